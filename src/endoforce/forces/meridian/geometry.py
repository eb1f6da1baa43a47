"""The meridian of an axisymmetric membrane at any depth, and its curvatures (docs/model.md §12).

The membrane is the surface of revolution of the curve r(s), z(s), s the arc length from the pole
(s = 0 on the axis), with r' = cos psi and z' = sin psi (primes are d/ds). psi is the angle of the
tangent from the r axis, equal to the angle of the normal n = (-sin psi, cos psi) from the z axis;
z is positive toward the cell wall (docs/model.md §0), so a dimple or tube into the cell starts at
psi = 0 on the axis, passes psi = 90 degrees where the membrane is vertical and psi > 90 degrees
past a bulb (the neck folds back toward the axis). No graph w(r) is assumed anywhere.

Curvatures (docs/model.md §12): c1 = psi' (meridional), c2 = sin(psi)/r (parallel),
H = (c1 + c2)/2 (positive at the bottom of a dimple into the cell), K = c1 c2. On the axis
c2 = c1 (analytic limit). The surface Laplacian of an axisymmetric field phi(s) is
Lap_s phi = (1/r) d/ds (r phi') = phi'' + (cos psi / r) phi', equal to 2 phi''(0) on the axis.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: A meridian has a neck when r falls past its widest point by at least this fraction of the
#: widest radius (smaller dips are the wobble of a near-vertical wall, not a constriction).
NECK_MIN_NARROWING = 0.05
#: Below this r (nm) a grid point is treated as on the axis and takes the analytic limits.
AXIS_TOL_NM = 1e-9


def cumulative(y: np.ndarray, s: np.ndarray) -> np.ndarray:
    """int_0^s y ds on the grid, Simpson's rule (fourth order on smooth y), starting at 0."""
    # scipy is imported on use: the figures are drawn without it
    from scipy.integrate import cumulative_simpson

    if s.size < 3:
        return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(s))])
    return cumulative_simpson(y, x=s, initial=0.0)


