"""Computations of the paper's appendix that chain several stages (docs/model.md §7-§9).

:func:`start_profile_family`: Fig. A5, the start profiles grown and compared with f_A; its
table is in docs/studies.md (``scripts/appendix_numbers.py``), its figure drawn by
``scripts/fig_a5.py``.
"""

from __future__ import annotations

from typing import Any


def start_profile_family() -> tuple[Any, list[tuple[str, Any, Any]]]:
    """Fig. A5's start profiles (tanh with eta = 0.16 1/nm and r0 = 42.0, 52.5, 63.0 nm; the
    arctangent profile of eq. A4), each grown with the nonlinear network until its peak pull
    equals the required one, at the baseline with the continuum wall.

    Returns
    -------
    (ForceBalance, [(label, g on the forces grid, GrowthResult), ...])
    """
    from endoforce.actin import forward
    from endoforce.actin.options import GrowthOptions, default_stop
    from endoforce.actin.profiles import (
        ATAN_R0_NM,
        ATAN_WIDTH_NM,
        FIG_A5_TANH_R0_NM,
        TANH_ETA_PER_NM,
        atan_profile,
        tanh_profile,
    )
    from endoforce.forces.balance import compute_forces
    from endoforce.params import Params

    b = compute_forces(Params())
    model = forward.GrowthModel(b.params, GrowthOptions())
    stop = default_stop(b.params, b.f_A_mpa, False)
    starts = [(f"tanh, r0 = {r0:g} nm, eta = {TANH_ETA_PER_NM:g}/nm", tanh_profile(r0))
              for r0 in FIG_A5_TANH_R0_NM]
    starts.append((f"atan, r0 = {ATAN_R0_NM:g} nm, width {ATAN_WIDTH_NM:g} nm", atan_profile()))
    return b, [(label, g(b.r_nm), model.solve(g, stop, r_nm=b.r_nm, network=False))
               for label, g in starts]
