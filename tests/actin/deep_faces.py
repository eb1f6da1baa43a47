"""Faces of the deep network's tests (docs/model.md §12.9): a Gaussian pit and a hemispherical
cup on a tube wall, as meridians cut at the R_A sphere."""

import math

import numpy as np

from endoforce.actin.deep_face import DeepFace
from endoforce.params import Params

P = Params()


def gaussian_pit(depth_nm: float, width_nm: float = 20.0) -> DeepFace:
    """The meridian of the graph z = -A exp(-r^2 / (2 w^2)) (a dimple into the cell)."""
    r = np.linspace(0.0, 400.0, 8001)
    z = -depth_nm * np.exp(-r ** 2 / (2 * width_nm ** 2))
    dz = depth_nm * r / width_nm ** 2 * np.exp(-r ** 2 / (2 * width_nm ** 2))
    s = np.r_[0.0, np.cumsum(np.hypot(np.diff(r), np.diff(z)))]
    return DeepFace.from_meridian(s, r, z, np.arctan(dz), P.R_A)


def spherical_pit(radius_nm: float = 30.0, n: int = 400) -> DeepFace:
    """A hemispherical cup of radius a about (0, a) below the far field z = a: psi = s / a up
    to 90 degrees, then a vertical wall up to z = a + 200 (a tube's end cap)."""
    a = radius_nm
    s = np.linspace(0.0, a * math.pi / 2 + 200.0, n)
    psi = np.minimum(s / a, math.pi / 2)
    cap = s <= a * math.pi / 2
    r = np.where(cap, a * np.sin(psi), a)
    z = np.where(cap, a - a * np.cos(psi), a + (s - a * math.pi / 2))
    return DeepFace.from_meridian(s, r, z, psi, P.R_A)
