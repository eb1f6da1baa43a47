"""Known-answer 3D inputs: a meridian revolved about a tilted, shifted axis, as a triangle mesh
or a voxelised membrane mask (docs/surfaces.md, "Known-answer data").

The meridian r(s), z(s) is given in the site's own frame: the membrane is its surface of
revolution about the z axis, z negative into the cell, the far field flat at z = 0
(docs/model.md §0, §12). A :class:`SitePose` places that frame in the tomogram: world = axis
point + R local, with R turning e_z onto the axis direction. Pure: the arrays are returned, and
``endoforce.app.surface_files`` writes them as the MRC and mesh files that
:mod:`endoforce.forces.surfaces` reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Below this radius (nm) a meridian point is on the axis: one vertex, not a ring.
ON_AXIS_NM = 1e-9
#: The mask's distance test uses the meridian resampled this much finer than the smaller of
#: the voxel and the thickness: the distance to the resampled points is then within
#: (spacing/2)^2 / (2 d) of the distance to the curve.
MASK_RESAMPLING = 16
#: Query points handled at once by the brute-force distance (memory ~ chunk x segments x 8 B).
DISTANCE_CHUNK = 4096


def _checked_meridian(r_nm, z_nm) -> tuple[np.ndarray, np.ndarray]:
    r = np.asarray(r_nm, dtype=float)
    z = np.asarray(z_nm, dtype=float)
    if r.ndim != 1 or r.shape != z.shape or r.size < 2:
        raise ValueError(f"r_nm and z_nm must be 1-D arrays of one length >= 2, got shapes "
                         f"{r.shape} and {z.shape}")
    if not (np.isfinite(r).all() and np.isfinite(z).all()):
        raise ValueError("r_nm and z_nm must be finite")
    if (r < 0).any():
        raise ValueError(f"r_nm must be >= 0 (a radius), got min {r.min():.3g}")
    return r, z


def u_pit_meridian(depth_nm: float = 100.0, radius_nm: float = 20.0,
                   shoulder_nm: float = 20.0, far_nm: float = 100.0,
                   spacing_nm: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """The meridian of a U-shaped pit, from the pole outward, points ``spacing_nm`` apart in arc
    length: a hemispherical cap of radius ``radius_nm`` at z = -depth, a tube of that radius,
    a quarter-circle shoulder of radius ``shoulder_nm`` turning the tube into the flat far field
    z = 0, which runs out to r = ``far_nm``. Tangent-continuous; needs
    depth >= radius + shoulder (the tube's length) and far >= radius + shoulder.

    Returns
    -------
    r_nm, z_nm : the meridian, nm; r_nm[0] = 0 (the pole), z_nm[-1] = 0.
    """
    for name, value in (("depth_nm", depth_nm), ("radius_nm", radius_nm),
                        ("shoulder_nm", shoulder_nm), ("spacing_nm", spacing_nm)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value!r}")
    tube_nm = depth_nm - radius_nm - shoulder_nm
    flat_nm = far_nm - radius_nm - shoulder_nm
    if tube_nm < 0 or flat_nm < 0:
        raise ValueError(f"need depth_nm and far_nm >= radius_nm + shoulder_nm = "
                         f"{radius_nm + shoulder_nm:g}, got {depth_nm:g} and {far_nm:g}")
    ends = np.cumsum([0.0, 0.5 * np.pi * radius_nm, tube_nm, 0.5 * np.pi * shoulder_nm,
                      flat_nm])
    s = np.linspace(0.0, ends[-1], int(np.ceil(ends[-1] / spacing_nm)) + 1)
    piece = np.clip(np.searchsorted(ends, s, side="right") - 1, 0, 3)
    u = s - ends[piece]
    theta = u / radius_nm                    # cap: angle from the pole
    alpha = np.pi - u / shoulder_nm          # shoulder: angle about its centre
    r = np.choose(piece, [radius_nm * np.sin(theta), np.full_like(s, radius_nm),
                          radius_nm + shoulder_nm + shoulder_nm * np.cos(alpha),
                          radius_nm + shoulder_nm + u])
    z = np.choose(piece, [-depth_nm + radius_nm * (1.0 - np.cos(theta)),
                          -depth_nm + radius_nm + u,
                          -shoulder_nm + shoulder_nm * np.sin(alpha), np.zeros_like(s)])
    return r, z


@dataclass(frozen=True)
class SitePose:
    """Where a site's frame sits in the tomogram: world = ``axis_point_nm`` + ``rotation`` @
    local, local being the meridian's frame (axis along e_z, far field at z = 0).

    Attributes
    ----------
    axis_point_nm : the point of the axis at the far-field level (local origin), world nm, (3,).
    rotation : proper rotation (3, 3); its third column is the axis direction in the world.
    """

    axis_point_nm: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    @classmethod
    def tilted(cls, axis_point_nm=(0.0, 0.0, 0.0), tilt_deg: float = 0.0,
               azimuth_deg: float = 0.0) -> SitePose:
        """The axis tilted by ``tilt_deg`` from the world z axis toward the azimuth
        ``azimuth_deg`` (from x toward y): direction (sin t cos a, sin t sin a, cos t); the
        rotation turns e_z onto it about the horizontal axis perpendicular to both."""
        t, a = np.radians(tilt_deg), np.radians(azimuth_deg)
        k = np.array([-np.sin(a), np.cos(a), 0.0])
        cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        rotation = np.cos(t) * np.eye(3) + np.sin(t) * cross + (1 - np.cos(t)) * np.outer(k, k)
        return cls(np.asarray(axis_point_nm, dtype=float), rotation)

    @property
    def axis_direction(self) -> np.ndarray:
        return self.rotation[:, 2]

    def to_world(self, xyz_local_nm: np.ndarray) -> np.ndarray:
        return self.axis_point_nm + np.asarray(xyz_local_nm, dtype=float) @ self.rotation.T

    def to_local(self, xyz_world_nm: np.ndarray) -> np.ndarray:
        return (np.asarray(xyz_world_nm, dtype=float) - self.axis_point_nm) @ self.rotation


@dataclass(frozen=True)
class SurfaceMesh:
    """A triangle mesh: ``points_nm`` (N, 3) world nm, ``triangles`` (M, 3) vertex indices."""

    points_nm: np.ndarray
    triangles: np.ndarray


@dataclass(frozen=True)
class SyntheticMask:
    """A membrane mask: ``volume_zyx`` (nz, ny, nx) uint8, 1 on the membrane (numpy's order of
    an MRC volume); the centre of voxel (k, j, i) is at ``origin_nm`` + ``voxel_nm`` (i, j, k)
    in world nm (x, y, z)."""

    volume_zyx: np.ndarray
    voxel_nm: float
    origin_nm: np.ndarray


def revolved_mesh(r_nm, z_nm, *, n_phi: int = 64, pose: SitePose | None = None) -> SurfaceMesh:
    """The surface of revolution of the meridian (r_nm, z_nm) as triangles: a ring of ``n_phi``
    vertices per meridian point (one vertex where r = 0), neighbouring rings joined by two
    triangles per quad (a fan at an axis vertex), placed by ``pose``. Every vertex lies exactly
    on the surface."""
    r, z = _checked_meridian(r_nm, z_nm)
    if n_phi < 3:
        raise ValueError(f"n_phi must be >= 3, got {n_phi}")
    phi = 2.0 * np.pi * np.arange(n_phi) / n_phi
    points, starts = [], []
    count = 0
    for ri, zi in zip(r, z, strict=True):
        starts.append(count)
        if ri <= ON_AXIS_NM:
            points.append([[0.0, 0.0, zi]])
            count += 1
        else:
            points.append(np.column_stack([ri * np.cos(phi), ri * np.sin(phi),
                                           np.full(n_phi, zi)]))
            count += n_phi
    j = np.arange(n_phi)
    jn = (j + 1) % n_phi
    triangles = []
    for k in range(r.size - 1):
        a, b = starts[k], starts[k + 1]
        axis_a, axis_b = r[k] <= ON_AXIS_NM, r[k + 1] <= ON_AXIS_NM
        if axis_a and axis_b:
            continue
        if axis_a:
            triangles.append(np.column_stack([np.full(n_phi, a), b + j, b + jn]))
        elif axis_b:
            triangles.append(np.column_stack([a + j, np.full(n_phi, b), a + jn]))
        else:
            triangles.append(np.column_stack([a + j, b + j, b + jn]))
            triangles.append(np.column_stack([a + j, b + jn, a + jn]))
    xyz = np.concatenate(points)
    pose = pose or SitePose()
    return SurfaceMesh(pose.to_world(xyz), np.concatenate(triangles).astype(np.int64))


def _resampled(r: np.ndarray, z: np.ndarray, spacing_nm: float) -> np.ndarray:
    """The meridian polyline resampled at ``spacing_nm`` or finer, every vertex kept, (K, 2)."""
    seg = np.hypot(np.diff(r), np.diff(z))
    pieces = [np.column_stack([r[:1], z[:1]])]
    for k in np.flatnonzero(seg > 0):
        t = np.arange(1, int(np.ceil(seg[k] / spacing_nm)) + 1) / np.ceil(seg[k] / spacing_nm)
        pieces.append(np.column_stack([r[k] + t * (r[k + 1] - r[k]),
                                       z[k] + t * (z[k + 1] - z[k])]))
    return np.concatenate(pieces)


def revolved_mask(r_nm, z_nm, *, voxel_nm: float, thickness_nm: float,
                  pose: SitePose | None = None, margin_nm: float | None = None) -> SyntheticMask:
    """The surface of revolution of (r_nm, z_nm), thickened to ``thickness_nm``, voxelised: a
    voxel is membrane when its centre lies within thickness/2 of the surface (the distance in
    the meridian's half-plane, which for a surface of revolution is the 3D distance). The box
    covers the surface with ``margin_nm`` to spare (default: thickness/2 + 2 voxels); its origin
    is a multiple of the voxel, generally not 0."""
    r, z = _checked_meridian(r_nm, z_nm)
    if not (voxel_nm > 0 and thickness_nm > 0):
        raise ValueError(f"voxel_nm and thickness_nm must be > 0, got {voxel_nm!r} and "
                         f"{thickness_nm!r}")
    from scipy.spatial import cKDTree

    pose = pose or SitePose()
    margin = 0.5 * thickness_nm + 2 * voxel_nm if margin_nm is None else margin_nm
    hull = revolved_mesh(r, z, n_phi=256, pose=pose).points_nm
    lo = np.floor((hull.min(axis=0) - margin) / voxel_nm) * voxel_nm
    shape_xyz = np.ceil((hull.max(axis=0) + margin - lo) / voxel_nm).astype(int) + 1
    tree = cKDTree(_resampled(r, z, min(voxel_nm, thickness_nm) / MASK_RESAMPLING))
    half = 0.5 * thickness_nm
    jj, ii = np.meshgrid(np.arange(shape_xyz[1]), np.arange(shape_xyz[0]), indexing="ij")
    plane = np.column_stack([ii.ravel(), jj.ravel()]) * voxel_nm + lo[:2]
    volume = np.zeros(shape_xyz[::-1], dtype=np.uint8)
    for k in range(shape_xyz[2]):
        world = np.column_stack([plane, np.full(len(plane), lo[2] + k * voxel_nm)])
        local = pose.to_local(world)
        d, _ = tree.query(np.column_stack([np.hypot(local[:, 0], local[:, 1]), local[:, 2]]),
                          distance_upper_bound=half + voxel_nm)
        volume[k] = (d <= half).reshape(shape_xyz[1], shape_xyz[0])
    return SyntheticMask(volume, float(voxel_nm), lo)


def meridian_distance_nm(rho_nm, z_nm, r_nm, zm_nm) -> np.ndarray:
    """Distance from the points (rho_nm, z_nm) of the meridian half-plane to the polyline
    (r_nm, zm_nm), exact (every segment tried; O(points x segments)): the distance of a 3D
    point to the surface of revolution, rho being its distance from the axis."""
    r, zm = _checked_meridian(r_nm, zm_nm)
    q = np.column_stack([np.ravel(rho_nm), np.ravel(z_nm)]).astype(float)
    a = np.column_stack([r[:-1], zm[:-1]])
    ab = np.column_stack([np.diff(r), np.diff(zm)])
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), np.finfo(float).tiny)
    out = np.empty(len(q))
    for start in range(0, len(q), DISTANCE_CHUNK):
        aq = q[start:start + DISTANCE_CHUNK, None, :] - a[None]
        t = np.clip(np.einsum("pij,ij->pi", aq, ab) / length2, 0.0, 1.0)
        gap = aq - t[..., None] * ab[None]
        out[start:start + DISTANCE_CHUNK] = np.sqrt(np.einsum("pij,pij->pi", gap, gap).min(1))
    return out.reshape(np.shape(rho_nm))


def sliced_contours(r_nm, z_nm, offsets_nm, *, tilt_deg: float = 0.0,
                    pose: SitePose | None = None, spacing_nm: float = 4.0,
                    noise_nm: float = 0.0, seed: int = 0) -> list[np.ndarray]:
    """The surface of revolution of a meridian cut by parallel planes, as a tomogram's stacked
    slices are traced (docs/surfaces.md, "Known-answer data"): in the site's frame the planes
    have the normal m = (0, cos t, sin t) (``tilt_deg`` = t: the axis leaves the slices' plane
    by t) and lie at m . (x - x_pole) = d for each offset d in ``offsets_nm`` (d = 0 through
    the pole). Each cut is the curve sin phi = (d' - m_z z) / (rho m_xy) over the meridian,
    traced from one far end through its point nearest the axis to the other, points every
    ``spacing_nm`` of its length, Gaussian noise ``noise_nm`` on each coordinate, placed by
    ``pose``.

    Returns
    -------
    list of (n, 3) arrays, world nm, one per offset that cuts the surface, in tracing order.

    Raises
    ------
    ValueError
        A plane cuts the surface in more than one curve (no single traced contour).
    """
    r, z = _checked_meridian(r_nm, z_nm)
    r, z = (np.interp(np.linspace(0, 1, 8 * r.size), np.linspace(0, 1, r.size), v)
            for v in (r, z))
    t = np.radians(tilt_deg)
    m_xy, m_z = np.cos(t), np.sin(t)
    rng = np.random.default_rng(seed)
    out = []
    for d in np.atleast_1d(np.asarray(offsets_nm, float)) + m_z * z[0]:
        with np.errstate(divide="ignore", invalid="ignore"):
            c = (d - m_z * z) / (r * m_xy)
        ok = np.abs(c) <= 1.0
        if ok.sum() < 2:
            continue
        if np.count_nonzero(np.diff(ok.astype(int)) == 1) + int(ok[0]) > 1:
            raise ValueError(f"the plane at offset {d - m_z * z[0]:g} nm cuts the surface in "
                             "more than one curve (a tube cut obliquely): use a smaller tilt or "
                             "offset")
        # phi measured from the plane's in-slice direction (the local y axis is m_xy's)
        a = np.arccos(c[ok])
        phi = np.concatenate([np.pi / 2 + a[::-1], np.pi / 2 - a])
        rr, zz = np.concatenate([r[ok][::-1], r[ok]]), np.concatenate([z[ok][::-1], z[ok]])
        pts = np.column_stack([rr * np.cos(phi), rr * np.sin(phi), zz])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        u = np.arange(rng.uniform(0.0, spacing_nm), s[-1], spacing_nm)
        curve = np.column_stack([np.interp(u, s, pts[:, k]) for k in range(3)])
        curve += noise_nm * rng.standard_normal(curve.shape)
        out.append(curve if pose is None else pose.to_world(curve))
    return out
