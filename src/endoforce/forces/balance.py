"""The force balance and the required actin force on a membrane of any depth (docs/model.md §6
and §12.6-§12.7): the one forces core.

Every membrane is a meridian (:class:`endoforce.forces.meridian.geometry.Meridian`); the paper's
dimple is the meridian of a graph w(r) (:func:`compute_forces` builds it), on which every number
equals the paper's eq. 1: f_A = -(P0 + f_W + f_M + f_CGP), R_W the first radius where f_A turns
from pulling to pushing, F_A = |int_0^R_W 2 pi r f_A dr|. :func:`solve_balance` does the rest of
the stage for any meridian: the wall on its upper envelope (:mod:`endoforce.forces.envelope`), the
membrane mechanics of :mod:`endoforce.forces.meridian.mechanics`, and the numbers.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from endoforce.choices import WALL_MODELS, WALLS
from endoforce.forces.envelope import (
    WALL_SOLVERS,
    solve_envelope_wall,
    solve_wall,
    wall_on_meridian,
)
from endoforce.forces.headline import (
    RESULTANT_COAT_FRACTION,
    RESULTANT_WINDOW,
    balance_numbers,
    first_pull_to_push_crossing,
    pull_to_push_crossing,
    resultant_estimate,
)
from endoforce.forces.meridian.coat_limit import FLAT_COAT_MAX_SLOPE, CoatModel, resolve_coat
from endoforce.forces.meridian.geometry import Meridian
from endoforce.forces.meridian.mechanics import MembraneState, solve_membrane
from endoforce.forces.wall.base import WallResult
from endoforce.forces.wall.rigid import rigid_wall
from endoforce.params import Params
from endoforce.results import Status

__all__ = ["RESULTANT_COAT_FRACTION", "RESULTANT_WINDOW", "WALL_MODELS", "WALL_SOLVERS",
           "ForceBalance", "balance_numbers", "check_width", "compute_forces",
           "first_pull_to_push_crossing", "forces_grid", "pull_to_push_crossing",
           "resultant_estimate", "solve_balance", "solve_wall"]

#: Default spacing of the forces grid, nm. R_W is interpolated between grid points, and the
#: profile varies on ~20 nm, so 0.1 nm resolves every force to well below 1e-3 relative.
GRID_STEP_NM = 0.1
#: Fixed-point steps of the rigid wall with the axial force (its tension depends on f_W).
RIGID_AXIAL_STEPS = 4
#: ``coat="auto"`` keeps the flat coat where its slope limit holds only if its pull F_A is
#: within this of the full coat's on the same membrane (docs/model.md §4, "Choices").
FLAT_COAT_MAX_PULL_CHANGE = 0.05
def forces_grid(R_A_nm: float, step_nm: float = GRID_STEP_NM,
                min_intervals: int = 10) -> np.ndarray:
    """Uniform radial grid 0 .. R_A (inclusive), steps of about ``step_nm``."""
    n = max(int(round(R_A_nm / step_nm)), min_intervals)
    return np.linspace(0.0, R_A_nm, n + 1)


@dataclass(frozen=True)
class ForceBalance:
    """The required actin force along a meridian and its numbers (docs/model.md §6, §12.7).

    Attributes
    ----------
    meridian : the membrane (on a graph, sampled at the radii of the forces grid).
    state : the membrane mechanics (tension, force components, f_M, f_CGP, F_mem).
    f_W_mpa : the wall's normal pressure on the meridian's grid (0 off its upper envelope).
    wall : the wall solve on the upper envelope (None with ``wall_model="none"``).
    params : the parameters of the balance (on traced graphs, A and beta of the fit).
    coat : the coat model used, "flat", "full" or "none" (``coat="auto"`` resolved on this
        meridian; ``coat_model`` says how and why, docs/model.md §4).
    direction, coat_along, membrane_form, wall_model : the model options.
    R_W_nm, s_W_nm : radius and arc length where f_A . e_z first turns from pull to push (NaN
        when it never does, or never pulls).
    F_A_pN : |int f_A . e_z dA| over the pulling region (the whole meridian if it never turns;
        0 when the actin nowhere pulls, a valid answer for a membrane that needs only pushing).
    F_axial_pN : int f_A . e_z dA over the whole membrane (< 0: a net pull).
    F_axial_res_pN : the actin's total axial force from the axial stress resultant, averaged
        over the outer window (robust: needs psi'' only, docs/model.md §12.5); NaN where the
        wall or turgor act in the window, which then holds only part of the actin force
        (``F_axial_res_reason`` says which).
    net_force_residual : int f_A . e_z dA / int |f_A . e_z| dA (docs/model.md §6).
    peak_pull_mpa : largest pulling force density of the actin, per membrane area.
    depth_nm, neck_radius_nm : of the meridian (neck None on a shape that never folds back).
    shape : the graph w(r) the meridian was sampled from (None for any other meridian).
    coat_model : the coat as asked, the model used, the flat-coat criterion and the reason
        (:func:`endoforce.forces.meridian.coat_limit.resolve_coat`).
    F_axial_res_reason : why F_axial_res_pN is not reported (None when it is).
    """

    meridian: Meridian
    state: MembraneState
    f_W_mpa: np.ndarray
    wall: WallResult | None
    params: Params
    coat: str
    direction: str
    coat_along: str
    membrane_form: str
    wall_model: str
    R_W_nm: float
    s_W_nm: float
    F_A_pN: float
    F_axial_pN: float
    F_axial_res_pN: float
    net_force_residual: float
    peak_pull_mpa: float
    depth_nm: float
    neck_radius_nm: float | None
    shape: Any = field(repr=False, compare=False, default=None)
    elapsed_s: float = 0.0
    coat_model: CoatModel | None = None
    F_axial_res_reason: str | None = None

    @property
    def status(self) -> Status:
        """The wall solve's status (the rest is closed-form); converged without a wall."""
        return Status.CONVERGED if self.wall is None else self.wall.status

    # the paper's names of the §6 fields, on the meridian's grid
    @property
    def r_nm(self) -> np.ndarray:
        """Radius of each point of the meridian, nm (the forces grid on a graph)."""
        return self.meridian.r_nm

    @property
    def f_A_mpa(self) -> np.ndarray:
        """The actin force's normal component f_A . n, MPa (the paper's f_A on a graph)."""
        return self.state.f_A_n_mpa

    @property
    def f_M_mpa(self) -> np.ndarray:
        """The bare membrane's normal force f_M, MPa (docs/model.md §3)."""
        return self.state.f_M_mpa

    @property
    def f_CGP_mpa(self) -> np.ndarray:
        """The coat's normal force f_CGP, MPa (docs/model.md §4)."""
        return self.state.f_coat_mpa

    @property
    def P0_mpa(self) -> float:
        """Turgor pressure, MPa."""
        return self.params.P0

    @property
    def delta_nm(self) -> float:
        """The uniform push of eq. 13 (docs/model.md §5), nm; NaN without a wall."""
        return float("nan") if self.wall is None else self.wall.delta_nm

    @property
    def A_nm(self) -> float | None:
        """The Gaussian's amplitude when the membrane is one, nm."""
        value = getattr(self.shape, "A_nm", None)
        return None if value is None else float(value)

    @property
    def beta_per_nm2(self) -> float | None:
        """The Gaussian's beta when the membrane is one, 1/nm^2."""
        value = getattr(self.shape, "beta_per_nm2", None)
        return None if value is None else float(value)

    def summary(self) -> dict[str, Any]:
        """The forces stage's keys of summary.json (docs/model.md §10 and §12.7)."""
        out: dict[str, Any] = {
            "F_A_pN": self.F_A_pN,
            "R_W_nm": self.R_W_nm,
            "net_force_residual": self.net_force_residual,
            "peak_pull_mpa": self.peak_pull_mpa,
            "F_axial_pN": self.F_axial_pN,
            "F_axial_res_pN": self.F_axial_res_pN,
            "F_axial_res_reason": self.F_axial_res_reason,
            "depth_nm": self.depth_nm,
            "neck_radius_nm": self.neck_radius_nm,
            "force_direction": self.direction,
            "coat": self.coat,
            "coat_along": self.coat_along,
            "membrane_form": self.membrane_form,
        }
        if self.coat_model is not None:
            out.update(self.coat_model.summary())
        if self.A_nm is not None:
            out.update(beta_per_nm2=self.beta_per_nm2, A_nm=self.A_nm)
        out.update(forces_status=self.status, forces_elapsed_s=self.elapsed_s)
        if self.wall is not None:
            out.update(self.wall.summary())
            out["delta_nm"] = self.wall.delta_nm
        else:
            out["wall_model"] = "none"
        out["params"] = self.params.to_dict()
        return out

    def columns(self) -> dict[str, np.ndarray]:
        """forces.csv's columns (docs/model.md §10): r_nm with the paper's f_A, f_W, f_M,
        f_CGP, P0 and the any-depth ones; F_A = |int f_A_z_mpa 2 pi r ds| (or, on a graph,
        |int f_A_mpa 2 pi r dr|) up to R_W."""
        m, st = self.meridian, self.state
        return {
            "r_nm": m.r_nm, "f_A_mpa": st.f_A_n_mpa, "f_W_mpa": self.f_W_mpa,
            "f_M_mpa": st.f_M_mpa, "f_CGP_mpa": st.f_coat_mpa,
            "P0_mpa": np.full_like(m.s_nm, self.params.P0),
            "s_nm": m.s_nm, "z_nm": m.z_nm, "psi_rad": m.psi, "f_A_n_mpa": st.f_A_n_mpa,
            "f_A_z_mpa": st.f_A_z_mpa, "f_A_t_mpa": st.f_A_t_mpa,
            "lambda_pn_per_nm": st.lam_pn_per_nm, "F_mem_pN": st.F_mem_pN,
        }


