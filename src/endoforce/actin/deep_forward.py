"""Growth of the network around a membrane of any depth (docs/model.md §12.9): the facade.

:class:`DeepGrowthModel` solves ``deep_body.DeepBody`` at a growth amount q along the face,
q a function of the face's area radius rho(s) (``DeepFace.area_radius_nm``), and reports each
state as a :class:`~endoforce.actin.result.GrowthResult` on a grid of rho: ``r_nm`` is rho,
``face_R_nm`` the area radius of the face samples and ``face_x_nm`` that of the membrane points
they sit on after sliding. On a flat face rho = r and every field means what it means for
``forward.GrowthModel``, so the inversion (``endoforce.inverse``) fits it unchanged.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from endoforce.actin.deep_body import DeepBody, DeepOptions
from endoforce.actin.deep_face import DeepFace
from endoforce.actin.options import Stop
from endoforce.actin.result import GrowthConvergenceError, GrowthResult, GrowthState
from endoforce.params import Params
from endoforce.results import Status

Profile = Callable[[np.ndarray], np.ndarray]


class DeepGrowthModel:
    """The network on ``face`` (module docstring); ``r_nm`` the output grid of rho."""

    def __init__(self, face: DeepFace, params: Params, options: DeepOptions = DeepOptions(),
                 r_nm: np.ndarray | None = None) -> None:
        self.face, self.params, self.options = face, params, options
        self.body = DeepBody(face, params, options)
        rho_max = float(face.area_radius_nm(face.length_nm))
        self.r_nm = np.linspace(0.0, rho_max, 201) if r_nm is None else np.asarray(r_nm, float)
        self.rho_ip = face.area_radius_nm(self.body.s_ip)
        self.key = f"deep:{id(self.body)}"

    @property
    def rho_max_nm(self) -> float:
        return float(self.face.area_radius_nm(self.face.length_nm))

    def amount(self, q: Profile) -> np.ndarray:
        """a = q(rho(s)) exp(-d^2/Z_p^2) at the integration points."""
        return np.asarray(q(self.rho_ip), dtype=float) * self.body.depth_ip

    # ------------------------------------------------------------------ solves
    def _path(self, w0: np.ndarray, a0: np.ndarray, a1: np.ndarray, first: float,
              max_cuts: int | None = None) -> tuple[np.ndarray, int, int, int]:
        """Newton along a0 + tau (a1 - a0), tau 0 -> 1: (w, steps, iterations, cuts); it fails
        when the step is cut below 1e-4 or, given ``max_cuts``, cut more than that often."""
        body = self.body
        tau, dtau, w = 0.0, first, w0
        steps = iterations = cuts = 0
        tangent_at = None  # (tau, dw/dtau there): kept while the step is cut at this tau
        while tau < 1.0:
            new = min(1.0, tau + dtau)
            if tangent_at is None or tangent_at[0] != tau:
                # tangent predictor: K dw = -dR/da da, with the tangent factorised at w
                a_now = a0 + tau * (a1 - a0)
                rhs = body.dresidual_da(w, a_now, a1 - a0)
                dw = np.zeros_like(w)
                dw[body.free] = -body.factorise(w, a_now).solve(rhs[body.free])
                tangent_at = (tau, dw)
            guess = w + (new - tau) * tangent_at[1]
            out = body.newton(guess, a0 + new * (a1 - a0))
            if out is None:
                cuts += 1
                dtau *= 0.5
                if dtau < 1e-4:
                    raise GrowthConvergenceError(f"Newton failed at tau = {tau:.4g} of the "
                                                 f"growth path (step cut below 1e-4)", None)
                if max_cuts is not None and cuts > max_cuts:
                    raise GrowthConvergenceError(f"Newton failed at tau = {tau:.4g} of the "
                                                 f"growth path (step cut {cuts} times, more "
                                                 f"than the {max_cuts} allowed)", None)
                continue
            w, tau = out[0], new
            steps += 1
            iterations += out[1]
            if out[1] <= 4:
                dtau *= 1.6
        return w, steps, iterations, cuts

    def solve_fixed(self, q: Profile, start: GrowthResult | None = None, *,
                    warm_max_cuts: int | None = None) -> GrowthResult:
        """The state at growth amount q(rho), from ``start`` (warm) or from no growth;
        ``warm_max_cuts``: a warm path fails once its step is cut more often (``_path``; the
        deep fit's cap, docs/model.md §12.9, "The fit")."""
        t0 = time.perf_counter()
        a1 = self.amount(q)
        if start is not None and start.state is not None and start.state.model_key == self.key:
            w0, a0, first, max_cuts = start.state.u, start.state.q, 1.0, warm_max_cuts
        else:
            w0, a0, first, max_cuts = np.zeros(self.body.ndof), np.zeros_like(a1), 0.25, None
        w, steps, its, cuts = self._path(w0, a0, a1, first, max_cuts)
        q_grid = np.asarray(q(self.r_nm), dtype=float)
        return self.result(w, a1, q_grid, t=1.0, steps=steps, iterations=its, cuts=cuts,
                           started=t0)

    def grow(self, g: Profile, stop: Stop, *, warm_max_cuts: int | None = None
             ) -> GrowthResult:
        """Grow q = t g(rho) from t = 0 until ``stop`` (its t, or its peak pull max(-f_sim),
        met to 1e-3 by bisection); ``warm_max_cuts`` as :meth:`solve_fixed`'s, for each step
        from the last."""
        if stop.peak_strain is not None:
            raise ValueError("the deep model stops at t or at a peak pull, not at a strain")
        t_end = stop.t if stop.t is not None else 100.0
        target = stop.peak_pull_mpa
        t, dt, last = 0.0, min(0.5, t_end), None
        steps = 0
        while True:
            t_new = min(t + dt, t_end)
            try:
                res = self.solve_fixed(lambda rho, tt=t_new: tt * np.asarray(g(rho)), last,
                                       warm_max_cuts=warm_max_cuts)
            except GrowthConvergenceError as exc:
                raise GrowthConvergenceError(f"growth failed at t = {t_new:.3g}: {exc}",
                                             last) from exc
            steps += 1
            if target is not None and res.peak_pull_mpa >= target:
                break
            t, last = t_new, res
            if t >= t_end:
                return res
            dt *= 1.5
        lo, hi, lo_res, hi_res = t, t_new, last, res
        for _ in range(30):  # bisect the peak-pull target
            if abs(hi_res.peak_pull_mpa - target) <= 1e-3 * target:
                break
            mid = 0.5 * (lo + hi)
            mid_res = self.solve_fixed(lambda rho, tt=mid: tt * np.asarray(g(rho)),
                                       lo_res if lo_res is not None else hi_res,
                                       warm_max_cuts=warm_max_cuts)
            if mid_res.peak_pull_mpa >= target:
                hi, hi_res = mid, mid_res
            else:
                lo, lo_res = mid, mid_res
        return hi_res

    # ------------------------------------------------------------------ results
    def spatial(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """The face samples with where they sit: s_x (the membrane point the material point
        is on), ``gap_nm`` (how far it has moved off the membrane along its normal, against its
        offset at rest: the mesh's geometric error), the stretches and the spatial normal
        traction f_n / (lambda_s lambda_theta) (docs/model.md §12.9)."""
        fs = self.body.face_samples(w)
        s = fs["s_nm"]
        if self.options.face == "bonded":
            s_x = s.copy()
            gap = np.zeros_like(s)
        else:
            s_x, d_x = self.face.footpoints(fs["r_nm"] + fs["u_r_nm"], fs["z_nm"] + fs["u_z_nm"])
            # against the sample's own offset at rest (the mesh's geometric error)
            gap = self.face.footpoints(fs["r_nm"], fs["z_nm"])[1] - d_x
        lam_s = np.gradient(s_x, s)
        r_x, _ = self.face.position(s_x)
        with np.errstate(divide="ignore", invalid="ignore"):
            lam_t = np.where(fs["r_nm"] > 1e-9, r_x / fs["r_nm"], lam_s)
        fs.update(s_x_nm=s_x, gap_nm=gap, lambda_s=lam_s, lambda_theta=lam_t,
                  f_n_mpa=fs["f_n_ref_mpa"] / (lam_s * lam_t),
                  rho_nm=self.face.area_radius_nm(s), rho_x_nm=self.face.area_radius_nm(s_x))
        return fs

    def forces_on_grid(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict]:
        """(f_sim at rho_x = r_nm, 0 beyond the deformed edge; f_ref at rho = r_nm; samples)."""
        fs = self.spatial(w)
        grid = self.r_nm
        f_sim = np.interp(grid, fs["rho_x_nm"], fs["f_n_mpa"], right=0.0)
        f_ref = np.interp(grid, fs["rho_nm"], fs["f_n_ref_mpa"])
        return f_sim, f_ref, fs

    def result(self, w: np.ndarray, a: np.ndarray, q_grid: np.ndarray, *, t: float,
               steps: int = 0, iterations: int = 0, cuts: int = 0, started: float | None = None
               ) -> GrowthResult:
        f_sim, f_ref, fs = self.forces_on_grid(w)
        Je, strain = self.body.strain(w, a)
        net = self.body.net_axial_force_rel(w)
        return GrowthResult(
            r_nm=self.r_nm, f_sim_mpa=f_sim, f_sim_ref_mpa=f_ref, face_R_nm=fs["rho_nm"],
            face_x_nm=fs["rho_x_nm"], t=t, face_f_mpa=fs["f_n_mpa"],
            face_f_ref_mpa=fs["f_n_ref_mpa"], q_on_r=q_grid, status=Status.CONVERGED,
            elapsed_s=0.0 if started is None else time.perf_counter() - started, steps=steps,
            newton_iterations=iterations, failed_steps=cuts, max_strain=float(np.max(strain)),
            min_Je=float(np.min(Je)), peak_pull_mpa=float(np.max(-f_sim)),
            net_force_rel=net, ndof=self.body.ndof, body_volume_nm3=self.body.volume_nm3,
            added_volume_nm3=self.body.added_volume_nm3(a),
            state=GrowthState(u=w.copy(), q=a.copy(), model_key=self.key))

    # ------------------------------------------------------------------ sensitivity
    def sensitivity(self, state: GrowthResult, basis: list[Profile]) -> np.ndarray:
        """d f_sim(r_nm) / d c_j for q = sum c_j phi_j(rho) at ``state``: the tangent solve
        for du_j, then the spatial map (sliding included) differentiated along it by central
        differences (it is cheap: sampling and interpolation)."""
        if state.state is None or state.state.model_key != self.key:
            raise ValueError("this GrowthResult was not produced by this DeepGrowthModel")
        w, a = state.state.u, state.state.q
        body = self.body
        lu = body.factorise(w, a)
        cols = []
        scale = max(float(np.max(np.abs(w[: body.X.components[0].ndof]))), 1.0)
        for phi in basis:
            da = self.amount(phi)
            dw = np.zeros_like(w)
            dw[body.free] = -lu.solve(body.dresidual_da(w, a, da)[body.free])
            h = 1e-4 * scale / max(float(np.max(np.abs(dw))), 1e-300)
            plus = self.forces_on_grid(w + h * dw)[0]
            minus = self.forces_on_grid(w - h * dw)[0]
            cols.append((plus - minus) / (2 * h))
        return np.column_stack(cols)


__all__ = ["DeepGrowthModel"]
