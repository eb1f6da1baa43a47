"""EM tracings of any depth -> halves by arc length -> one mean meridian (docs/model.md §12.1):
loading, screening, the fit, and its result classes.

The graph path of docs/model.md §2 averages halves w(r) by r, which a contour that folds back (a
U-shaped pit, a tube, an Omega with a neck) does not have. This path keeps every half a curve:

1. **Orient** each traced profile as §2 does (the chord between its far-field ends horizontal,
   the invagination toward -z, far field at z = 0).
2. **Axis from both sides**: the median of the two branches' midpoints over 25 heights; the pole
   where the contour crosses the axis, the deepest such crossing.
3. **Halves by arc length** from the pole outward, r the signed distance from the axis. Steps 1-3
   are :func:`~endoforce.forces.meridian.halves.split_meridian_halves`
   (:mod:`endoforce.forces.meridian.halves`).
4. **One psi(s)** fitted to all halves jointly by orthogonal distance, smoothing by GCV
   (:mod:`endoforce.forces.meridian.spline`); each half's pole at its own depth, the axis of a
   contour with both halves in the fit refined from both sides. The mean meridian runs from the
   pole to the arc length that half of the halves reach, less :data:`END_MARGIN_NM` (the
   spline's one-sided end). Its depth is measured from the membrane's far-field plane: the
   fitted curve's height at each half's outermost point above its pole, averaged over the
   halves (not the trimmed end of the mean, which under tension still slopes).
5. **Quality** (:func:`quality`): the two sides' rms distance after the axis fit
   (``asymmetry_nm``) and the fit's rms residual, each against the tracing's own point scatter;
   a site that one axisymmetric meridian does not describe, or whose mean dips below its pole
   where no data do, is ``stopped`` with a message naming the problem.

Per-contour problems are skipped with a reason (:attr:`MeridianSet.skipped`): no clear axis (as
§2: too few points, depth under 4x the far-field roughness, deepest point in an end region, or no
height at which both branches cross), a self-intersecting contour, a half whose depth differs
from the median half's by more than :data:`MAX_DEPTH_RATIO` (orientation puts both far ends of a
contour at z = 0, so the two halves of one contour share its depth), a half much shorter than
the others. Fewer than :data:`MIN_HALVES` usable halves is an error of the whole input.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from endoforce.forces.meridian.force_smoothing import refit_for_forces
from endoforce.forces.meridian.geometry import Meridian, cumulative
from endoforce.forces.meridian.halves import (
    AXIS_LEVELS,
    BISECTOR_FRACTION,
    CROSSING_BIN_NM,
    N_AXIS_LEVELS,
    MeridianHalf,
    UnusableProfile,
    first_crossing,
    split_meridian_halves,
)
from endoforce.forces.meridian.quality import (
    NOISY_SCATTER_NM,
    QUALITY_FACTOR,
    quality,
    site_quality,
)
from endoforce.forces.meridian.screening import (
    MAX_DEPTH_RATIO,
    MIN_HALF_POINTS,
    MIN_LENGTH_FRACTION,
    screen_halves,
)
from endoforce.forces.meridian.spline import KNOT_SPACING_NM, PointSet, fit_psi, weighted_median
from endoforce.forces.meridian.stacked import StackedSlices, read_site_points, surface_sources
from endoforce.forces.profile import (
    ProfileSource,
    read_sources,
    select_halves,
    split_all,
)
from endoforce.forces.tracings import ProfileError, SkippedContour
from endoforce.results import Status

if TYPE_CHECKING:
    from endoforce.forces.meridian.spline import PsiFit
    from endoforce.forces.profile import MeanProfile

# Public names, with those imported from here before orientation and the halves moved to halves.
__all__ = [
    "AXIS_LEVELS", "BISECTOR_FRACTION", "CROSSING_BIN_NM", "END_MARGIN_FRACTION", "END_MARGIN_NM",
    "FAR_FIELD_Z_NM", "GRID_STEP_NM", "KNOT_SPACING_POINTS", "MAX_DEPTH_RATIO", "MIN_HALF_POINTS",
    "REFINED_KNOT_SPACING_NM",
    "MIN_HALVES", "MIN_LENGTH_FRACTION", "N_AXIS_LEVELS", "QUALITY_FACTOR",
    "MeanMeridian", "MeridianHalf", "MeridianSet", "first_crossing", "fit_mean_meridian",
    "load_meridians", "load_profiles", "quality", "site_quality", "split_meridian_halves",
]

#: Fewest halves one psi(s) is fitted to: the two sides of one contour (many datasets trace one
#: central slice per site; its two halves share the pole and the axis).
MIN_HALVES = 2
#: Step of the mean meridian's arc-length grid, nm.
GRID_STEP_NM = 0.2
#: Knots no closer than this many times the median point spacing along a half.
KNOT_SPACING_POINTS = 1.0
#: Knots of a fit whose data ask for no penalty (``unsmoothed``), nm: refitted this far apart
#: (or the points' spacing, if wider), so that the knots no longer smooth what the data resolve
#: (docs/model.md §12.1 "Knots": the wall's line force 3 nm from a pull's edge).
REFINED_KNOT_SPACING_NM = 1.0
#: The mean meridian stops this far (at most this fraction of its extent) short of the arc
#: length that half of the halves reach (:func:`fit_mean_meridian`).
END_MARGIN_NM = 30.0
END_MARGIN_FRACTION = 0.1
#: Height of the far field in the traced frame (orientation puts every contour's ends there), nm.
FAR_FIELD_Z_NM = 0.0


@dataclass(frozen=True)
class MeanMeridian:
    """The mean meridian of traced halves (docs/model.md §12.1).

    Attributes
    ----------
    meridian : on a uniform s grid (about :data:`GRID_STEP_NM`) from the pole to the shortest
        half's arc length; z = 0 at its end.
    halves : the halves fitted (a bootstrap draw repeats some).
    skipped : contours and halves left out, with their reasons.
    smoothing : the penalty weight lam, nm^2; ``smoothing_criterion`` "gcv" or "fixed".
    edf : effective degrees of freedom of the fit (psi, pole depths, axis shifts).
    rms_residual_nm : rms orthogonal distance of the traced points to the fitted curve.
    pole_depths_nm : each half's fitted pole below the far field of its own contour (z = 0 of
        its oriented frame): each half's pole sits at its own depth.
    status : converged; or stopped at the iteration limit or by :func:`quality`.
    n_iterations, elapsed_s : Gauss-Newton steps and seconds the fit took.
    asymmetry_nm : rms distance between the two sides of the contours after the axis fit (masks
        and meshes: :func:`~endoforce.forces.meridian.surface_fit.invagination_asymmetry_nm`), nm.
    scatter_nm : of the curves compared (forces.meridian.quality; 3-D points: the sectors'), nm.
    tip_dip_nm : how far the mean meridian dips below its pole, nm (0: the pole is deepest).
    message : what stopped it, in words ("" when converged).
    psi_fit : the spline fit itself (its residuals re-noise the parametric bands, §12.7).
    """

    meridian: Meridian
    halves: tuple[MeridianHalf, ...]
    skipped: tuple[SkippedContour, ...]
    smoothing: float
    smoothing_criterion: str
    edf: float
    rms_residual_nm: float
    pole_depths_nm: tuple[float, ...]
    status: Status
    n_iterations: int
    elapsed_s: float
    asymmetry_nm: float = float("nan")
    scatter_nm: float = float("nan")
    tip_dip_nm: float = 0.0
    message: str = ""
    psi_fit: PsiFit | None = field(default=None, repr=False, compare=False)

    def summary(self) -> dict[str, Any]:
        """Scalar fields with their units, and the status."""
        m = self.meridian
        return {"depth_nm": m.depth_nm, "neck_radius_nm": m.neck_radius_nm,
                "s_end_nm": float(m.s_nm[-1]), "n_halves": len(self.halves),
                "n_skipped": len(self.skipped), "smoothing_nm2": self.smoothing,
                "smoothing_criterion": self.smoothing_criterion, "edf": self.edf,
                "rms_residual_nm": self.rms_residual_nm, "n_iterations": self.n_iterations,
                "asymmetry_nm": self.asymmetry_nm, "scatter_nm": self.scatter_nm,
                "tip_dip_nm": self.tip_dip_nm, "status": str(self.status),
                "message": self.message, "elapsed_s": self.elapsed_s}


@dataclass(frozen=True)
class MeridianSet:
    """The usable halves of one or more tracings and what was left out (docs/model.md §12.1).

    Attributes
    ----------
    sources : the files read (``<memory>`` for in-memory profiles).
    selection : the named selection of halves ("all": every half).
    halves : the usable selected halves in a stable order; bootstrap draws index into it.
    skipped : every contour or half left out, with its reason.
    asymmetry_nm, scatter_nm : the site's, for halves that are sectors of 3-D points (None:
        from the halves' contour axes).
    smoothing_for : "forces" for the sectors of a mask or mesh (the weight chosen for psi''',
        :mod:`~endoforce.forces.meridian.force_smoothing`), else "positions" (cross-validation).
    """

    sources: tuple[str, ...]
    selection: str
    halves: tuple[MeridianHalf, ...]
    skipped: tuple[SkippedContour, ...] = ()
    asymmetry_nm: float | None = None
    scatter_nm: float | None = None
    smoothing_for: str = "positions"

    def mean(self, indices: Sequence[int] | None = None, *,
             smoothing: float | None = None) -> MeanMeridian:
        """The mean meridian of every half, or of the halves ``indices`` (a bootstrap draw,
        repeats allowed: a half drawn k times weighs k).

        ``smoothing``: a fixed penalty weight (nm^2). Without it the data choose it, and a
        draw by cross-validation over contours, which leaves a repeated half out as one unit
        (docs/model.md §12.7 "Bands"); with GCV (under 6 contours), which counts a repeat as
        new data and under-smooths, a draw keeps the full set's weight; so does a draw of the
        sectors of 3-D points (``smoothing_for`` "forces"), whose choice for the forces takes
        a repeated sector's noise as new too."""
        if indices is None:
            return self._gcv_mean if smoothing is None else fit_mean_meridian(
                self.halves, smoothing=smoothing, skipped=self.skipped, **self._quality)
        n = len(self.halves)
        bad = [i for i in indices if not 0 <= i < n]
        if bad:
            raise ProfileError(f"half index {bad[0]} out of range: the set has {n} halves")
        counts = Counter(int(i) for i in indices)
        order = sorted(counts)
        if len(order) < MIN_HALVES:
            raise ProfileError(f"the draw holds {len(order)} distinct halves; a mean meridian "
                               f"needs at least {MIN_HALVES}")
        cv = smoothing is None and self._gcv_mean.smoothing_criterion == "cv"
        lam = smoothing if smoothing is not None or cv else self._gcv_mean.smoothing
        return fit_mean_meridian([self.halves[i] for i in order],
                                 weights=[float(counts[i]) for i in order], smoothing=lam,
                                 criterion="cv" if cv else None, skipped=self.skipped,
                                 **self._quality)

    @property
    def _quality(self) -> dict[str, float]:
        if self.asymmetry_nm is None:
            return {}
        return {"asymmetry_nm": self.asymmetry_nm, "scatter_nm": self.scatter_nm}

    def gaussian(self, indices: Sequence[int] | None = None) -> MeanProfile:
        """The paper's mean profile and its Gaussian fit (docs/model.md §2) of every half, or of
        the halves ``indices``: the other fit of the same halves, for a set whose halves are
        graphs (:func:`load_profiles`).

        With ``indices`` (a bootstrap draw, repeats allowed) each drawn half's depth is weighted
        by 1 / (halves of its profile in this set), so that a draw of every half once gives the
        plain per-profile mean depth (:func:`~endoforce.forces.profile.mean_from_halves`).
        """
        from endoforce.forces.profile import mean_from_halves

        if indices is None:
            return mean_from_halves(self.halves, skipped=self.skipped)
        n = len(self.halves)
        bad = [i for i in indices if not 0 <= i < n]
        if bad:
            raise ProfileError(f"half index {bad[0]} out of range: the set has {n} halves")
        sides = Counter(h.profile_id for h in self.halves)
        drawn = [self.halves[i] for i in indices]
        return mean_from_halves(drawn, depth_weights=[1.0 / sides[h.profile_id] for h in drawn],
                                skipped=self.skipped)

    def sides(self) -> dict[str, list[MeridianHalf]]:
        """The halves of each side of the site: "left" and "right" of its contours (for
        sectors of 3-D points, ``side`` names the azimuthal half they lie in)."""
        out: dict[str, list[MeridianHalf]] = {}
        for h in self.halves:
            out.setdefault(h.side, []).append(h)
        return out

    @cached_property
    def _gcv_mean(self) -> MeanMeridian:
        return fit_mean_meridian(self.halves, skipped=self.skipped, **self._quality,
                                 criterion="forces" if self.smoothing_for == "forces" else None)


# ---------------------------------------------------------------- loading and screening


def load_meridians(sources: ProfileSource | Sequence[ProfileSource], *,
                   voxel_nm: float | None = None,
                   selection: str | None = None) -> MeridianSet:
    """The usable selected halves of traced profiles of any depth, with every left-out contour
    and its reason (docs/model.md §12.1; the readers and selections of docs/model.md §2).

    Parameters
    ----------
    sources : profile file(s) (.csv, model2point .txt/.pts/.dat, IMOD .mod) and/or
        :class:`~endoforce.forces.tracings.TracedProfile` objects.
    voxel_nm : voxel size in nm of IMOD tracings (required for model2point text).
    selection : a named selection of :func:`endoforce.forces.profile.selections`, or None / "all".

    Raises
    ------
    ProfileError
        A file cannot be read; the selection is unknown or names a missing profile; or fewer
        than :data:`MIN_HALVES` usable halves remain (the message gives every reason).
    """
    surfaces = surface_sources(sources)
    if surfaces:
        name, sectors, asymmetry, scatter, skipped = read_site_points(surfaces, sources, voxel_nm)
        kept = screen_halves(sectors, skipped)
        if len(kept) < MIN_HALVES:
            reasons = "; ".join(str(s) for s in skipped) or "none skipped"
            raise ProfileError(f"{name}: only {len(kept)} usable sectors; a mean meridian "
                               f"needs at least {MIN_HALVES} ({reasons})")
        return MeridianSet(sources=(name,), selection="all", halves=tuple(kept),
                           skipped=tuple(skipped), asymmetry_nm=asymmetry, scatter_nm=scatter,
                           smoothing_for="positions" if isinstance(surfaces[0], StackedSlices)
                           else "forces")
    sources_t, profiles, halves, skipped = _split_sources(sources, voxel_nm)
    chosen = screen_halves(select_halves(halves, selection, skipped) if halves else [], skipped)
    if len(chosen) < MIN_HALVES:
        reasons = "; ".join(str(s) for s in skipped) or "none skipped"
        raise ProfileError(f"{', '.join(sources_t)}: only {len(chosen)} usable halves of "
                           f"{len(profiles)} profiles; a mean meridian needs at least "
                           f"{MIN_HALVES} ({reasons})")
    return MeridianSet(sources=sources_t, selection=selection or "all", halves=tuple(chosen),
                       skipped=tuple(skipped))


def _split_sources(sources: ProfileSource | Sequence[ProfileSource], voxel_nm: float | None
                   ) -> tuple[tuple[str, ...], list[Any], list[MeridianHalf],
                              list[SkippedContour]]:
    """Every source read and every profile split into its halves, the one path both loaders
    take: (source names, profiles, halves, the contours left out with their reasons)."""
    names, profiles, skipped = read_sources(sources, voxel_nm)
    halves: list[MeridianHalf] = split_all(profiles, split_meridian_halves, skipped)
    return tuple(dict.fromkeys(names)), profiles, halves, skipped


def load_profiles(sources: ProfileSource | Sequence[ProfileSource], *,
                  voxel_nm: float | None = None, selection: str | None = None) -> MeridianSet:
    """The selected halves of traced profiles that are graphs w(r), for the paper's Gaussian
    fit (docs/model.md §2; :meth:`MeridianSet.gaussian`): the halves :func:`load_meridians`
    makes, less the contours that fold back (:data:`~endoforce.forces.meridian.halves.OVERHANG`),
    with no depth or length screening (the Gaussian averages halves by r). Raises ProfileError
    as :func:`load_meridians` does, or when nothing usable remains (naming every reason)."""
    sources_t, profiles, halves, skipped = _split_sources(sources, voxel_nm)
    folded = {}
    for h in halves:
        try:
            h.graph()
        except UnusableProfile as exc:
            folded.setdefault(h.profile_id, exc.reason)
    skipped.extend(SkippedContour(pid, why) for pid, why in folded.items())
    graphs = [h for h in halves if h.profile_id not in folded]
    if not graphs:
        reasons = "; ".join(str(s) for s in skipped)
        raise ProfileError(f"none of the {len(profiles)} profiles in {', '.join(sources_t)} "
                           f"is usable: {reasons}")
    chosen = select_halves(graphs, selection, skipped)
    return MeridianSet(sources=sources_t, selection=selection or "all", halves=tuple(chosen),
                       skipped=tuple(skipped))


# ---------------------------------------------------------------- the fit


def fit_mean_meridian(halves: Sequence[MeridianHalf], *, weights: Sequence[float] | None = None,
                      smoothing: float | None = None, skipped: Sequence[SkippedContour] = (),
                      knot_spacing_nm: float | None = None,
                      grid_step_nm: float = GRID_STEP_NM, min_halves: int = MIN_HALVES,
                      asymmetry_nm: float | None = None, scatter_nm: float | None = None,
                      criterion: str | None = None) -> MeanMeridian:
    """One psi(s) through all ``halves`` (module docstring step 4) as a :class:`MeanMeridian`.

    ``weights`` (one per half) counts bootstrap repeats; ``smoothing`` fixes the penalty weight
    (nm^2) instead of choosing it by ``criterion`` (:func:`fit_psi`'s, or "forces": the weight
    chosen for psi''' on a first fit, at ``smoothing`` or by the data, with the noise
    ``scatter_nm``, :func:`~endoforce.forces.meridian.force_smoothing.refit_for_forces`).
    ``knot_spacing_nm``:
    max(KNOT_SPACING_NM, the median point spacing) by default (finer knots only add freedom
    the data cannot fix); where clean data (a scatter up to
    :data:`~endoforce.forces.meridian.quality.NOISY_SCATTER_NM`) then ask for no penalty (the
    fit ``unsmoothed``; not for the forces), refitted on knots
    :data:`REFINED_KNOT_SPACING_NM` apart (or the point spacing, if wider).
    ``min_halves``: fewest halves (1 for the fit of one side alone). ``asymmetry_nm`` and
    ``scatter_nm`` default to the halves' contour axes (:func:`site_quality`); 3-D points,
    whose halves are sectors, give their own.
    """
    t0 = time.perf_counter()
    if len(halves) < min_halves:
        raise ProfileError(f"{len(halves)} distinct halves; a mean meridian needs at least "
                           f"{min_halves}")
    if weights is not None and len(weights) != len(halves):
        raise ValueError(f"{len(weights)} weights for {len(halves)} halves")
    ids = {pid: i for i, pid in enumerate(dict.fromkeys(h.profile_id for h in halves))}
    frames = {f: i for i, f in enumerate(dict.fromkeys(h.frame for h in halves if h.frame))}
    points = [PointSet(h.r_nm, h.z_nm, h.s0_nm, ids[h.profile_id],
                       -1 if h.side == "left" else 1, 1.0 if weights is None else float(w),
                       frames.get(h.frame, -1), h.point_weight)
              for h, w in zip(halves, weights or [1.0] * len(halves), strict=True)]
    asym, scatter = site_quality(halves) if asymmetry_nm is None else (asymmetry_nm,
                                                                         scatter_nm)
    finest = None
    if knot_spacing_nm is None:
        spacing = KNOT_SPACING_POINTS * float(np.median(np.concatenate(
            [np.hypot(np.diff(h.r_nm), np.diff(h.z_nm)) for h in halves])))
        knot_spacing_nm = max(KNOT_SPACING_NM, spacing)
        finest = max(REFINED_KNOT_SPACING_NM, spacing)
    forces = criterion == "forces"
    fit = fit_psi(points, smoothing=smoothing, knot_spacing_nm=knot_spacing_nm,
                  criterion=None if forces else criterion)
    if (not forces and fit.unsmoothed and scatter <= NOISY_SCATTER_NM and finest is not None
            and finest < knot_spacing_nm):
        # clean data that ask for no penalty: the knots alone smooth, so they go as fine as
        # the data fix (docs/model.md §12.1 "Knots")
        knot_spacing_nm = finest
        fit = fit_psi(points, knot_spacing_nm=knot_spacing_nm, criterion=criterion)
    w = np.array([p.weight for p in points])
    ends, s_end = _mean_end(fit, halves, w)
    if forces:
        fit = refit_for_forces(fit, points, s_end, scatter_nm if scatter_nm is not None
                               else float("nan"), knot_spacing_nm)
        ends, s_end = _mean_end(fit, halves, w)
    n = max(int(np.floor(s_end / grid_step_nm)) + 1, 3)
    s = np.linspace(0.0, s_end, n)
    psi = [fit.spline.derivative(k)(s) if k else fit.spline(s) for k in range(4)]
    # The traced frame: each half's far field at z = 0, the pole at the halves' mean fitted depth.
    z_pole = float(np.average(fit.z_pole_nm, weights=w))
    # The far-field plane: the fitted curve's height at each half's outermost point.
    s_far = np.linspace(0.0, min(max(ends), fit.s_model_nm), 4 * n)
    z_far = cumulative(np.sin(fit.spline(s_far)), s_far)
    depth = float(np.average(np.interp(ends, s_far, z_far), weights=w))
    meridian = Meridian.from_psi(s, *psi, z_pole_nm=z_pole, far_field_z_nm=z_pole + depth)
    pole_depths = tuple(-zp for zp in fit.z_pole_nm)
    dip = max(0.0, float(np.max(z_far[0] - z_far[s_far <= s_end])))
    message = quality(asym, scatter, fit.rms_nm, dip, meridian.min_radius_beyond_pole_nm,
                      fit.unsmoothed)
    if not fit.converged:
        message = (f"the fit stopped after {fit.n_iterations} steps without converging"
                   + (f"; {message}" if message else ""))
    return MeanMeridian(meridian=meridian, halves=tuple(halves), skipped=tuple(skipped),
                        smoothing=fit.smoothing,
                        smoothing_criterion=fit.criterion,
                        edf=fit.edf, rms_residual_nm=fit.rms_nm, pole_depths_nm=pole_depths,
                        status=Status.STOPPED if message else Status.CONVERGED,
                        n_iterations=fit.n_iterations, elapsed_s=time.perf_counter() - t0,
                        asymmetry_nm=asym, scatter_nm=scatter, tip_dip_nm=dip,
                        message=message, psi_fit=fit)


def _mean_end(fit: PsiFit, halves: Sequence[MeridianHalf], w: np.ndarray
              ) -> tuple[list[float], float]:
    """Each half's fitted end and where the mean meridian ends (module docstring step 4)."""
    # To the arc length that at least half of the halves reach (their weighted median end), as
    # fitted (footpoints) and as traced (first guess): a half that strays from the curve near
    # its end projects its last points onto the end of the model's domain, which no half reaches.
    ends = [float(np.max(s)) for s in fit.s_points_nm]
    s_end = min(weighted_median(ends, w), weighted_median([h.arc_length_nm for h in halves], w))
    # Less the last stretch, where the spline is held by points on one side only: its psi''
    # there rings by ~1e-5 /nm^2 even on clean tracings, and the axial resultant at the end,
    # which F_axial is (docs/model.md §12.5), carries it times 2 pi r kappa (~2e5 pN nm at
    # r = 400 nm): 10-800 % off on forward shapes, within 1 % from 30 nm inward.
    return ends, s_end - min(END_MARGIN_NM, END_MARGIN_FRACTION * s_end)
