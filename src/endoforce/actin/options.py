"""Options of the growth forward model and the one stop rule of a growth run (docs/model.md §7).

Light: no finite elements imported, so the inversion, the study runner and the CLI can build
options and stop rules without NGSolve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from endoforce.choices import GROWTH_FRAMES
from endoforce.params import Params

#: The paper's linear-strain runs stop at a peak elastic strain of 0.1 (docs/model.md §7).
LINEAR_PEAK_STRAIN = 0.1
#: Floor of the default peak-pull target, MPa: a required force without any pull (a degenerate
#: input) still gives a valid, positive stop target.
_MIN_PEAK_PULL_MPA = 1e-6
#: Conditions of the network on the membrane face (``GrowthOptions.face``): the paper's free
#: slip, and bonded (no tangential slip), docs/referee.md.
FACE_CONDITIONS = ("slip", "bonded")


@dataclass(frozen=True)
class GrowthOptions:
    """Discretisation and solver options of the growth model (docs/growth.md).

    Defaults: P3 on 2 nm face elements, graded to 15 nm: f_sim within 0.02% of the peak of a
    P4 / 1 nm solution at the baseline (docs/growth.md). ``linear`` selects the small-strain
    linear-elastic mode; the inversion compares its forces normalised (docs/model.md §8).
    ``dirichlet_z`` lists the boundaries with u_z = 0 (block tests add ``top``);
    ``mesh_geometry="block:W,H,h"`` replaces the hemisphere by a rectangle (verification only).
    ``face`` is the contact of the network with the membrane face Z = 0: ``"slip"`` (the
    paper's, u_z = 0 and u_r free: the network slides along the membrane) or ``"bonded"``
    (u_z = u_r = 0: no tangential slip; a referee's check, docs/referee.md).
    ``growth_frame`` is where g lives: ``"material"`` (the paper's, g of the reference radius R)
    or ``"membrane"`` (g of the membrane position x = R + u_r(R, 0) of the face point below a
    body point: growth where the nucleators are; docs/model.md §7 "Frames").
    """

    h_face_nm: float = 2.0
    h_far_nm: float = 15.0
    grading: float = 0.3
    order: int = 3
    curve_order: int | None = None  # None: same as order
    linear: bool = False
    newton_rtol: float = 1e-8  # |r_free| / (mu_A 2 pi R_A h_face); table: benchmarks/RESULTS.md
    newton_utol_nm: float = 1e-10  # stagnation: max |du| below this counts as converged
    max_newton: int = 12
    line_search_halvings: int = 8
    max_steps: int = 200
    dt_initial: float = 0.25  # first load step, in units of max |q direction|
    dt_max: float = 1.5
    dt_min: float = 1e-5
    grow_factor: float = 1.6
    cut_factor: float = 0.5
    easy_iterations: int = 4
    hard_iterations: int = 8
    t_max: float = 100.0  # give up if a stop target is not reached below this t
    stop_rtol: float = 1e-3  # relative tolerance on hitting a peak-traction/strain target
    face_samples_per_element: int = 8
    predictor: str = "tangent"  # "tangent" (du/dt from the factorised tangent) or "secant"
    compile: str = "compile"  # "none" | "compile" | "realcompile" (needs a C++ compiler)
    dirichlet_z: str = "membrane"
    #: 1: serial (default); None: NGSolve's TaskManager on all cores, which on a 2-core
    #: machine bought <= 8% and after the forces stage cost 3.5x (benchmarks/RESULTS.md)
    threads: int | None = 1
    quadrature: int | None = None  # IntegrationRuleSpace order k (exact to degree 2k); None: order
    #: "numpy": the forms summed over the integration points by ``actin.assembly`` (default,
    #: 2-3x faster tangents); "ngsolve": NGSolve's symbolic forms (the same to round-off)
    assembly: str = "numpy"
    mesh_geometry: str = "hemisphere"  # or "block:WIDTH,HEIGHT,H" (verification only)
    face: str = "slip"  # "slip" (u_r free on the membrane face) or "bonded" (u_r = 0 there)
    growth_frame: str = "material"  # "material" (q of R) or "membrane" (q of x = R + u_r(R, 0))

    def __post_init__(self) -> None:
        if self.order < 1:
            raise ValueError(f"order={self.order} must be >= 1")
        if self.threads not in (None, 1):
            raise ValueError(f"threads={self.threads!r}: use None (TaskManager) or 1 (serial)")
        if self.compile not in ("none", "compile", "realcompile"):
            raise ValueError(f"compile={self.compile!r}: use none, compile or realcompile")
        if self.assembly not in ("numpy", "ngsolve"):
            raise ValueError(f"assembly={self.assembly!r}: use numpy or ngsolve")
        if self.face not in FACE_CONDITIONS:
            raise ValueError(f"face={self.face!r}: use one of {', '.join(FACE_CONDITIONS)}")
        GROWTH_FRAMES.check(self.growth_frame)
        if self.growth_frame == "membrane" and self.linear:
            raise ValueError("growth_frame='membrane' needs the nonlinear model (linear=False): "
                             "the linear mode keeps the face at x = R")


@dataclass(frozen=True)
class Stop:
    """When a growth run stops: the first of the given targets reached (docs/model.md §7).

    t : target load factor (growth amount q = t g), or path fraction tau of a fixed-q solve.
    peak_pull_mpa : target max(-f_sim) in MPa (the paper ran nonlinear models until the peak
    stress equals the required one). peak_strain : target max principal elastic strain (the
    paper's linear-strain runs: :data:`LINEAR_PEAK_STRAIN`).
    """

    t: float | None = None
    peak_pull_mpa: float | None = None
    peak_strain: float | None = None

    def __post_init__(self) -> None:
        if self.t is None and self.peak_pull_mpa is None and self.peak_strain is None:
            raise ValueError("Stop needs at least one of t, peak_pull_mpa, peak_strain")
        for name in ("t", "peak_pull_mpa", "peak_strain"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ValueError(f"Stop.{name}={v} must be positive")


def default_stop(params: Params, f_target_mpa: np.ndarray | None = None,
                 linear: bool = False) -> Stop:
    """The stop rule of a growth run when none is given (docs/model.md §7 and §8).

    Parameters
    ----------
    params : model parameters; P0 is the required peak pull when no target force is given.
    f_target_mpa : required force f_A (> 0 pushing); its peak pull max(-f_A) is the target.
    linear : linear-strain runs stop at the peak strain :data:`LINEAR_PEAK_STRAIN` instead.

    Returns
    -------
    Stop
        ``peak_strain=0.1`` if ``linear``, else ``peak_pull_mpa`` = max(-f_target) when given,
        else P0 (the required peak pull is about P0, docs/model.md §9).
    """
    if linear:
        return Stop(peak_strain=LINEAR_PEAK_STRAIN)
    if f_target_mpa is None:
        return Stop(peak_pull_mpa=params.P0)
    peak = float(-np.min(np.asarray(f_target_mpa, dtype=float)))
    return Stop(peak_pull_mpa=max(peak, _MIN_PEAK_PULL_MPA))
