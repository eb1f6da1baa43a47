"""Where ``profile_fit="auto"`` takes the paper's Gaussian (docs/model.md §12.1 "Which fit"):
only where the Gaussian describes the traced halves.

A shallow site is a graph w(r), and the paper fits one Gaussian to its mean profile (§2). Being a
graph is not enough: a membrane pulled at its tip is a graph at 30 nm depth, but narrower at the
tip and wider at the rim than any Gaussian, and the force that balances the Gaussian is 18 % off
the forward solver's (tests/test_graph_rule.py). The test compares the Gaussian with the
arc-length spline of §12.1 fitted to the same halves: the Gaussian's rms height residual about
the traced points (the Gaussian scaled to each half's depth) within :data:`GAUSSIAN_FACTOR`
times the spline's rms residual (or under :data:`RESIDUAL_FLOOR_NM`). A Gaussian that
describes the data leaves about the noise, as the spline does; one that does not leaves its
misfit besides. (The tracing's point scatter is no yardstick here: a set of profiles of
different depths, such as examples/synthetic_profiles.csv, leaves 2x its scatter about any one
mean shape, as does a Gaussian through one noisy tip-pulled contour.)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from endoforce.forces.meridian.ingest import MeridianSet
    from endoforce.forces.profile import MeanProfile

#: The Gaussian describes the halves when it leaves at most this factor of the spline's rms
#: residual on the same points: both leave the noise sigma, and sqrt(sigma^2 + m^2) <= 1.5
#: sigma keeps the Gaussian's own misfit m under 1.1 sigma (docs/model.md §12.1 "Which fit").
GAUSSIAN_FACTOR = 1.5
#: ... or at most this, nm (a tenth of the scatter below which a tomogram does not resolve the
#: membrane, axis.SCATTER_FLOOR_NM): on clean tracings both residuals vanish, and their ratio
#: says nothing.
RESIDUAL_FLOOR_NM = 0.05


def steepest_slope(mean: MeanProfile) -> float:
    """Largest |dw/dr| of a mean profile (docs/model.md §2 step 3)."""
    return float(np.max(np.abs(np.gradient(mean.w_nm, mean.r_nm))))


def gaussian_residual_nm(mean: MeanProfile) -> float:
    """rms of the traced points' heights about the fitted Gaussian, nm: each half's graph
    w(r) about the Gaussian scaled to that half's depth (the mean profile averages the halves
    normalised by their depths, :func:`~endoforce.forces.profile.mean_from_halves`), over the
    radii the mean profile spans."""
    res = []
    for h in mean.halves:
        r, w = h.graph()
        keep = r <= mean.r_nm[-1]
        model = -mean.A_nm * np.exp(-mean.beta_per_nm2 * r[keep] ** 2) + mean.B_nm
        res.append(w[keep] - model * h.depth_nm / mean.mean_depth_nm)
    d = np.concatenate(res) if res else np.empty(0)
    return float(np.sqrt(np.mean(d * d))) if d.size else float("nan")


def gaussian_describes(mean: MeanProfile, halves: MeridianSet) -> tuple[bool, str]:
    """Whether the Gaussian of ``mean`` describes the points of ``halves`` (module
    docstring), and why in words. Where the spline cannot be fitted, the Gaussian is kept."""
    from endoforce.forces.tracings import ProfileError

    rms = gaussian_residual_nm(mean)
    try:
        spline = halves.mean().rms_residual_nm
    except (ProfileError, ValueError) as exc:
        return True, f"the Gaussian is kept: no spline to compare it with ({exc})"
    if not (np.isfinite(rms) and np.isfinite(spline)):
        return True, "the Gaussian is kept: no residual to compare"
    ok = rms <= max(GAUSSIAN_FACTOR * spline, RESIDUAL_FLOOR_NM)
    return ok, (f"the Gaussian leaves {rms:.2f} nm rms about the traced points, "
                f"{'within' if ok else 'over'} {GAUSSIAN_FACTOR:g}x the spline's {spline:.2f} nm")
