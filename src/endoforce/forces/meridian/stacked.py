"""Stacked slices of one site -> halves of one meridian in space (docs/model.md §12.1 "Stacked
slices").

An IMOD tracing of a tomogram draws one membrane in many parallel slices, most of them off the
site's axis. A slice at distance d from the axis cuts a surface of revolution along a curve whose
closest point to the axis is at radius d: projected onto its own plane it is a narrower,
shallower pit, not the meridian. Here each point keeps its slice coordinate (the third column
of the tracing, in nm: the slice index times the voxel size, or a slice thickness of its own,
:func:`read_stacked`), so the slices are 3-D points of one surface:

1. **The site's axis in space** (:func:`~endoforce.forces.meridian.axis.fit_site_axis`), fitted
   so that the points' azimuthal sectors coincide.
2. **Each point on the meridian plane**: rho its distance from the axis, h its height along it.
   Every point of a surface of revolution lies on the meridian at (rho, h), whatever slice it
   was traced in, so an off-axis slice's points fall on the meridian from rho = d outward.
3. **Halves from each contour's order**: a contour is split at its point closest to the axis;
   each half runs outward in tracing order. Its first-guess arc length is that of the nearest
   point of the slice nearest the axis (whose closest point is the site's pole; arc length from
   there along its smoothed halves) plus its own smoothed chord length from there: the
   contours' order is what a point cloud lacks, and it joins sparse points (a tracing's points
   are often 10 nm apart) and keeps a half on its branch where the walls of a pit come close.
4. **One psi(s)** through all halves (:func:`~endoforce.forces.meridian.ingest.
   fit_mean_meridian`), the halves of one site in one frame (``MeridianHalf.frame``): one pole
   depth for all, no axis shift per contour (the axis is the site's). Sectors are not pooled:
   slices cover the azimuths very unevenly (an off-axis slice's points span a range of azimuths,
   its closest point at one), which a sector's curve averages into a shape no slice has.

Which path a tracing takes (:func:`choose_slices`): stacked when its open contours lie in
parallel planes at :data:`MIN_SLICES` or more distinct offsets and fall on one meridian about
the axis fitted to them; else each contour is a cut through the axis
(:func:`~endoforce.forces.tracings.contours_to_tracing`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from endoforce.forces.meridian import surface_fit
from endoforce.forces.meridian.axis import SCATTER_FLOOR_NM, SiteAxis, resample, scatter_nm
from endoforce.forces.meridian.halves import MeridianHalf
from endoforce.forces.meridian.psi_model import smoothed
from endoforce.forces.meridian.quality import QUALITY_FACTOR
from endoforce.forces.meridian.slice_axis import fit_slice_axis
from endoforce.forces.meridian.surface_fit import FAR_FRACTION
from endoforce.forces.tracings import (
    MIN_CONTOUR_POINTS,
    MODEL2POINT_SUFFIXES,
    ProfileError,
    SkippedContour,
    _is_closed,
    contour_groups,
    read_contour_points,
)
from endoforce.results import Progress, quiet

#: How a tracing's contours are read: ``auto`` (:func:`choose_slices`), ``stacked`` (3-D points
#: of one surface) or ``through-axis`` (each contour a cut through the axis).
SLICE_MODES = ("auto", "stacked", "through-axis")
#: Fewest distinct slice offsets for ``auto`` to stack the contours.
MIN_SLICES = 3
#: Contours lie in parallel planes when each one's rms distance from its plane (the common
#: normal through its centroid) is within this fraction of its in-plane extent.
PLANE_RMS_FRACTION = 0.03
#: Two offsets are distinct slices when they differ by more than this many times the largest
#: contour's rms distance from its plane (at least :data:`MIN_GAP_NM`).
GAP_FACTOR = 3.0
MIN_GAP_NM = 0.5
#: Fewest points a half of a stacked contour needs.
MIN_STACKED_HALF_POINTS = 5


@dataclass(frozen=True)
class StackedSlices:
    """The open contours of one site's tracing as 3-D points (module docstring).

    Attributes
    ----------
    source : the file.
    names : each contour's id (``file:objN:cM``).
    contours : each contour's points, (n, 3) nm, in tracing order.
    slice_nm : the thickness given to one unit of the third column (None: the voxel size).
    skipped : contours left out (too few points, rings), with their reasons.
    reason : why the tracing is read as stacked slices, in words.
    axis : the site's axis fitted to the slices (:func:`choose_slices` fits it; None: not yet).
    """

    source: str
    names: tuple[str, ...]
    contours: tuple[np.ndarray, ...]
    slice_nm: float | None = None
    skipped: tuple[SkippedContour, ...] = ()
    reason: str = ""
    axis: SiteAxis | None = None

    def __str__(self) -> str:
        return self.source


def read_stacked(path: str | Path, voxel_nm: float | None = None,
                 slice_nm: float | None = None, reason: str = "") -> StackedSlices:
    """The open contours of an IMOD tracing as 3-D points in nm: x and y times ``voxel_nm``,
    the third column (the tomogram's slice index) times ``slice_nm`` (default ``voxel_nm``:
    IMOD reconstructs tomograms with cubic voxels; a different slice thickness is the
    option). Contours under :data:`~endoforce.forces.tracings.MIN_CONTOUR_POINTS` points and
    closed rings are skipped with their reasons."""
    if slice_nm is not None and not (np.isfinite(slice_nm) and slice_nm > 0):
        raise ProfileError(f"{path}: slice thickness must be a positive number of nm, "
                           f"got {slice_nm!r}")
    obj, cont, xyz = read_contour_points(path, voxel_nm)
    if slice_nm is not None:
        xyz = xyz * np.array([1.0, 1.0, slice_nm / (voxel_nm or 1.0)])
    stem = Path(path).stem
    names, contours, skipped = [], [], []
    for _, name, pts in contour_groups(obj, cont, xyz, stem):
        if len(pts) < MIN_CONTOUR_POINTS:
            skipped.append(SkippedContour(name, f"only {len(pts)} points; a contour needs at "
                                                f"least {MIN_CONTOUR_POINTS}"))
        elif _is_closed(pts):
            skipped.append(SkippedContour(name, "a closed ring: stacked slices are open "
                                                "contours (rings are read through the axis)"))
        else:
            names.append(name)
            contours.append(pts)
    if not contours:
        rings = sum("closed ring" in k.reason for k in skipped)
        raise ProfileError(f"{path}: no open contour with at least {MIN_CONTOUR_POINTS} points"
                           + (f" ({rings} closed ring(s): stacked slices are open contours; "
                              "rings are read through the axis)" if rings else ""))
    return StackedSlices(str(path), tuple(names), tuple(contours), slice_nm, tuple(skipped),
                         reason)


def slice_planes(contours: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The contours' common plane normal (the least-variance direction of all contours, each
    about its own centroid), each contour's offset along it and its rms distance from its
    plane, nm."""
    centred = np.concatenate([c - c.mean(axis=0) for c in contours])
    normal = np.linalg.svd(centred, full_matrices=False)[2][2]
    offsets = np.array([float(c.mean(axis=0) @ normal) for c in contours])
    rms = np.array([float(np.sqrt(np.mean(((c - c.mean(axis=0)) @ normal) ** 2)))
                    for c in contours])
    return normal, offsets, rms


