"""EM tracings -> halves -> mean membrane profile -> Gaussian fit (docs/model.md §2).

One loading path: :func:`load_profiles` reads traced files (or takes in-memory profiles), splits
every usable profile into halves, keeps the halves a named selection asks for and lists every
contour it left out with its reason (:attr:`ProfileSet.skipped`); :meth:`ProfileSet.mean`
averages them (all of them, or a bootstrap draw of them). The CLI, ``compute_forces``, studies
and the bootstrap all go through it, so they use the same halves under the same rules.

Pipeline (docs/model.md §2): orient each profile (chord between its ends horizontal, dimple
pointing to -z), take the deepest point as the axis, split into left/right halves, keep the halves
a named selection asks for, normalise each by its peak depth, spline them onto a common r grid,
average, scale by the mean peak depth, fit w = -A exp(-beta r^2) + B and drop B. File formats:
:mod:`endoforce.forces.tracings`. The psi(s) polynomial and the shapes:
:mod:`endoforce.forces.shape`.
"""

from __future__ import annotations

import time
import tomllib
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from endoforce.choices import PSI_FIT_MAX_NM
from endoforce.forces.shape import (
    PSI_POWERS,
    GaussianShape,
    PsiPolynomial,
    PsiPolynomialShape,
    fit_psi_polynomial,
)
from endoforce.forces.tracings import (
    ProfileError,
    SkippedContour,
    TracedProfile,
    read_csv_profiles,
    read_imod_model,
    read_model2point,
    read_profiles,
    read_tracing,
)
from endoforce.results import Status

# Names other modules imported from here before the readers and the psi(s) polynomial moved.
__all__ = [
    "PSI_FIT_MAX_NM", "PSI_POWERS", "Half", "MeanProfile", "ProfileError", "ProfileSet",
    "PsiPolynomial", "PsiPolynomialShape", "SkippedContour", "TracedProfile", "UnusableProfile",
    "fit_psi_polynomial", "load_profiles", "mean_from_halves",
    "orient", "psi_polynomial_shape", "read_csv_profiles", "read_imod_model",
    "read_model2point", "read_profiles", "selections", "split_halves",
]

#: Fraction of a profile's points at each end taken as the flat far field (orientation, noise).
END_FRACTION = 0.15
#: A dimple is "clear" when its depth exceeds this many times the far-field roughness.
CLEAR_DEPTH_FACTOR = 4.0
#: Largest fraction of a half's points that may be dropped for back-tracking in r.
MAX_BACKTRACK_FRACTION = 0.2
#: Fewest points a profile needs for its axis to be found.
MIN_PROFILE_POINTS = 10

#: Words of the reason a contour that folds back is skipped (the graph path of §2 cannot use it;
#: the arc-length path of docs/model.md §12 can).
OVERHANG = "an overhang"

#: What a profile source may be: a file, or a profile already in memory.
ProfileSource = str | Path | TracedProfile


class UnusableProfile(ProfileError):
    """One profile has no clear axis or is not single-valued; it is skipped, with its reason."""

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"profile {name!r}: {reason}")
        self.name = name
        self.reason = reason


@dataclass(frozen=True)
class Half:
    """One side of an oriented profile: w(r) with w(0) = -depth, r increasing from the axis."""

    profile_id: str
    side: str  # "left" or "right"
    r_nm: np.ndarray
    w_nm: np.ndarray
    depth_nm: float


