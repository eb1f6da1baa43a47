"""Growth profiles g(R) in closed form (SPEC section 8); light, no finite elements imported."""

from __future__ import annotations

import numpy as np

#: The paper's full-magnitude starting profile: hole edge r0 and steepness eta (SPEC section 8).
TANH_R0_NM = 52.5
TANH_ETA_PER_NM = 0.16


def tanh_growth(R_nm: np.ndarray, r0_nm: float = TANH_R0_NM,
                eta_per_nm: float = TANH_ETA_PER_NM) -> np.ndarray:
    """g(R) = (1/2)(tanh(eta (R - r0)) + 1) on the reference radius R (SPEC section 8)."""
    return 0.5 * (np.tanh(eta_per_nm * (np.asarray(R_nm, dtype=float) - r0_nm)) + 1.0)