# ------------------------------------------------------------------------------ the balance


def solve_balance(meridian: Meridian, params: Params, *, wall: str = "continuum",
                  coat: str | CoatModel = "auto", direction: str = "normal",
                  coat_along: str = "arc",
                  membrane_form: str = "full", include_membrane: bool = True,
                  wall_result: WallResult | None = None,
                  height: Callable[[np.ndarray], np.ndarray] | None = None,
                  wall_options: dict[str, Any] | None = None,
                  shape: Any = None) -> ForceBalance:
    """The forces stage on a meridian: wall, membrane, coat -> f_A and its numbers
    (docs/model.md §6, §12).

    Parameters
    ----------
    meridian : the membrane, from the pole.
    params : model parameters (P0, sigma, kappa_B, the coat, the wall's).
    wall : "continuum", "spring", "rigid" (the membrane on the wall plane takes its whole
        normal balance from the wall, docs/model.md §12.6) or "none".
    coat : "auto" (the flat coat where its limit holds on this meridian, else the full coat:
        docs/model.md §4), "flat" (the paper's f_CGP; warns where its limit does not hold),
        "full" (the coat's rigidity in the shape equation) or "none"; or a coat model already
        resolved (on another meridian: a bootstrap draw keeps the full set's).
    direction : "normal" or "axial" actin force.
    coat_along : the coat given along arc length ("arc") or membrane area ("area").
    membrane_form : "full" shape equation or the paper's eq. 2 ("paper"), docs/model.md §3.
    include_membrane : False leaves f_M out (the paper's spring-bed figures).
    wall_result : an already solved wall for this membrane (it is not solved again).
    height : the graph the wall is solved under, on the meridian's radii (default the
        meridian's upper envelope, on the forces grid).
    wall_options : options of the wall solver.
    shape : the graph w(r) the meridian was sampled from, kept in the result (figures, the
        wall's ParaView files, the Gaussian's A and beta).
    """
    t0 = time.perf_counter()
    WALLS.check(wall)
    m = meridian
    coat_model = coat if isinstance(coat, CoatModel) else resolve_coat(
        coat, m, params, coat_along, membrane=include_membrane)
    if wall not in ("none", "rigid") and wall_result is None:
        # under an exact graph the wall is solved on the meridian's own radii
        r_grid = m.r_nm if height is not None else forces_grid(params.R_A)
        wall_result = solve_envelope_wall(m, params, wall, r_grid, height, wall_options)
    model = dict(direction=direction, along=coat_along, form=membrane_form,
                 membrane=include_membrane)
    wall_result, f_W, state, x, nums = _balanced(m, params, wall, wall_result,
                                                 coat_model.model, **model)
    if (coat == "auto" and coat_model.model == "flat" and include_membrane and shape is None
            and membrane_form == "full"):
        # on a traced meridian (not the paper's graph w(r)) the flat coat's limit must hold
        # in the pull too (docs/model.md §4, "Choices")
        full = _balanced(m, params, wall, wall_result, "full", **model)
        change = _relative_change(nums.F_A_pN, full[4].F_A_pN)
        if change > FLAT_COAT_MAX_PULL_CHANGE:
            wall_result, f_W, state, x, nums = full
            coat_model = replace(coat_model, model="full", reason=(
                f"full coat (auto): the slope under the coat's force is small "
                f"({coat_model.slope:.3g} <= {FLAT_COAT_MAX_SLOPE:g}), but the flat coat's "
                f"pull F_A differs from the full coat's by {100 * change:.0f} % > "
                f"{100 * FLAT_COAT_MAX_PULL_CHANGE:.0f} % (docs/model.md §4)"))
    pull = -state.f_A_n_mpa if direction == "normal" else -state.f_A_z_mpa
    F_res, F_res_reason = resultant_estimate(m, state, f_W, params.P0)
    return ForceBalance(
        meridian=m, state=state, f_W_mpa=f_W, wall=wall_result, params=params,
        coat=coat_model.model, direction=direction, coat_along=coat_along,
        membrane_form=membrane_form, wall_model=wall,
        R_W_nm=_convert(nums.x_W, x, m.r_nm), s_W_nm=_convert(nums.x_W, x, m.s_nm),
        F_A_pN=nums.F_A_pN, F_axial_pN=nums.F_axial_pN,
        F_axial_res_pN=F_res,
        net_force_residual=nums.net_force_residual,
        peak_pull_mpa=float(np.max(pull)), depth_nm=m.depth_nm,
        neck_radius_nm=m.neck_radius_nm, shape=shape, elapsed_s=time.perf_counter() - t0,
        coat_model=coat_model, F_axial_res_reason=F_res_reason)


