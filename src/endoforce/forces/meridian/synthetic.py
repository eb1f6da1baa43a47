"""Synthetic tracings of a known meridian, for closed-loop tests of the ingestion
(docs/model.md §12.1): traced like a tomogram slice through the axis, with noise."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from endoforce.forces.meridian.geometry import Meridian


def synthetic_contours(meridian: Meridian, n_contours: int = 12, noise_nm: float = 0.5,
                       spacing_nm: float = 1.0, seed: int = 0,
                       offset_nm: float = 0.0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Contours (x, z) through the axis: the left half mirrored (x = -r) from its far end to the
    pole, then the right half out to its far end; far field at z = 0; points every
    ``spacing_nm`` of arc length from a random start, Gaussian noise of ``noise_nm`` on x and z,
    and each contour shifted by up to +-``offset_nm`` in x and z (an unknown axis and level)."""
    s = meridian.s_nm
    r = CubicHermiteSpline(s, meridian.r_nm, np.cos(meridian.psi))
    z = CubicHermiteSpline(s, meridian.z_nm - meridian.z_nm[-1], np.sin(meridian.psi))
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_contours):
        sl = np.arange(rng.uniform(0.0, spacing_nm), s[-1], spacing_nm)
        sr = np.arange(rng.uniform(0.0, spacing_nm), s[-1], spacing_nm)
        x = np.concatenate([-r(sl[::-1]), r(sr)])
        zz = np.concatenate([z(sl[::-1]), z(sr)])
        dx, dz = rng.uniform(-offset_nm, offset_nm, 2) if offset_nm else (0.0, 0.0)
        out.append((x + dx + noise_nm * rng.standard_normal(x.size),
                    zz + dz + noise_nm * rng.standard_normal(x.size)))
    return out
