"""The symmetry axis of a site from all of its data, and how far one meridian describes it
(docs/model.md §12.1 "The axis and the quality of the fit").

A traced site is not an ideal meridian: it is tilted in the slice, slices miss the axis, the two
sides differ. The axis is therefore a fitted unknown, chosen so that the sides coincide:

- **One contour** (a 2-D slice through the site, :func:`fit_contour_axis`): the axis is a line in
  the slice, its position x0 and tilt theta. Rotated by theta about (x0, pole), the contour's
  points at x < x0 and at x > x0 are two curves in (rho, zeta) = (|x - x0|, z'); the fit
  minimises their mean squared distance (each point to the other side's nearest point) over the
  radii both sides reach.
- **3-D points** (stacked slices, whose slice coordinate is the third dimension; a segmentation
  mask; a surface mesh; :func:`fit_site_axis`): the axis is a line in space, two tilt angles and
  two coordinates of its point on the far-field plane. Every point of a surface of revolution has
  (rho, zeta) on one meridian; the points are cut into :data:`N_SECTORS` sectors of azimuth, and
  the fit minimises the distance of each sector's points to the opposite sector's and to those a
  quarter turn away.

Both are Nelder-Mead searches over a distance that is piecewise smooth (nearest neighbours on
polylines resampled every :data:`RESAMPLE_NM`), capped at :data:`DISTANCE_CAP_NM` so that an end
traced on one side only does not pull the axis. The minimum is reported as the site's
**asymmetry** (rms distance between the sides), beside the tracing's own **scatter**
(:func:`scatter_nm`): one axisymmetric meridian describes a site whose sides agree to within the
scatter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Polylines are resampled at this arc-length step before the sides are compared, nm.
RESAMPLE_NM = 0.5
#: A point farther than this from the other side counts as this far (an end traced on one side
#: only, a stray point), nm.
DISTANCE_CAP_NM = 10.0
#: Azimuthal sectors of a 3-D fit (opposite sectors are compared; the meridian fit gets one
#: half per sector).
N_SECTORS = 8
#: The 3-D fit compares at most this many points (a seeded subsample): the axis has 4 unknowns.
MAX_AXIS_POINTS = 12_000
#: Largest tilt of an axis from its first guess, rad (20 degrees in a slice, 45 in space):
#: beyond it the "axis" is a different site or a wrong orientation.
MAX_TILT_RAD = np.radians(20.0)
MAX_SITE_TILT_RAD = np.pi / 4
#: A tilt is kept when it brings a contour's sides closer by more than this many times the
#: tracing's scatter (rms, nm), which is taken as at least SCATTER_FLOOR_NM: below it a
#: tomogram does not resolve the membrane.
TILT_GAIN = 1.0
SCATTER_FLOOR_NM = 0.5
#: A contour is resampled at this step for its axis fit (the polyline distance is exact between
#: the points), nm.
CONTOUR_RESAMPLE_NM = 2.0
#: The sides are compared out to this quantile of the radius each side reaches.
COMMON_RADIUS_QUANTILE = 0.98


# ---------------------------------------------------------------- the tracing's own scatter


def scatter_nm(x: np.ndarray, z: np.ndarray) -> float:
    """Noise of a traced polyline's points, nm, from the points themselves: the distance of each
    point from the chord of its two neighbours, d_i, has variance sigma^2 (1 + t^2 + (1-t)^2)
    for independent noise sigma on every point (t the point's fraction along the chord), and
    only O(kappa h^2 / 8) from the membrane's own curvature (h the spacing). Robust: the median
    of |d_i| / sqrt(1 + t^2 + (1-t)^2), over the normal's median absolute deviation factor."""
    p = np.column_stack([np.asarray(x, float), np.asarray(z, float)])
    if len(p) < 3:
        return float("nan")
    a, b, c = p[:-2], p[1:-1], p[2:]
    chord = c - a
    length = np.hypot(chord[:, 0], chord[:, 1])
    ok = length > 0
    if not np.any(ok):
        return float("nan")
    a, b, chord, length = a[ok], b[ok], chord[ok], length[ok]
    rel = b - a
    d = np.abs(rel[:, 0] * chord[:, 1] - rel[:, 1] * chord[:, 0]) / length
    t = np.clip(np.einsum("ij,ij->i", rel, chord) / length**2, 0.0, 1.0)
    norm = np.sqrt(1.0 + t * t + (1.0 - t) ** 2)
    return float(np.median(d / norm) / 0.6745)


def resample(x: np.ndarray, z: np.ndarray, step_nm: float = RESAMPLE_NM
             ) -> tuple[np.ndarray, np.ndarray]:
    """The polyline (x, z) at points every ``step_nm`` of its arc length (ends kept)."""
    x, z = np.asarray(x, float), np.asarray(z, float)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(z)))])
    keep = np.concatenate([[True], np.diff(s) > 0])
    s, x, z = s[keep], x[keep], z[keep]
    if s[-1] <= step_nm:
        return x, z
    t = np.linspace(0.0, s[-1], int(np.ceil(s[-1] / step_nm)) + 1)
    return np.interp(t, s, x), np.interp(t, s, z)


