"""The parametric bands (docs/model.md §12.7 "Bands"): the noise estimated from the spline fit's
residuals, synthetic halves re-traced about the fitted curve with it, the draws deterministic in
their seed, and bad input refused by name."""

from types import SimpleNamespace

import numpy as np
import pytest
from tests.meridian.test_ingest import omega

from endoforce.forces.bands import check_band_method, parametric_bands
from endoforce.forces.meridian.ingest import load_meridians
from endoforce.forces.meridian.resample import (
    noise_sigma_nm,
    parametric_halves,
    parametric_mean,
)
from endoforce.forces.meridian.synthetic import synthetic_contours
from endoforce.forces.stage import required_force
from endoforce.forces.tracings import TracedProfile

NOISE_NM = 0.5
#: The Omega meridian of tests/meridian/test_ingest.py, out to a flat far field.
TRUE = omega(np.linspace(0.0, 250.0, 2501))


def _profiles(noise_nm, n=6, seed=3):
    return [TracedProfile(f"c{i}", x, z) for i, (x, z) in
            enumerate(synthetic_contours(TRUE, n, noise_nm=noise_nm, spacing_nm=1.0, seed=seed))]


@pytest.fixture(scope="module")
def noisy():
    """6 contours (cross-validated smoothing), 0.5 nm Gaussian noise on x and z."""
    ms = load_meridians(_profiles(NOISE_NM))
    return ms, ms.mean()


def test_the_noise_is_estimated_from_the_residuals_and_a_draw_reproduces_it(noisy):
    ms, mean = noisy
    n = sum(int(k.sum()) for k in mean.psi_fit.kept)
    sigma = noise_sigma_nm(mean)
    # isotropic noise of 0.5 nm has a normal component of 0.5 nm; with ~3000 points sigma's
    # standard error is 0.5 / sqrt(2 n) ~ 0.007 nm: 3 % is over four standard errors
    assert n > 2000
    assert sigma == pytest.approx(NOISE_NM, rel=0.03)
    # the degrees of freedom taken out: sigma above the plain rms by sqrt(n / (n - edf))
    assert sigma == pytest.approx(mean.rms_residual_nm * np.sqrt(n / (n - mean.edf)), rel=1e-9)
    # a draw re-traced at 0.8 nm and refitted as the data were gives 0.8 nm back
    draw = parametric_mean(mean, 0.8, np.random.default_rng(5), ms.skipped)
    assert draw.smoothing_criterion == mean.smoothing_criterion == "cv"
    assert noise_sigma_nm(draw) == pytest.approx(0.8, rel=0.03)
    # its curve differs from the fit by about the noise's effect, not more (depth, nm)
    assert draw.meridian.depth_nm != mean.meridian.depth_nm
    assert draw.meridian.depth_nm == pytest.approx(mean.meridian.depth_nm, abs=1.0)


def test_re_traced_points_lie_at_the_drawn_normal_distance_from_the_fit(noisy):
    _, mean = noisy
    fit = mean.psi_fit
    halves = parametric_halves(mean, 0.0, np.random.default_rng(0))
    for h, new, kept, d in zip(mean.halves, halves, fit.kept, fit.residual_nm, strict=True):
        moved = np.hypot(new.r_nm - h.r_nm, new.z_nm - h.z_nm)
        # at sigma = 0 each fitted point moves onto the curve: by |its residual|, nm
        np.testing.assert_allclose(moved[kept], np.abs(d), atol=1e-12)
        assert np.all(moved[~kept] == 0.0)  # the tail the fit leaves out stays as traced
        assert new.s0_nm is h.s0_nm and (new.profile_id, new.side) == (h.profile_id, h.side)


def test_parametric_draws_are_deterministic_in_their_seed(noisy):
    _, mean = noisy
    a = parametric_halves(mean, NOISE_NM, np.random.default_rng(3))
    b = parametric_halves(mean, NOISE_NM, np.random.default_rng(3))
    c = parametric_halves(mean, NOISE_NM, np.random.default_rng(4))
    assert all(np.array_equal(x.r_nm, y.r_nm) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x.r_nm, y.r_nm) for x, y in zip(a, c, strict=True))

    def draw(rng):  # a stand-in balance: the first normal deviate of the draw's generator
        v = float(rng.standard_normal())
        return SimpleNamespace(F_A_pN=v, F_axial_pN=2 * v, F_axial_res_pN=-v)

    one, two = parametric_bands(draw, 8, seed=11), parametric_bands(draw, 8, seed=11)
    assert one.method == "parametric" and one.summary()["bands_method"] == "parametric"
    np.testing.assert_array_equal(one.samples["F_A_pN"], two.samples["F_A_pN"])
    assert len(set(one.samples["F_A_pN"])) == 8  # independent draws
    assert not np.array_equal(one.samples["F_A_pN"],
                              parametric_bands(draw, 8, seed=12).samples["F_A_pN"])


def test_the_band_of_a_noise_free_tracing_holds_its_forces():
    """No noise: sigma is the fit's own rounding, and the band holds the clean forces."""
    profiles = _profiles(0.0, n=4)
    run = required_force(profiles=profiles, wall="none", coat="none", profile_fit="spline",
                         bands=3, band_method="parametric", seed=1)
    # measured: sigma 3e-7 nm, the bands 2e-9 (F_A) and 1e-11 (F_axial) of the force wide and
    # the full fit's forces within 1e-10 of them
    assert run.bands.noise_nm < 1e-4 and run.bands.n_failed == 0
    for key, name in (("F_A_pN", "F_A_band_pN"), ("F_axial_pN", "F_axial_band_pN")):
        value = getattr(run.balance, key)
        lo, hi = run.bands.bands[name]
        tol = 1e-6 * abs(value)
        assert hi - lo < tol and lo - tol <= value <= hi + tol, (key, value, lo, hi)


def test_bad_band_input_is_refused_by_name(noisy):
    _, mean = noisy
    with pytest.raises(ValueError, match="unknown band_method 'halves'"):
        check_band_method("halves")
    with pytest.raises(ValueError, match="unknown band_method"):
        required_force(profiles=_profiles(0.0, n=2), bands=2, band_method="bogus")
    with pytest.raises(ValueError, match="sigma_nm=-1"):
        parametric_halves(mean, -1.0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="n_draws=-1"):
        parametric_bands(lambda rng: None, -1)
    gaussian = SimpleNamespace(psi_fit=None)
    with pytest.raises(ValueError, match="no spline fit"):
        noise_sigma_nm(gaussian)
    with pytest.raises(ValueError, match="needs profile_fit 'spline' or 'auto'"):
        required_force(profiles=_profiles(0.2, n=2), profile_fit="gaussian", wall="none",
                       bands=2, band_method="parametric")
