"""The spline's smoothing weight is chosen near the solution (docs/model.md §12.1, "Smoothing"):
a regression test of a noisy tracing on which cross-validation, run from a state far from the
fit, once chose a near-interpolating weight and an F_A five times the truth, unflagged."""

from __future__ import annotations

import numpy as np
import pytest

from endoforce.forces.meridian.synthetic import synthetic_contours
from endoforce.forces.stage import required_force
from endoforce.forces.tracings import TracedProfile
from endoforce.params import Params
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import ForwardProblem
from endoforce.shapes.loads import ActinLoad

#: The bare membrane of docs/anydepth.md's closed loop (no turgor, sigma 0.02 pN/nm).
BARE = Params(sigma=0.02, P0=0.0, kappa_CGP=0.0)


@pytest.mark.slow
def test_a_noisy_tube_is_not_fitted_far_from_its_points_nor_called_converged_across_the_axis():
    """The bare tube pulled to ~125 nm, traced as 12 contours with 0.5 nm noise: seed 4 (of
    docs/anydepth.md's band coverage) once got the weight 3e-6 nm^2 (edf 211, against ~1e6 and
    edf ~52 on the other seeds), its fit rms 0.79 nm against a scatter of 0.48 nm, F_A 41 pN
    against 7.5 imposed, status converged. The smooth warm start had ended on one poor step
    (gain ratio 0.009) far from the fit, where the cross-validation over contours is no guide;
    now a poor step does not end it. The fit then lies within its noise (stated: rms within
    10 % of the scatter; measured 0.496 against 0.476 nm, weight 1.9e3 nm^2, edf 75). Its
    curve still reaches the axis beyond the pole (r = -11 nm at s ~ 58 nm; the pointwise force
    runs to ~8e5 MPa there, F_axial to -1e4 pN): on this seed the cross-validation score is flat
    within 2 % over ten decades of the weight, and no weight holds the curve. So it is stopped,
    "crosses the axis" named, not converged. Seed 1 is as before (weight 3.48e6 nm^2, F_A 7.65
    pN, converged)."""
    problem = ForwardProblem(kappa_B=BARE.kappa_B, lambda_far=BARE.sigma,
                             load=ActinLoad(area_nm2=2e3))
    # the targets of scripts/band_coverage.py, so that the 120 nm point is the same shape
    curve = continuation(problem, [20, 40, 60, 80, 100, 120, 140, 160, 180, 200, 220, 250,
                                   270], control="arclength")
    sol = curve.nearest(120)
    runs = {}
    for seed in (4, 1):
        contours = synthetic_contours(sol.meridian, 12, 0.5, seed=seed)
        profiles = [TracedProfile(f"synthetic-{i:02d}", x, z)
                    for i, (x, z) in enumerate(contours, start=1)]
        runs[seed] = required_force(BARE, profiles=profiles, wall="none", coat="full",
                                    coat_along="area", force_direction="normal",
                                    profile_fit="spline")
    fit = runs[4].meridian_fit
    assert fit.rms_residual_nm < 1.1 * fit.scatter_nm
    assert np.isfinite(fit.smoothing) and fit.smoothing > 1e2
    assert np.min(fit.meridian.r_nm[1:]) < 0
    assert str(fit.status) == "stopped" and "reaches the axis beyond its pole" in fit.message
    assert str(runs[4].status) == "stopped"
    good = runs[1]
    assert str(good.status) == "converged"
    assert good.meridian_fit.smoothing == pytest.approx(3.48e6, rel=0.01)
    assert good.balance.F_A_pN == pytest.approx(7.65, abs=0.01)
    assert good.balance.F_A_pN == pytest.approx(abs(sol.F_axial_pN), rel=0.02)


def test_a_meridian_that_reaches_the_axis_beyond_its_pole_is_flagged():
    """quality_problems names a mean meridian whose radius beyond the pole reaches 0 (or
    below), and only then; the other three tests as before."""
    from endoforce.forces.meridian.quality import quality, quality_flags

    clean = (0.4, 0.5, 0.5, 0.0)
    assert quality_flags(*clean) == () and quality_flags(*clean, 0.2) == ()
    assert quality_flags(*clean, 0.0) == ("crosses the axis",)
    assert "r = -11.1 nm" in quality(*clean, -11.14)
    assert quality_flags(5.0, 0.5, 0.5, 0.0, -1.0) == ("asymmetric", "crosses the axis")


def test_a_fit_that_cross_validation_does_not_smooth_is_flagged():
    """The flag "no smoothing" (PsiFit.unsmoothed: a chosen weight below 10**UNSMOOTHED_DEX of
    the data/penalty scale on noisy data) is named alone and beside the others; the case
    itself is tests/meridian/test_stacked.py's slices parallel to a necked axis."""
    from endoforce.forces.meridian import spline
    from endoforce.forces.meridian.quality import quality, quality_flags

    clean = (0.4, 0.5, 0.5, 0.0)
    assert quality_flags(*clean, np.inf, True) == ("no smoothing",)
    assert "follows the tracing's noise" in quality(*clean, np.inf, True)
    assert quality_flags(*clean, -1.0, True) == ("crosses the axis", "no smoothing")

    assert spline.UNSMOOTHED_DEX <= -3.0
    # on clean data (a scatter under NOISY_SCATTER_NM: a faceted mesh's curves) it is no problem
    assert quality_flags(0.4, 0.01, 0.05, 0.0, np.inf, True) == ()
