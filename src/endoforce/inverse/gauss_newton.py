"""Growth profile by Levenberg-Marquardt on a B-spline growth field (beyond the paper, SPEC 8).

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

from endoforce.inverse.forward import ForwardEval, ForwardFailure, ForwardModel
from endoforce.inverse.metrics import fit_error


@dataclass(frozen=True)
class GaussNewtonOptions:
    """Levenberg-Marquardt controls; defaults measured on the baseline (docs/inversion.md)."""

    max_iterations: int = 25
    smoothness: float = 1e-4
    initial_damping: float = 1e-3
    rtol: float = 1e-4
    target_error: float = 0.0
    max_wall_time_s: float = float("inf")


@dataclass(frozen=True)
class GaussNewtonRun:
    state: ForwardEval
    coeffs: np.ndarray
    history: tuple[float, ...]
    iterations: int
    forward_solves: int
    jacobians: int
    converged: bool
    message: str


def _weights(r_nm: np.ndarray) -> np.ndarray:
    dr = np.gradient(r_nm)
    return 2.0 * np.pi * r_nm * dr


def gauss_newton_fit(model: ForwardModel, f_target_mpa: np.ndarray, c0: np.ndarray, *,
                     normalised: bool, initial: ForwardEval | None = None,
                     options: GaussNewtonOptions = GaussNewtonOptions(),
                     progress: Callable[[str], None] | None = None) -> GaussNewtonRun:
    """Fit c >= 0 so that f_sim(c) matches f_target in the spatial frame (module docstring)."""
    say = progress or (lambda _msg: None)
    r = model.r_nm
    f_t = np.asarray(f_target_mpa, dtype=float)
    sw = np.sqrt(_weights(r))
    S = float(np.sqrt(np.sum((sw * f_t) ** 2)))
    n = model.basis.n
    c = np.maximum(np.asarray(c0, dtype=float), 0.0)
    c_s = max(float(c.max()), 1e-12)
    D2 = np.diff(np.eye(n), 2, axis=0) * np.sqrt(options.smoothness) / c_s
    start = time.perf_counter()
    solves = jacobians = 0

    def residual(ev: ForwardEval) -> np.ndarray:
        return sw * (ev.f_sim_mpa - f_t) / S

    def cost(ev: ForwardEval, cc: np.ndarray) -> float:
        return 0.5 * float(np.sum(residual(ev) ** 2) + np.sum((D2 @ cc) ** 2))

    solves += 1
    ev = model.solve_coeffs(c, initial)
    J_now = cost(ev, c)
    history = [fit_error(r, ev.f_sim_mpa, f_t, normalised)]
    say(f"gauss-newton: start E_A = {history[-1]:.4f}")
    mu = options.initial_damping
    jac = None
    iterations = 0
    converged = False
    message = "maximum iterations reached"
    while iterations < options.max_iterations:
        if jac is None:
            jacobians += 1
            jac = (sw[:, None] * model.jacobian(ev)) / S
            scale = np.sqrt(np.maximum(np.sum(jac * jac, axis=0), 1e-12 * np.max(jac * jac)))
        iterations += 1
        A = np.vstack([jac, D2, np.sqrt(mu) * np.diag(scale)])
        b = -np.concatenate([residual(ev), D2 @ c, np.zeros(n)])
        step = lsq_linear(A, b, bounds=(-c, np.inf), method="bvls").x
        predicted = J_now - 0.5 * float(np.sum((A[: len(b) - n] @ step - b[: len(b) - n]) ** 2))
        c_new = np.maximum(c + step, 0.0)
        try:
            solves += 1
            ev_new = model.solve_coeffs(c_new, ev)
        except ForwardFailure as exc:
            mu *= 10.0
            say(f"gauss-newton: iteration {iterations} forward failed ({exc}); damping {mu:.1e}")
            continue
        J_new = cost(ev_new, c_new)
        gain = (J_now - J_new) / max(predicted, 1e-300)
        if J_new < J_now:
            rel = (J_now - J_new) / J_now
            c, ev, J_now = c_new, ev_new, J_new
            jac = None
            history.append(fit_error(r, ev.f_sim_mpa, f_t, normalised))
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * gain - 1.0) ** 3) if gain > 0 else 2.0
            say(f"gauss-newton: iteration {iterations} E_A = {history[-1]:.4f} "
                f"(cost {J_now:.3e}, damping {mu:.1e})")
            if rel < options.rtol:
                converged, message = True, "relative cost decrease below rtol"
                break
            if history[-1] <= options.target_error:
                converged, message = True, "target E_A reached"
                break
        else:
            mu *= 4.0
            say(f"gauss-newton: iteration {iterations} rejected (cost {J_new:.3e} >= "
                f"{J_now:.3e}); damping {mu:.1e}")
            if mu > 1e8:
                converged, message = True, "no further decrease possible"
                break
        if time.perf_counter() - start > options.max_wall_time_s:
            message = "wall-time limit reached"
            break
    return GaussNewtonRun(state=ev, coeffs=c, history=tuple(history), iterations=iterations,
                          forward_solves=solves, jacobians=jacobians, converged=converged,
                          message=message)