def _relative_change(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300) if np.isfinite(a) and np.isfinite(b) else np.inf


def _balanced(m: Meridian, params: Params, wall: str, wall_result: WallResult | None,
              coat: str, *, direction: str, along: str, form: str, membrane: bool) -> tuple:
    """(wall, f_W, membrane state, x, headline numbers) of one coat model on ``m``; the
    continuum or spring wall is given solved (it depends on the shape only)."""
    if wall == "none":
        wall_result, f_W = None, np.zeros_like(m.s_nm)
    elif wall == "rigid":
        wall_result = _rigid_wall(m, params, coat, direction, along, form, membrane)
        f_W = wall_result.f_W_mpa
    else:
        f_W = wall_on_meridian(m, wall_result)
    state = solve_membrane(m, params, f_W, coat=coat, direction=direction, along=along,
                           form=form, membrane=membrane)
    x, f = pull_grid(m, state, direction)
    nums = balance_numbers(x, m.r_nm, f)
    if wall == "rigid" and np.isnan(nums.x_W) and nums.F_A_pN > 0:
        # f_A = 0 on the wall by construction: a pull that never turns to a push ends there
        nums = replace(nums, x_W=float(x[np.argmax(wall_result.on_wall)]))
    return wall_result, f_W, state, x, nums


