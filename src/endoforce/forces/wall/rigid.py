"""The rigid wall (docs/model.md §12.6, "The rigid wall"): a plane the membrane may lie on but
not enter, frictionless and non-adhesive, as the forward solver's ``contact`` base has it
(docs/model.md §12.8).

Where the membrane lies on the plane, its normal balance holds between the membrane, the turgor
and the actin on one side and the wall on the other, and a traced shape cannot tell the wall's
push from the network's: the rigid wall takes all of it there (f_A = 0 on the contact), and the
actin force is what is left inside the contact radius. So the pull F_A over the pulling region
is pinned by the shape while the wall carries the turgor (hundreds of pN at yeast turgor); the
net axial actin force F_axial is then minus the pull, not eq. 13's zero: the network's push on
the base beside the wall is not resolved from the shape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from endoforce.forces.envelope import on_envelope
from endoforce.forces.meridian.geometry import Meridian, cumulative
from endoforce.forces.wall.base import WallResult

#: A point lies on the wall when it is on the upper envelope within this of the wall plane, nm:
#: a traced membrane is never exactly on it (tracing scatter ~0.5-1 nm, docs/model.md §12.1).
RIGID_TOL_NM = 0.5
#: ... and no steeper than this (sin psi): the membrane on a plane is flat.
RIGID_MAX_SLOPE = 0.05


@dataclass(frozen=True)
class RigidWallResult(WallResult):
    """A :class:`WallResult` on the meridian's own points (``r_nm``; 0 off the contact), with
    the points on the wall (``on_wall``), the contact's extent and the largest pull the wall
    would have to exert (should be <= 0: a non-adhesive wall only pushes)."""

    on_wall: np.ndarray | None = None
    contact_radius_nm: float = float("nan")
    wall_force_pN: float = float("nan")
    max_pull_mpa: float = float("nan")

    def summary(self) -> dict[str, Any]:
        out = super().summary()
        out.update(wall_contact_radius_nm=self.contact_radius_nm,
                   wall_force_pN=self.wall_force_pN, wall_max_pull_mpa=self.max_pull_mpa)
        return out


def wall_plane_nm(meridian: Meridian) -> float:
    """Height of the wall plane in the meridian's frame: its far-field level (where the depth
    is measured from, :attr:`Meridian.depth_nm`)."""
    m = meridian
    return float(m.z_nm[-1] if m.far_field_z_nm is None else m.far_field_z_nm)


def on_wall(meridian: Meridian, tol_nm: float = RIGID_TOL_NM,
            max_slope: float = RIGID_MAX_SLOPE) -> np.ndarray:
    """The points that lie on the wall: on the upper envelope (seen by the wall), within
    ``tol_nm`` of the wall plane, and flat to ``max_slope``."""
    m = meridian
    close = m.z_nm >= wall_plane_nm(m) - tol_nm
    return on_envelope(m) & close & (np.abs(np.sin(m.psi)) <= max_slope)


def rigid_wall(meridian: Meridian, f_n_free_mpa: np.ndarray, P0_mpa: float,
               tol_nm: float = RIGID_TOL_NM, max_slope: float = RIGID_MAX_SLOPE
               ) -> RigidWallResult:
    """The rigid wall's reaction: on the contact (:func:`on_wall`) the wall pressure is the
    normal actin force the balance would need there without a wall, ``f_n_free_mpa`` (so that
    f_A = 0 on the contact), 0 elsewhere (docs/model.md §12.6).

    Raises ValueError when no point lies on the wall: a rigid wall needs a membrane that
    reaches its plane (trace the flat membrane beside the site, or use ``--wall continuum``).
    """
    m = meridian
    contact = on_wall(m, tol_nm, max_slope)
    if not contact.any():
        raise ValueError(
            f"wall 'rigid': no point of the membrane lies on the wall plane (flat, within "
            f"{tol_nm:g} nm of the far-field level): trace the flat membrane beside the site "
            "out to where it lies on the wall, or use --wall continuum")
    f_W = np.where(contact, np.asarray(f_n_free_mpa, dtype=float), 0.0)
    r = m.r_nm
    r_c = float(r[contact].min())
    # the wall's axial reaction on the contact (n = e_z there to max_slope), along s
    dA = 2 * np.pi * r * np.cos(m.psi)
    wall_pN = float(cumulative(f_W * dA, m.s_nm)[-1])
    turgor = P0_mpa * np.pi * r[-1] ** 2
    return RigidWallResult(
        r_nm=r.copy(), f_W_mpa=f_W, delta_nm=0.0, contact_start_nm=r_c, iterations=0,
        balance_residual=(turgor + wall_pN) / turgor if turgor > 0 else float("nan"),
        model="rigid", on_wall=contact, contact_radius_nm=r_c, wall_force_pN=wall_pN,
        max_pull_mpa=float(np.max(f_W[contact])))
