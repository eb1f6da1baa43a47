"""Newton's method for r(x) = 0 with an optional back-tracking line search on a merit function
(docs/growth.md "Numerics"; docs/architecture.md "Packages and modules").

A free function in the FElupe style (``felupe.newtonrhapson``): the caller passes its residual,
the solve with its Jacobian and, for a damped method, a merit function (for a potential problem,
the stored energy whose gradient is the residual); :func:`newton` iterates and returns a
:class:`NewtonResult` of plain data, the fields named as scipy's ``OptimizeResult``. Whatever a
caller keeps between solves (a factorised tangent reused for other right-hand sides, load
stepping, what counts as a singular tangent) stays in the caller, behind the callables.

The iteration, from x_0 (k = 0, 1, ...):

    r_k = fun(x_k);  stop if |r_k| <= tol (converged) or k = max_iter (failed);
    dx_k = jac_solve(x_k, r_k), i.e. J(x_k) dx_k = -r_k  (None: singular, failed);
    x_{k+1} = x_k + alpha dx_k,  alpha = 1, 1/2, 1/4, ... (``line_search_halvings`` cuts)
        until merit(x_{k+1}) <= merit(x_k) (1 + MERIT_RTOL), or failed;
    stop if alpha max|dx_k| <= step_tol (converged: the update stagnated).

Without a merit every step is a full step (undamped Newton).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: A trial point whose merit exceeds the current one by less than this, relative, is accepted:
#: below it the merit's difference is the rounding of its sum, not a rise.
MERIT_RTOL = 1e-12
#: A step shorter than NOISE_STEPS * step_tol (max |alpha dx|) is accepted whatever its merit:
#: so close to the root the merit's differences are rounding too.
NOISE_STEPS = 1e3

Fun = Callable[[np.ndarray], np.ndarray]
JacSolve = Callable[[np.ndarray, np.ndarray], "np.ndarray | None"]


@dataclass(frozen=True)
class NewtonResult:
    """The outcome of :func:`newton`.

    Attributes
    ----------
    x : the last iterate (on failure: the last accepted one, not necessarily near a root).
    fun : the last residual evaluated (at ``x`` when ``success``); None if none was.
    success : |fun| fell below ``tol``, or the update stagnated below ``step_tol``.
    iterations : Newton updates taken (each one Jacobian solve).
    message : why the iteration stopped.
    residual_norms : |r| at each iterate, in order (plus the stagnated iterate's).
    """

    x: np.ndarray
    fun: np.ndarray | None
    success: bool
    iterations: int
    message: str
    residual_norms: tuple[float, ...]


def _two_norm(r: np.ndarray) -> float:
    return float(np.linalg.norm(r))


def newton(fun: Fun, jac_solve: JacSolve, x0: np.ndarray, *, tol: float,
           max_iter: int = 50, norm: Callable[[np.ndarray], float] | None = None,
           merit: Callable[[np.ndarray], float] | None = None, line_search_halvings: int = 0,
           step_tol: float = 0.0,
           callback: Callable[[int, np.ndarray, np.ndarray], None] | None = None
           ) -> NewtonResult:
    """Solve fun(x) = 0 by Newton's method from x0 (module docstring).

    Parameters
    ----------
    fun : the residual r(x).
    jac_solve : (x, r) -> dx with J(x) dx = -r, J = dr/dx at x, called after fun(x) (so a
        caller may assemble J with r); None (or ``numpy.linalg.LinAlgError``) when J is
        singular: the solve fails.
    x0 : the start; not modified.
    tol : converged when norm(r) <= tol.
    max_iter : the most Newton updates.
    norm : the residual's norm (default the 2-norm), e.g. over the free dofs only.
    merit : f(x) to decrease along each step (e.g. the energy whose gradient is r); None: full
        steps, no line search.
    line_search_halvings : how often a step may be halved before the solve fails (with a merit).
    step_tol : converged when the update's max |alpha dx| falls to this (stagnation); 0: never.
    callback : called as callback(k, x_k, r_k) at each iterate, after its residual.

    Returns
    -------
    NewtonResult. A non-finite residual or merit, a singular Jacobian, a non-finite step, a
    line search that finds no decrease and ``max_iter`` updates without convergence are
    failures (``success=False``, ``message`` says which); nothing is raised.

    The last call of ``fun`` is at the returned ``x`` when ``success``: a caller that keeps
    state with its residual (an assembled body) holds the converged state.
    """
    if not tol >= 0:
        raise ValueError(f"newton: tol={tol} must be >= 0")
    if max_iter < 0 or line_search_halvings < 0:
        raise ValueError(f"newton: max_iter={max_iter} and line_search_halvings="
                         f"{line_search_halvings} must be >= 0")
    size = norm if norm is not None else _two_norm
    x = np.array(x0, dtype=float)
    r: np.ndarray | None = None
    norms: list[float] = []

    def stop(success: bool, it: int, message: str) -> NewtonResult:
        return NewtonResult(x, r, success, it, message, tuple(norms))

    m = merit(x) if merit is not None else 0.0
    if not math.isfinite(m):
        return stop(False, 0, "the merit function is not finite at x0")
    for it in range(max_iter + 1):
        r = fun(x)
        rnorm = size(r)
        norms.append(rnorm)
        if callback is not None:
            callback(it, x, r)
        if not math.isfinite(rnorm):
            return stop(False, it, f"the residual is not finite at iteration {it}")
        if rnorm <= tol:
            return stop(True, it, f"converged: |r| = {rnorm:.3g} <= tol = {tol:.3g}")
        if it == max_iter:
            return stop(False, it, f"no convergence in max_iter={max_iter} iterations "
                                   f"(|r| = {rnorm:.3g} > tol = {tol:.3g})")
        try:
            dx = jac_solve(x, r)
        except np.linalg.LinAlgError:
            dx = None
        if dx is None:
            return stop(False, it, f"the Jacobian is singular at iteration {it}")
        step = float(np.max(np.abs(dx), initial=0.0))
        if not math.isfinite(step):
            return stop(False, it, f"the Newton step is not finite at iteration {it}")
        alpha = 1.0
        if merit is None:
            trial = x + dx
        else:
            for _ in range(line_search_halvings + 1):
                trial = x + alpha * dx
                m_trial = merit(trial)
                if math.isfinite(m_trial) and (m_trial <= m + MERIT_RTOL * abs(m)
                                               or alpha * step < NOISE_STEPS * step_tol):
                    break
                alpha *= 0.5
            else:
                return stop(False, it, f"the line search found no decrease of the merit in "
                                       f"{line_search_halvings} halvings at iteration {it}")
            m = m_trial
        x = trial
        if alpha * step <= step_tol:
            r = fun(x)
            norms.append(size(r))
            if callback is not None:
                callback(it + 1, x, r)
            return stop(True, it + 1, f"converged: the update {alpha * step:.3g} <= "
                                      f"step_tol = {step_tol:.3g}")
    raise AssertionError("unreachable")  # the loop returns at it == max_iter
