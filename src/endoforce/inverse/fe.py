"""The finite-element growth model (``endoforce.actin.forward``) as a :class:`ForwardModel`."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from endoforce.actin.forward import GrowthModel
from endoforce.actin.options import GrowthOptions, Stop
from endoforce.actin.result import GrowthConvergenceError, GrowthResult
from endoforce.inverse.forward import ForwardFailure, GrowthBasis, as_function
from endoforce.params import Params


class FEForwardModel:
    """Adapter: grow / solve at fixed q (warm-started) / spatial sensitivities on grid r_nm.

    ``options`` are those of the FE model (its ``linear`` flag picks the linear-strain mode).
    Growth runs (:meth:`grow`: the paper's runs, the start and the regrowth of a fit) keep the
    deformed network for figures; the many fixed-q solves of a fit do not. Counts its FE solves
    (``solves``) and Jacobians (``jacobians``). With ``newton_tangent`` the Jacobian at a
    state a solve has just reached reuses that solve's last tangent factorisation
    (``GrowthModel.sensitivity``): the fit's steps are still judged by exact forward solves.
    """

    def __init__(self, r_nm: np.ndarray, params: Params, basis: GrowthBasis,
                 options: GrowthOptions = GrowthOptions(), newton_tangent: bool = False
                 ) -> None:
        self.newton_tangent = newton_tangent
        self.r_nm = np.asarray(r_nm, dtype=float)
        self.basis = basis
        self.params = params
        self.model = GrowthModel(params, options)
        self._basis_fns = [self._basis_function(j) for j in range(basis.n)]
        self._design_cache: list[tuple[np.ndarray, np.ndarray]] = []
        self.solves = 0
        self.jacobians = 0
        #: a fixed-q solve fails once its step is cut below this fraction of the path (6
        #: halvings): the fit then damps its step; cutting on to dt_min only costs time
        self.fixed_min_step = 2.0 ** -6

    def _design(self, R_nm: np.ndarray) -> np.ndarray:
        """Basis matrix at R_nm, cached: every solve evaluates q at the same two point sets,
        the integration points and the output grid, so both stay cached."""
        R = np.asarray(R_nm, dtype=float)
        for cached_R, mat in self._design_cache:
            if cached_R.shape == R.shape and np.array_equal(cached_R, R):
                return mat
        mat = self.basis.matrix(R)
        self._design_cache = [*self._design_cache[-1:], (R.copy(), mat)]
        return mat

    def _basis_function(self, j: int) -> Callable[[np.ndarray], np.ndarray]:
        def phi(R_nm: np.ndarray) -> np.ndarray:
            return self._design(R_nm)[:, j]
        return phi

    def grow(self, g: np.ndarray | Callable[[np.ndarray], np.ndarray], stop: Stop
             ) -> GrowthResult:
        """Grow q = t g from t = 0 until ``stop`` (g on r_nm, or a function of R)."""
        g_fn = as_function(g, self.r_nm)
        self.solves += 1
        try:
            return self.model.solve(g_fn, stop, self.r_nm)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc), exc.last_result) from exc

    def solve_coeffs(self, coeffs: np.ndarray, initial: GrowthResult | None = None
                     ) -> GrowthResult:
        """Solve at q = sum_j coeffs_j phi_j(R), warm-started from ``initial`` if given."""
        c = np.asarray(coeffs, dtype=float).copy()

        def q_fn(R_nm: np.ndarray) -> np.ndarray:
            return self._design(R_nm) @ c

        def dq_fn(R_nm: np.ndarray) -> np.ndarray:
            return self.basis.derivative_matrix(R_nm) @ c
        q_fn.derivative_nm = dq_fn  # the membrane frame's tangent (actin.frame)
        self.solves += 1
        try:
            res = self.model.solve_fixed(q_fn, self.r_nm, start=initial, network=False,
                                         min_step=self.fixed_min_step)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
        return dataclasses.replace(res, coeffs=c)

    def jacobian_and_edge(self, state: GrowthResult) -> tuple[np.ndarray, np.ndarray]:
        """(d f_sim / d c, d x_edge / d c): the sensitivity and the sliding of the network
        edge R = R_A (``GrowthModel.sensitivity(..., with_face=True)``)."""
        self.jacobians += 1
        try:
            df, dx_face = self.model.sensitivity(state, self._basis_fns, with_face=True,
                                                 newton_tangent=self.newton_tangent)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
        return df, np.asarray(dx_face)[-1]

    def jacobian(self, state: GrowthResult) -> np.ndarray:
        """d f_sim / d c in the spatial frame, shape (len(r_nm), n_basis)."""
        self.jacobians += 1
        try:
            return self.model.sensitivity(state, self._basis_fns,
                                          newton_tangent=self.newton_tangent)
        except GrowthConvergenceError as exc:
            raise ForwardFailure(str(exc)) from exc
