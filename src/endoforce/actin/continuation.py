"""Load stepping of a growth run (docs/model.md §7, 11; docs/growth.md "Numerics").

The growth field follows the path q(tau) = q0 + tau dq (in the membrane frame q0 + tau (dq +
Q(x(u))), ``actin.frame``). :func:`march` takes adaptive steps in
tau (grow on easy convergence, cut on failure; a singular tangent, a non-finite energy or a folded
face count as failure) with a tangent or secant predictor, until the :class:`Stop` rule is met;
a peak-pull or peak-strain target is then hit by Illinois regula falsi on tau (:func:`_refine`).
Kept apart from the body: the body solves one state, this module decides which states to solve.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from endoforce.actin.newton import newton
from endoforce.actin.options import Stop
from endoforce.actin.result import GrowthConvergenceError, GrowthResult, GrowthState
from endoforce.results import Status

if TYPE_CHECKING:
    from endoforce.actin.body import GrowthBody
    from endoforce.actin.traction import FaceRecovery


@dataclass(frozen=True)
class GrowthPath:
    """q(tau) = q0 + tau dq at the integration points (q0, dq); on the output grid (reference
    R = r_grid) from q0_r at tau = 0 to q1_r at tau = 1; u0: the displacement dofs at tau = 0
    (None: undeformed). ``q_fn``: in the membrane frame, Q of the membrane position x, and then
    q(tau) = q0 + tau (dq + Q(x(u))) and r_grid is x (docs/model.md §7 "Frames")."""

    q0: np.ndarray
    dq: np.ndarray
    r_grid: np.ndarray
    q0_r: np.ndarray
    q1_r: np.ndarray
    u0: np.ndarray | None = None
    #: first step in tau (None: ``options.dt_initial`` in units of max |dq|); warm-started
    #: fixed-q solves try the whole path at once with the tangent predictor
    first_step: float | None = None
    #: give up when a cut step falls below this (tau units) as well as below options.dt_min
    min_step: float | None = None
    q_fn: Callable[[np.ndarray], np.ndarray] | None = None

    def q_on_grid(self, tau: float) -> np.ndarray:
        """q on r_grid at tau; exactly q1_r at the end of the path."""
        return self.q1_r.copy() if tau == 1.0 else self.q0_r + tau * (self.q1_r - self.q0_r)


@dataclass
class _Run:
    """What one march carries around: the solver pieces and its counters."""

    body: GrowthBody
    recovery: FaceRecovery
    path: GrowthPath
    started: float
    steps: int = 0
    iterations: int = 0
    failed: int = 0
    history: list[tuple[float, ...]] = field(default_factory=list)

    def attempt(self, tau: float, guess: np.ndarray) -> int | None:
        """Newton at q(tau) from ``guess``; its iterations, or None on failure."""
        self.body.u_np[:] = guess
        set_growth(self.body, self.path, tau)
        res = newton(self.body, self.body.options)
        self.history.append(res.residual_norms)
        return res.iterations if res.success else None

    def result(self, tau: float, steps: int, iterations: int) -> GrowthResult:
        """The body's current (converged) state as a :class:`GrowthResult` at tau."""
        return state_result(self.body, self.recovery, self.path, tau, steps=steps,
                            iterations=iterations, failed=self.failed, history=self.history,
                            elapsed_s=time.perf_counter() - self.started)


@dataclass(frozen=True)
class _Bracket:
    """A converged state on one side of a stop target: tau, the measured value, u dofs."""

    tau: float
    value: float
    u: np.ndarray


def set_growth(body: GrowthBody, path: GrowthPath, tau: float) -> None:
    """Put the body's growth at tau of ``path`` (for its current u in the membrane frame)."""
    if path.q_fn is None:
        body.q_np[:] = path.q0 + tau * path.dq
    else:
        body.set_membrane_growth(path.q0, path.dq, tau, path.q_fn)