def choose_slices(stack: StackedSlices) -> tuple[bool, str, SiteAxis | None]:
    """Whether ``auto`` reads a tracing as stacked slices, why, and the axis fitted to them
    (module docstring): its open contours lie in parallel planes (each within
    :data:`PLANE_RMS_FRACTION` of its extent of the common plane) at :data:`MIN_SLICES` or
    more distinct offsets (apart by more than :data:`GAP_FACTOR` times the contours' rms
    distance from their planes), and on the axis fitted to them in space the slices fall on one
    meridian as cuts through a surface of revolution do: their distance from one another
    (the axis fit's asymmetry) within :data:`~endoforce.forces.meridian.quality.QUALITY_FACTOR`
    times the tracing's scatter. Parallel slices at several offsets are sections of one
    surface, of which one at most passes through the axis; contours in one plane, or in planes
    turned about the axis, are cuts through it; slices that no surface of revolution explains
    are read as cuts through the axis too, and the meridian's quality then says how far one
    meridian describes them."""
    if len(stack.contours) < MIN_SLICES:
        return False, (f"{len(stack.contours)} open contour(s): under {MIN_SLICES}, each is "
                       "taken as a cut through the axis"), None
    _, offsets, rms = slice_planes(stack.contours)
    extent = np.array([float(np.max(np.ptp(c, axis=0))) for c in stack.contours])
    bent = rms > PLANE_RMS_FRACTION * extent
    if np.any(bent):
        return False, (f"{int(bent.sum())} of {len(rms)} contours are not in planes parallel "
                       "to the others: cuts through the axis"), None
    gap = max(GAP_FACTOR * float(np.max(rms)), MIN_GAP_NM)
    distinct = 1 + int(np.sum(np.diff(np.sort(offsets)) > gap))
    if distinct < MIN_SLICES:
        return False, (f"the contours lie in {distinct} parallel slice(s): under "
                       f"{MIN_SLICES}, each is taken as a cut through the axis"), None
    where = (f"{len(offsets)} open contours in {distinct} parallel slices over "
             f"{np.ptp(offsets):.1f} nm")
    try:
        axis = fit_slice_axis(stack.contours)
    except ValueError as exc:
        return False, f"{where}, but no axis in space: {exc}; cuts through the axis", None
    noise = float(np.nanmedian([_contour_scatter(c) for c in stack.contours]))
    floor = max(noise, SCATTER_FLOOR_NM) if np.isfinite(noise) else SCATTER_FLOOR_NM
    if axis.asymmetry_nm > QUALITY_FACTOR * floor:
        return False, (f"{where}, but on the best axis in space they lie {axis.asymmetry_nm:.1f} "
                       f"nm rms apart, over {QUALITY_FACTOR:g}x the tracing's scatter "
                       f"{floor:.2f} nm: no surface of revolution explains them; read as cuts "
                       "through the axis"), axis
    return True, (f"{where}, {axis.asymmetry_nm:.2f} nm rms apart on the axis fitted in space "
                  f"(scatter {floor:.2f} nm): 3-D points of one surface"), axis