@dataclass(frozen=True)
class Meridian:
    """An axisymmetric membrane meridian on an arc-length grid from the pole (docs/model.md §12).

    Attributes
    ----------
    s_nm : arc length from the pole, increasing, s_nm[0] = 0 (the axis).
    r_nm, z_nm : the meridian; r_nm = int cos psi ds (kept consistent with psi: an arc length
        that lags r by a fraction of a nm biases the forces by several %).
    psi : tangent angle from the r axis, rad; psi[0] = 0.
    psi_s, psi_ss, psi_sss : its first three derivatives in s (1/nm, 1/nm^2, 1/nm^3): the
        forces need the fourth derivative of position, i.e. psi'''.
    far_field_z_nm : height of the far-field membrane in the meridian's frame, nm, or None
        (the default): the last point is the far field. A mean of traced halves that end before
        their far field (docs/model.md §12.1) sets it (0, the level of the traced ends), so that
        the depth is measured from it and not from wherever the meridian happens to end.
    """

    s_nm: np.ndarray
    r_nm: np.ndarray
    z_nm: np.ndarray
    psi: np.ndarray
    psi_s: np.ndarray
    psi_ss: np.ndarray
    psi_sss: np.ndarray
    far_field_z_nm: float | None = None

    def __post_init__(self) -> None:
        arrays = [np.asarray(getattr(self, n), dtype=float) for n in
                  ("s_nm", "r_nm", "z_nm", "psi", "psi_s", "psi_ss", "psi_sss")]
        sizes = {a.shape for a in arrays}
        if len(sizes) != 1 or arrays[0].ndim != 1 or arrays[0].size < 3:
            raise ValueError(f"Meridian arrays must be 1-D of one length >= 3, got {sizes}")
        if not np.all(np.isfinite(np.concatenate(arrays))):
            raise ValueError("Meridian arrays contain NaN or inf")
        if arrays[0][0] != 0.0 or np.any(np.diff(arrays[0]) <= 0):
            raise ValueError("s_nm must start at 0 (the pole) and increase")
        if self.far_field_z_nm is not None and not np.isfinite(self.far_field_z_nm):
            raise ValueError(f"far_field_z_nm must be finite or None, got {self.far_field_z_nm}")

    # ------------------------------------------------------------------ constructors

    @classmethod
    def from_psi(cls, s_nm: np.ndarray, psi: np.ndarray, psi_s: np.ndarray,
                 psi_ss: np.ndarray, psi_sss: np.ndarray, z_pole_nm: float = 0.0,
                 far_field_z_nm: float | None = None) -> Meridian:
        """The meridian of psi(s) and its derivatives: r = int cos psi, z = z_pole + int sin psi
        (``far_field_z_nm``: the attribute; None, the last point is the far field)."""
        s = np.asarray(s_nm, dtype=float)
        p = np.asarray(psi, dtype=float)
        return cls(s, cumulative(np.cos(p), s), z_pole_nm + cumulative(np.sin(p), s), p,
                   np.asarray(psi_s, float), np.asarray(psi_ss, float),
                   np.asarray(psi_sss, float),
                   None if far_field_z_nm is None else float(far_field_z_nm))

    @classmethod
    def from_graph(cls, shape, r_nm: np.ndarray) -> Meridian:
        """The meridian of a graph w(r) (a :class:`endoforce.forces.membrane.Shape` with exact
        r-derivatives up to order 4, e.g. the Gaussian) sampled at the radii ``r_nm`` from 0.

        psi = arctan w', and with q = ds/dr = sqrt(1 + w'^2) the s-derivatives follow by the
        chain rule d/ds = (1/q) d/dr: psi' = w''/q^3, and so on. s = int q dr.
        """
        r = np.asarray(r_nm, dtype=float)
        if r[0] != 0.0:
            raise ValueError("from_graph: the radii must start at 0 (the axis)")
        w1, w2, w3, w4 = (np.asarray(shape.derivative(r, k), float) for k in (1, 2, 3, 4))
        q2 = 1.0 + w1 * w1
        q = np.sqrt(q2)
        # psi_s = w2 q^-3; d/dr of it: w3 q^-3 - 3 w1 w2^2 q^-5; divide by q for d/ds.
        g = w2 / q**3
        g_r = w3 / q**3 - 3.0 * w1 * w2 * w2 / q**5
        g_rr = (w4 / q**3 - 3.0 * w3 * w1 * w2 / q**5
                - 3.0 * (w2**3 + 2.0 * w1 * w2 * w3) / q**5
                + 15.0 * w1 * w1 * w2**3 / q**7)
        q_r = w1 * w2 / q
        psi_ss = g_r / q
        psi_sss = (g_rr / q - g_r * q_r / q2) / q
        s = cumulative(q, r)
        return cls(s, r, np.asarray(shape(r), float), np.arctan(w1), g, psi_ss, psi_sss)

    # ------------------------------------------------------------------ curvatures

    @cached_property
    def _on_axis(self) -> np.ndarray:
        return self.r_nm < AXIS_TOL_NM

    def _over_r(self, num: np.ndarray, limit: np.ndarray) -> np.ndarray:
        """num / r, and ``limit`` where r is on the axis."""
        out = np.array(limit, dtype=float, copy=True)
        off = ~self._on_axis
        out[off] = num[off] / self.r_nm[off]
        return out

    @cached_property
    def c1_per_nm(self) -> np.ndarray:
        """Meridional curvature psi'."""
        return self.psi_s

    @cached_property
    def c2_per_nm(self) -> np.ndarray:
        """Parallel curvature sin(psi)/r (psi'(0) on the axis)."""
        return self._over_r(np.sin(self.psi), self.psi_s)

    @cached_property
    def H_per_nm(self) -> np.ndarray:
        """Mean curvature (c1 + c2)/2."""
        return 0.5 * (self.c1_per_nm + self.c2_per_nm)

    @cached_property
    def K_per_nm2(self) -> np.ndarray:
        """Gaussian curvature c1 c2."""
        return self.c1_per_nm * self.c2_per_nm

    @cached_property
    def _c2_derivatives(self) -> tuple[np.ndarray, np.ndarray]:
        """c2' = cos psi (c1 - c2)/r and c2''; on the axis 0 and psi'''(0)/3."""
        cos, sin = np.cos(self.psi), np.sin(self.psi)
        d = self.c1_per_nm - self.c2_per_nm
        c2_s = self._over_r(cos * d, np.zeros_like(d))
        d_s = self.psi_ss - c2_s
        num = -sin * self.psi_s * d + cos * d_s - cos * c2_s
        c2_ss = self._over_r(num, self.psi_sss / 3.0)
        return c2_s, c2_ss

    @cached_property
    def H_s(self) -> np.ndarray:
        """dH/ds, 1/nm^2."""
        return 0.5 * (self.psi_ss + self._c2_derivatives[0])

    @cached_property
    def H_ss(self) -> np.ndarray:
        """d^2H/ds^2, 1/nm^3."""
        return 0.5 * (self.psi_sss + self._c2_derivatives[1])

    @cached_property
    def area_nm2(self) -> np.ndarray:
        """Membrane area from the pole, A(s) = int 2 pi r ds, nm^2."""
        return cumulative(2.0 * np.pi * self.r_nm, self.s_nm)

    def laplacian(self, phi_s: np.ndarray, phi_ss: np.ndarray) -> np.ndarray:
        """Lap_s phi = phi'' + (cos psi / r) phi' from phi's s-derivatives; 2 phi''(0) on the
        axis (phi even in s, phi'(0) = 0)."""
        phi_s = np.asarray(phi_s, float)
        phi_ss = np.asarray(phi_ss, float)
        return phi_ss + self._over_r(np.cos(self.psi) * phi_s, phi_ss)

    # ------------------------------------------------------------------ scalars

    @property
    def depth_nm(self) -> float:
        """Depth of the pole below the far-field membrane level, nm: below
        :attr:`far_field_z_nm` when it is set, else below the last point."""
        far = self.z_nm[-1] if self.far_field_z_nm is None else self.far_field_z_nm
        return float(far - self.z_nm[0])

    @property
    def neck_radius_nm(self) -> float | None:
        """Smallest r past the widest point of a shape that folds back (psi > 90 degrees
        somewhere), nm; None when r never decreases along s, or decreases by less than
        :data:`NECK_MIN_NARROWING` of the widest radius (a wall that wobbles about vertical is
        not a neck)."""
        back = np.nonzero(np.cos(self.psi) < 0.0)[0]
        if back.size == 0:
            return None
        widest = int(back[0])  # where r stops growing
        after = self.r_nm[widest:]
        turn = np.nonzero(np.cos(self.psi[widest:]) > 0.0)[0]
        neck = float(after.min() if turn.size == 0 else after[: turn[0] + 1].min())
        if self.r_nm[widest] - neck < NECK_MIN_NARROWING * self.r_nm[widest]:
            return None
        return neck

    @property
    def min_radius_beyond_pole_nm(self) -> float:
        """Smallest r past the pole (the grid's first point), nm: <= 0 when the curve reaches
        or crosses the axis, which no surface of revolution does."""
        return float(np.min(self.r_nm[1:]))

    def is_graph(self) -> bool:
        """True when r increases along the whole meridian (psi < 90 degrees): a graph w(r)."""
        return bool(np.all(np.cos(self.psi[1:]) > 0.0))
