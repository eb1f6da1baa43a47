"""Growing actin network: the hyperelastic growth forward model (docs/model.md §7).

The network is the reference quarter disk R^2 + Z^2 <= R_A^2 (Z = depth into the cell) of a
slightly compressible Fung hemisphere with multiplicative growth F = F_e G,
G_zz = 1 + q(R) exp(-Z^2 / Z_p^2). The output is the traction it exerts on the membrane,
f_A^sim(x) = -sigma_zz (Cauchy, positive = pushing), at the spatial position x = R + u_r(R, 0) on
the membrane face (the membrane does not move; the network slides along it).

API (the inversion, ``endoforce.inverse``, calls it; docs/growth.md "API")
-------------------------------------------------------------------------
``GrowthModel(params, options=GrowthOptions())``
    Takes the discretisation (mesh, spaces and their arrays: from this process's memory, the
    disk cache, or built by NGSolve once, ``discretisation.cached_discretisation``) and sets
    up the assembly and the face-traction recovery ONCE; reuse it for many solves with the
    same params/options.
``GrowthModel.solve(g, stop, r_nm=None, network=True) -> GrowthResult``
    Grows q = t g(R) from t = 0 with adaptive steps in t until ``stop`` (a :class:`Stop`: a
    target t, peak pulling traction max(-f_sim) in MPa, or peak elastic strain) is met.
``GrowthModel.solve_fixed(q, r_nm=None, start=None, network=True) -> GrowthResult``
    Solves for a fixed growth amount q(R) along q_start + tau (q - q_start), tau 0 -> 1, from
    ``start`` (a previous result of this model: warm start) or from the undeformed state (then
    this is the "regrow from t = 0" reachability check). ``result.t`` is tau (1.0).
``GrowthModel.sensitivity(result, basis, frame="spatial", with_face=False)``
    d f_sim(x_i) / d c_j for q = sum_j c_j basis_j(R) at ``result``'s state
    (``endoforce.actin.sensitivity``).
``GrowthConvergenceError``: a failed solve; ``.last_result`` is the last converged state.

Results are plain data (``endoforce.actin.result``): they hold the warm-start arrays and, with
``network=True``, the deformed network for the Fig. 5 figure; never the model. Callables g, q,
basis_j take the reference radius R in nm (numpy array) and return arrays; with
``GrowthOptions(growth_frame="membrane")`` they take the membrane position x = R + u_r(R, 0)
instead (``frame``, docs/model.md §7 "Frames"). The pieces:
``body`` (FE discretisation), ``newton``, ``continuation`` (load stepping, target refinement),
``traction`` (weak-form reaction -> f_sim), ``sensitivity``; ``discretisation`` (the FE
arrays), ``assembly`` (numpy forms) and ``fe`` (NGSolve: builds the arrays, the reference
forms and the fields of the ParaView export, :meth:`GrowthModel.fe_body`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from endoforce.actin.assembly import PointAssembly
from endoforce.actin.body import GrowthBody
from endoforce.actin.continuation import GrowthPath, march
from endoforce.actin.discretisation import Discretisation, cached_discretisation
from endoforce.actin.frame import MembraneFrame, cached_membrane_sampling
from endoforce.actin.options import GrowthOptions, Stop, default_stop
from endoforce.actin.profiles import tanh_profile
from endoforce.actin.result import GrowthConvergenceError, GrowthResult
from endoforce.actin.sensitivity import traction_sensitivity
from endoforce.actin.traction import FaceRecovery
from endoforce.params import Params

if TYPE_CHECKING:
    from endoforce.actin.fe import FEBody

Profile = Callable[[np.ndarray], np.ndarray]


def discretisation_for(params: Params, options: GrowthOptions) -> tuple[Discretisation, str]:
    """(the FE arrays of this model, where they came from: "memory", "disk" or "built"):
    ``discretisation.cached_discretisation``, built by NGSolve (``fe.FEBody``) on a miss."""
    def build() -> Discretisation:
        from endoforce.actin.fe import FEBody

        return FEBody(params, options).discretisation()
    return cached_discretisation(params, options, build)


class GrowthModel:
    """Forward model of docs/model.md §7 on a fixed mesh; see the module docstring."""

    def __init__(self, params: Params, options: GrowthOptions = GrowthOptions()) -> None:
        self.params = params
        self.options = options
        self._fe: FEBody | None = None
        if options.assembly == "ngsolve":  # NGSolve's forms: the body that also builds the arrays
            from endoforce.actin.fe import FEBody

            fe = FEBody(params, options)
            disc, self.discretisation_source = cached_discretisation(params, options,
                                                                     fe.discretisation)
            assembler = self._fe = self._checked(fe, disc)
        else:
            disc, self.discretisation_source = discretisation_for(params, options)
            assembler = PointAssembly(disc, params, options.linear)
        self.body = GrowthBody(params, options, disc, assembler, self._frame(disc))
        self.recovery = FaceRecovery(self.body)
        #: first tau step of a warm-started :meth:`solve_fixed` (None: the options' dt_initial)
        self.warm_first_step: float | None = 1.0

    def _frame(self, disc: Discretisation) -> MembraneFrame | None:
        """The membrane frame's sampling (``actin.frame``), or None in the material frame."""
        if self.options.growth_frame != "membrane":
            return None

        def build():
            return self.fe_body(disc).membrane_sampling()
        S = cached_membrane_sampling(self.params, self.options, build)
        return MembraneFrame.build(disc.R_ip, S, disc.free)

    @property
    def ndof(self) -> int:
        """Displacement degrees of freedom."""
        return self.body.ndof

    @property
    def face_length_nm(self) -> float:
        """Length of the membrane face in the reference configuration (R_A), nm."""
        return self.body.face_length_nm

    @property
    def integration_radii_nm(self) -> np.ndarray:
        """Reference radius R of every integration point (where profiles are evaluated), nm."""
        return self.body.R_ip.copy()

    def solve(self, g: Profile, stop: Stop, r_nm: np.ndarray | None = None,
              network: bool = True) -> GrowthResult:
        """Grow q = t g(R) from the undeformed state until ``stop`` (docs/model.md §7).

        Parameters
        ----------
        g : growth profile of the reference radius R (nm); in the membrane frame
            (``options.growth_frame``) of the membrane position x = R + u_r(R, 0).
        stop : the stop rule (``endoforce.actin.options.Stop``; default rules: ``default_stop``).
        r_nm : output grid (default 201 points on 0..R_A).
        network : keep the deformed network (``result.network``) for figures.
        """
        grid = self._grid(r_nm)
        g_ip = self.body.eval_profile(g, "g")
        g_r = self._on_grid(g, grid)
        if self.body.frame is None:
            path = GrowthPath(np.zeros_like(g_ip), g_ip, grid, np.zeros_like(g_r), g_r)
        else:  # q = t g(x): nothing fixed at the points
            zero = np.zeros_like(g_ip)
            path = GrowthPath(zero, zero, grid, np.zeros_like(g_r), g_r, q_fn=g)
        return self._finish(march(self.body, self.recovery, path, stop), network)

    def solve_fixed(self, q: Profile, r_nm: np.ndarray | None = None,
                    start: GrowthResult | None = None, network: bool = True,
                    min_step: float | None = None) -> GrowthResult:
        """Solve for the fixed growth amount q(R) along q_start + tau (q - q_start), tau 0 -> 1.

        ``start``: a previous result of this model (warm start); None: from the undeformed
        state. ``min_step``: fail once a cut step in tau falls below it (None: only at
        ``options.dt_min``). Other arguments as :meth:`solve`.
        """
        grid = self._grid(r_nm)
        q_ip = self.body.eval_profile(q, "q")
        q_r = self._on_grid(q, grid)
        if start is not None:
            self._check_own(start)
            q0, u0 = start.state.q, start.state.u
            q0_r = (np.interp(grid, start.r_nm, start.q_on_r) if start.q_on_r is not None
                    else np.zeros_like(q_r))
        else:
            q0, u0, q0_r = np.zeros_like(q_ip), None, np.zeros_like(q_r)
        # warm start: the whole path in one step first (the march cuts it if Newton fails);
        # membrane frame: from the start's q (fixed at its points) to q(x(u)) at tau = 1
        membrane = self.body.frame is not None
        path = GrowthPath(q0, -q0 if membrane else q_ip - q0, grid, q0_r, q_r, u0,
                          first_step=None if start is None else self.warm_first_step,
                          min_step=min_step, q_fn=q if membrane else None)
        return self._finish(march(self.body, self.recovery, path, Stop(t=1.0)), network)

    def sensitivity(self, result: GrowthResult, basis: list[Profile], frame: str = "spatial",
                    with_face: bool = False, newton_tangent: bool = False
                    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """d f_sim / d c_j at ``result``'s state (``sensitivity.traction_sensitivity``)."""
        self._check_own(result)
        self.body.load(result.state.u, result.state.q, result.state.q_slope)
        return traction_sensitivity(self.body, self.recovery, result, basis, frame, with_face,
                                    newton_tangent)

    def load_state(self, result: GrowthResult) -> None:
        """Put this model at ``result``'s solved state (a result of a model with the same
        params, options and mesh), e.g. to evaluate its fields (``endoforce.app.actin_vtk``)."""
        self._check_own(result)
        self.body.load(result.state.u, result.state.q, result.state.q_slope)

    def fe_body(self, disc: Discretisation | None = None) -> FEBody:
        """The NGSolve body of this model's discretisation (built on the first call unless
        the model assembles with it), at the model's current state: its mesh, spaces and
        CFs, e.g. for the ParaView export. ``disc``: the discretisation to check it against
        while the model is being set up (it then holds no state yet)."""
        if self._fe is None:
            from endoforce.actin.fe import FEBody

            self._fe = self._checked(FEBody(self.params, self.options),
                                     disc if disc is not None else self.body.disc)
        if disc is None:
            self._fe.load(self.body.u_np, self.body.q_np)
        return self._fe

    @staticmethod
    def _checked(fe: FEBody, disc: Discretisation) -> FEBody:
        """``fe``, once it is known to hold the dofs and points of ``disc``."""
        if not fe.matches(disc):  # a cached discretisation of another mesh: never expected
            raise RuntimeError("the NGSolve mesh differs from the cached discretisation; "
                               "clear the cache (endoforce info shows its folder)")
        return fe

    # ------------------------------------------------------------------ internals
    def _finish(self, result: GrowthResult, network: bool) -> GrowthResult:
        # march leaves the body at the returned state: snapshot it before anything moves
        return dataclasses.replace(result, network=self.body.snapshot()) if network else result

    def _check_own(self, result: GrowthResult) -> None:
        if result.state is None or result.state.model_key != self.body.key:
            raise ValueError("this GrowthResult was not produced by this GrowthModel "
                             "(same params, options and mesh)")

    def _grid(self, r_nm: np.ndarray | None) -> np.ndarray:
        if r_nm is None:
            return np.linspace(0.0, self.face_length_nm, 201)
        r = np.asarray(r_nm, dtype=float)
        if r.ndim != 1 or np.any(r < 0):
            raise ValueError("r_nm must be a 1-D array of radii >= 0 (nm)")
        return r

    @staticmethod
    def _on_grid(fn: Profile, grid: np.ndarray) -> np.ndarray:
        vals = np.asarray(fn(grid), dtype=float)
        return np.broadcast_to(vals, grid.shape).astype(float) if vals.shape != grid.shape \
            else vals


__all__ = [
    "GrowthConvergenceError", "GrowthModel", "GrowthOptions", "GrowthResult", "Stop",
    "default_stop", "tanh_profile",
]
