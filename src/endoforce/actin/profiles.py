"""The start profile g(R) and the columns of growth_profile.csv (docs/model.md §8, §10); no
finite elements (the file is written by :func:`endoforce.app.actin_io.write_growth_profile_csv`)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: The paper's full-magnitude starting profile: hole edge r0 and steepness eta (docs/model.md §8).
TANH_R0_NM = 52.5
TANH_ETA_PER_NM = 0.16

#: Columns of growth_profile.csv (docs/model.md §10 and docs/growth.md): the first four are the
#: contract's; the last three keep the reference and the spatial frame apart.
GROWTH_PROFILE_COLUMNS = ("r_nm", "g", "f_target_mpa", "f_sim_mpa", "R_nm", "x_nm",
                          "f_sim_face_mpa")

Profile = Callable[[np.ndarray], np.ndarray]


def tanh_profile(r0_nm: float = TANH_R0_NM, eta_per_nm: float = TANH_ETA_PER_NM) -> Profile:
    """g(R) = (1/2)(tanh(eta (R - r0)) + 1), the paper's starting profile (docs/model.md §8).

    Returns a function of the reference radius R (nm, array) like every growth profile here;
    call it on a grid for the values: ``tanh_profile()(r_nm)``.
    """
    def g(R_nm: np.ndarray) -> np.ndarray:
        return 0.5 * (np.tanh(eta_per_nm * (np.asarray(R_nm, dtype=float) - r0_nm)) + 1.0)
    return g


#: The paper's arctangent start profile (its eq. A4, Fig. A5): hole edge and width, nm.
ATAN_R0_NM = 39.5
ATAN_WIDTH_NM = 14.5
#: The tanh family of Fig. A5: hole edges r0 at eta = TANH_ETA_PER_NM, nm.
FIG_A5_TANH_R0_NM = (42.0, 52.5, 63.0)


def atan_profile(r0_nm: float = ATAN_R0_NM, width_nm: float = ATAN_WIDTH_NM) -> Profile:
    """g(R) = 1/2 + arctan((R - r0)/w)/pi, an arctangent step from 0 to 1 at r0 of width w
    (endoforce's reading of the paper's eq. A4; Fig. A5)."""
    if not width_nm > 0:
        raise ValueError(f"width_nm={width_nm!r} must be positive")

    def g(R_nm: np.ndarray) -> np.ndarray:
        return 0.5 + np.arctan((np.asarray(R_nm, dtype=float) - r0_nm) / width_nm) / np.pi
    return g
