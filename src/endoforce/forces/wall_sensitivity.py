"""Sensitivity of the wall reaction to turgor: alpha_T(r) and R'_W (the paper's eq. A5, Fig. A6;
docs/model.md §5, "Wall-model sensitivity").

The wall and turgor alone, f_W + P0, set where the membrane stops needing a pull: R'_W, the
first radius where f_W + P0 turns from > 0 (no contact over the dimple) to < 0 (the wall pushes
back harder than turgor). The wall model is solved at the pressures P_n (default 0.25, 0.5,
0.75 MPa) on the same profile, and

    alpha_T(r) = max_n | (f_W + P)(r; P_n) - (f_W + P)(r; P0) |,

the largest change of f_W + P0 over the pressures, with P0 the central pressure (0.5 MPa).
R'_W_range is where the band (f_W + P0) -+ alpha_T crosses zero: the spread of R'_W that the
wall's dependence on turgor allows. The paper's own wording of eq. A5 is not reproduced in this
repository; this is endoforce's reading of it (docs/model.md §5). A second, smaller measure is
reported beside it: the same maximum after scaling each curve by P0 / P_n, which is zero for a
wall that responds linearly to turgor, so it isolates the contact nonlinearity (how far the
contact region moves with P).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from endoforce.choices import WALL_MODELS, WALLS
from endoforce.forces.balance import first_pull_to_push_crossing, forces_grid, solve_wall
from endoforce.forces.shape import GaussianShape
from endoforce.params import Params
from endoforce.results import Status

#: The paper's pressures P_n of eq. A5, MPa (the centre is the baseline turgor).
PRESSURES_MPA = (0.25, 0.5, 0.75)


@dataclass(frozen=True)
class WallSensitivity:
    """f_W + P at each pressure, alpha_T(r) and R'_W (eq. A5).

    Attributes
    ----------
    r_nm : forces grid 0 .. R_A, nm.
    pressures_mpa : the pressures P_n, MPa (ascending).
    P0_mpa : the central pressure, MPa (one of ``pressures_mpa``).
    fW_plus_P_mpa : f_W + P_n on the grid, one row per pressure, MPa.
    alpha_T_mpa : max_n |(f_W + P)(P_n) - (f_W + P)(P0)|, MPa.
    alpha_linear_mpa : the same after scaling each curve by P0/P_n (contact nonlinearity), MPa.
    R_W_prime_nm : where f_W + P0 = 0 at P0 (first + to - crossing), nm.
    R_W_prime_range_nm : (lower, upper) crossing of (f_W + P0) -+ alpha_T, nm.
    R_W_prime_linear_range_nm : the same for alpha_linear, nm.
    R_W_prime_per_pressure_nm : R'_W at each P_n, nm.
    wall : wall model ("continuum" or "spring").
    params : the parameters (P0 = the central pressure).
    elapsed_s : seconds the wall solves took.
    """

    r_nm: np.ndarray
    pressures_mpa: tuple[float, ...]
    P0_mpa: float
    fW_plus_P_mpa: np.ndarray
    alpha_T_mpa: np.ndarray
    alpha_linear_mpa: np.ndarray
    R_W_prime_nm: float
    R_W_prime_range_nm: tuple[float, float]
    R_W_prime_linear_range_nm: tuple[float, float]
    R_W_prime_per_pressure_nm: tuple[float, ...]
    wall: str
    params: Params
    elapsed_s: float = 0.0
    status: Status = Status.CONVERGED

    @property
    def fW_plus_P0_mpa(self) -> np.ndarray:
        """f_W + P0 at the central pressure, MPa."""
        return self.fW_plus_P_mpa[self.pressures_mpa.index(self.P0_mpa)]

    def summary(self) -> dict[str, Any]:
        """summary.json of ``endoforce wall-sensitivity`` (docs/model.md §10)."""
        return {
            "R_W_prime_nm": self.R_W_prime_nm,
            "R_W_prime_range_nm": list(self.R_W_prime_range_nm),
            "R_W_prime_linear_range_nm": list(self.R_W_prime_linear_range_nm),
            "R_W_prime_per_pressure_nm": dict(zip(
                (f"{p:g}" for p in self.pressures_mpa), self.R_W_prime_per_pressure_nm,
                strict=True)),
            "alpha_T_max_mpa": float(np.max(self.alpha_T_mpa)),
            "alpha_T_at_R_W_prime_mpa": float(np.interp(self.R_W_prime_nm, self.r_nm,
                                                        self.alpha_T_mpa)),
            "alpha_linear_max_mpa": float(np.max(self.alpha_linear_mpa)),
            "pressures_mpa": list(self.pressures_mpa),
            "P0_mpa": self.P0_mpa,
            "wall_model": self.wall,
            "status": str(self.status),
            "elapsed_s": self.elapsed_s,
            "params": self.params.to_dict(),
        }


def zero_crossing_nm(r_nm: np.ndarray, fW_plus_P_mpa: np.ndarray) -> float:
    """First radius where f_W + P turns from > 0 to < 0, interpolated (R'_W)."""
    try:
        return first_pull_to_push_crossing(r_nm, -np.asarray(fW_plus_P_mpa, dtype=float))
    except ValueError as exc:
        raise ValueError(f"f_W + P has no + to - crossing inside R_A, so no R'_W: {exc}") from exc


def _check_pressures(pressures: Sequence[float], P0: float) -> tuple[float, ...]:
    values = tuple(sorted(float(p) for p in pressures))
    if len(values) < 2:
        raise ValueError(f"pressures={list(pressures)}: give at least two pressures (MPa)")
    if any(not np.isfinite(p) or p <= 0 for p in values):
        raise ValueError(f"pressures={list(pressures)}: every pressure must be > 0 MPa")
    if len(set(values)) != len(values):
        raise ValueError(f"pressures={list(pressures)}: a pressure is repeated")
    if P0 not in values:
        raise ValueError(f"pressures={list(pressures)} must include the central turgor "
                         f"P0={P0:g} MPa (set P0 to one of them)")
    return values


def wall_sensitivity(params: Params | None = None, *,
                     pressures: Sequence[float] = PRESSURES_MPA, wall: str = "continuum",
                     wall_options: dict[str, Any] | None = None) -> WallSensitivity:
    """alpha_T(r), R'_W and its range from the wall model at the pressures P_n (eq. A5).

    Parameters
    ----------
    params : model parameters; ``params.P0`` is the central pressure and must be one of
        ``pressures`` (default baseline, P0 = 0.5 MPa). The profile is the Gaussian of
        ``params`` (A, beta).
    pressures : the pressures P_n, MPa (default 0.25, 0.5, 0.75).
    wall : "continuum" (default) or "spring".
    wall_options : keyword options of the wall solver (mesh size, order).

    Returns
    -------
    WallSensitivity
    """
    t0 = time.perf_counter()
    params = Params() if params is None else params
    WALLS.check(wall, WALL_MODELS)
    values = _check_pressures(pressures, params.P0)
    shape = GaussianShape.from_params(params)
    r = forces_grid(params.R_A)
    curves = np.array([solve_wall(wall, shape, params.replace(P0=p), r, wall_options).f_W_mpa + p
                       for p in values])
    centre = curves[values.index(params.P0)]
    alpha = np.max(np.abs(curves - centre), axis=0)
    scaled = curves * (params.P0 / np.asarray(values))[:, None]
    alpha_lin = np.max(np.abs(scaled - centre), axis=0)
    R_prime = zero_crossing_nm(r, centre)
    result = WallSensitivity(
        r_nm=r, pressures_mpa=values, P0_mpa=params.P0, fW_plus_P_mpa=curves,
        alpha_T_mpa=alpha, alpha_linear_mpa=alpha_lin, R_W_prime_nm=R_prime,
        R_W_prime_range_nm=(zero_crossing_nm(r, centre - alpha),
                            zero_crossing_nm(r, centre + alpha)),
        R_W_prime_linear_range_nm=(zero_crossing_nm(r, centre - alpha_lin),
                                   zero_crossing_nm(r, centre + alpha_lin)),
        R_W_prime_per_pressure_nm=tuple(zero_crossing_nm(r, c) for c in curves),
        wall=wall, params=params, elapsed_s=time.perf_counter() - t0)
    return result