def _contour_scatter(c: np.ndarray) -> float:
    """A contour's point scatter (:func:`~endoforce.forces.meridian.axis.scatter_nm`) in its
    own plane, nm."""
    centred = c - c.mean(axis=0)
    vt = np.linalg.svd(centred, full_matrices=False)[2]
    return scatter_nm(centred @ vt[0], centred @ vt[1])


def resolve_slices(sources: Any, voxel_nm: float | None, slices: str = "auto",
                   slice_nm: float | None = None, progress: Progress = quiet,
                   readings: list[str] | None = None) -> list[Any]:
    """``sources`` with each IMOD tracing file replaced by its :class:`StackedSlices` where
    ``slices`` is "stacked", or "auto" and :func:`choose_slices` says so; everything else as
    given (``slice_nm`` needs an IMOD tracing read as stacked slices). ``progress`` hears
    which way each IMOD tracing is read, and why; so does ``readings``, when given (one line
    per IMOD tracing, appended)."""
    if slices not in SLICE_MODES:
        raise ValueError(f"slices={slices!r} is not one of {', '.join(SLICE_MODES)}")
    items = list(sources) if isinstance(sources, (list, tuple)) else [sources]
    out = []
    note = readings.append if readings is not None else (lambda _line: None)
    for item in items:
        imod = isinstance(item, (str, Path)) and Path(item).suffix.lower() in (
            *MODEL2POINT_SUFFIXES, ".mod")
        if not imod or slices == "through-axis":
            if imod:
                note(f"{item}: cuts through the axis: asked for (slices='through-axis')")
            out.append(item)
            continue
        try:
            stack = read_stacked(item, voxel_nm, slice_nm)
        except ProfileError:
            if slices == "stacked":
                raise
            note(f"{item}: cuts through the axis: no open contour (closed rings)")
            out.append(item)  # no open contour: the rings of the through-axis reader
            continue
        stacked, why, axis = (True, "asked for (slices='stacked')", None) \
            if slices == "stacked" else choose_slices(stack)
        line = f"{item}: {'stacked slices' if stacked else 'cuts through the axis'}: {why}"
        progress(line)
        note(line)
        out.append(StackedSlices(stack.source, stack.names, stack.contours, slice_nm,
                                 stack.skipped, why, axis) if stacked else item)
    if slice_nm is not None and not any(isinstance(s, StackedSlices) for s in out):
        raise ProfileError(f"a slice thickness (slice_nm={slice_nm:g}) is for stacked slices "
                           "of an IMOD tracing; no input is read as stacked slices")
    return out