@dataclass(frozen=True)
class MeanProfile:
    """The averaged profile and its Gaussian fit (docs/model.md §2 steps 3-4).

    Attributes
    ----------
    r_nm, w_nm : the mean profile on its common grid, far field at ``B_nm``.
    A_nm, beta_per_nm2, B_nm : the fit w = -A exp(-beta r^2) + B.
    fit_rms_nm : root-mean-square residual of the fit.
    halves : the halves averaged (a bootstrap draw repeats some).
    mean_depth_nm : the depth the normalised mean is scaled by.
    skipped : contours and profiles left out, with their reasons.
    status : converged, or stopped when a fitted value sits on its bound (see
        :func:`mean_from_halves`).
    elapsed_s : seconds the averaging and fit took.
    """

    r_nm: np.ndarray
    w_nm: np.ndarray
    A_nm: float
    beta_per_nm2: float
    B_nm: float
    fit_rms_nm: float
    halves: tuple[Half, ...]
    mean_depth_nm: float
    skipped: tuple[SkippedContour, ...] = ()
    status: Status = Status.CONVERGED
    elapsed_s: float = 0.0

    @property
    def shape(self) -> GaussianShape:
        """The fitted Gaussian with B dropped (docs/model.md §2 step 4)."""
        return GaussianShape(self.A_nm, self.beta_per_nm2)

    def summary(self) -> dict[str, Any]:
        """Scalar fields with their units, and the status."""
        return {"A_nm": self.A_nm, "beta_per_nm2": self.beta_per_nm2, "B_nm": self.B_nm,
                "fit_rms_nm": self.fit_rms_nm, "mean_depth_nm": self.mean_depth_nm,
                "n_halves": len(self.halves), "n_skipped": len(self.skipped),
                "status": str(self.status), "elapsed_s": self.elapsed_s}


@dataclass(frozen=True)
class ProfileSet:
    """The selected halves of one or more tracings and what was left out (docs/model.md §2).

    Attributes
    ----------
    sources : the files read (or ``<memory>`` for in-memory profiles).
    selection : the named selection of halves ("all": every half).
    halves : the selected halves, in a stable order (files, then profiles, left before right);
        bootstrap draws index into this tuple.
    skipped : every contour or profile left out, with its reason.
    """

    sources: tuple[str, ...]
    selection: str
    halves: tuple[Half, ...]
    skipped: tuple[SkippedContour, ...] = ()

    def mean(self, indices: Sequence[int] | None = None) -> MeanProfile:
        """The mean profile and its Gaussian fit, of every half or of the halves ``indices``.

        With ``indices`` (a bootstrap draw, repeats allowed) each drawn half's depth is weighted
        by 1 / (halves of its profile in this set), so that a draw of every half once gives the
        plain per-profile mean depth (:func:`mean_from_halves`).
        """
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


# ---------------------------------------------------------------- orientation and halves


def chord_frame(profile: TracedProfile) -> tuple[np.ndarray, np.ndarray, int]:
    """The profile in the frame of its far-field chord (docs/model.md §2 step 1): x along the
    chord between the means of the END_FRACTION end regions, z across it, origin at the
    chord's middle (the invagination's side not yet chosen). Returns x, z and the number of
    points in each end region.

    Raises UnusableProfile for too few points or ends that coincide.
    """
    x, z = np.asarray(profile.x_nm, float), np.asarray(profile.z_nm, float)
    n, pid = x.size, profile.profile_id
    if n < MIN_PROFILE_POINTS:
        raise UnusableProfile(pid, f"only {n} points; need at least {MIN_PROFILE_POINTS} to "
                                   "find an axis")
    m = max(2, int(END_FRACTION * n))
    p0 = np.array([x[:m].mean(), z[:m].mean()])
    p1 = np.array([x[-m:].mean(), z[-m:].mean()])
    chord = p1 - p0
    length = np.hypot(*chord)
    if length == 0:
        raise UnusableProfile(pid, "its two ends coincide; cannot orient it")
    ex = chord / length
    pts = np.column_stack([x, z]) - 0.5 * (p0 + p1)
    return pts @ ex, pts @ np.array([-ex[1], ex[0]]), m


def split_all(profiles: Sequence[TracedProfile], split: Any,
              skipped: list[SkippedContour]) -> list[Any]:
    """The halves ``split(profile)`` gives of every profile; a profile it refuses
    (UnusableProfile) is appended to ``skipped`` with its reason."""
    halves: list[Any] = []
    for p in profiles:
        try:
            halves.extend(split(p))
        except UnusableProfile as exc:
            skipped.append(SkippedContour(exc.name, exc.reason))
    return halves


