"""The closed loop under turgor (docs/anydepth.md "The closed loop under turgor"): forward
shapes of yeast at P0 = 0.5 MPa lying on the wall beyond a contact radius (``endoforce shape
--base contact``), written as tracings with the flat membrane on the wall, read back by the
forces stage with the rigid wall (docs/model.md §12.6), and the pull recovered.

The forward shapes are the truth; the inverse is the matching model (the same Params, the full
coat along area where the forward has the coat, none where it does not, the normal force).
The pull is a compact tanh profile over the tip (300 nm^2 of membrane area, edge 100 nm^2, along
n): it ends before the contact, where no shape can tell the actin's push from the wall's.
Shared by tests/validation/test_closed_loop_turgor.py and scripts/turgor_loop_numbers.py.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from endoforce.params import Params

if TYPE_CHECKING:
    from endoforce.forces.meridian.ingest import MeanMeridian, MeridianSet
    from endoforce.forces.stage import ForcesResult
    from endoforce.shapes.continuation import ForceDepthCurve
    from endoforce.shapes.problem import ForwardProblem
    from endoforce.shapes.solution import ShapeSolution

#: The shapes: (membrane, depth nm). The bare membrane is taken at 10 nm only: deeper, under
#: yeast turgor it pulls a tube of radius ~2.5 nm (docs/model.md §12.8), below a tracing's
#: point spacing and the membrane's own thickness.
SHAPES = (("bare", 10.0), ("coated", 10.0), ("coated", 20.0), ("coated", 40.0),
          ("coated", 100.0))
#: The pull's profile over the tip: area and edge width, nm^2.
LOAD_AREA_NM2 = 300.0
LOAD_EDGE_NM2 = 100.0
#: The base radius R_b, nm: beyond every contact radius of the shapes (<= 31 nm).
BASE_RADIUS_NM = 150.0
#: Continuation targets up to the deepest shape, nm.
TARGETS_NM = (5.0, 10.0, 20.0, 30.0, 40.0, 60.0, 80.0, 100.0)
#: The tracings: clean (4 contours) and noisy (12 contours, 0.5 nm Gaussian noise).
CLEAN = (4, 0.0)
NOISY = (12, 0.5)


def loop_params(membrane: str) -> Params:
    """The yeast baseline; the bare membrane without the coat."""
    return Params() if membrane == "coated" else Params(kappa_CGP=0.0)


def forward_problem(membrane: str, load_area_nm2: float = LOAD_AREA_NM2) -> ForwardProblem:
    """The forward problem of the loop: yeast at turgor on the wall (base ``contact``, R_b =
    BASE_RADIUS_NM), the coat along area or none, the tanh pull along n over ``load_area_nm2``
    of the tip (edge LOAD_EDGE_NM2)."""
    from endoforce.forces.coat import Coat
    from endoforce.shapes.loads import ActinLoad
    from endoforce.shapes.problem import ForwardProblem

    if not load_area_nm2 > LOAD_EDGE_NM2:
        raise ValueError(f"load_area_nm2={load_area_nm2!r} must exceed the pull's edge, "
                         f"{LOAD_EDGE_NM2:g} nm^2")
    p = loop_params(membrane)
    return ForwardProblem(
        kappa_B=p.kappa_B, lambda_far=p.sigma, P0=p.P0,
        coat=Coat.from_params(p, along="area") if membrane == "coated" else None,
        load=ActinLoad(area_nm2=load_area_nm2, profile="tanh", width_nm2=LOAD_EDGE_NM2,
                       direction="normal"),
        base="contact", R_far_nm=BASE_RADIUS_NM)


def forward_curve(membrane: str, targets_nm: tuple[float, ...] = TARGETS_NM,
                  load_area_nm2: float = LOAD_AREA_NM2) -> ForceDepthCurve:
    """The loop's forward shapes of ``membrane`` continued in depth through ``targets_nm``;
    RuntimeError when the curve does not converge."""
    from endoforce.shapes.continuation import continuation

    curve = continuation(forward_problem(membrane, load_area_nm2), list(targets_nm),
                         control="arclength")
    if str(curve.status) != "converged":
        raise RuntimeError(f"the {membrane} forward curve did not converge: {curve.message}")
    return curve


@cache
def forward_shapes() -> dict[tuple[str, float], ShapeSolution]:
    """(membrane, depth) -> the forward solution nearest that depth (two continuations, ~3 s)."""
    out = {}
    for membrane in ("bare", "coated"):
        curve = forward_curve(membrane)
        for m, d in SHAPES:
            if m == membrane:
                out[m, d] = curve.nearest(d)
    return out


def imposed_pull_pN(sol: ShapeSolution) -> float:
    """The forward solution's pull by the definition of F_A (docs/model.md §12.7): |int f . e_z
    dA| from the pole to where the applied force first turns from pulling to pushing."""
    from endoforce.forces.headline import balance_numbers

    m = sol.meridian
    return balance_numbers(m.s_nm, m.r_nm, sol.f_z_mpa).F_A_pN


@contextmanager
def _tracing(sol: ShapeSolution, n_contours: int, noise_nm: float, seed: int) -> Iterator[Path]:
    """A temporary tracing file of ``sol`` with its flat part on the wall."""
    from endoforce.app.files import write_synthetic_tracings
    from endoforce.shapes.solution import with_flat_part

    with tempfile.TemporaryDirectory() as tmp:
        yield write_synthetic_tracings(with_flat_part(sol), Path(tmp) / "loop.csv",
                                       n_contours=n_contours, noise_nm=noise_nm, seed=seed)


def recover(sol: ShapeSolution, membrane: str, n_contours: int, noise_nm: float, seed: int = 1,
            bands: int = 0) -> ForcesResult:
    """Trace ``sol`` with its flat part on the wall (``n_contours``, ``noise_nm``, ``seed``)
    and read it back through the forces stage with the rigid wall (``bands`` draws of the
    stage's default band method, the envelope of resampled halves and parametric draws)."""
    from endoforce.forces.stage import required_force

    with _tracing(sol, n_contours, noise_nm, seed) as path:
        return required_force(loop_params(membrane), profiles=[path], wall="rigid",
                              coat="full" if membrane == "coated" else "none",
                              coat_along="area", force_direction="normal",
                              profile_fit="spline", bands=bands, seed=seed)


def traced_set(sol: ShapeSolution, n_contours: int, noise_nm: float,
               seed: int = 1) -> MeridianSet:
    """The loaded tracings of ``sol`` as :func:`recover` traces them, for a fit with a chosen
    weight (:func:`weight_effect`)."""
    from endoforce.forces.meridian.ingest import load_meridians

    with _tracing(sol, n_contours, noise_nm, seed) as path:
        return load_meridians([path])


def weight_effect(sol: ShapeSolution, membrane: str, seed: int = 1) -> dict[str, float]:
    """What the smoothing alone does to F_A (docs/anydepth.md "The closed loop under turgor"):
    the noisy tracing's cross-validated weight (12 contours, ``seed``) and its F_A, and the
    clean 12 contours fitted at their own weight (the stage's fit: on clean data that ask for
    no penalty its knots refined, docs/model.md §12.1 "Knots"), at the noisy tracing's weight,
    and at their own weight on the default knots alone (KNOT_SPACING_NM apart, not refined),
    with the forces stage's model of :func:`recover`.
    pN, nm^2."""
    from endoforce.forces.balance import solve_balance
    from endoforce.forces.meridian.ingest import fit_mean_meridian
    from endoforce.forces.meridian.spline import KNOT_SPACING_NM

    params = loop_params(membrane)
    model = {"wall": "rigid", "coat": "full" if membrane == "coated" else "none",
             "coat_along": "area", "direction": "normal"}
    noisy = traced_set(sol, *NOISY, seed=seed).mean()
    clean = traced_set(sol, NOISY[0], 0.0, seed=seed)

    def pull(mean: MeanMeridian) -> float:
        return solve_balance(mean.meridian, params, **model).F_A_pN

    return {"lam_nm2": noisy.smoothing, "noisy_pN": pull(noisy),
            "clean_cv_pN": pull(clean.mean()),
            "clean_at_lam_pN": pull(clean.mean(smoothing=noisy.smoothing)),
            "clean_default_knots_pN": pull(fit_mean_meridian(
                clean.halves, knot_spacing_nm=KNOT_SPACING_NM))}


def seed_errors(sol: ShapeSolution, membrane: str, seeds: range) -> np.ndarray:
    """Relative error of F_A against the imposed pull over noisy tracings of ``seeds``."""
    true = imposed_pull_pN(sol)
    return np.array([recover(sol, membrane, *NOISY, seed=s).balance.F_A_pN / true - 1.0
                     for s in seeds])