def state_result(body: GrowthBody, recovery: FaceRecovery, path: GrowthPath, tau: float, *,
                 steps: int = 0, iterations: int = 0, failed: int = 0,
                 history: list[tuple[float, ...]] | tuple = (), elapsed_s: float = 0.0,
                 status: Status = Status.CONVERGED) -> GrowthResult:
    """Traction, diagnostics and warm-start data of the body's current state (residual
    assembled at it), as plain data; no field snapshot (see ``GrowthBody.snapshot``)."""
    tr = recovery.recover(path.r_grid)
    d = body.diagnostics()
    return GrowthResult(
        r_nm=path.r_grid, f_sim_mpa=tr.f_grid, f_sim_ref_mpa=tr.f_ref_grid,
        face_R_nm=recovery.R.copy(), face_x_nm=tr.x, t=float(tau), face_f_mpa=tr.f_sp,
        face_f_ref_mpa=tr.f_ref, q_on_r=path.q_on_grid(tau), status=status,
        elapsed_s=elapsed_s, steps=steps, newton_iterations=iterations, failed_steps=failed,
        max_strain=d.max_strain, min_Je=d.min_Je, peak_pull_mpa=tr.peak, net_force_rel=tr.net,
        net_force_spatial_rel=tr.net_sp, linear=body.options.linear, ndof=body.ndof,
        body_volume_nm3=d.body_volume_nm3, added_volume_nm3=d.added_volume_nm3,
        deformed_added_volume_nm3=d.deformed_added_volume_nm3,
        newton_history=tuple(tuple(h) for h in history),
        growth_frame=body.options.growth_frame,
        state=GrowthState(body.u_np.copy(), body.q_np.copy(), body.key,
                          None if body.q_slope is None else body.q_slope.copy()))


def _measure(res: GrowthResult, kind: str) -> float:
    return res.peak_pull_mpa if kind == "peak" else res.max_strain