def orient(profile: TracedProfile) -> tuple[np.ndarray, np.ndarray, int]:
    """Rotate so the chord between the flat ends is horizontal at z = 0 and the dimple points
    to -z (docs/model.md §2 step 1). Returns x, z and the index of the axis (deepest point).

    Raises UnusableProfile when the profile has no clear axis: too few points, a depth not
    clearly above the far-field roughness, or the deepest point at an end.
    """
    xr, zr, m = chord_frame(profile)
    n = xr.size
    pid = profile.profile_id
    k = int(np.argmax(np.abs(zr)))
    if zr[k] > 0:
        zr = -zr
    axis = int(np.argmin(zr))
    depth = -zr[axis]
    ends = np.concatenate([zr[:m], zr[-m:]])
    rough = float(np.std(ends - np.polyval(np.polyfit(np.concatenate([xr[:m], xr[-m:]]),
                                                      ends, 1),
                                           np.concatenate([xr[:m], xr[-m:]]))))
    if np.min(np.abs(xr - xr[axis])[np.arange(n) != axis]) > 0.5 * np.ptp(xr) / max(n - 1, 1) * 4:
        raise UnusableProfile(pid, "no point near the axis (rings that do not close toward "
                                   "r = 0?); cannot find the dimple's bottom")
    if axis < m or axis >= n - m:
        raise UnusableProfile(pid, "deepest point lies in the flat end region; no clear axis "
                                   "(is the dimple inside the traced range?)")
    if depth <= CLEAR_DEPTH_FACTOR * max(rough, 1e-12):
        raise UnusableProfile(pid, f"no clear minimum: depth {depth:.3g} nm is not above "
                                   f"{CLEAR_DEPTH_FACTOR:g}x the far-field roughness "
                                   f"{rough:.3g} nm")
    return xr, zr, axis


def _monotone(r: np.ndarray, w: np.ndarray, pid: str,
              side: str) -> tuple[np.ndarray, np.ndarray]:
    keep = np.zeros(r.size, dtype=bool)
    last = -np.inf
    for i, ri in enumerate(r):
        if ri > last + 1e-9:
            keep[i] = True
            last = ri
    dropped = 1 - keep.mean()
    if dropped > MAX_BACKTRACK_FRACTION:
        raise UnusableProfile(pid, f"{side} half: {100 * dropped:.0f}% of the points go back "
                                   f"toward the axis ({OVERHANG}); a profile must be "
                                   "single-valued in r")
    return r[keep], w[keep]


def split_halves(profile: TracedProfile) -> tuple[Half, Half]:
    """Left and right halves about the axis, r >= 0 increasing, w <= 0 (docs/model.md §2 step 2)."""
    x, z, axis = orient(profile)
    depth = float(-z[axis])
    halves = []
    for side, sl in (("left", slice(axis, None, -1)), ("right", slice(axis, None))):
        r = np.abs(x[sl] - x[axis])
        r, w = _monotone(r, z[sl], profile.profile_id, side)
        halves.append(Half(profile.profile_id, side, r, w, depth))
    return halves[0], halves[1]


# ---------------------------------------------------------------- selections and loading


def selections() -> dict[str, dict[str, list[str]]]:
    """Named selection sets shipped as data (src/endoforce/data/selections.toml):
    {set name: {profile id: [sides]}}. The set "all" (every half) is implicit."""
    text = resources.files("endoforce").joinpath("data/selections.toml").read_text()
    return dict(tomllib.loads(text))


def _as_sources(sources: ProfileSource | Sequence[ProfileSource]) -> list[ProfileSource]:
    if isinstance(sources, (str, Path, TracedProfile)):
        return [sources]
    return list(sources)


