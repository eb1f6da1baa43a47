"""Spring-bed cell wall (docs/model.md §5): f_W = -k max(0, penetration), delta from eq. 13."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from endoforce.forces.wall.base import WallResult, disk_force_pn, turgor_balance_residual
from endoforce.params import Params

#: Spring-bed calibration (docs/model.md §5, docs/calibration.md): k = factor * E_W / h_W with
#: the factor for which the bare spring bed (f_M = f_CGP = 0, as in the paper's spring-bed
#: figures) gives R_W = 48 nm at baseline, the value the paper reports for its spring bed.
#: Recomputed by ``python -m endoforce.app.calibrate --spring`` (after beta). Not the default:
#: ``--wall spring`` keeps k = E_W / h_W; studies opt in with ``[forces] k_factor``.
SPRING_K_FACTOR_CALIBRATED = 1.453198


def spring_wall_force(w_nm: np.ndarray, delta_nm: float, k_mpa_per_nm: float) -> np.ndarray:
    """f_W(r) = -k max(0, w(r) + delta): the membrane, pushed up by delta, penetrates the wall
    (bottom face at z = 0) by w + delta where that is positive; points are independent."""
    return -k_mpa_per_nm * np.maximum(0.0, w_nm + delta_nm)


def solve_spring_wall(w: Callable[[np.ndarray], np.ndarray], params: Params,
                      r_nm: np.ndarray, k_mpa_per_nm: float | None = None,
                      k_factor: float | str = 1.0) -> WallResult:
    """Spring-bed wall reaction with delta from eq. 13, found by bracketed root finding.

    Parameters
    ----------
    w : membrane height w(r) in nm (<= 0 at the dimple), vectorised.
    params : model parameters (P0, E_W, h_W).
    r_nm : forces grid 0 .. R_A, nm.
    k_mpa_per_nm : bed stiffness; default ``k_factor`` E_W / h_W.
    k_factor : multiplies E_W / h_W when ``k_mpa_per_nm`` is not given; "calibrated" is
        :data:`SPRING_K_FACTOR_CALIBRATED`.
    """
    # scipy is imported on use: the figures are drawn without it
    from scipy.optimize import brentq

    t0 = time.perf_counter()
    factor = spring_k_factor(k_factor)
    k = factor * params.k_spring_mpa_per_nm if k_mpa_per_nm is None else float(k_mpa_per_nm)
    if not k > 0:
        raise ValueError(f"spring-bed stiffness k={k} MPa/nm must be positive")
    w_grid = np.asarray(w(r_nm), dtype=float)
    turgor_pn = np.pi * r_nm[-1] ** 2 * params.P0

    def imbalance(delta: float) -> float:
        return turgor_pn + disk_force_pn(r_nm, spring_wall_force(w_grid, delta, k))

    if params.P0 == 0:
        delta = float(-w_grid.max())
    else:
        lo = float(-w_grid.max())  # no contact anywhere: imbalance = turgor > 0
        hi = lo + params.P0 / k + float(w_grid.max() - w_grid.min()) + 1.0
        delta = brentq(imbalance, lo, hi, xtol=1e-14, rtol=1e-14, maxiter=200)
    f_W = spring_wall_force(w_grid, delta, k)
    in_contact = np.nonzero(f_W < 0)[0]
    start = float(r_nm[in_contact[0]]) if in_contact.size else float("nan")
    return WallResult(r_nm=r_nm, f_W_mpa=f_W, delta_nm=float(delta), contact_start_nm=start,
                      iterations=0,
                      balance_residual=turgor_balance_residual(r_nm, f_W, params.P0),
                      model="spring", elapsed_s=time.perf_counter() - t0,
                      info={"k_mpa_per_nm": k, "k_factor": factor})


def spring_k_factor(value: float | str) -> float:
    """The factor on E_W / h_W: a positive number, or "calibrated"."""
    if value == "calibrated":
        return SPRING_K_FACTOR_CALIBRATED
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ValueError(f"spring-bed k_factor={value!r} must be a positive number or "
                         "'calibrated'")
    return float(value)