def march(body: GrowthBody, recovery: FaceRecovery, path: GrowthPath, stop: Stop
          ) -> GrowthResult:
    """Adaptive continuation along ``path`` until ``stop`` (tau plays t; module docstring).

    Raises
    ------
    GrowthConvergenceError
        when a step falls below dt_min, max_steps is exceeded, a target is not reached by
        t_max or its refinement fails; ``last_result`` is the last converged state.
    """
    o = body.options
    run = _Run(body, recovery, path, time.perf_counter())
    q0, dq = path.q0, path.dq
    scale = float(np.max(np.abs(dq if path.q_fn is None
                                else dq + body.eval_profile(path.q_fn, "q"))))
    if scale == 0.0:  # nothing to grow: one step to the end
        scale = o.dt_initial / max(stop.t or 1.0, 1e-12)
    uvec, qvec = body.u_np, body.q_np
    uvec[:] = 0.0 if path.u0 is None else path.u0
    if path.q_fn is None:
        qvec[:] = q0
    else:
        set_growth(body, path, 0.0)
    tau_end = stop.t if stop.t is not None else o.t_max
    targets = [(k, v) for k, v in (("peak", stop.peak_pull_mpa),
                                   ("strain", stop.peak_strain)) if v is not None]
    tau, u_prev, tau_prev = 0.0, None, None
    u_cur = uvec.copy()
    rate = None if o.predictor == "tangent" else np.zeros_like(u_cur)
    dtau = min(o.dt_initial / scale if path.first_step is None else path.first_step, tau_end)
    last: GrowthResult | None = None

    with body.threads():
        if targets:
            body.assemble_residual()
            last = state_result(body, recovery, path, 0.0)
        while True:
            if run.steps + run.failed >= o.max_steps:
                raise GrowthConvergenceError(
                    f"no convergence within max_steps={o.max_steps} (t={tau:.4g})", last)
            tau_new = min(tau + dtau, tau_end)
            if rate is None:
                uvec[:] = u_cur
                set_growth(body, path, tau)
                rate = body.tangent_rate(dq)
            guess = u_cur if rate is None else u_cur + (tau_new - tau) * rate
            n = run.attempt(tau_new, guess)
            if n is None and rate is not None:
                n = run.attempt(tau_new, u_cur)
            if n is None:
                run.failed += 1
                dtau *= o.cut_factor
                if dtau * scale < o.dt_min:
                    raise GrowthConvergenceError(
                        f"load step fell below dt_min={o.dt_min} at t={tau:.4g}", last)
                if path.min_step is not None and dtau < path.min_step:
                    raise GrowthConvergenceError(
                        f"load step fell below {path.min_step:.3g} of the path at "
                        f"t={tau:.4g}", last)
                continue
            try:
                res = run.result(tau_new, run.steps + 1, run.iterations + n)
            except GrowthConvergenceError:  # the face folded: treat as a failed step
                run.failed += 1
                dtau *= o.cut_factor
                continue
            run.iterations += n
            run.steps += 1
            hit = [(k, v) for k, v in targets if _measure(res, k) >= v * (1 - o.stop_rtol)]
            if hit:
                kind, target = hit[0]
                m_new = _measure(res, kind)
                if m_new <= target * (1 + o.stop_rtol):
                    return res
                return _refine(run, kind, target, _Bracket(tau, _measure(last, kind), u_cur),
                               _Bracket(tau_new, m_new, uvec.copy()), last)
            if tau_new >= tau_end:
                if targets and stop.t is None:
                    raise GrowthConvergenceError(
                        f"stop target not reached by t_max={o.t_max}", res)
                return res
            u_cur, tau, last = uvec.copy(), tau_new, res
            if o.predictor == "tangent":
                rate = body.tangent_rate(dq, refactor=False)
            else:
                rate = (u_cur - u_prev) / (tau - tau_prev) if u_prev is not None else None
            u_prev, tau_prev = u_cur, tau
            if n <= o.easy_iterations:
                dtau = min(dtau * o.grow_factor, o.dt_max / scale)
            elif n >= o.hard_iterations:
                dtau *= o.cut_factor ** 0.5


def _refine(run: _Run, kind: str, target: float, lo: _Bracket, hi: _Bracket,
            last: GrowthResult | None) -> GrowthResult:
    """Illinois regula falsi on tau between a state below (lo) and one above (hi) the target."""
    o = run.body.options
    t_lo, m_lo, u_lo = lo.tau, lo.value, lo.u
    t_hi, m_hi, u_hi = hi.tau, hi.value, hi.u
    side = 0
    for _ in range(30):
        f_lo, f_hi = m_lo - target, m_hi - target
        tau = (t_lo * f_hi - t_hi * f_lo) / (f_hi - f_lo)
        tau = min(max(tau, t_lo + 1e-3 * (t_hi - t_lo)), t_hi - 1e-3 * (t_hi - t_lo))
        s = (tau - t_lo) / (t_hi - t_lo)
        n = run.attempt(tau, u_lo + s * (u_hi - u_lo))
        if n is None:
            n = run.attempt(tau, u_lo)
        if n is None:
            raise GrowthConvergenceError(f"Newton failed refining t near {tau:.4g}", last)
        run.iterations += n
        run.steps += 1
        res = run.result(tau, run.steps, run.iterations)
        m = _measure(res, kind)
        if abs(m - target) <= o.stop_rtol * target:
            return res
        if m < target:
            t_lo, m_lo, u_lo, last = tau, m, run.body.u_np.copy(), res
            m_hi = target + (m_hi - target) / 2 if side == -1 else m_hi
            side = -1
        else:
            t_hi, m_hi, u_hi = tau, m, run.body.u_np.copy()
            m_lo = target + (m_lo - target) / 2 if side == 1 else m_lo
            side = 1
    raise GrowthConvergenceError("stop target refinement did not converge", last)