def read_sources(sources: ProfileSource | Sequence[ProfileSource], voxel_nm: float | None
                 ) -> tuple[list[str], list[TracedProfile], list[SkippedContour]]:
    """The profiles of every source (files read, in-memory profiles as given), the sources'
    names (``<memory>`` for in-memory ones) and the contours the readers left out."""
    items = _as_sources(sources)
    if not items:
        raise ProfileError("no profile sources given")
    names: list[str] = []
    profiles: list[TracedProfile] = []
    skipped: list[SkippedContour] = []
    for item in items:
        if isinstance(item, TracedProfile):
            names.append("<memory>")
            profiles.append(item)
            continue
        tracing = read_tracing(item, voxel_nm=voxel_nm)
        names.append(tracing.source)
        profiles.extend(tracing.profiles)
        skipped.extend(tracing.skipped)
    return names, profiles, skipped


def load_profiles(sources: ProfileSource | Sequence[ProfileSource], *,
                  voxel_nm: float | None = None,
                  selection: str | None = None) -> ProfileSet:
    """The selected halves of traced profiles, with every left-out contour and its reason.

    The one set of rules (docs/model.md §2): a contour too short to be a profile, or a profile
    without a clear axis (no clear minimum, no point near the axis, deepest point at an end) or
    with an overhang, is skipped and listed in :attr:`ProfileSet.skipped`; the halves of the
    others are kept as ``selection`` asks.

    Parameters
    ----------
    sources : profile file(s) (.csv, model2point .txt/.pts/.dat, IMOD .mod) and/or
        :class:`~endoforce.forces.tracings.TracedProfile` objects.
    voxel_nm : voxel size in nm of IMOD tracings (required for model2point text).
    selection : a named selection of :func:`selections`, or None / "all" for every half.

    Returns
    -------
    ProfileSet

    Raises
    ------
    ProfileError
        A file cannot be read; the selection is unknown or names a profile that is not there
        (or was skipped: its reason is given); or nothing usable remains (the message names the
        files and every reason).
    """
    names, profiles, skipped = read_sources(sources, voxel_nm)
    halves: list[Half] = split_all(profiles, split_halves, skipped)
    sources_t = tuple(dict.fromkeys(names))
    if not halves:
        reasons = "; ".join(str(s) for s in skipped)
        raise ProfileError(f"none of the {len(profiles)} profiles in {', '.join(sources_t)} "
                           f"is usable: {reasons}")
    chosen = select_halves(halves, selection, skipped)
    return ProfileSet(sources=sources_t, selection=selection or "all", halves=tuple(chosen),
                      skipped=tuple(skipped))


def select_halves(halves: list[Half], selection: str | None,
            skipped: list[SkippedContour]) -> list[Half]:
    if selection in (None, "all"):
        return halves
    sets = selections()
    if selection not in sets:
        raise ProfileError(f"unknown selection {selection!r}; known: all, {', '.join(sets)}")
    wanted = sets[selection]
    ids = {h.profile_id for h in halves}
    why = {s.name: s.reason for s in skipped}
    for pid in sorted(set(wanted) - ids):
        if pid in why:
            raise ProfileError(f"selection {selection!r} needs profile {pid!r}, which was "
                               f"skipped: {why[pid]}")
    missing = sorted(set(wanted) - ids)
    if missing:
        raise ProfileError(f"selection {selection!r} names profiles not in the input: "
                           f"{', '.join(missing)}")
    return [h for h in halves if h.side in wanted.get(h.profile_id, [])]


# ---------------------------------------------------------------- averaging and fit


def _gaussian_model(r: np.ndarray, A: float, beta: float, B: float) -> np.ndarray:
    return -A * np.exp(-beta * r * r) + B


