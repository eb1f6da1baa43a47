import numpy as np
import pytest

from endoforce.inverse.metrics import fit_error, hole_radius, level_crossing, width_20_80


def test_fit_error_of_exact_match_is_zero_and_of_zero_sim_is_one():
    r = np.linspace(0, 100, 401)
    f = np.cos(r / 15.0)
    assert fit_error(r, f, f, linear=False) == 0.0
    assert fit_error(r, 0 * f, f, linear=False) == pytest.approx(1.0, rel=1e-12)


def test_normalised_fit_error_ignores_scale():
    r = np.linspace(0, 100, 401)
    f = np.cos(r / 15.0)
    assert fit_error(r, 3.0 * f, f, linear=True) == pytest.approx(0.0, abs=1e-14)
    assert fit_error(r, 3.0 * f, f, linear=False) == pytest.approx(2.0, rel=1e-12)


def test_fit_error_matches_analytic_l1_of_a_sign_changing_linear_function():
    # f_sim - f_A = r - 50 on 0..100: integral |r - 50| 2 pi r dr has a closed form; the
    # cell containing the sign change is split exactly, so a coarse grid that straddles it works.
    r = np.linspace(0, 100, 12)
    target = np.ones_like(r)
    sim = target + (r - 50.0)
    # integral |r - 50| 2 pi r dr = 2 pi (50^3/6 + 50^3/6 + 50^3) = 2 pi 125000; / (pi 100^2)
    exact = 25.0
    # piecewise-linear |f| r is not exactly integrated by the trapezoid rule: 2 % on 12 points
    assert fit_error(r, sim, target, linear=False) == pytest.approx(exact, rel=2e-2)


def test_hole_radius_and_width_of_a_tanh_profile():
    r = np.linspace(0, 100, 2001)
    eta, r0 = 0.16, 52.5
    g = 0.5 * (np.tanh(eta * (r - r0)) + 1)
    assert hole_radius(r, g) == pytest.approx(r0, abs=1e-3)
    width, rel = width_20_80(r, g)
    exact = 2 * np.arctanh(0.6) / eta  # tanh(eta(r - r0)) = +/-0.6
    assert width == pytest.approx(exact, abs=1e-3)
    assert rel == pytest.approx(exact / (r0 - np.arctanh(0.6) / eta), rel=1e-4)
    assert np.isnan(level_crossing(r, 0.1 * g, 0.5))


def test_the_package_re_exports_every_name_lazily():
    """endoforce.inverse imports its modules on first use (PEP 562): every name of __all__
    resolves, and importing the package for its metrics loads no solver."""
    import subprocess
    import sys

    import endoforce.inverse as inverse

    assert set(inverse._EXPORTS) == set(inverse.__all__)
    for name in inverse.__all__:
        assert getattr(inverse, name) is not None
    with pytest.raises(AttributeError, match="no_such_name"):
        inverse.no_such_name  # noqa: B018
    script = ("import sys; from endoforce.inverse.metrics import fit_error; "
              "print('endoforce.inverse.inversion' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False"]
