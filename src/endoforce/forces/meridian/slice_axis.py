"""The axis in space of a site traced in stacked parallel slices (docs/model.md §12.1 "Stacked
slices").

The 3-D fit of masks and meshes (:func:`~endoforce.forces.meridian.axis.fit_site_axis`) starts
from the far-field plane of all points and compares azimuthal sectors. Neither suits slices: a
stack is thin across its slices (its least-variance direction is the slices' normal, not the
membrane's), and its points cover the azimuths very unevenly. Here the first guess comes from
the contours themselves, and the fit asks what a surface of revolution implies for slices:

- **First guess**: the axis lies in the slices (they are drawn to show the pit), across each
  contour's chord toward its far field, the mean over contours of that in-plane direction; it
  passes through the deepest point of the deepest contour.
- **Fit**: two tilts and two coordinates of the axis's point, by Nelder-Mead, minimising the
  distance of every contour's points on the meridian plane (rho, h) to the other contours'
  points there (resampled every :data:`STEP_NM` of their own arc length, distances capped at
  :data:`~endoforce.forces.meridian.axis.DISTANCE_CAP_NM`). On the right axis every slice,
  through it or not, falls on one meridian curve.

Its minimum is the site's **asymmetry** (rms, nm): how far the slices disagree on one meridian,
for :func:`~endoforce.forces.meridian.quality.quality` beside the tracing's own scatter.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from endoforce.forces.meridian.axis import (
    DISTANCE_CAP_NM,
    MAX_SITE_TILT_RAD,
    SiteAxis,
    _cylindrical,
    _frame,
    _side_distances,
)
from endoforce.forces.meridian.halves import END_FRACTION

#: Most Nelder-Mead searches of the axis, each from the last one's best (:func:`fit_slice_axis`).
RESTARTS = 3


def _chord_guess(contours: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, int]:
    """First guess (module docstring): the axis direction toward the far field, the pole and
    the deepest contour (the reference of the fit)."""
    dirs, deepest = [], (-1.0, None, -1)
    for i, c in enumerate(contours):
        m = max(2, int(END_FRACTION * len(c)))
        a, b = c[:m].mean(axis=0), c[-m:].mean(axis=0)
        chord = b - a
        chord /= max(np.linalg.norm(chord), 1e-12)
        off = c - a
        off -= np.outer(off @ chord, chord)  # each point's offset from the chord's line
        d = np.linalg.norm(off, axis=1)
        k = int(np.argmax(d))
        if d[k] > 0:
            dirs.append(-off[k])
        if d[k] > deepest[0]:
            deepest = (float(d[k]), c[k], i)
    if not dirs or deepest[1] is None:
        raise ValueError("no contour departs from its chord: no invagination to find an axis of")
    n = np.sum(dirs, axis=0)  # deeper contours weigh more (their offset's length)
    return n / np.linalg.norm(n), np.asarray(deepest[1], float), deepest[2]


def _mismatch(contours: tuple[np.ndarray, ...], ref: int, origin: np.ndarray, n: np.ndarray,
              e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
    """Capped distances on the meridian plane: every other contour's points to the reference
    contour's polyline, and the reference's two halves to each other."""
    own = contours[ref]
    others = np.concatenate([c for i, c in enumerate(contours) if i != ref] or [own[:0]])
    rho, h, _ = _cylindrical(np.concatenate([own, others]), origin, n, e1, e2)
    rz = np.column_stack([rho, h])
    curve, rest = rz[:len(own)], rz[len(own):]
    k = int(np.argmin(curve[:, 0]))
    left, right = curve[k::-1], curve[k:]
    return np.concatenate([_side_distances(rest, curve, polyline=True),
                           _side_distances(left, right, polyline=True),
                           _side_distances(right, left, polyline=True)])


def fit_slice_axis(contours: tuple[np.ndarray, ...]) -> SiteAxis:
    """The axis in space on which a site's stacked slices fall on one meridian (module
    docstring); its origin on the far-field level (the median height of the contours' end
    regions along it)."""
    if len(contours) < 2:
        raise ValueError(f"stacked slices need at least 2 contours to fit an axis, got "
                         f"{len(contours)}")
    n0, pole, ref = _chord_guess(contours)
    # sector 0 across the axis in the slices' common plane
    centred = np.concatenate([c - c.mean(axis=0) for c in contours])
    normal = np.linalg.svd(centred, full_matrices=False)[2][2]
    e1, e2 = _frame(n0, np.cross(normal, n0))
    depth = float(np.max([np.ptp(c @ n0) for c in contours]))

    def axis_of(t: np.ndarray) -> tuple[np.ndarray, ...]:
        n = n0 + t[0] * e1 + t[1] * e2
        n /= np.linalg.norm(n)
        f1, f2 = _frame(n, e1)
        return pole + t[2] * e1 + t[3] * e2, n, f1, f2

    def cost(t: np.ndarray) -> float:
        if np.hypot(t[0], t[1]) > np.tan(MAX_SITE_TILT_RAD):
            return DISTANCE_CAP_NM**2 * 2.0
        d = _mismatch(contours, ref, *axis_of(t))
        return float(np.mean(d * d))

    scale = max(0.05 * depth, 1.0)
    t, best = np.zeros(4), np.inf
    # restarted with a fresh simplex until a restart gains nothing: the capped distances make
    # the landscape rough, and one search stalls on a tilted axis (8 degrees off at 20)
    for _ in range(RESTARTS):
        simplex = t + np.vstack([np.zeros(4), np.diag([0.05, 0.05, scale, scale])])
        res = minimize(cost, t, method="Nelder-Mead",
                       options={"initial_simplex": simplex, "xatol": 1e-3, "fatol": 1e-5,
                                "maxiter": 600})
        if not res.fun < best - 1e-6 * max(best, 1e-12) and np.isfinite(best):
            break
        t, best = res.x, float(res.fun)
    origin, n, f1, f2 = axis_of(t)
    ends = np.concatenate([c[np.r_[0:m, len(c) - m:len(c)]] for c in contours
                           for m in [max(2, int(END_FRACTION * len(c)))]])
    origin = origin + float(np.median((ends - origin) @ n)) * n
    d = _mismatch(contours, ref, origin, n, f1, f2)
    return SiteAxis(origin, n, f1, f2, float(np.sqrt(np.mean(d * d))),
                    float(np.arccos(np.clip(n @ n0, -1.0, 1.0))))
