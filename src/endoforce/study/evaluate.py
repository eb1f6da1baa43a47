"""The default point function of a study: forces (SPEC sections 2-6), optionally the inversion
(SPEC section 8), as plain numbers and curves.

It runs in Dask worker processes: it takes everything from its :class:`StudyPoint` argument and
keeps no state between calls.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from endoforce.study.spec import CURVE_STEP_NM, OUTPUTS, StudyPoint


def evaluate_point(point: StudyPoint) -> dict[str, Any]:
    """Run one study point; returns {"outputs": {name: number}, "curves": {name: list}}.

    Curves (f_A(r), and g(r) when the inversion runs) are kept only for bootstrap samples,
    on a CURVE_STEP_NM grid, to keep the point files small.
    """
    from endoforce.balance import compute_forces

    params = point.params
    options = dict(point.forces_options)
    if point.halves is not None:
        shape = shape_from_halves(point.profiles, point.selection, point.halves)
        params = params.replace(A=shape.A_nm, beta=shape.beta_per_nm2)
        forces = compute_forces(params, shape=shape, wall=point.wall, **options)
    elif point.profiles is not None:
        forces = compute_forces(params, wall=point.wall, profiles=point.profiles,
                                selection=point.selection, **options)
    else:
        forces = compute_forces(params, wall=point.wall, **options)
    outputs = _numbers(forces.summary())
    keep_curves = point.sample is not None
    curves: dict[str, Any] = {}
    if keep_curves:
        r = curve_grid(params.R_A)
        curves["r_nm"] = r
        curves["f_A_mpa"] = np.interp(r, forces.r_nm, forces.f_A_mpa)
    if "invert" in point.run:
        from endoforce.inverse import invert

        inv = invert(forces.r_nm, forces.f_A_mpa, forces.params, **dict(point.invert_options))
        for name, (_, stage) in OUTPUTS.items():
            if stage == "invert" and _is_number(getattr(inv, name, None)):
                outputs[name] = float(getattr(inv, name))
        if keep_curves:
            r_g = np.asarray(inv.r_nm, dtype=float)
            g = np.asarray(inv.g, dtype=float)
            curves["g"] = np.interp(curves["r_nm"], r_g, g)
    return {"outputs": outputs, "curves": curves}


def curve_grid(R_A_nm: float) -> np.ndarray:
    """The radial grid of stored curves: 0 .. R_A in CURVE_STEP_NM steps."""
    n = max(int(round(R_A_nm / CURVE_STEP_NM)), 2)
    return np.linspace(0.0, R_A_nm, n + 1)


def selected_halves(profiles: str, selection: str | None) -> list[Any]:
    """The traced halves kept by ``selection`` (SPEC section 2 step 2), in a stable order."""
    from endoforce import profile

    return list(profile.select_halves(profile.read_profiles(profiles), selection or "all"))


def shape_from_halves(profiles: str | None, selection: str | None,
                      indices: tuple[int, ...]) -> Any:
    """Gaussian fit of the mean of the halves ``indices`` (with repeats: a bootstrap sample)."""
    from endoforce import profile
    from endoforce.shape import GaussianShape

    if profiles is None:
        raise ValueError("resampling halves needs a profiles file")
    halves = selected_halves(profiles, selection)
    fit = profile.mean_from_halves([halves[i] for i in indices])
    return GaussianShape(float(fit.A_nm), float(fit.beta_per_nm2))


def _numbers(d: dict[str, Any]) -> dict[str, float]:
    return {k: float(v) for k, v in d.items() if _is_number(v)}


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
