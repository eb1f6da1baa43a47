"""Calibration of BETA_DEFAULT (docs/model.md §9): the beta for which the baseline continuum-wall
force balance gives R_W = 48 nm.

The paper does not print the Gaussian width of its mean profile; this is the one calibration the
docs/model.md §9 allows. Everything else (F_A in particular) then follows from the physics.

Run ``python -m endoforce.app.calibrate`` (prints the result as JSON); ``--write`` also puts the
value into ``src/endoforce/params.py`` (the BETA_DEFAULT and BETA_CALIBRATED lines only).
See docs/calibration.md.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any

from scipy.optimize import brentq

from endoforce.forces.balance import compute_forces
from endoforce.params import Params
from endoforce.results import Status

#: The paper's endocytic width at baseline (Tweten et al. 2017, docs/model.md §9), nm.
R_W_PAPER_NM = 48.0
#: The paper's required actin force at baseline, pN (a check, not a target).
F_A_PAPER_PN = 2800.0
#: Bracket for beta, 1/nm^2: e-folding radii 1/sqrt(beta) from 35 nm down to 14 nm.
BETA_BRACKET = (8e-4, 5e-3)
#: brentq tolerance on beta, 1/nm^2 (R_W moves by ~2e-4 nm per 1e-9 of beta).
BETA_XTOL = 1e-10


@dataclass(frozen=True)
class Calibration:
    """Calibrated beta and the baseline numbers it gives."""

    beta_per_nm2: float
    R_W_nm: float
    F_A_pN: float
    delta_nm: float
    contact_start_nm: float
    net_force_residual: float
    target_R_W_nm: float
    evaluations: int
    wall_options: dict[str, Any]
    elapsed_s: float
    status: Status = Status.CONVERGED

    def summary(self) -> dict[str, Any]:
        """Every field, JSON-ready."""
        return asdict(self)


def calibrate_beta(params: Params | None = None, *, target_R_W_nm: float = R_W_PAPER_NM,
                   bracket: tuple[float, float] = BETA_BRACKET,
                   wall_options: dict[str, Any] | None = None,
                   xtol: float = BETA_XTOL) -> Calibration:
    """beta with R_W(beta) = target at ``params`` (default baseline), continuum wall, by brentq.

    R_W is computed by :func:`endoforce.forces.balance.compute_forces` (docs/model.md §6) with the
    default continuum wall (docs/model.md §5), f_M and f_CGP included.
    """
    params = Params() if params is None else params
    opts = dict(wall_options or {})
    t0 = time.perf_counter()
    count = {"n": 0}

    def miss(beta: float) -> float:
        count["n"] += 1
        fb = compute_forces(params.replace(beta=beta), wall="continuum", wall_options=opts)
        return fb.R_W_nm - target_R_W_nm

    lo, hi = bracket
    f_lo, f_hi = miss(lo), miss(hi)
    if f_lo * f_hi > 0:
        raise RuntimeError(f"R_W - {target_R_W_nm} has the same sign at beta = {lo:g} "
                           f"({f_lo:+.3g} nm) and {hi:g} ({f_hi:+.3g} nm): widen the bracket")
    beta = brentq(miss, lo, hi, xtol=xtol, rtol=1e-12, maxiter=100)
    fb = compute_forces(params.replace(beta=beta), wall="continuum", wall_options=opts)
    return Calibration(beta_per_nm2=float(beta), R_W_nm=fb.R_W_nm, F_A_pN=fb.F_A_pN,
                       delta_nm=fb.delta_nm, contact_start_nm=fb.wall.contact_start_nm,
                       net_force_residual=fb.net_force_residual,
                       target_R_W_nm=target_R_W_nm, evaluations=count["n"] + 1,
                       wall_options=opts, elapsed_s=time.perf_counter() - t0)


@dataclass(frozen=True)
class SpringCalibration:
    """Calibrated spring-bed factor k = factor E_W / h_W and the bare baseline it gives."""

    k_factor: float
    k_mpa_per_nm: float
    R_W_nm: float
    F_A_pN: float
    target_R_W_nm: float
    F_A_uncalibrated_pN: float
    R_W_uncalibrated_nm: float
    elapsed_s: float
    status: Status = Status.CONVERGED

    def summary(self) -> dict[str, Any]:
        """Every field, JSON-ready."""
        return asdict(self)


def calibrate_spring(params: Params | None = None, *, target_R_W_nm: float = R_W_PAPER_NM,
                     bracket: tuple[float, float] = (0.1, 10.0)) -> SpringCalibration:
    """The factor on k = E_W / h_W for which the bare spring bed (f_M = f_CGP = 0, the paper's
    spring-bed figures) gives R_W = target at ``params`` (default baseline, calibrated beta);
    docs/calibration.md, "The spring bed"."""
    params = Params() if params is None else params
    t0 = time.perf_counter()

    def bare(factor: float) -> Any:
        return compute_forces(params, wall="spring", include_membrane=False,
                              include_coat=False, wall_options={"k_factor": factor})

    factor = brentq(lambda f: bare(f).R_W_nm - target_R_W_nm, *bracket, xtol=1e-9)
    fb, plain = bare(factor), bare(1.0)
    return SpringCalibration(k_factor=float(factor),
                             k_mpa_per_nm=float(factor * params.k_spring_mpa_per_nm),
                             R_W_nm=fb.R_W_nm, F_A_pN=fb.F_A_pN, target_R_W_nm=target_R_W_nm,
                             F_A_uncalibrated_pN=plain.F_A_pN,
                             R_W_uncalibrated_nm=plain.R_W_nm,
                             elapsed_s=time.perf_counter() - t0)
