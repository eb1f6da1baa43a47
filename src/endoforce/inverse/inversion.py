"""Growth profile from the required force: :func:`invert` and its result (docs/model.md §8).

The methods are registered in :data:`METHODS` (name -> function); each runs its solver on a
:class:`ForwardModel` and returns the one fit result, :class:`InversionResult`, through the common
ending :func:`_conclude` (reachability check of docs/model.md §8, profile descriptors, E_A in
both frames).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from endoforce.actin.admissibility import Admissibility, AdmissibilityLimits, admissibility
from endoforce.actin.budget import MassBudget, mass_budget
from endoforce.actin.options import GrowthOptions, Stop, default_stop
from endoforce.actin.profiles import tanh_profile
from endoforce.actin.result import GrowthResult
from endoforce.choices import INVERSION_METHODS
from endoforce.inverse.forward import ForwardFailure, ForwardModel, GrowthBasis
from endoforce.inverse.gauss_newton import GaussNewtonOptions, gauss_newton_fit
from endoforce.inverse.lgt import lgt_profile, normalise
from endoforce.inverse.metrics import fit_error, hole_radius, width_20_80
from endoforce.inverse.paper import paper_iteration
from endoforce.params import Params
from endoforce.results import Status

Say = Callable[[str], None]


@dataclass(frozen=True)
class InversionOptions:
    """Controls of :func:`invert` (defaults: docs/model.md §8 and docs/inversion.md).

    Attributes
    ----------
    start : "lgt" or "tanh"; None: the paper's choice, LGT for linear-strain, tanh for full
        magnitude.
    n_corrections : the paper's corrections; None: 2 linear, 3 full magnitude.
    step : A of the paper's correction in this package's units (see endoforce.inverse.paper).
    sign : the sign of the paper's correction; None: the one that reduces the misfit.
    n_basis : B-spline functions for q(R) (gauss-newton).
    gauss_newton : options of the Levenberg-Marquardt solver.
    check_reachability : regrow the fit along tau q_fit from t = 0 (docs/model.md §8).
    admissibility : the limits a full-magnitude fit is judged by as an actin network
        (docs/model.md §8, "Admissibility").
    growth : the FE options of the default forward model (mesh, order, solver); its ``linear``
        flag is set by invert's ``linear``.
    start_t_max, start_scale : the gauss-newton start (see their comments below).
    start_coeffs : the gauss-newton start profile as basis coefficients of q (only its shape
        counts: it is grown as a start profile is), instead of the profile ``start`` names
        (e.g. the deep fit's linear start, docs/model.md §12.9); ``start`` then only names it.
    """

    start: str | None = None
    n_corrections: int | None = None
    step: float = 1.0
    sign: int | None = None
    n_basis: int = 40
    gauss_newton: GaussNewtonOptions = GaussNewtonOptions()
    check_reachability: bool = True
    admissibility: AdmissibilityLimits = AdmissibilityLimits()
    growth: GrowthOptions = GrowthOptions()
    #: gauss-newton start: grow the start profile to the required peak pull, but no further
    #: than this t (near the model's limit point the start state is too stiff to move from).
    start_t_max: float = 5.0
    #: gauss-newton starts from this fraction of the grown start: the state at the required peak
    #: pull can sit next to a limit point of the growth path (seen at mu_A = 60 kPa), from which
    #: every step fails.
    start_scale: float = 0.8
    start_coeffs: tuple[float, ...] | None = None


@dataclass(frozen=True)
class InversionResult:
    """A fitted growth profile and how well its force matches the target (docs/model.md §8, 10).

    g is on r_nm read as the reference radius R, g = (q - min q)/(max q - min q) for the fitted
    growth amount q(R) (G_zz = 1 + q(R) exp(-Z^2/Z_p^2)), t = max q; with ``growth_frame``
    "membrane" g and q are functions of the membrane position x = r_nm (docs/model.md §7
    "Frames"). Either way ``hole_radius_nm`` is the material (reference) hole radius and
    ``hole_radius_spatial_nm`` where it sits on the membrane; f_sim_mpa is spatial
    (membrane point x = r_nm), f_sim_ref_mpa the same tractions at R = r_nm. E_A is spatial
    (docs/model.md §8), E_A_reference the reference-frame diagnostic; both on normalised forces
    when ``linear`` (linear-strain runs).
    fit : the fitted forward state (plain data). regrown : the fit regrown from t = 0 along
    tau q_fit (the reachability check; None when not run or when it failed), with its deformed
    network: draw growth_fig5.png from it. reachable : that regrowth converged with
    min J_e > 0 (min_Je: over the fit and the regrowth); E_A_regrown its E_A.
    budget : the fitted state's mass budget (``endoforce.actin.budget``: the network the
    growth adds and its subunits at the paper's 6000 in the hemisphere); None when the forward
    model reports no volumes.
    admissibility : whether the fitted state is admissible as an actin network, and why
        (``endoforce.actin.admissibility``, docs/model.md §8): its strain, mass budget, min J_e
        (over the fit and the regrowth) and E_A against the limits; None for linear-strain fits
        (normalised forces, no state at full magnitude) and without a budget.
    status : converged, or stopped when the gauss-newton budget ran out first (``message``).
    """

    r_nm: np.ndarray
    g: np.ndarray
    q: np.ndarray
    f_target_mpa: np.ndarray
    f_sim_mpa: np.ndarray
    f_sim_ref_mpa: np.ndarray
    E_A: float
    E_A_reference: float
    hole_radius_nm: float
    hole_radius_spatial_nm: float
    width_20_80_nm: float
    width_20_80_relative: float
    width_20_80_spatial_nm: float
    t: float
    mu_A_mpa: float
    linear: bool
    method: str
    start: str
    status: Status
    message: str
    elapsed_s: float
    iterations: int
    forward_solves: int
    jacobians: int
    history: tuple[float, ...]
    reachable: bool | None
    min_Je: float
    max_strain: float
    E_A_regrown: float | None = None
    coeffs: np.ndarray | None = None
    signs: tuple[int, ...] = ()
    start_failure: str | None = None
    regrowth_failure: str | None = None
    budget: MassBudget | None = None
    admissibility: Admissibility | None = None
    growth_frame: str = "material"
    fit: GrowthResult | None = dataclasses.field(default=None, repr=False, compare=False)
    regrown: GrowthResult | None = dataclasses.field(default=None, repr=False, compare=False)

    def summary(self) -> dict[str, Any]:
        """The scalar fields, JSON-ready (for summary.json, docs/model.md §10)."""
        keys = ("E_A", "E_A_reference", "hole_radius_nm", "hole_radius_spatial_nm",
                "width_20_80_nm", "width_20_80_relative", "width_20_80_spatial_nm", "t",
                "mu_A_mpa", "linear", "method", "elapsed_s", "iterations", "forward_solves",
                "jacobians", "reachable", "min_Je", "max_strain", "E_A_regrown",
                "growth_frame")
        out: dict[str, Any] = {k: getattr(self, k) for k in keys}
        # prefixed: summary.json merges this flat with the other stages' summaries
        out.update(status=str(self.status), start_profile=self.start,
                   solver_message=self.message)
        out["history"] = [float(v) for v in self.history]
        if self.budget is not None:
            out.update(self.budget.summary())
        if self.admissibility is not None:
            out.update(self.admissibility.summary())
        else:
            out.update(admissible=None, admissibility_reason=None)
        return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in out.items()}


@dataclass(frozen=True)
class _Problem:
    """One inversion's inputs, shared by the methods."""

    model: ForwardModel
    r_nm: np.ndarray
    f_target: np.ndarray
    params: Params
    linear: bool
    options: InversionOptions
    start: str
    g0: np.ndarray
    stop: Stop
    say: Say
    started: float
    on_fit: Callable[[InversionResult], None] | None = None


def _fit_paper(p: _Problem) -> InversionResult:
    """The paper's LGT corrections from the start profile (``endoforce.inverse.paper``)."""
    o = p.options
    n_corr = o.n_corrections if o.n_corrections is not None else (2 if p.linear else 3)
    run = paper_iteration(p.model, p.f_target, p.g0, p.stop, linear=p.linear,
                          n_corrections=n_corr, step=o.step, sign=o.sign, progress=p.say)
    return _conclude(p, "paper", run.state, history=run.history, iterations=run.iterations,
                     solves=run.forward_solves, jacobians=0, status=Status.CONVERGED,
                     message=f"{run.iterations} corrections", signs=run.signs)


def _fit_gauss_newton(p: _Problem) -> InversionResult:
    """Levenberg-Marquardt on the B-spline coefficients of q (``endoforce.inverse.gauss_newton``),
    from the start profile grown towards the required peak pull."""
    o, model = p.options, p.model
    if o.start_coeffs is not None:
        c0, ev0, start_failure = _given_start(p)
    else:
        c0, ev0, start_failure = _grown_start(p)
    run = gauss_newton_fit(model, p.f_target, c0, linear=p.linear, initial=ev0,
                           options=o.gauss_newton, progress=p.say)
    return _conclude(p, "gauss-newton", run.state, history=run.history,
                     iterations=run.iterations, solves=run.forward_solves + 1,
                     jacobians=run.jacobians,
                     status=Status.CONVERGED if run.converged else Status.STOPPED,
                     message=run.message, coeffs=run.coeffs, start_failure=start_failure,
                     unreachable=run.unreachable)


def _grow_start(p: _Problem, g: np.ndarray | Callable[[np.ndarray], np.ndarray], what: str
                ) -> tuple[GrowthResult, str | None]:
    """Grow the start ``g`` towards the required peak pull (no further than ``start_t_max``):
    (its state, or the last converged one with why the growth stopped short, else None)."""
    o = p.options
    start_stop = p.stop if p.linear else Stop(t=o.start_t_max,
                                              peak_pull_mpa=p.stop.peak_pull_mpa)
    try:
        return p.model.grow(g, start_stop), None
    except ForwardFailure as exc:
        if exc.last is None:
            raise
        p.say(f"gauss-newton: {what} cannot reach the stop target ({exc}); "
              f"starting from its last converged state, t = {exc.last.t:.3g}")
        return exc.last, str(exc)


def _grown_start(p: _Problem) -> tuple[np.ndarray, GrowthResult, str | None]:
    """The start profile grown towards the required peak pull: (coefficients, state, why the
    growth stopped short or None)."""
    ev0, failure = _grow_start(p, p.g0, "the start profile")
    return (p.options.start_scale * p.model.basis.project_nonnegative(p.r_nm, ev0.q_on_r), ev0,
            failure)


def _given_start(p: _Problem) -> tuple[np.ndarray, GrowthResult, str | None]:
    """The profile of ``options.start_coeffs`` grown as a start profile is (towards the
    required peak pull, ``start_scale`` of it kept), its coefficients scaled exactly:
    (coefficients, state, why the growth stopped short or None)."""
    o, model = p.options, p.model
    c_dir = np.maximum(np.asarray(o.start_coeffs, dtype=float), 0.0)
    c_dir = c_dir / max(float(np.max(c_dir)), 1e-300)
    ev, failure = _grow_start(p, lambda x: model.basis.evaluate(c_dir, x), f"the {p.start} start")
    c0 = o.start_scale * ev.t * c_dir
    return c0, model.solve_coeffs(c0, ev), failure


#: The inversion methods, name -> function (``invert(method=...)``; docs/inversion.md).
METHODS: dict[str, Callable[[_Problem], InversionResult]] = {
    "gauss-newton": _fit_gauss_newton,
    "paper": _fit_paper,
}


def _regrow(p: _Problem, ev: GrowthResult, coeffs: np.ndarray | None
            ) -> tuple[GrowthResult | None, str | None]:
    """Regrow the fit from t = 0 along tau q_fit (docs/model.md §8): (state, failure message)."""
    model = p.model
    q_fit = ev.q_on_r
    t_fit = float(q_fit.max())
    g_fit = q_fit / t_fit if t_fit > 0 else q_fit
    try:
        if coeffs is not None:
            return model.grow(lambda R: model.basis.evaluate(coeffs, R) / t_fit,
                              Stop(t=t_fit)), None
        return model.grow(g_fit, Stop(t=t_fit)), None
    except ForwardFailure as exc:
        return None, str(exc)


def _conclude(p: _Problem, method: str, ev: GrowthResult, *, history: tuple[float, ...],
              iterations: int, solves: int, jacobians: int, status: Status, message: str,
              coeffs: np.ndarray | None = None, signs: tuple[int, ...] = (),
              start_failure: str | None = None, unreachable: str | None = None
              ) -> InversionResult:
    """The reachability check and the descriptors of the fitted state ``ev``; a fit that
    stopped as ``unreachable`` (its own solves from t = 0 failed, or min J_e collapsed) is
    not regrown again: not reachable, for that reason."""
    r_nm, f_target, linear = p.r_nm, p.f_target, p.linear
    q = ev.q_on_r
    # shifted to min 0 like the LGT g: a uniform part of q is (nearly) force-free, so only the
    # shape above the minimum is determined by the force
    g = normalise(q)
    t_fit = float(q.max())
    membrane = ev.growth_frame == "membrane"
    if membrane:  # g of the membrane position x = r_nm: its material points R(x)
        # q acts only where the network covers the membrane, x <= x(R_A): the shape and the
        # amount are those there (beyond, no material point samples q)
        covered = r_nm <= ev.face_x_nm[-1]
        if np.count_nonzero(covered) >= 2:
            lo, t_fit = float(q[covered].min()), float(q[covered].max())
            g = (q - lo) / (t_fit - lo) if t_fit > lo else np.zeros_like(q)
        x_half = hole_radius(r_nm, g)
        R_half = float(ev.material_position(np.array([x_half]))[0])
        width_sp = width_20_80(r_nm, g)[0]
        R_of_g = ev.material_position(r_nm)
        width, width_rel = (width_20_80(R_of_g, g) if np.all(np.diff(R_of_g) > 0)
                            else (float("nan"), float("nan")))
    else:
        R_half = hole_radius(r_nm, g)
        x_half = float(ev.spatial_position(np.array([R_half]))[0])
        width, width_rel = width_20_80(r_nm, g)
        x_of_g = ev.spatial_position(r_nm)
        width_sp = width_20_80(x_of_g, g)[0] if np.all(np.diff(x_of_g) > 0) else float("nan")
    result = InversionResult(
        r_nm=r_nm, g=g, q=q, f_target_mpa=f_target, f_sim_mpa=ev.f_sim_mpa,
        f_sim_ref_mpa=ev.f_sim_ref_mpa,
        E_A=fit_error(r_nm, ev.f_sim_mpa, f_target, linear),
        E_A_reference=fit_error(r_nm, ev.f_sim_ref_mpa, f_target, linear),
        hole_radius_nm=R_half,
        hole_radius_spatial_nm=x_half,
        width_20_80_nm=width, width_20_80_relative=width_rel, width_20_80_spatial_nm=width_sp,
        t=t_fit, mu_A_mpa=p.params.mu_A, linear=linear, method=method,
        start=p.start, status=status, message=message,
        elapsed_s=time.perf_counter() - p.started, iterations=iterations,
        forward_solves=solves, jacobians=jacobians, history=tuple(history),
        reachable=None, min_Je=float(ev.min_Je), max_strain=float(ev.max_strain),
        E_A_regrown=None, coeffs=coeffs, signs=tuple(signs),
        start_failure=start_failure, regrowth_failure=None,
        budget=(mass_budget(ev, p.params.R_A) if np.isfinite(ev.added_volume_nm3) else None),
        growth_frame=ev.growth_frame,
        fit=ev, regrown=None)
    if p.on_fit is not None:  # e.g. its figures, drawn while the regrowth runs
        p.on_fit(result)
    reachable: bool | None = None
    min_Je = ev.min_Je
    regrown = failure = E_A_regrown = None
    if p.options.check_reachability and not linear and unreachable is not None:
        reachable, failure = False, f"not regrown: the fit stopped as unreachable ({unreachable})"
        p.say(f"reachability: NOT reachable ({unreachable}), min J_e {min_Je:.3f}")
    elif p.options.check_reachability and not linear:
        solves += 1
        regrown, failure = _regrow(p, ev, coeffs)
        if regrown is not None:
            reachable = bool(regrown.converged and regrown.min_Je > 0)
            min_Je = min(min_Je, regrown.min_Je)
            E_A_regrown = fit_error(r_nm, regrown.f_sim_mpa, f_target, linear)
        else:
            reachable = False
        p.say(f"reachability: {'reachable' if reachable else 'NOT reachable'}, "
              f"min J_e {min_Je:.3f}")
    verdict = None
    if not linear and result.budget is not None:
        verdict = admissibility(
            max_strain=result.max_strain, min_Je=float(min_Je),
            added_subunits=result.budget.added_subunits,
            reference_subunits=result.budget.reference_subunits, E_A=result.E_A,
            alpha=p.params.alpha, limits=p.options.admissibility)
        p.say(f"admissibility: {verdict.reason}")
    result = dataclasses.replace(
        result, reachable=reachable, min_Je=float(min_Je), E_A_regrown=E_A_regrown,
        regrowth_failure=failure, regrown=regrown, forward_solves=solves,
        admissibility=verdict, elapsed_s=time.perf_counter() - p.started)
    p.say(f"{method}: E_A = {result.E_A:.4f} (reference frame {result.E_A_reference:.4f}), "
          f"hole radius {R_half:.1f} nm (spatial {result.hole_radius_spatial_nm:.1f} nm), "
          f"{solves} forward solves, {result.elapsed_s:.1f} s")
    return result


def _start_profile(kind: str, r_nm: np.ndarray, f_target: np.ndarray, params: Params
                   ) -> np.ndarray:
    if kind == "lgt":
        return lgt_profile(r_nm, f_target, params, warn=False).g
    if kind == "tanh":
        return tanh_profile()(r_nm)
    raise ValueError(f"start={kind!r} is not 'lgt' or 'tanh'")


def default_forward_model(r_nm: np.ndarray, params: Params, *, linear: bool,
                          options: InversionOptions = InversionOptions()) -> ForwardModel:
    """The FE growth model of ``endoforce.actin`` on grid r_nm, as a :class:`ForwardModel`;
    its Jacobians reuse the tangent of the solve that reached the state (``FEForwardModel``,
    ``newton_tangent``: one factorisation fewer per Gauss-Newton iteration, the same fit)."""
    from endoforce.inverse.fe import FEForwardModel

    if options.growth.linear and not linear:
        raise ValueError("InversionOptions.growth.linear is True but invert(linear=False): "
                         "set the linear-strain mode with invert's linear")
    return FEForwardModel(r_nm, params, GrowthBasis.uniform(params.R_A, options.n_basis),
                          dataclasses.replace(options.growth, linear=linear),
                          newton_tangent=True)


def invert(r_nm: np.ndarray, f_target_mpa: np.ndarray, params: Params,
           method: str = "gauss-newton", *, linear: bool = False,
           options: InversionOptions = InversionOptions(),
           forward: ForwardModel | None = None,
           progress: Say | None = None,
           on_fit: Callable[[InversionResult], None] | None = None) -> InversionResult:
    """Growth profile g(R) whose simulated force matches f_target (docs/model.md §8).

    Parameters
    ----------
    r_nm, f_target_mpa : required actin force f_A on 0..R_A (docs/model.md §0 sign: > 0
        pushing).
    params : model parameters (mu_A, K_A, alpha, Z_p, R_A).
    method : a key of :data:`METHODS`: "gauss-newton" or "paper" (LGT/tanh start + the
        paper's corrections).
    linear : linear-strain model, fitted to normalised forces (stops at peak strain 0.1);
        else nonlinear at full magnitude (stops at the required peak pull); the stop rule is
        ``endoforce.actin.options.default_stop``.
    options : :class:`InversionOptions`.
    forward : a :class:`ForwardModel` (default: the FE growth model on this grid).
    progress : optional callable receiving log lines.
    on_fit : optional callable receiving the fitted result before its reachability regrowth
        (``reachable``, ``E_A_regrown``, ``regrown`` and ``regrowth_failure`` not yet set,
        ``min_Je`` the fit's own): what depends on the fit alone, e.g. its figures, can be
        done while the regrowth runs (``endoforce run`` draws them then).

    Returns
    -------
    InversionResult
    """
    INVERSION_METHODS.check(method, tuple(METHODS))
    t0 = time.perf_counter()
    r_nm = np.asarray(r_nm, dtype=float)
    f_target = np.asarray(f_target_mpa, dtype=float)
    if r_nm.shape != f_target.shape:
        raise ValueError(f"r_nm {r_nm.shape} and f_target_mpa {f_target.shape} differ in shape")
    model = forward or default_forward_model(r_nm, params, linear=linear, options=options)
    if model.r_nm.shape != r_nm.shape or not np.allclose(model.r_nm, r_nm):
        raise ValueError("the forward model's grid differs from r_nm")
    if options.growth.growth_frame != "material" and method != "gauss-newton":
        raise ValueError(f"growth_frame={options.growth.growth_frame!r} is fitted by "
                         f"method='gauss-newton' only (the paper's corrections map g to the "
                         f"material point, docs/model.md §8), not method={method!r}")
    if options.start_coeffs is not None and method != "gauss-newton":
        raise ValueError(f"start_coeffs start the gauss-newton fit only, not method={method!r}")
    start = options.start or ("given" if options.start_coeffs is not None
                              else "lgt" if linear else "tanh")
    g0 = (np.zeros_like(r_nm) if options.start_coeffs is not None
          else _start_profile(start, r_nm, f_target, params))
    problem = _Problem(model=model, r_nm=r_nm, f_target=f_target, params=params, linear=linear,
                       options=options, start=start, g0=g0,
                       stop=default_stop(params, f_target, linear), say=progress or _quiet,
                       started=t0, on_fit=on_fit)
    return METHODS[method](problem)


def _quiet(_msg: str) -> None:
    """The default progress sink: say nothing."""
