"""What every wall model returns, and the eq. 13 balance they all satisfy (docs/model.md §5)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from endoforce.disk import disk_force_pn
from endoforce.results import Status


@dataclass(frozen=True)
class WallResult:
    """Wall reaction on the forces grid.

    Attributes
    ----------
    r_nm : radial grid, nm (0 .. R_A).
    f_W_mpa : wall force density on the membrane, MPa, <= 0 (the wall pushes it back).
    delta_nm : uniform push of the membrane toward the wall that satisfies eq. 13, nm.
    contact_start_nm : smallest radius in contact with the wall, nm.
    iterations : contact iterations (active-set steps) summed over the delta search.
    balance_residual : (turgor force + wall force) / turgor force over the disk (eq. 13).
    model : "spring" or "continuum".
    elapsed_s : time the wall solve took, s.
    status : converged (eq. 13 solved by root finding; a failure raises instead).
    info : model-specific extras (dofs, mesh size, timings, ...).
    """

    r_nm: np.ndarray
    f_W_mpa: np.ndarray
    delta_nm: float
    contact_start_nm: float
    iterations: int
    balance_residual: float
    model: str
    elapsed_s: float = 0.0
    status: Status = Status.CONVERGED
    info: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The scalar fields, names with units (summary.json keys ``wall_*``)."""
        return {
            "wall_model": self.model,
            "wall_status": self.status,
            "wall_contact_start_nm": self.contact_start_nm,
            "wall_iterations": self.iterations,
            "wall_balance_residual": self.balance_residual,
            "wall_elapsed_s": self.elapsed_s,
        }


def turgor_balance_residual(r_nm: np.ndarray, f_W_mpa: np.ndarray, P0_mpa: float) -> float:
    """Relative eq. 13 residual: (int 2 pi r P0 + int 2 pi r f_W) / int 2 pi r P0."""
    turgor = np.pi * r_nm[-1] ** 2 * P0_mpa
    return (turgor + disk_force_pn(r_nm, f_W_mpa)) / turgor if turgor > 0 else 0.0
