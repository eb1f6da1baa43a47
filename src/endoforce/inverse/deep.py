"""The growth profile along a membrane of any depth from its required force (docs/model.md
§12.9): ``actin.deep_forward.DeepGrowthModel`` as a
:class:`~endoforce.inverse.forward.ForwardModel`, fitted by
:func:`endoforce.inverse.inversion.invert` unchanged.

The coordinate of the fit is the face's area radius rho(s) = sqrt(A(s)/pi) (2 pi rho d rho =
dA): the inversion's disk weights 2 pi r dr become the membrane's area along s, E_A is the
area-weighted misfit of docs/model.md §8 on the curved membrane, and on a flat membrane rho = r.
The required force comes along the meridian's s (``forces.balance.ForceBalance``'s f_A on its
grid); :func:`invert_deep` resamples it onto rho.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np
from scipy.optimize import lsq_linear

from endoforce.actin.deep_body import DeepOptions
from endoforce.actin.deep_face import DeepFace
from endoforce.actin.deep_forward import DeepGrowthModel
from endoforce.actin.options import Stop
from endoforce.actin.result import GrowthConvergenceError, GrowthResult
from endoforce.inverse.forward import ForwardFailure, GrowthBasis, as_function
from endoforce.inverse.gauss_newton import GaussNewtonOptions
from endoforce.inverse.inversion import InversionOptions, InversionResult, invert
from endoforce.params import Params
from endoforce.results import Status

#: A deep fit whose normalised misfit E_A (docs/model.md §8) exceeds this describes less than
#: half of the required force: it is reported stopped, never converged (the paper's fit: 0.027).
DEEP_MAX_E_A = 0.5
#: B-splines of q(rho) in a deep fit: fewer than the flat fit's 40 (a Jacobian costs one
#: tangent solve and two face evaluations per function).
DEEP_N_BASIS = 20
#: The default face condition of the deep fit of a traced site: bonded (the network glued to
#: the membrane). The slipping face (exact, docs/model.md §12.9) is ``face="slip"``
#: (``endoforce invert --face slip``); docs/deepnetwork.md has where its body reaches.
DEEP_FIT_FACE = "bonded"
#: Gauss-Newton iterations of a deep fit (each ~0.5-2 s: one tangent solve per function).
DEEP_MAX_ITERATIONS = 40
#: A warm-started forward solve of the fit (from the last accepted state, or a start's growth
#: step from the one before) fails once its growth path's step is cut more than this often:
#: the fit then regrows that state from no growth, or starts from the last grown one, as after
#: any failed warm solve (docs/model.md §12.9, "The fit"). A warm path that fails cuts its
#: step 14-19 times before the step falls below 1e-4; those that succeed in the fits of
#: docs/deepnetwork.md cut it at most 3 times (benchmarks/RESULTS.md). Solves from no growth
#: are not capped: one of the 10 nm site's succeeds after 15 cuts.
DEEP_WARM_MAX_CUTS = 4
#: Iterations whose forward solve failed from the warm and the cold start before a deep fit
#: stops as unreachable (``GaussNewtonOptions.max_failed_iterations``; the flat fit's is 2):
#: each costs two failing growth paths (5-14 s each on docs/deepnetwork.md's sites), and there
#: no converged fit has such an iteration, while every fit that went on past one stopped
#: anyway (a second one, or E_A > DEEP_MAX_E_A); it stops sooner now (benchmarks/RESULTS.md).
DEEP_MAX_FAILED_ITERATIONS = 1


class DeepForwardModel:
    """Adapter: grow / solve at fixed q (warm) / Jacobian, on the grid ``r_nm`` of rho."""

    def __init__(self, face: DeepFace, params: Params, r_nm: np.ndarray,
                 n_basis: int = DEEP_N_BASIS, options: DeepOptions = DeepOptions()) -> None:
        self.model = DeepGrowthModel(face, params, options, r_nm=r_nm)
        self.r_nm = self.model.r_nm
        # q along the whole face (the network covers it), compared on r_nm only
        self.basis = GrowthBasis.uniform(self.model.rho_max_nm, n_basis)
        self._phis = [self._phi(j) for j in range(self.basis.n)]
        self.solves = self.jacobians = 0

    def _phi(self, j: int) -> Callable[[np.ndarray], np.ndarray]:
        return lambda rho: self.basis.matrix(rho)[:, j]

    def grow(self, g, stop: Stop) -> GrowthResult:
        """Grow q = t g (g on r_nm, or a function of rho) from t = 0 until ``stop``."""
        g_fn = as_function(g, self.r_nm)
        self.solves += 1
        try:
            return self.model.grow(g_fn, stop, warm_max_cuts=DEEP_WARM_MAX_CUTS)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc), exc.last_result) from exc

    def solve_coeffs(self, coeffs: np.ndarray, initial: GrowthResult | None = None
                     ) -> GrowthResult:
        c = np.asarray(coeffs, dtype=float).copy()
        self.solves += 1
        try:
            res = self.model.solve_fixed(lambda rho: self.basis.evaluate(c, rho), initial,
                                         warm_max_cuts=DEEP_WARM_MAX_CUTS)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
        return GrowthResult(**{**res.__dict__, "coeffs": c})

    def jacobian(self, state: GrowthResult) -> np.ndarray:
        self.jacobians += 1
        return self.model.sensitivity(state, self._phis)


def linear_start(model: DeepForwardModel, f_target_mpa: np.ndarray,
                 smoothness: float = GaussNewtonOptions().smoothness) -> np.ndarray:
    """The start of a deep fit: the non-negative coefficients c whose force in the linear
    response about the ungrown network, f(0) + J(0) c, best matches f_target on the area
    weights of docs/model.md §8, with the Gauss-Newton fit's curvature penalty on c
    (docs/model.md §12.9, "The fit"). On a short face the paper's tanh start is nearly zero
    where the force is compared, and the fit's trust region, relative to the growth it has,
    needs dozens of steps to leave it; the linear response starts at the right size and
    shape."""
    zero = model.solve_coeffs(np.zeros(model.basis.n))
    J = model.jacobian(zero)
    r = model.r_nm
    sw = np.sqrt(2.0 * np.pi * r * np.gradient(r))
    A = sw[:, None] * J
    b = sw * (np.asarray(f_target_mpa, dtype=float) - zero.f_sim_mpa)
    # the penalty scaled to the system (the fit's own is relative to its coefficients' size)
    D2 = np.diff(np.eye(model.basis.n), 2, axis=0) * np.sqrt(smoothness) * np.linalg.norm(A, 2)
    return lsq_linear(np.vstack([A, D2]), np.r_[b, np.zeros(D2.shape[0])],
                      bounds=(0.0, np.inf), method="bvls").x


def required_on_area_radius(face: DeepFace, s_nm: np.ndarray, f_nm: np.ndarray,
                            rho_nm: np.ndarray) -> np.ndarray:
    """The required force f(s) of a meridian resampled at the face's area radii rho (the
    meridian's s and the face's agree: the face is the meridian cut at the sphere)."""
    return np.interp(face.arc_length_at_area_radius(rho_nm), np.asarray(s_nm, dtype=float),
                     np.asarray(f_nm, dtype=float))


def invert_deep(face: DeepFace, s_nm: np.ndarray, f_target_mpa: np.ndarray, params: Params, *,
                s_max_nm: float | None = None, n_grid: int = 161, n_basis: int = DEEP_N_BASIS,
                options: DeepOptions = DeepOptions(),
                inversion: InversionOptions | None = None,
                progress: Callable[[str], None] | None = None) -> InversionResult:
    """Growth profile q(rho) along the face whose normal traction matches the required
    force f_target(s) (docs/model.md §12.9): Gauss-Newton of docs/model.md §8 on the deep
    model. Returns the :class:`InversionResult` on the grid of rho (``r_nm``), its E_A, mass
    budget and strain; the face's arc length of each grid point is
    ``face.arc_length_at_area_radius(result.r_nm)``. ``s_max_nm`` (default: the whole face)
    ends the compared part of the face: beyond a contact line the membrane lies on the wall,
    which takes any push, so the required force there is not the membrane's to say; the
    network still covers the whole face and grows there."""
    s_end = face.length_nm if s_max_nm is None else min(float(s_max_nm), face.length_nm)
    if not s_end > 0:
        raise ValueError(f"s_max_nm={s_max_nm} must be positive")
    rho = np.linspace(0.0, float(face.area_radius_nm(s_end)), n_grid)
    f_rho = required_on_area_radius(face, s_nm, f_target_mpa, rho)
    model = DeepForwardModel(face, params, rho, n_basis, options)
    if inversion is not None:
        return judged(invert(rho, f_rho, params, forward=model, options=inversion,
                             progress=progress))
    # the linear start first; the paper's tanh start where that fit does not converge
    # (docs/model.md §12.9, "The fit"), the better of the two kept
    started = time.perf_counter()
    gn = GaussNewtonOptions(max_iterations=DEEP_MAX_ITERATIONS, irls_rounds=0,
                            max_failed_iterations=DEEP_MAX_FAILED_ITERATIONS)
    base = InversionOptions(start="tanh", n_basis=n_basis, check_reachability=False,
                            gauss_newton=gn)
    try:
        first = judged(invert(rho, f_rho, params, forward=model, progress=progress,
                              options=replace(base, start="linear", start_coeffs=tuple(
                                  linear_start(model, f_rho)))))
    except ForwardFailure as exc:
        first, why = None, f"the linear start failed ({exc})"
    else:
        if str(first.status) == "converged":
            return first
        why = f"from the linear start: {first.status}, E_A = {first.E_A:.3g}"
    if progress is not None:
        progress(f"deep growth fit: {why}; fitting again from the tanh start")
    second = judged(invert(rho, f_rho, params, forward=model, options=base, progress=progress))
    best = second if first is None or str(second.status) == "converged" or (
        second.E_A < first.E_A) else first
    return replace(best, elapsed_s=time.perf_counter() - started,
                   message=f"{best.message} (the better of the linear and the tanh start; "
                           f"{why})")


def invert_meridian(s_nm: np.ndarray, r_nm: np.ndarray, z_nm: np.ndarray, psi: np.ndarray,
                    f_n_mpa: np.ndarray, params: Params, *, face: str = DEEP_FIT_FACE,
                    progress: Callable[[str], None] | None = None
                    ) -> tuple[InversionResult, np.ndarray]:
    """The deep fit of a traced site (docs/model.md §12.9, "Commands"): its meridian (s, r, z,
    psi on one grid, from the pole) cut at the R_A sphere as the face, its required normal
    force f_A . n along s as the target over the whole face, the ``face`` condition
    (:data:`DEEP_FIT_FACE`). Returns the fit and the face's arc length of each grid point,
    nm. ValueError when the meridian does not reach the sphere."""
    deep_face = DeepFace.from_meridian(s_nm, r_nm, z_nm, psi, params.R_A)
    if progress is not None:
        progress(f"deep growth fit: face {deep_face.length_nm:.0f} nm along s, {face} "
                 "(docs/model.md §12.9)")
    fit = invert_deep(deep_face, s_nm, f_n_mpa, params, options=DeepOptions(face=face),
                      progress=progress)
    return fit, np.asarray(deep_face.arc_length_at_area_radius(fit.r_nm), dtype=float)


def judged(fit: InversionResult) -> InversionResult:
    """``fit``, stopped with the reason when its E_A exceeds :data:`DEEP_MAX_E_A`: a fit that
    did not move, or moved nowhere useful, is no fit, whatever its steps converged to."""
    if fit.E_A > DEEP_MAX_E_A and str(fit.status) == "converged":
        return replace(fit, status=Status.STOPPED, message=(
            f"the growth does not describe the required force: E_A = {fit.E_A:.3g} > "
            f"{DEEP_MAX_E_A:g} (docs/model.md §12.9); {fit.message}"))
    return fit


__all__ = ["DEEP_FIT_FACE", "DEEP_MAX_E_A", "DEEP_MAX_FAILED_ITERATIONS", "DEEP_MAX_ITERATIONS",
           "DEEP_N_BASIS", "DEEP_WARM_MAX_CUTS",
           "DeepForwardModel", "invert_deep", "invert_meridian", "judged", "linear_start",
           "required_on_area_radius"]