def pull_grid(m: Meridian, state: MembraneState, direction: str
              ) -> tuple[np.ndarray, np.ndarray]:
    """The grid x and the force f whose integral int f 2 pi r dx is the axial actin force
    (docs/model.md §6): on a graph over the projected disk, x = r, with (f_A . e_z) ds =
    (f_A . e_z / cos psi) dr, which is f_A . n dr for the normal force (the paper's eq. 1
    quadrature); on any other meridian along s, x = s and f = f_A . e_z."""
    if not m.is_graph():
        return m.s_nm, state.f_A_z_mpa
    if direction == "normal":
        return m.r_nm, state.f_A_n_mpa
    return m.r_nm, state.f_A_z_mpa / np.cos(m.psi)


def _rigid_wall(m: Meridian, params: Params, coat: str, direction: str, along: str,
                form: str, membrane: bool) -> WallResult:
    """The rigid wall on ``m`` (docs/model.md §12.6): the wall pressure on the contact is the
    normal actin force of the balance without a wall there. With the axial force the tension
    depends on f_W (§12.4), so the contact's f_A is driven to zero by a few fixed-point steps."""
    f_W = np.zeros_like(m.s_nm)
    for _ in range(1 if direction == "normal" else RIGID_AXIAL_STEPS):
        st = solve_membrane(m, params, f_W, coat=coat, direction=direction, along=along,
                            form=form, membrane=membrane)
        result = rigid_wall(m, st.f_A_n_mpa + f_W, params.P0)
        f_W = result.f_W_mpa
    return result


def _convert(value: float, x: np.ndarray, to: np.ndarray) -> float:
    """``value`` of the coordinate ``x`` in the coordinate ``to`` (NaN stays NaN)."""
    return float("nan") if np.isnan(value) else float(np.interp(value, x, to))


