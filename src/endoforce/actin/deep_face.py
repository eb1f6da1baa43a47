"""The membrane face of the network at any depth, and the network's region (docs/model.md §12.9).

The face is the meridian r(s), z(s), psi(s) of the membrane (s the arc length from the pole,
z toward the cell wall, docs/model.md §12.1) from the pole to where it leaves the sphere of
radius R_A about the pole. The network lies on the **cytoplasm side**: opposite to the membrane
normal n = (-sin psi, cos psi), which points out of the cell. A point of the network is

    X = m(s) - d n(s),   d >= 0 its distance from the face, s its footpoint,

so on a flat membrane d = -z is the depth Z of docs/model.md §7 and s = R. Plain numpy (no
finite elements): :mod:`endoforce.actin.deep_mesh` meshes the region,
:mod:`endoforce.actin.deep_body` grows the network on it. The arrays come from any meridian
(``endoforce.forces`` makes them); this layer does not import it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial import cKDTree

#: Spacing of the dense face samples the footpoints are first found on, nm (then refined on
#: the chord between samples and by Newton on the curve).
FOOT_SPACING_NM = 0.05


@dataclass(frozen=True)
class DeepFace:
    """The network's face: the meridian from the pole to the R_A sphere (module docstring).

    Attributes
    ----------
    s_nm, r_nm, z_nm, psi : the meridian on its grid, truncated at the sphere (last point on
        it); s_nm[0] = 0 on the axis.
    R_A_nm : radius of the network's sphere about the pole (docs/model.md §7's hemisphere).
    """

    s_nm: np.ndarray
    r_nm: np.ndarray
    z_nm: np.ndarray
    psi: np.ndarray
    R_A_nm: float

    @classmethod
    def from_meridian(cls, s_nm, r_nm, z_nm, psi, R_A_nm: float) -> DeepFace:
        """The face of a meridian (arrays of ``forces.meridian.Meridian``), cut at the sphere.

        Raises ValueError when the meridian stays inside the sphere (its far field must reach
        R_A from the pole) or re-enters it after leaving (the region would not be one face's).
        """
        s, r, z, psi = (np.asarray(a, dtype=float) for a in (s_nm, r_nm, z_nm, psi))
        if not (s.shape == r.shape == z.shape == psi.shape) or s.ndim != 1 or s.size < 3:
            raise ValueError("s_nm, r_nm, z_nm, psi must be 1-D arrays of one length >= 3")
        if s[0] != 0.0 or np.any(np.diff(s) <= 0) or abs(r[0]) > 1e-9:
            raise ValueError("the meridian must start on the axis (s = 0, r = 0) and s increase")
        if not R_A_nm > 0:
            raise ValueError(f"R_A_nm={R_A_nm} must be positive")
        curve = CubicHermiteSpline(s, np.c_[r, z], np.c_[np.cos(psi), np.sin(psi)])
        dist = np.hypot(r, z - z[0])
        out = np.nonzero(dist >= R_A_nm)[0]
        if out.size == 0:
            raise ValueError(f"the meridian ends {dist[-1]:.1f} nm from its pole, inside the "
                             f"network's sphere R_A = {R_A_nm:g} nm: extend its far field")
        k = int(out[0])
        # the exit point between grid points k-1 and k, by bisection on the Hermite curve
        lo, hi = s[k - 1], s[k]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            rm, zm = curve(mid)
            lo, hi = (mid, hi) if np.hypot(rm, zm - z[0]) < R_A_nm else (lo, mid)
        s_exit = 0.5 * (lo + hi)
        if np.any(dist[k + 1:] < R_A_nm * (1 - 1e-9)):
            j = k + 1 + int(np.nonzero(dist[k + 1:] < R_A_nm)[0][0])
            raise ValueError(f"the meridian leaves the network's sphere at s = {s_exit:.1f} nm "
                             f"and re-enters it at s = {s[j]:.1f} nm: a region bounded by one "
                             f"face needs a smaller R_A")
        s_new = np.r_[s[:k], s_exit]
        rz = curve(s_new)
        psi_new = np.r_[psi[:k], np.interp(s_exit, s, np.unwrap(psi))]
        return cls(s_nm=s_new, r_nm=rz[:, 0], z_nm=rz[:, 1], psi=psi_new, R_A_nm=float(R_A_nm))

    @classmethod
    def flat(cls, R_A_nm: float, n: int = 201) -> DeepFace:
        """The flat membrane z = 0 from the axis to R_A: docs/model.md §7's face."""
        s = np.linspace(0.0, R_A_nm, n)
        return cls(s_nm=s, r_nm=s.copy(), z_nm=np.zeros(n), psi=np.zeros(n),
                   R_A_nm=float(R_A_nm))

    # ------------------------------------------------------------------ the curve
    @property
    def length_nm(self) -> float:
        return float(self.s_nm[-1])

    @property
    def pole_z_nm(self) -> float:
        return float(self.z_nm[0])

    @cached_property
    def _curve(self) -> CubicHermiteSpline:
        return CubicHermiteSpline(self.s_nm, np.c_[self.r_nm, self.z_nm],
                                  np.c_[np.cos(self.psi), np.sin(self.psi)])

    def position(self, s_nm) -> tuple[np.ndarray, np.ndarray]:
        """(r, z) of the face at arc length s (cubic Hermite through the grid), nm; beyond
        the far end (s > length) the face continued along its end tangent."""
        s = np.asarray(s_nm, dtype=float)
        L = self.length_nm
        rz = self._curve(np.clip(s, 0.0, L))
        past = np.maximum(s - L, 0.0)
        return (rz[..., 0] + past * np.cos(self.psi[-1]),
                rz[..., 1] + past * np.sin(self.psi[-1]))

    def normal(self, s_nm) -> tuple[np.ndarray, np.ndarray]:
        """The membrane normal n = (-sin psi, cos psi) at s (out of the cell, away from the
        network), from the curve's tangent."""
        d = self._curve(np.clip(np.asarray(s_nm, dtype=float), 0.0, self.length_nm), 1)
        norm = np.hypot(d[..., 0], d[..., 1])
        return -d[..., 1] / norm, d[..., 0] / norm

    def curvature_per_nm(self, s_nm) -> np.ndarray:
        """The meridional curvature kappa = dpsi/ds at s, from the curve (r' z'' - z' r'')/|m'|^3;
        0 beyond the far end (the straight continuation along the end tangent)."""
        s = np.asarray(s_nm, dtype=float)
        sc = np.clip(s, 0.0, self.length_nm)
        d1, d2 = self._curve(sc, 1), self._curve(sc, 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        kappa = cross / np.hypot(d1[..., 0], d1[..., 1]) ** 3
        return np.where(s > self.length_nm, 0.0, kappa)

    def area_radius_nm(self, s_nm) -> np.ndarray:
        """rho(s) = sqrt(A(s)/pi), A(s) = int_0^s 2 pi r ds the membrane area from the pole.

        The coordinate of the growth profile and of the fit (docs/model.md §12.9): 2 pi rho
        d rho = dA, so the disk integrals of docs/model.md §8 are area integrals along s, and
        rho = r on a flat membrane.
        """
        s = self._dense_s
        r, _ = self.position(s)
        area = np.r_[0.0, np.cumsum(np.pi * (r[1:] + r[:-1]) * np.diff(s))]
        sq = np.asarray(s_nm, dtype=float)
        past = np.maximum(sq - self.length_nm, 0.0)  # the end tangent's cone beyond the end
        extra = np.pi * past * (2 * r[-1] + past * np.cos(self.psi[-1]))
        return np.sqrt((np.interp(sq, s, area) + extra) / np.pi)

    def arc_length_at_area_radius(self, rho_nm) -> np.ndarray:
        """The inverse of :meth:`area_radius_nm` (rho increases with s)."""
        s = np.r_[self._dense_s, self.length_nm + np.linspace(0.0, self.R_A_nm, 2001)[1:]]
        return np.interp(np.asarray(rho_nm, dtype=float), self.area_radius_nm(s), s)

    @cached_property
    def _dense_s(self) -> np.ndarray:
        n = max(int(np.ceil(self.length_nm / FOOT_SPACING_NM)), 2) + 1
        return np.linspace(0.0, self.length_nm, n)

    @cached_property
    def _tree(self) -> tuple[cKDTree, np.ndarray, np.ndarray]:
        r, z = self.position(self._dense_s)
        pts = np.c_[r, z]
        return cKDTree(pts), pts, self._dense_s

    def footpoints(self, r_nm, z_nm) -> tuple[np.ndarray, np.ndarray]:
        """(s, d) of points of the network: the footpoint's arc length on the face and the
        distance from it, d > 0 on the cytoplasm side (module docstring). A point beyond the
        face's far end (a material point of the face slid past R_A) has s > length: the face
        continued along its end tangent."""
        X = np.c_[np.ravel(r_nm), np.ravel(z_nm)]
        tree, pts, s = self._tree
        _, k = tree.query(X)
        best_s = s[k].copy()
        best_d = np.full(len(X), np.inf)
        for a in (k - 1, k):  # the chords on either side of the nearest sample
            a = np.clip(a, 0, len(s) - 2)
            p0, p1 = pts[a], pts[a + 1]
            e = p1 - p0
            t = np.clip(np.einsum("ij,ij->i", X - p0, e) / np.einsum("ij,ij->i", e, e), 0, 1)
            foot = p0 + t[:, None] * e
            dist = np.hypot(*(X - foot).T)
            better = dist < best_d
            best_d[better] = dist[better]
            best_s[better] = (s[a] + t * (s[a + 1] - s[a]))[better]
        for _ in range(3):  # Newton on (m(s) - X) . m'(s) = 0 on the curve itself
            m0 = self._curve(best_s)
            m1, m2 = self._curve(best_s, 1), self._curve(best_s, 2)
            gap = m0 - X
            slope = np.einsum("ij,ij->i", m1, m1) + np.einsum("ij,ij->i", gap, m2)
            step = np.einsum("ij,ij->i", gap, m1) / np.where(slope > 0, slope, np.inf)
            best_s = np.clip(best_s - step, 0.0, self.length_nm)
        nr, nz = self.normal(best_s)
        fr, fz = self.position(best_s)
        signed = -((X[:, 0] - fr) * nr + (X[:, 1] - fz) * nz)
        end = best_s >= self.length_nm
        best_s[end] += (X[end, 0] - fr[end]) * nz[end] - (X[end, 1] - fz[end]) * nr[end]
        shape = np.shape(r_nm)
        return best_s.reshape(shape), signed.reshape(shape)


__all__ = ["FOOT_SPACING_NM", "DeepFace"]
