"""The regrow stage of a study point: the paper's Table A2 as it defines it (docs/studies.md,
"Table A2").

The baseline growth profile g(R) is fitted once (per process) at the baseline parameters
(docs/model.md §1) and then held fixed: at each point it is regrown under the point's
parameters, in the paper's two ways (docs/model.md §7, §8),

- linear strains, stopped at a peak elastic strain of 0.1, E_A of the normalised forces;
- nonlinear (Fung), grown until the peak pull equals the point's required peak pull, E_A at
  full magnitude (``regrow_E_A``, the paper's stop rule); and, beside it, the baseline's fitted
  growth amount q(R) itself regrown unchanged (``regrow_E_A_fixed_q``), which at the baseline
  gives back the fit's own E_A. The two differ because a Gauss-Newton fit does not put its
  peak pull exactly at the required one (docs/studies.md, "Table A2").

Each column regrows the baseline fit of its own kind (the linear-strain fit for the linear
column, the full-magnitude fit for the nonlinear one), both by the default method
(Gauss-Newton). g is a function of the reference radius; beyond the baseline R_A (a larger
network) it is continued at its edge value.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from endoforce.params import Params

#: [regrow] keys that are not GrowthOptions fields: the inversion method of the baseline fits.
REGROW_KEYS = ("method",)


@lru_cache(maxsize=8)
def baseline_fit(linear: bool, method: str = "gauss-newton",
                 growth_items: tuple[tuple[str, Any], ...] = ()
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R_nm, g, q) of the baseline fit of one kind (continuum wall, docs/model.md §1 baseline);
    cached per process, so a study's points share it."""
    from endoforce import inverse
    from endoforce.actin.options import GrowthOptions
    from endoforce.forces.balance import compute_forces

    params = Params()
    forces = compute_forces(params)
    options = inverse.InversionOptions(growth=GrowthOptions(**dict(growth_items)))
    fit = inverse.invert(forces.r_nm, forces.f_A_mpa, params, method=method, linear=linear,
                         options=options)
    return (np.asarray(fit.r_nm, dtype=float), np.asarray(fit.g, dtype=float),
            np.asarray(fit.q, dtype=float))


def fixed_profile(R_nm: np.ndarray, g: np.ndarray) -> Any:
    """g(R) by linear interpolation, continued at the end values outside the table."""
    def profile(R: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(R, dtype=float), R_nm, g)
    return profile


def run_regrow(forces: Any, options: dict[str, Any]) -> dict[str, float]:
    """Both Table A2 columns at one point: E_A of the fixed baseline profiles regrown under the
    point's parameters (``forces.params``) against the point's required force f_A."""
    from endoforce.actin import forward
    from endoforce.actin.options import GrowthOptions, default_stop
    from endoforce.inverse.metrics import fit_error

    method = str(options.pop("method", "gauss-newton"))
    growth_items = tuple(sorted(options.items()))
    out: dict[str, float] = {}
    for linear, suffix in ((True, "_linear"), (False, "")):
        R, g, q = baseline_fit(linear, method, growth_items)
        model = forward.GrowthModel(forces.params, GrowthOptions(linear=linear, **options))
        stop = default_stop(forces.params, forces.f_A_mpa, linear)
        res = model.solve(fixed_profile(R, g), stop, r_nm=forces.r_nm, network=False)
        if not linear:
            fixed = model.solve_fixed(fixed_profile(R, q), r_nm=forces.r_nm, network=False)
            out["regrow_E_A_fixed_q"] = fit_error(forces.r_nm, fixed.f_sim_mpa, forces.f_A_mpa,
                                                  False)
            out["regrow_fixed_q_converged"] = float(bool(fixed.converged))
            out["regrow_fixed_q_min_Je"] = float(fixed.min_Je)
        out[f"regrow_E_A{suffix}"] = fit_error(forces.r_nm, res.f_sim_mpa, forces.f_A_mpa,
                                               linear)
        out[f"regrow_E_A_reference{suffix}"] = fit_error(forces.r_nm, res.f_sim_ref_mpa,
                                                         forces.f_A_mpa, linear)
        out[f"regrow_t{suffix}"] = float(res.t)
        out[f"regrow_min_Je{suffix}"] = float(res.min_Je)
        out[f"regrow_max_strain{suffix}"] = float(res.max_strain)
        out[f"regrow_converged{suffix}"] = float(bool(res.converged))
    return out