def compute_forces(params: Params, *, shape: Any = None, wall: str = "continuum",
                   profiles: Any = None, selection: str | None = None,
                   voxel_nm: float | None = None, r_nm: np.ndarray | None = None,
                   membrane_form: str = "full", include_membrane: bool = True,
                   include_coat: bool = True, membrane_shape: Any = None,
                   wall_options: dict[str, Any] | None = None, coat: str | CoatModel = "auto",
                   direction: str = "normal", coat_along: str = "arc",
                   require_width: bool = True) -> ForceBalance:
    """The forces stage on a graph w(r) (docs/model.md §2-§6): the Gaussian of ``params`` or
    of traced ``profiles``, or any ``shape``, as a meridian for :func:`solve_balance`.

    Parameters
    ----------
    params : model parameters; ``params.A`` and ``params.beta`` define the default profile.
    shape : membrane shape w(r) (exact derivatives to order 4); default the Gaussian of
        ``params`` or of ``profiles``.
    wall : "continuum" (FE contact, default), "spring" (spring bed) or "none".
    profiles : the traced profiles: file(s) read by
        :func:`endoforce.forces.meridian.ingest.load_profiles` (with ``selection`` and
        ``voxel_nm``), a loaded ``MeridianSet`` of graph halves or its ``MeanProfile``;
        the mean profile's Gaussian fit then replaces params.A and params.beta
        (docs/model.md §2). Give either ``shape`` or ``profiles``, not both.
    selection, voxel_nm : named selection of halves and voxel size of IMOD tracings, for
        profile files only.
    r_nm : forces grid from 0 (default uniform 0.1 nm on 0..R_A).
    membrane_form : "full" shape equation (default) or the paper's eq. 2 ("paper").
    include_membrane, include_coat : switch f_M and f_CGP off (the paper's spring-bed
        figures exclude both).
    membrane_shape : the shape whose meridian carries the membrane and coat forces (e.g. the
        psi(s) polynomial of docs/model.md §3's alternative, which falls back on the Gaussian
        beyond its fit); the wall is still solved under ``shape``.
    wall_options : keyword options of the wall solver (mesh size, order, ...).
    coat, direction, coat_along : the options of :func:`solve_balance` (coat "auto": the
        paper's flat coat where its limit holds, as on the paper's dimple, docs/model.md §4).
    require_width : raise when the balance has no R_W (the paper's stage needs one); False
        returns it with R_W = NaN (a membrane that needs only pushing, or pulls everywhere).

    Raises
    ------
    ValueError
        With ``require_width``: f_A never pulls, or never turns to pushing inside R_A.
    """
    from endoforce.forces.shape import GaussianShape

    if profiles is not None:
        fit = _mean_profile(profiles, shape, selection, voxel_nm)
        params = params.replace(A=fit.A_nm, beta=fit.beta_per_nm2)
    elif selection is not None or voxel_nm is not None:
        raise ValueError("compute_forces: selection and voxel_nm apply to profile files; "
                         "give profiles= too")
    if shape is None:
        shape = GaussianShape.from_params(params)
    grid = forces_grid(params.R_A) if r_nm is None else np.asarray(r_nm, dtype=float)
    meridian = Meridian.from_graph(membrane_shape if membrane_shape is not None else shape,
                                   grid)
    result = solve_balance(meridian, params, wall=wall, coat=coat if include_coat else "none",
                           direction=direction, coat_along=coat_along,
                           membrane_form=membrane_form, include_membrane=include_membrane,
                           height=shape, wall_options=wall_options, shape=shape)
    if require_width:
        check_width(result)
    return result


def check_width(balance: ForceBalance) -> None:
    """Raise ValueError, naming the cause, when ``balance`` has no R_W (docs/model.md §6)."""
    if np.isnan(balance.R_W_nm):
        first_pull_to_push_crossing(balance.r_nm, balance.state.f_A_z_mpa)


def _mean_profile(profiles: Any, shape: Any, selection: str | None,
                  voxel_nm: float | None) -> Any:
    """The mean profile of the one profile source given (docs/model.md §2)."""
    from endoforce.forces.meridian.ingest import MeridianSet, load_profiles
    from endoforce.forces.profile import MeanProfile

    if shape is not None:
        raise ValueError("compute_forces: give either shape= or profiles=, not both "
                         "(shape would silently replace the traced profiles)")
    if isinstance(profiles, (MeridianSet, MeanProfile)):
        if selection is not None or voxel_nm is not None:
            raise ValueError(f"compute_forces: selection and voxel_nm apply to profile files; "
                             f"profiles= is an already loaded {type(profiles).__name__}")
        return profiles.gaussian() if isinstance(profiles, MeridianSet) else profiles
    return load_profiles(profiles, voxel_nm=voxel_nm, selection=selection).gaussian()

