"""Growth profile by Levenberg-Marquardt on a B-spline growth field (docs/model.md §8; beyond
the paper).

Unknowns: the coefficients c >= 0 of q(R) = t g(R) = sum_j c_j phi_j(R) (so the growth amount t
= max q and the shape g = q / t are fitted together, and q >= 0 holds by construction). Misfit:

    J(c) = 1/2 sum_i w_i (f_sim(x_i; c) - f_A(x_i))^2 / S^2 + rho/2 |D2 c|^2 / c_s^2,

w_i = 2 pi x_i dx_i the disk quadrature weights in the spatial frame, S^2 = sum w_i f_A^2, D2
second differences of the coefficients (smoothness), c_s the start's max coefficient. Steps solve
the damped, bound-constrained linearised problem with ``scipy.optimize.lsq_linear``; the Jacobian
d f_sim / d c comes from the forward model (FE: direct differentiation with the tangent).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear
from threadpoolctl import threadpool_limits

from endoforce.actin.result import GrowthResult
from endoforce.inverse.forward import ForwardFailure, ForwardModel
from endoforce.inverse.metrics import fit_error


@dataclass(frozen=True)
class GaussNewtonOptions:
    """Levenberg-Marquardt controls; defaults measured on the baseline (docs/inversion.md)."""

    max_iterations: int = 30
    smoothness: float = 1e-4
    initial_damping: float = 1e-3
    rtol: float = 1e-4
    #: stop when the misfit part of the cost is below this (an exact fit, e.g. synthetic data)
    atol: float = 1e-12
    #: largest change of q per step, relative to max q (keeps warm-started solves close)
    max_step: float = 0.5
    target_error: float = 0.0
    max_elapsed_s: float = float("inf")
    #: Rounds of iteratively reweighted least squares towards the L1 misfit that E_A measures
    #: (weights 1/sqrt(e^2 + (irls_floor max|f_A|)^2), e the pointwise misfit); 0: plain L2.
    #: Measured at baseline: 2 rounds lower E_A by ~0.005-0.01 (docs/inversion.md).
    irls_rounds: int = 2
    irls_floor: float = 0.02
    irls_iterations: int = 3
    #: unreachable states recognised early: stop (``GaussNewtonRun.unreachable`` says why) after
    #: this many iterations whose forward solve failed from the warm and from the cold start,
    #: or once an accepted state has min J_e below ``min_Je_floor`` (near-inverted elements);
    #: None switches a rule off. Never met at mu_A >= 60 kPa on the baseline (docs/inversion.md)
    max_failed_iterations: int | None = 2
    min_Je_floor: float | None = 0.1


@dataclass(frozen=True)
class GaussNewtonRun:
    state: GrowthResult
    coeffs: np.ndarray
    history: tuple[float, ...]
    iterations: int
    forward_solves: int
    jacobians: int
    converged: bool
    message: str
    #: why the fit stopped as unreachable (forward solves kept failing, min J_e collapsed)
    unreachable: str | None = None


def _weights(r_nm: np.ndarray) -> np.ndarray:
    dr = np.gradient(r_nm)
    return 2.0 * np.pi * r_nm * dr


def _bounded_lsq(A: np.ndarray, b: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """argmin |A x - b| subject to x >= lower, by BVLS on the QR-reduced system.

    A = Q R: |A x - b|^2 = |R x - Q^T b|^2 + |b - Q Q^T b|^2, so the reduced (n + 1) x n problem
    (last row: zeros against the out-of-range norm) has the same cost and solution, at a
    fraction of the work of BVLS on the tall system (its least-squares calls dominated).
    """
    Q, R = np.linalg.qr(A)
    qb = Q.T @ b
    rest = float(np.linalg.norm(b - Q @ qb))
    A_red = np.vstack([R, np.zeros((1, A.shape[1]))])
    b_red = np.r_[qb, rest]
    return lsq_linear(A_red, b_red, bounds=(lower, np.inf), method="bvls").x


def gauss_newton_fit(model: ForwardModel, f_target_mpa: np.ndarray, c0: np.ndarray, *,
                     linear: bool, initial: GrowthResult | None = None,
                     options: GaussNewtonOptions = GaussNewtonOptions(),
                     progress: Callable[[str], None] | None = None) -> GaussNewtonRun:
    """Fit c >= 0 so that f_sim(c) matches f_target in the spatial frame (module docstring).

    With ``options.irls_rounds`` > 0 the L2 fit is followed by that many reweighted fits that
    approach the L1 norm of E_A; the counters and histories add up over all rounds.
    """
    # the dense steps are small (~1000 x 40): threaded BLAS only contends with the FE solves
    # (measured: a QR took 0.1-0.3 s threaded on a loaded 2-core machine, 3 ms serial)
    with threadpool_limits(1, user_api="blas"):
        return _gauss_newton_fit(model, f_target_mpa, c0, linear=linear, initial=initial,
                                 options=options, progress=progress)


def _gauss_newton_fit(model: ForwardModel, f_target_mpa: np.ndarray, c0: np.ndarray, *,
                      linear: bool, initial: GrowthResult | None, options: GaussNewtonOptions,
                      progress: Callable[[str], None] | None) -> GaussNewtonRun:
    run = _lm(model, f_target_mpa, c0, linear=linear, initial=initial, options=options,
              progress=progress, extra_weights=None, max_iterations=options.max_iterations)
    f_t = np.asarray(f_target_mpa, dtype=float)
    floor = options.irls_floor * float(np.max(np.abs(f_t)))
    for k in range(options.irls_rounds if run.unreachable is None else 0):
        e = run.state.f_sim_mpa - f_t
        wts = 1.0 / np.sqrt(e * e + floor * floor)
        say = progress or (lambda _msg: None)
        say(f"gauss-newton: IRLS round {k + 1}")
        nxt = _lm(model, f_t, run.coeffs, linear=linear, initial=run.state,
                  options=options, progress=progress, extra_weights=wts / wts.mean(),
                  max_iterations=options.irls_iterations)
        hist = run.history + nxt.history[1:]
        if nxt.history[-1] > run.history[-1]:
            run = GaussNewtonRun(run.state, run.coeffs, hist, run.iterations + nxt.iterations,
                                 run.forward_solves + nxt.forward_solves,
                                 run.jacobians + nxt.jacobians, run.converged, run.message,
                                 nxt.unreachable)
            break
        run = GaussNewtonRun(nxt.state, nxt.coeffs, hist, run.iterations + nxt.iterations,
                             run.forward_solves + nxt.forward_solves,
                             run.jacobians + nxt.jacobians, nxt.converged, nxt.message,
                             nxt.unreachable)
        if run.unreachable is not None:
            break
    return run


def _lm(model: ForwardModel, f_target_mpa: np.ndarray, c0: np.ndarray, *, linear: bool,
        initial: GrowthResult | None, options: GaussNewtonOptions,
        progress: Callable[[str], None] | None, extra_weights: np.ndarray | None,
        max_iterations: int) -> GaussNewtonRun:
    say = progress or (lambda _msg: None)
    r = model.r_nm
    f_t = np.asarray(f_target_mpa, dtype=float)
    w = _weights(r) if extra_weights is None else _weights(r) * extra_weights
    sw = np.sqrt(w)
    S = float(np.sqrt(np.sum((sw * f_t) ** 2)))
    n = model.basis.n
    c = np.maximum(np.asarray(c0, dtype=float), 0.0)
    c_s = max(float(c.max()), 1e-12)
    D2 = np.diff(np.eye(n), 2, axis=0) * np.sqrt(options.smoothness) / c_s
    Phi = model.basis.matrix(r)
    # the trust region measures q where it grows: past the compared grid too when the basis
    # runs beyond it (the deep fit's face beyond a contact line, docs/model.md §12.9)
    knots = model.basis.knots_nm
    Phi_q = (Phi if knots[-1] <= r[-1] * (1 + 1e-12)
             else model.basis.matrix(np.linspace(knots[0], knots[-1], 4 * len(r))))
    start = time.perf_counter()
    solves = jacobians = 0

    jac_edge = getattr(model, "jacobian_and_edge", None)
    use_edge = [False]  # switched on once the model returns d x_edge / d c
    r_end = float(r[-1])

    def strip_energy(x_e: float) -> float:
        """integral_{x_e}^{r_end} 2 pi x f_A^2 dx / S^2: the uncovered strip, continuous in x_e."""
        if x_e >= r_end:
            return 0.0
        xs = np.linspace(x_e, r_end, 33)
        return float(np.trapezoid(2 * np.pi * xs * np.interp(xs, r, f_t) ** 2, xs)) / S**2

    def residual(ev: GrowthResult) -> np.ndarray:
        res = sw * (ev.f_sim_mpa - f_t) / S
        if not use_edge[0]:
            return np.r_[res, 0.0]
        x_e = float(ev.face_x_nm[-1])
        res[r > x_e] = 0.0
        return np.r_[res, np.sqrt(strip_energy(x_e))]

    def jacobian(ev: GrowthResult) -> np.ndarray:
        if jac_edge is None:
            J, dxe = model.jacobian(ev), None
        else:
            J, dxe = jac_edge(ev)
        J = sw[:, None] * J / S
        row = np.zeros(n)
        if dxe is not None:
            use_edge[0] = True
            x_e = float(ev.face_x_nm[-1])
            J[r > x_e] = 0.0
            Es = strip_energy(x_e)
            if Es > 1e-14:
                dEs = -2 * np.pi * x_e * float(np.interp(x_e, r, f_t)) ** 2 / S**2
                row = 0.5 * dEs / np.sqrt(Es) * np.asarray(dxe, dtype=float)
        return np.vstack([J, row])

    def cost(ev: GrowthResult, cc: np.ndarray) -> float:
        return 0.5 * float(np.sum(residual(ev) ** 2) + np.sum((D2 @ cc) ** 2))

    if initial is not None and initial.coeffs is not None and np.array_equal(initial.coeffs, c):
        ev = initial
    else:
        try:
            solves += 1
            ev = model.solve_coeffs(c, initial)
        except ForwardFailure:
            if initial is None:
                raise
            solves += 1
            ev = model.solve_coeffs(c, None)
    J_now = cost(ev, c)
    history = [fit_error(r, ev.f_sim_mpa, f_t, linear)]
    say(f"gauss-newton: start E_A = {history[-1]:.4f}")
    mu = options.initial_damping
    radius: float | None = None
    jac = None
    iterations = 0
    converged = False
    message = "maximum iterations reached"
    unreachable = None
    failed_iterations = 0
    while iterations < max_iterations:
        if jac is None:
            jacobians += 1
            was_edge = use_edge[0]
            jac = jacobian(ev)
            if use_edge[0] and not was_edge:  # the cost now treats the strip exactly
                J_now = cost(ev, c)
            scale = np.sqrt(np.maximum(np.sum(jac * jac, axis=0), 1e-12 * np.max(jac * jac)))
        iterations += 1
        A = np.vstack([jac, D2, np.sqrt(mu) * np.diag(scale)])
        b = -np.concatenate([residual(ev), D2 @ c, np.zeros(n)])
        step = _bounded_lsq(A, b, -c)
        dq = float(np.max(np.abs(Phi_q @ step)))
        if radius is None:
            radius = options.max_step * max(float(np.max(Phi_q @ c)), 1e-12)
        if dq > radius:  # trust region on max |dq|; scaling keeps c + step >= 0
            step *= radius / dq
            dq = radius
        predicted = J_now - 0.5 * float(np.sum((A[: len(b) - n] @ step - b[: len(b) - n]) ** 2))
        c_new = np.maximum(c + step, 0.0)
        ev_new = None
        for warm in (ev, None):  # warm start; if that fails, regrow from t = 0
            try:
                solves += 1
                ev_new = model.solve_coeffs(c_new, warm)
                break
            except ForwardFailure as exc:
                say(f"gauss-newton: iteration {iterations} forward failed "
                    f"({'warm' if warm is not None else 'cold'} start: {exc})")
        if ev_new is None:
            failed_iterations += 1
            if (options.max_failed_iterations is not None
                    and failed_iterations >= options.max_failed_iterations):
                unreachable = (f"the forward solves failed from the warm and the cold start in "
                               f"{failed_iterations} iteration"
                               f"{'' if failed_iterations == 1 else 's'}")
                message = f"unreachable: {unreachable}"
                break
            mu *= 10.0
            radius = 0.25 * dq
            continue
        J_new = cost(ev_new, c_new)
        gain = (J_now - J_new) / max(predicted, 1e-300)
        if J_new < J_now:
            rel = (J_now - J_new) / J_now
            c, ev, J_now = c_new, ev_new, J_new
            jac = None
            history.append(fit_error(r, ev.f_sim_mpa, f_t, linear))
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * gain - 1.0) ** 3) if gain > 0 else 2.0
            if gain > 0.75:
                q_max = max(float(np.max(Phi_q @ c)), 1e-12)
                radius = min(max(radius, 2.0 * dq), options.max_step * q_max)
            say(f"gauss-newton: iteration {iterations} E_A = {history[-1]:.4f} "
                f"(cost {J_now:.3e}, damping {mu:.1e}, min J_e {ev.min_Je:.3f})")
            if options.min_Je_floor is not None and ev.min_Je < options.min_Je_floor:
                unreachable = (f"min J_e collapsed to {ev.min_Je:.3g} (< {options.min_Je_floor:g}"
                               f"; near-inverted elements)")
                message = f"unreachable: {unreachable}"
                break
            if J_now - 0.5 * float(np.sum((D2 @ c) ** 2)) < options.atol:
                converged, message = True, "exact fit (misfit below atol)"
                break
            if rel < options.rtol:
                converged, message = True, "relative cost decrease below rtol"
                break
            if history[-1] <= options.target_error:
                converged, message = True, "target E_A reached"
                break
        else:
            mu *= 4.0
            radius = 0.25 * dq
            say(f"gauss-newton: iteration {iterations} rejected (cost {J_new:.3e} >= "
                f"{J_now:.3e}); damping {mu:.1e}")
            if mu > 1e8:
                converged, message = True, "no further decrease possible"
                break
        if time.perf_counter() - start > options.max_elapsed_s:
            message = "time limit (max_elapsed_s) reached"
            break
    return GaussNewtonRun(state=ev, coeffs=c, history=tuple(history), iterations=iterations,
                          forward_solves=solves, jacobians=jacobians, converged=converged,
                          message=message, unreachable=unreachable)