def mean_from_halves(halves: Sequence[Half], grid_step_nm: float = 0.5,
                     depth_weights: Sequence[float] | None = None,
                     skipped: Sequence[SkippedContour] = ()) -> MeanProfile:
    """Normalise, spline, average, rescale and fit a Gaussian (docs/model.md §2 steps 3-4).

    The mean profile is scaled by the mean peak depth of the distinct profiles used (the
    paper's seven depths give A = 8.8 nm). ``depth_weights`` (one per half) replaces that by a
    weighted mean over the halves as given, repeats included: a bootstrap resample weights
    each drawn half by 1 / (halves of its profile in the original selection), so the original
    sample gives the plain per-profile mean and a resample counts what it drew. The fit is
    bounded (depth within 3x the data's, e-folding radius within 3x the common range); a fit
    that ends on a bound has status "stopped". ``skipped`` is passed on to the result.
    """
    # scipy is imported on use: the figures are drawn without it
    from scipy.interpolate import CubicSpline
    from scipy.optimize import curve_fit

    t0 = time.perf_counter()
    if depth_weights is not None and len(depth_weights) != len(halves):
        raise ValueError(f"{len(depth_weights)} depth weights for {len(halves)} halves")
    if not halves:
        raise ProfileError("no profile halves selected")
    r_max = min(float(h.r_nm[-1]) for h in halves)
    if r_max <= 5 * grid_step_nm:
        raise ProfileError(f"the selected halves share only r <= {r_max:.3g} nm; too short")
    r = np.arange(0.0, r_max + 1e-9, grid_step_nm)
    normed = [CubicSpline(h.r_nm, h.w_nm / h.depth_nm)(r) for h in halves]
    if depth_weights is not None:
        mean_depth = float(np.average([h.depth_nm for h in halves], weights=depth_weights))
    else:
        mean_depth = float(np.mean(list({h.profile_id: h.depth_nm for h in halves}.values())))
    w = np.mean(normed, axis=0) * mean_depth
    A0 = float(max(-w.min(), 1e-3))
    half_depth = r[np.argmax(w > w.min() / 2)] if np.any(w > w.min() / 2) else r_max / 3
    beta0 = np.log(2) / max(half_depth, grid_step_nm) ** 2
    # Bounds keep a flat-bottomed or truncated mean profile from running off to a parabola
    # (A -> inf, beta -> 0): depth within 3x the data's, e-folding radius within 3x r_max.
    lower = (0.0, 1.0 / (3 * r_max) ** 2, -mean_depth)
    upper = (3 * mean_depth, 10.0, mean_depth)
    try:
        p0 = (min(A0, 2.9 * mean_depth), float(np.clip(beta0, lower[1] * 1.01, 9.0)), 0.0)
        (A, beta, B), _ = curve_fit(_gaussian_model, r, w, p0=p0, bounds=(lower, upper),
                                    maxfev=20000)
    except RuntimeError as exc:
        raise ProfileError(f"Gaussian fit of the mean profile failed ({exc})") from exc
    if not (A > 0 and beta > 0):
        raise ProfileError(f"Gaussian fit gave a non-dimple (A={A:.3g} nm, beta={beta:.3g})")
    on_bound = any(np.isclose(v, b, rtol=1e-6, atol=0.0) for v, b in
                   zip((A, beta, B, A, beta, B), (*lower, *upper), strict=True) if b != 0.0)
    rms = float(np.sqrt(np.mean((_gaussian_model(r, A, beta, B) - w) ** 2)))
    return MeanProfile(r_nm=r, w_nm=w, A_nm=float(A), beta_per_nm2=float(beta), B_nm=float(B),
                       fit_rms_nm=rms, halves=tuple(halves), mean_depth_nm=mean_depth,
                       skipped=tuple(skipped),
                       status=Status.STOPPED if on_bound else Status.CONVERGED,
                       elapsed_s=time.perf_counter() - t0)


def psi_polynomial_shape(shape: GaussianShape, mean: MeanProfile | None = None,
                         r_fit_max_nm: float = PSI_FIT_MAX_NM) -> PsiPolynomialShape:
    """The psi(s) polynomial fitted to the mean profile (B removed), or to ``shape`` sampled on
    0..r_fit_max when there is no traced data, as a Shape with ``shape`` beyond its range."""
    if mean is not None:
        r, w = mean.r_nm, mean.w_nm - mean.B_nm
    else:
        r = np.linspace(0.0, r_fit_max_nm, 200)
        w = shape(r)
    poly = fit_psi_polynomial(r, w, r_fit_max_nm=r_fit_max_nm)
    return PsiPolynomialShape(poly, shape, float(w[0]))
