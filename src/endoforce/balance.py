"""Force balance and the required actin force (docs/model.md §6).

f_A(r) = -(P0 + f_W + f_M + f_CGP) on 0 <= r <= R_A (eq. 1); R_W is the first radius where f_A
changes from pulling (< 0) to pushing (> 0), interpolated; F_A = |int_0^R_W 2 pi r f_A dr|.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from endoforce.choices import WALL_MODELS, WALLS
from endoforce.disk import relative_net_force
from endoforce.membrane import H_STENCIL_NM, MembraneForm, Shape, coat_force, helfrich_force
from endoforce.params import Params
from endoforce.profile import MeanProfile, ProfileSet, ProfileSource, load_profiles
from endoforce.results import Status
from endoforce.shape import GaussianShape
from endoforce.wall.base import WallResult
from endoforce.wall.spring import solve_spring_wall

WallModel = Literal["continuum", "spring"]

#: Default spacing of the forces grid, nm. R_W is interpolated between grid points, and the
#: profile varies on ~20 nm, so 0.1 nm resolves every force to well below 1e-3 relative.
GRID_STEP_NM = 0.1


def forces_grid(R_A_nm: float, step_nm: float = GRID_STEP_NM,
                min_intervals: int = 10) -> np.ndarray:
    """Uniform radial grid 0 .. R_A (inclusive), steps of about ``step_nm``."""
    n = max(int(round(R_A_nm / step_nm)), min_intervals)
    return np.linspace(0.0, R_A_nm, n + 1)


@dataclass(frozen=True)
class BalanceNumbers:
    """Headline numbers of a force balance (docs/model.md §6)."""

    R_W_nm: float
    F_A_pN: float
    net_force_residual: float
    peak_pull_mpa: float


@dataclass(frozen=True)
class ForceBalance:
    """Required actin force and its parts on the forces grid (docs/model.md §6 and §10)."""

    r_nm: np.ndarray
    f_A_mpa: np.ndarray
    f_W_mpa: np.ndarray
    f_M_mpa: np.ndarray
    f_CGP_mpa: np.ndarray
    P0_mpa: float
    R_W_nm: float
    F_A_pN: float
    net_force_residual: float
    peak_pull_mpa: float
    delta_nm: float
    beta_per_nm2: float
    A_nm: float
    wall: WallResult
    params: Params
    shape: Any = field(repr=False, compare=False, default=None)
    elapsed_s: float = 0.0

    @property
    def status(self) -> Status:
        """The wall solve's status: the rest of the stage is closed-form."""
        return self.wall.status

    def summary(self) -> dict[str, Any]:
        """The summary.json keys of the forces stage (docs/model.md §10)."""
        return {
            "F_A_pN": self.F_A_pN,
            "R_W_nm": self.R_W_nm,
            "net_force_residual": self.net_force_residual,
            "delta_nm": self.delta_nm,
            "beta_per_nm2": self.beta_per_nm2,
            "A_nm": self.A_nm,
            "peak_pull_mpa": self.peak_pull_mpa,
            "forces_status": self.status,
            "forces_elapsed_s": self.elapsed_s,
            **self.wall.summary(),
            "params": self.params.to_dict(),
        }


def pull_to_push_crossing(x: np.ndarray, f_mpa: np.ndarray) -> float | None:
    """First x (radius or arc length) where f goes from < 0 to > 0, linearly interpolated;
    None when f pulls but never turns to pushing. Raises ValueError when f never pulls."""
    pulling = np.nonzero(f_mpa < 0)[0]
    if pulling.size == 0:
        raise ValueError("f_A never pulls (f_A >= 0 everywhere): no endocytic width R_W")
    start = pulling[0]
    after = np.nonzero(f_mpa[start:] > 0)[0]
    if after.size == 0:
        return None
    j = start + after[0]
    i = j - 1
    while f_mpa[i] == 0 and i > start:
        i -= 1
    x0, x1, f0, f1 = x[i], x[j], f_mpa[i], f_mpa[j]
    return float(x0 + (x1 - x0) * (-f0) / (f1 - f0))


def first_pull_to_push_crossing(r_nm: np.ndarray, f_mpa: np.ndarray) -> float:
    """First radius where f goes from < 0 to > 0, linearly interpolated (docs/model.md §6).

    Raises ValueError when f never pulls, or never turns to pushing after pulling.
    """
    crossing = pull_to_push_crossing(r_nm, f_mpa)
    if crossing is None:
        raise ValueError("f_A pulls but never changes to pushing inside R_A: no R_W")
    return crossing


