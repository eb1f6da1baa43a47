"""The finite-element growth model (endoforce.actin.forward) as a :class:`ForwardModel`."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from endoforce.inverse.forward import ForwardEval, ForwardFailure, GrowthBasis, Stop
from endoforce.params import Params


class FEForwardModel:
    """Adapter: grow / solve at fixed q (warm-started) / spatial sensitivities on grid r_nm.

    Counts its FE solves (``solves``) and Jacobians (``jacobians``).
    """

    def __init__(self, r_nm: np.ndarray, params: Params, *, linear: bool, basis: GrowthBasis,
                 h_face_nm: float | None = None, order: int | None = None,
                 **growth_options: object) -> None:
        from endoforce.actin.forward import GrowthModel, GrowthOptions

        kw: dict[str, object] = dict(growth_options, linear=linear)
        if h_face_nm is not None:
            kw["h_face_nm"] = h_face_nm
        if order is not None:
            kw["order"] = order
        self.r_nm = np.asarray(r_nm, dtype=float)
        self.basis = basis
        self.params = params
        self.model = GrowthModel(params, GrowthOptions(**kw))
        self._basis_fns = [self._basis_function(j) for j in range(basis.n)]
        self._design_cache: tuple[np.ndarray, np.ndarray] | None = None
        self.solves = 0
        self.jacobians = 0

    def _design(self, R_nm: np.ndarray) -> np.ndarray:
        """Basis matrix at R_nm, cached: the model asks for the same integration points often."""
        R = np.asarray(R_nm, dtype=float)
        cached = self._design_cache
        if cached is not None and cached[0].shape == R.shape and np.array_equal(cached[0], R):
            return cached[1]
        mat = self.basis.matrix(R)
        self._design_cache = (R.copy(), mat)
        return mat

    def _basis_function(self, j: int) -> Callable[[np.ndarray], np.ndarray]:
        def phi(R_nm: np.ndarray) -> np.ndarray:
            return self._design(R_nm)[:, j]
        return phi

    def _wrap(self, res, q_on_r: np.ndarray, coeffs: np.ndarray | None) -> ForwardEval:
        return ForwardEval(r_nm=self.r_nm, f_sim_mpa=res.f_sim_mpa,
                           f_sim_ref_mpa=res.f_sim_ref_mpa, t=float(np.max(q_on_r)),
                           q_on_r=q_on_r, face_R_nm=res.face_R_nm, face_x_nm=res.face_x_nm,
                           converged=bool(res.converged), min_Je=float(res.min_Je),
                           max_strain=float(res.max_strain),
                           newton_iterations=int(res.newton_iterations), coeffs=coeffs,
                           state=res)

    def grow(self, g: np.ndarray | Callable[[np.ndarray], np.ndarray], stop: Stop
             ) -> ForwardEval:
        from endoforce.actin.forward import GrowthConvergenceError, StopCriterion

        if callable(g):
            g_fn = g
        else:
            g_arr = np.asarray(g, dtype=float)

            def g_fn(R_nm: np.ndarray) -> np.ndarray:
                return np.interp(R_nm, self.r_nm, g_arr)
        self.solves += 1
        g_on_r = np.asarray(g_fn(self.r_nm), dtype=float)
        try:
            res = self.model.solve(g_fn, StopCriterion(t=stop.t, peak_pull_mpa=stop.peak_pull_mpa,
                                                       peak_strain=stop.peak_strain), self.r_nm)
        except GrowthConvergenceError as exc:
            last = exc.last_result
            raise ForwardFailure(str(exc), None if last is None else
                                 self._wrap(last, last.t * g_on_r, None)) from exc
        return self._wrap(res, res.t * g_on_r, None)

    def solve_coeffs(self, coeffs: np.ndarray, initial: ForwardEval | None = None
                     ) -> ForwardEval:
        from endoforce.actin.forward import GrowthConvergenceError

        c = np.asarray(coeffs, dtype=float).copy()

        def q_fn(R_nm: np.ndarray) -> np.ndarray:
            return self._design(R_nm) @ c
        start = initial.state if initial is not None else None
        self.solves += 1
        try:
            res = self.model.solve_fixed(q_fn, self.r_nm, start=start)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
        return self._wrap(res, q_fn(self.r_nm), c)

    def jacobian_and_edge(self, state: ForwardEval) -> tuple[np.ndarray, np.ndarray | None]:
        """(d f_sim / d c, d x_edge / d c or None): the sliding of the network edge R = R_A,
        where the model's sensitivity can return the face sliding (``with_face=True``)."""
        import inspect

        from endoforce.actin.forward import GrowthConvergenceError

        if "with_face" not in inspect.signature(self.model.sensitivity).parameters:
            return self.jacobian(state), None
        self.jacobians += 1
        try:
            df, dx_face = self.model.sensitivity(state.state, self._basis_fns, with_face=True)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
        return df, np.asarray(dx_face)[-1]

    def jacobian(self, state: ForwardEval) -> np.ndarray:
        from endoforce.actin.forward import GrowthConvergenceError

        self.jacobians += 1
        try:
            return self.model.sensitivity(state.state, self._basis_fns)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