def _side_distances(a: np.ndarray, b: np.ndarray, *, polyline: bool = False) -> np.ndarray:
    """Capped distance of each point of ``a`` to the other side ``b`` (rows (rho, zeta)), both
    cut to the radii both reach: to its nearest point, or with ``polyline`` (``b`` in tracing
    order) to the nearer of the two segments at that point (smooth in the axis, so a clean
    tracing's axis is found to ~1e-6 nm instead of the point spacing)."""
    if len(a) == 0 or len(b) == 0:
        return np.empty(0)
    limit = min(np.quantile(a[:, 0], COMMON_RADIUS_QUANTILE),
                np.quantile(b[:, 0], COMMON_RADIUS_QUANTILE))
    a, b = a[a[:, 0] <= limit], b[b[:, 0] <= limit]
    d = polyline_distance_nm(a, b, cap_nm=DISTANCE_CAP_NM, polyline=polyline)
    return np.minimum(d, DISTANCE_CAP_NM)


def polyline_distance_nm(a: np.ndarray, b: np.ndarray, *, cap_nm: float = np.inf,
                         polyline: bool = True) -> np.ndarray:
    """Distance of each point of ``a`` to the curve ``b`` (rows (r, z), ``b`` in curve order),
    nm: to ``b``'s nearest vertex, or with ``polyline`` to the nearer of the two segments at
    it (exact when ``b`` is resampled finer than its curvature radius); inf for a point whose
    nearest vertex is farther than ``cap_nm``."""
    if len(a) == 0 or len(b) == 0:
        return np.empty(0)
    from scipy.spatial import cKDTree  # scipy on use: results unpickle without it

    d, j = cKDTree(b).query(a, distance_upper_bound=cap_nm)
    if polyline and len(b) > 1:
        hit = np.isfinite(d)
        jj = j[hit]
        best = d[hit]
        for lo in (np.maximum(jj - 1, 0), np.minimum(jj, len(b) - 2)):
            p0, seg = b[lo], b[lo + 1] - b[lo]
            length2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-30)
            t = np.clip(np.einsum("ij,ij->i", a[hit] - p0, seg) / length2, 0.0, 1.0)
            foot = p0 + t[:, None] * seg
            best = np.minimum(best, np.hypot(*(a[hit] - foot).T))
        d[hit] = best
    return d


# ---------------------------------------------------------------- one contour