def _integral_to(r_nm: np.ndarray, f_mpa: np.ndarray, R_nm: float) -> float:
    """int_0^R 2 pi r f dr with the last partial cell (f linear in it) included, pN."""
    y = 2 * np.pi * r_nm * f_mpa
    j = int(np.searchsorted(r_nm, R_nm))
    full = np.trapezoid(y[:j], r_nm[:j]) if j > 1 else 0.0
    if 0 < j < r_nm.size and R_nm > r_nm[j - 1]:
        y_R = np.interp(R_nm, r_nm, y)
        full += 0.5 * (y[j - 1] + y_R) * (R_nm - r_nm[j - 1])
    return float(full)


def balance_numbers(r_nm: np.ndarray, f_A_mpa: np.ndarray) -> BalanceNumbers:
    """R_W, F_A, the net-force residual int 2 pi r f_A / int |2 pi r f_A| and the peak pull."""
    R_W = first_pull_to_push_crossing(r_nm, f_A_mpa)
    F_A = abs(_integral_to(r_nm, f_A_mpa, R_W))
    return BalanceNumbers(R_W_nm=R_W, F_A_pN=F_A,
                          net_force_residual=relative_net_force(r_nm, f_A_mpa),
                          peak_pull_mpa=float(-np.min(f_A_mpa)))


def _continuum_wall(shape: Shape, params: Params, r_nm: np.ndarray, **options) -> WallResult:
    # imported on use: the finite-element wall (and NGSolve on a cache miss) only when chosen
    from endoforce.wall.continuum import solve_continuum_wall

    return solve_continuum_wall(shape, params, r_nm, **options)


#: The wall solvers of the graph balance, keyed by the graph names of
#: :data:`endoforce.choices.WALLS` (docs/model.md §5): the one place that maps a name to a model.
WALL_SOLVERS: dict[str, Callable[..., WallResult]] = {
    "continuum": _continuum_wall, "spring": solve_spring_wall}


def solve_wall(model: WallModel, shape: Shape, params: Params, r_nm: np.ndarray,
               options: dict[str, Any] | None = None) -> WallResult:
    """Dispatch to the chosen wall model (docs/model.md §5)."""
    solver = WALL_SOLVERS[WALLS.check(model, WALL_MODELS)]
    return solver(shape, params, r_nm, **dict(options or {}))


def compute_forces(params: Params, *, shape: Shape | None = None,
                   wall: WallModel = "continuum",
                   profiles: ProfileSource | Sequence[ProfileSource] | ProfileSet
                   | MeanProfile | None = None,
                   selection: str | None = None, voxel_nm: float | None = None,
                   r_nm: np.ndarray | None = None,
                   membrane_form: MembraneForm = "full",
                   include_membrane: bool = True, include_coat: bool = True,
                   membrane_shape: Shape | None = None,
                   wall_options: dict[str, Any] | None = None) -> ForceBalance:
    """The whole forces stage: profile -> f_M, f_CGP, f_W -> f_A, R_W, F_A (docs/model.md §2–6).

    Parameters
    ----------
    params : model parameters; ``params.A`` and ``params.beta`` define the default profile.
    shape : membrane shape w(r); default the Gaussian of ``params`` or of ``profiles``.
    wall : "continuum" (FE contact, default) or "spring" (spring bed).
    profiles : the traced profiles: file(s) read by :func:`endoforce.profile.load_profiles`
        (with ``selection`` and ``voxel_nm``), a loaded ``ProfileSet`` or its ``MeanProfile``;
        the mean profile's Gaussian fit then replaces params.A and params.beta
        (docs/model.md §2). Give either ``shape`` or ``profiles``, not both.
    selection, voxel_nm : named selection of halves and voxel size of IMOD tracings, for
        profile files only.
    r_nm : forces grid (default uniform 0.1 nm on 0..R_A).
    membrane_form : "full" shape equation (default) or the paper's eq. 2 ("paper").
    include_membrane, include_coat : switch f_M and f_CGP off (the paper's spring-bed
        figures exclude both).
    membrane_shape : shape used for f_M and f_CGP only (e.g. the psi(s) polynomial of docs/model.md
        section 3's alternative); default the same shape as the wall.
    wall_options : keyword options of the wall solver (mesh size, order, ...).
    """
    t0 = time.perf_counter()
    if profiles is not None:
        fit = _mean_profile(profiles, shape, selection, voxel_nm)
        params = params.replace(A=fit.A_nm, beta=fit.beta_per_nm2)
    elif selection is not None or voxel_nm is not None:
        raise ValueError("compute_forces: selection and voxel_nm apply to profile files; "
                         "give profiles= too")
    if shape is None:
        shape = GaussianShape.from_params(params)
    if r_nm is None:
        r_nm = forces_grid(params.R_A)
    r_nm = np.asarray(r_nm, dtype=float)
    wall_result = solve_wall(wall, shape, params, r_nm, wall_options)
    zeros = np.zeros_like(r_nm)
    f_M, f_CGP = zeros, zeros
    if include_membrane:
        f_M = _spliced(helfrich_force, shape, membrane_shape, params, r_nm, form=membrane_form)
    if include_coat:
        f_CGP = _spliced(coat_force, shape, membrane_shape, params, r_nm)
    f_A = -(params.P0 + wall_result.f_W_mpa + f_M + f_CGP)
    numbers = balance_numbers(r_nm, f_A)
    A_nm = getattr(shape, "A_nm", params.A)
    beta = getattr(shape, "beta_per_nm2", params.beta)
    return ForceBalance(
        r_nm=r_nm, f_A_mpa=f_A, f_W_mpa=wall_result.f_W_mpa, f_M_mpa=f_M, f_CGP_mpa=f_CGP,
        P0_mpa=params.P0, R_W_nm=numbers.R_W_nm, F_A_pN=numbers.F_A_pN,
        net_force_residual=numbers.net_force_residual, peak_pull_mpa=numbers.peak_pull_mpa,
        delta_nm=wall_result.delta_nm, beta_per_nm2=float(beta), A_nm=float(A_nm),
        wall=wall_result, params=params, shape=shape,
        elapsed_s=time.perf_counter() - t0)


