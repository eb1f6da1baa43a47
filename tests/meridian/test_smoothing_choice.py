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
def test_a_noisy_tube_gets_a_smoothing_weight_like_its_neighbours_seeds():
    """The bare tube pulled to ~125 nm, traced as 12 contours with 0.5 nm noise: seed 4 (of
    docs/anydepth.md's band coverage) once got the weight 3e-6 nm^2 (edf 211, against ~1e6 and
    edf ~52 on the other seeds), its fit rms 0.79 nm against a scatter of 0.48 nm, F_A 41 pN
    against 7.5 imposed. The smooth warm start then ended on one poor step (gain ratio 0.009)
    far from the fit, where the cross-validation over contours is no guide; now a poor step
    does not end it. Stated: the fit's rms within 10 % of the tracing's scatter (measured 0.496
    against 0.476 nm: no longer a fit worse than its noise), the weight above 1e2 nm^2
    (measured 1.9e3, edf 75), F_A within 25 % of the imposed pull (measured 8.90 against 7.54
    pN, +18 %: on this seed the cross-validation score is flat within 2 % over ten decades of
    the weight, and the data do not pin it; the other 19 seeds lie within -2 % to +7 %), and
    seed 1 as before (weight 3.48e6 nm^2, F_A 7.65 pN)."""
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
    assert runs[4].balance.F_A_pN == pytest.approx(abs(sol.F_axial_pN), rel=0.25)
    assert runs[1].meridian_fit.smoothing == pytest.approx(3.48e6, rel=0.01)
    assert runs[1].balance.F_A_pN == pytest.approx(7.65, abs=0.01)
    assert np.isfinite(fit.smoothing) and fit.smoothing > 1e2