@dataclass(frozen=True)
class ContourAxis:
    """The symmetry axis of one traced contour in its slice (module docstring).

    Attributes
    ----------
    x_axis_nm : the axis's position along the contour's chord, nm.
    tilt_rad : the angle by which the contour is turned (about (x_axis_nm, z_pivot_nm)) to make
        its axis vertical, rad.
    z_pivot_nm : height of the pivot (the deepest point of the first guess), nm.
    asymmetry_nm : rms distance between the two sides after the fit, nm.
    scatter_nm : the tracing's own point scatter (:func:`scatter_nm`), nm.
    """

    x_axis_nm: float
    tilt_rad: float
    z_pivot_nm: float
    asymmetry_nm: float
    scatter_nm: float

    def apply(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The contour in the axis frame: turned by the tilt, the axis at x = 0."""
        return _turn(np.asarray(x, float), np.asarray(z, float), self.x_axis_nm,
                     self.z_pivot_nm, self.tilt_rad)


def _turn(x: np.ndarray, z: np.ndarray, x0: float, z0: float,
          theta: float) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(theta), np.sin(theta)
    dx, dz = x - x0, z - z0
    return c * dx + s * dz, -s * dx + c * dz + z0


def _contour_mismatch(x: np.ndarray, z: np.ndarray, x0: float, z0: float,
                      theta: float) -> np.ndarray:
    u, v = _turn(x, z, x0, z0, theta)
    left = np.column_stack([-u[u < 0], v[u < 0]])
    right = np.column_stack([u[u > 0], v[u > 0]])
    return np.concatenate([_side_distances(left, right, polyline=True),
                           _side_distances(right, left, polyline=True)])


def fit_contour_axis(x: np.ndarray, z: np.ndarray, x_guess_nm: float,
                     z_pivot_nm: float, *, fit_tilt: bool = True) -> ContourAxis:
    """The axis (position and tilt) that makes the two sides of one contour coincide (module
    docstring), from a first guess of its position; ``fit_tilt=False`` keeps it vertical.

    The vertical axis's best position comes first (a bounded scalar search), for the asymmetry;
    a tilt is kept only when it brings the sides closer by more than :data:`TILT_GAIN` times the
    tracing's scatter (at least :data:`SCATTER_FLOOR_NM`), with its fitted position. Otherwise
    the axis stays vertical at the first guess, whose shift the meridian's fit refines, so a
    symmetric contour keeps the halves it had, and off-axis slices, whose sides differ whatever
    the tilt, are not turned to hide it.
    """
    from scipy.optimize import minimize, minimize_scalar

    xr, zr = resample(x, z, CONTOUR_RESAMPLE_NM)
    scale = max(float(np.ptp(xr)), 1.0)
    noise = scatter_nm(x, z)
    floor = max(noise, SCATTER_FLOOR_NM) if np.isfinite(noise) else SCATTER_FLOOR_NM
    vertical = _contour_mismatch(xr, zr, x_guess_nm, z_pivot_nm, 0.0).size

    def cost(x0: float, tilt: float) -> float:
        if abs(tilt) > MAX_TILT_RAD:
            return DISTANCE_CAP_NM**2 * (1.0 + abs(tilt))
        d = _contour_mismatch(xr, zr, x0, z_pivot_nm, tilt)
        if not d.size:
            return DISTANCE_CAP_NM**2
        # an axis that makes the sides agree by comparing less of them is not better: the
        # points no longer compared count as unmatched
        lost = max(0.0, 1.0 - d.size / max(vertical, 1))
        return float(np.mean(d * d)) + DISTANCE_CAP_NM**2 * lost

    reach = 0.05 * scale + 5.0
    x0 = float(minimize_scalar(lambda v: cost(v, 0.0), bounds=(x_guess_nm - reach,
                                                              x_guess_nm + reach),
                               method="bounded", options={"xatol": 1e-4}).x)
    asym = _rms(_contour_mismatch(xr, zr, x0, z_pivot_nm, 0.0))
    # sides that already agree to about their scatter have nothing a tilt could gain
    if fit_tilt and asym > (1.0 + TILT_GAIN) * floor:
        simplex = np.array([[x0, 0.0], [x0 + 0.02 * scale, 0.0], [x0, 0.05]])
        res = minimize(lambda t: cost(t[0], t[1]), simplex[0], method="Nelder-Mead",
                       options={"initial_simplex": simplex, "xatol": 2e-3, "fatol": 1e-5,
                                "maxiter": 200})
        tilted = _rms(_contour_mismatch(xr, zr, res.x[0], z_pivot_nm, res.x[1]))
        if abs(res.x[1]) <= MAX_TILT_RAD and asym - tilted > TILT_GAIN * floor:
            return ContourAxis(float(res.x[0]), float(res.x[1]), z_pivot_nm, tilted, noise)
    # A vertical axis keeps its first guess's position: the meridian's fit refines each
    # contour's axis shift jointly with the curve (a better estimate than the sides' distance),
    # and it converges from there (a clean Omega moved by 0.17 nm by this search ran 100 steps
    # to a pole 43 % too deep). The asymmetry is the sides' distance at the best position.
    return ContourAxis(x_guess_nm, 0.0, z_pivot_nm, asym, noise)


def _rms(d: np.ndarray) -> float:
    return float(np.sqrt(np.mean(d * d))) if d.size else float("nan")


# ---------------------------------------------------------------- 3-D points


@dataclass(frozen=True)
class SiteAxis:
    """The symmetry axis of a site in space (module docstring).

    Attributes
    ----------
    origin_nm : the axis's point on the far-field plane, nm (3,).
    direction : unit vector along the axis, out of the invagination toward the far field (+zeta).
    e1, e2 : unit vectors across the axis (sector 0 is centred on e1).
    asymmetry_nm : rms distance between opposite sectors and sectors a quarter turn apart
        after the fit, nm.
    tilt_rad : angle between the axis and the normal of the far-field plane first fitted, rad.
    """

    origin_nm: np.ndarray
    direction: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    asymmetry_nm: float
    tilt_rad: float

    def coordinates(self, xyz_nm: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rho, zeta, phi) of points: distance from the axis, height above the far-field
        plane along it, azimuth from e1 (rad, in [0, 2 pi))."""
        return _cylindrical(np.asarray(xyz_nm, float), self.origin_nm, self.direction,
                            self.e1, self.e2)

    def sectors(self, phi: np.ndarray, n: int = N_SECTORS) -> np.ndarray:
        """Sector index of each azimuth (sector k centred on k 2 pi / n)."""
        return np.floor(np.mod(phi + np.pi / n, 2 * np.pi) / (2 * np.pi / n)).astype(int) % n


def _frame(n: np.ndarray, hint: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e1 = hint - (hint @ n) * n
    if np.linalg.norm(e1) < 1e-9:
        e1 = np.eye(3)[int(np.argmin(np.abs(n)))]
        e1 = e1 - (e1 @ n) * n
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


def _cylindrical(p: np.ndarray, origin: np.ndarray, n: np.ndarray, e1: np.ndarray,
                 e2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = p - origin
    zeta = d @ n
    a, b = d @ e1, d @ e2
    return np.hypot(a, b), zeta, np.mod(np.arctan2(b, a), 2 * np.pi)


def far_field_plane(xyz_nm: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The far-field plane of a site's points: (a point on it, its unit normal toward the side
    away from the invagination, each point's height above it). A plane through all points,
    refitted twice to the points within three median absolute deviations of it (the far field
    outnumbers the invagination in any tracing that shows where the membrane is flat)."""
    p = np.asarray(xyz_nm, float)
    keep = np.ones(len(p), bool)
    for _ in range(3):
        centre = p[keep].mean(axis=0)
        _, _, vt = np.linalg.svd(p[keep] - centre, full_matrices=False)
        n = vt[2]
        h = (p - centre) @ n
        mad = float(np.median(np.abs(h[keep] - np.median(h[keep]))))
        new = np.abs(h - np.median(h[keep])) <= 3.0 * max(mad, 1e-9) / 0.6745
        if new.sum() < 10 or np.array_equal(new, keep):
            break
        keep = new
    far = float(np.median(h[keep]))
    centre = centre + far * n
    h = h - far
    # the invagination lies on the side of the points farthest off the plane
    if h[int(np.argmax(np.abs(h)))] > 0:
        n, h = -n, -h
    return centre, n, h


def fit_site_axis(xyz_nm: np.ndarray, *, area_nm2: np.ndarray | None = None,
                  seed: int = 0) -> SiteAxis:
    """The axis in space that makes opposite azimuthal sectors of a site's points coincide
    (module docstring); from the far-field plane's normal through the invagination's deepest
    part as the first guess. ``area_nm2``: the area each point stands for (a mesh's vertices
    are denser where its meridian is finely sampled); the fit works on a seeded draw of at most
    :data:`MAX_AXIS_POINTS` points with probability in proportion to it, so that each part of
    the membrane counts by its area, not by its number of points."""
    from scipy.optimize import minimize

    p = np.asarray(xyz_nm, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 20:
        raise ValueError(f"a 3-D axis fit needs at least 20 points (N, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("3-D points contain NaN or infinite coordinates")
    rng = np.random.default_rng(seed)
    if area_nm2 is not None or len(p) > MAX_AXIS_POINTS:
        w = None if area_nm2 is None else np.clip(np.asarray(area_nm2, float), 0.0, None)
        prob = None if w is None or not w.sum() > 0 else w / w.sum()
        p = p[rng.choice(len(p), min(len(p), MAX_AXIS_POINTS), replace=prob is not None,
                         p=prob)]
    centre, n0, h = far_field_plane(p)
    depth = float(-np.min(h))
    if not depth > 0:
        raise ValueError("no invagination: every point lies on the far-field plane")
    deep = h <= -0.8 * depth
    lateral = p[deep] - centre
    lateral -= np.outer(lateral @ n0, n0)
    origin0 = centre + lateral.mean(axis=0)
    inplane = p - centre
    inplane -= np.outer(inplane @ n0, n0)
    _, _, vt = np.linalg.svd(inplane - inplane.mean(axis=0), full_matrices=False)
    e1, e2 = _frame(n0, vt[0])
    q = p
    half = N_SECTORS // 2

    def axis_of(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        n = n0 + theta[0] * e1 + theta[1] * e2
        n /= np.linalg.norm(n)
        f1, f2 = _frame(n, e1)
        return origin0 + theta[2] * e1 + theta[3] * e2, n, f1, f2

    def mismatch(theta: np.ndarray) -> np.ndarray:
        origin, n, f1, f2 = axis_of(theta)
        rho, zeta, phi = _cylindrical(q, origin, n, f1, f2)
        sector = np.floor(np.mod(phi + np.pi / N_SECTORS, 2 * np.pi)
                          / (2 * np.pi / N_SECTORS)).astype(int) % N_SECTORS
        pts = np.column_stack([rho, zeta])
        # opposite sectors (the axis's position and tilt) and a quarter turn apart (a site
        # squashed across the axis is symmetric through it but not a surface of revolution)
        pairs = [(k, k + half) for k in range(half)] + [(k, (k + half // 2) % N_SECTORS)
                                                        for k in range(N_SECTORS)]
        parts = [np.concatenate([_side_distances(pts[sector == a], pts[sector == b]),
                                 _side_distances(pts[sector == b], pts[sector == a])])
                 for a, b in pairs]
        return np.concatenate(parts)

    def cost(theta: np.ndarray) -> float:
        if np.hypot(theta[0], theta[1]) > np.tan(MAX_SITE_TILT_RAD):
            return DISTANCE_CAP_NM**2 * 2.0
        d = mismatch(theta)
        return float(np.mean(d * d)) if d.size else DISTANCE_CAP_NM**2
    scale = max(0.05 * depth, 1.0)
    start = np.zeros(4)
    simplex = np.vstack([start, np.diag([0.05, 0.05, scale, scale])])
    res = minimize(cost, start, method="Nelder-Mead",
                   options={"initial_simplex": simplex, "xatol": 1e-3, "fatol": 1e-5,
                            "maxiter": 600})
    origin, n, f1, f2 = axis_of(res.x)
    # the far-field plane's level along the new axis: the median height of the far field
    rho, zeta, _ = _cylindrical(p, origin, n, f1, f2)
    far = np.abs(h) <= max(0.05 * depth, 1.0)
    origin = origin + float(np.median(zeta[far])) * n if np.any(far) else origin
    d = mismatch(res.x)
    return SiteAxis(origin, n, f1, f2, float(np.sqrt(np.mean(d * d))) if d.size else np.nan,
                    float(np.arccos(np.clip(n @ n0, -1.0, 1.0))))