def _mean_profile(profiles: ProfileSource | Sequence[ProfileSource] | ProfileSet | MeanProfile,
                  shape: Shape | None, selection: str | None,
                  voxel_nm: float | None) -> MeanProfile:
    """The mean profile of the one profile source given (docs/model.md §2)."""
    if shape is not None:
        raise ValueError("compute_forces: give either shape= or profiles=, not both "
                         "(shape would silently replace the traced profiles)")
    if isinstance(profiles, (ProfileSet, MeanProfile)):
        if selection is not None or voxel_nm is not None:
            raise ValueError(f"compute_forces: selection and voxel_nm apply to profile files; "
                             f"profiles= is an already loaded {type(profiles).__name__}")
        return profiles.mean() if isinstance(profiles, ProfileSet) else profiles
    return load_profiles(profiles, voxel_nm=voxel_nm, selection=selection).mean()


def _spliced(force, shape: Shape, membrane_shape: Shape | None, params: Params,
             r_nm: np.ndarray, **kwargs: Any) -> np.ndarray:
    """``force`` from ``membrane_shape`` where it is valid, from ``shape`` beyond.

    A shape with ``valid_max_nm`` (the psi(s) polynomial) covers only its fit range; beyond it,
    less the finite-difference stencil's reach, the force comes from ``shape`` (the Gaussian).
    """
    if membrane_shape is None:
        return force(shape, params, r_nm, **kwargs)
    f = force(membrane_shape, params, r_nm, **kwargs)
    limit = getattr(membrane_shape, "valid_max_nm", None)
    if limit is not None:
        beyond = r_nm > limit - 4 * H_STENCIL_NM
        f[beyond] = force(shape, params, r_nm, **kwargs)[beyond]
    return f


def forces_columns(result: ForceBalance) -> dict[str, np.ndarray]:
    """The docs/model.md §10 columns of forces.csv on the balance's r grid."""
    return {"r_nm": result.r_nm, "f_A_mpa": result.f_A_mpa, "f_W_mpa": result.f_W_mpa,
            "f_M_mpa": result.f_M_mpa, "f_CGP_mpa": result.f_CGP_mpa,
            "P0_mpa": np.full_like(result.r_nm, result.P0_mpa)}


def write_columns_csv(columns: dict[str, np.ndarray], path: str | Path) -> Path:
    """A CSV of equal-length numeric columns, header = their names (NaN written as nan)."""
    path = Path(path)
    np.savetxt(path, np.column_stack(list(columns.values())), delimiter=",", fmt="%.10g",
               comments="", header=",".join(columns))
    return path


def write_forces_csv(result: ForceBalance, path: str | Path) -> Path:
    """forces.csv with the docs/model.md §10 columns."""
    return write_columns_csv(forces_columns(result), path)