def stacked_halves(stack: StackedSlices, axis: SiteAxis | None = None
                   ) -> tuple[list[MeridianHalf], SiteAxis, float, list[SkippedContour]]:
    """The halves of stacked slices (module docstring steps 1-3), the site's axis, the
    tracing's own scatter (median over contours, nm) and the halves left out with reasons."""
    axis = axis or stack.axis or fit_slice_axis(stack.contours)
    rz = [axis.coordinates(c)[:2] for c in stack.contours]
    # the slice nearest the axis: its pole is the site's, its arc length the first guess's
    ref = int(np.argmin([float(np.min(r)) for r, _ in rz]))
    k = int(np.argmin(rz[ref][0]))
    z_pole = float(rz[ref][1][k])
    guide = []
    for idx in (np.arange(k, -1, -1), np.arange(k, len(rz[ref][0]))):
        r, z = resample(*smoothed(rz[ref][0][idx], rz[ref][1][idx]), 1.0)
        guide.append(np.column_stack([r, z, r[0] + np.concatenate(
            [[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])]))
    guide = np.concatenate(guide)
    tree = cKDTree(guide[:, :2])
    rho = np.concatenate([r for r, _ in rz])
    h = np.concatenate([z for _, z in rz])
    s_all = guide[tree.query(np.column_stack([rho, h]))[1], 2]
    bounds = np.cumsum([0] + [len(c) for c in stack.contours])
    halves, skipped, noise = [], [], []
    for i, (name, c) in enumerate(zip(stack.names, stack.contours, strict=True)):
        r, z, s_c = (a[bounds[i]:bounds[i + 1]] for a in (rho, h, s_all))
        noise.append(_contour_scatter(c))
        k = int(np.argmin(r))
        for side, idx in (("left", np.arange(k, -1, -1)), ("right", np.arange(k, len(r)))):
            if idx.size < MIN_STACKED_HALF_POINTS:
                skipped.append(SkippedContour(f"{name} ({side} half)",
                                              f"only {idx.size} points beyond its point "
                                              f"closest to the axis (rho {r[k]:.1f} nm)"))
                continue
            rs, zs = smoothed(r[idx], z[idx])
            s0 = s_c[idx[0]] + np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(rs),
                                                                         np.diff(zs)))])
            far = max(1, int(FAR_FRACTION * idx.size))
            halves.append(MeridianHalf(name, side, r[idx], z[idx], s0,
                                       float(np.mean(z[idx][-far:]) - z_pole), None, z_pole,
                                       frame=stack.source))
    scatter = float(np.nanmedian(noise)) if np.isfinite(noise).any() else float("nan")
    return halves, axis, scatter, skipped


def surface_sources(sources: Any) -> list[Any]:
    """The 3-D inputs among ``sources``: :class:`StackedSlices`, and the masks and meshes of
    :func:`~endoforce.forces.meridian.surface_fit.surface_sources`."""
    items = sources if isinstance(sources, (list, tuple)) else [sources]
    return [s for s in items if isinstance(s, StackedSlices)] + surface_fit.surface_sources(
        [s for s in items if not isinstance(s, StackedSlices)])


def read_site_points(surfaces: list[Any], sources: Any, voxel_nm: float | None
                     ) -> tuple[str, list[MeridianHalf], float, float, list[SkippedContour]]:
    """The halves of one site's 3-D points: stacked slices (:func:`stacked_halves`), or a
    mask or mesh (:func:`~endoforce.forces.meridian.surface_fit.read_site_points`): its name,
    the halves, the axis fit's asymmetry, the tracing's scatter (nm) and what was left out."""
    if not isinstance(surfaces[0], StackedSlices):
        return (*surface_fit.read_site_points(surfaces, sources, voxel_nm), [])
    items = sources if isinstance(sources, (list, tuple)) else [sources]
    stack = surfaces[0]
    if len(items) != 1:
        raise ProfileError(f"{stack.source}: stacked slices are one site: give them alone, not "
                           f"with {len(items) - 1} other input(s)")
    try:
        halves, axis, scatter, skipped = stacked_halves(stack)
    except ValueError as exc:
        raise ProfileError(f"{stack.source}: {exc}") from exc
    return stack.source, halves, axis.asymmetry_nm, scatter, [*stack.skipped, *skipped]
