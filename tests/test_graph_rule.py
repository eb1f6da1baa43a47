"""profile_fit="auto" takes the paper's Gaussian only where it describes the traced points
(forces.graph_rule, docs/model.md §12.1 "Which fit"): the example Gaussian tracings keep it,
a forward shape pulled at its tip, a graph at 30 nm that no Gaussian follows, gets the
spline and its force."""

import pytest

from endoforce.app.files import write_synthetic_tracings
from endoforce.forces.graph_rule import gaussian_describes
from endoforce.forces.stage import graph_profiles, required_force
from endoforce.params import Params
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import ForwardProblem
from endoforce.shapes.loads import ActinLoad

BARE = Params(sigma=0.02, P0=0.0, kappa_CGP=0.0)
INVERSE = dict(wall="none", coat="full", coat_along="area", force_direction="normal")


def test_the_example_gaussian_tracings_keep_the_gaussian_and_its_numbers():
    pset, mean = graph_profiles(["examples/synthetic_profiles.csv"], None, None, "auto")
    ok, why = gaussian_describes(mean, pset)
    # measured: the Gaussian leaves 0.51 nm rms, the spline 0.69 nm
    assert ok, why
    assert mean.A_nm == pytest.approx(8.682, abs=5e-4)
    assert mean.beta_per_nm2 == pytest.approx(1.5862e-3, rel=1e-4)


@pytest.fixture(scope="module")
def tip_pulled():
    """The bare membrane pulled at its tip (2e3 nm^2 patch) to 30 nm: a graph, slope < 0.2."""
    problem = ForwardProblem(kappa_B=BARE.kappa_B, lambda_far=BARE.sigma, P0=0.0,
                             load=ActinLoad(area_nm2=2e3))
    return continuation(problem, [10, 20, 30], control="arclength").nearest(30)


@pytest.mark.parametrize("noise_nm", [0.0, 0.5])
def test_one_tip_pulled_contour_gets_the_spline_and_its_force(tip_pulled, tmp_path, noise_nm):
    """One contour. Measured F_axial_res vs the imposed -2.058 pN: spline -2.058 (clean) and
    -2.397 (0.5 nm noise); the Gaussian's -1.690 and -1.739 (18 % and 15 % off). The Gaussian
    leaves 0.95 / 1.11 nm rms, the spline 0.0015 / 0.51 nm."""
    path = write_synthetic_tracings(tip_pulled.meridian, tmp_path / "tip.csv", n_contours=1,
                                    noise_nm=noise_nm, seed=1)
    pset, mean = graph_profiles([path], None, None, "gaussian")
    ok, why = gaussian_describes(mean, pset)
    assert not ok, why
    run = required_force(BARE, profiles=[path], **INVERSE)
    s = run.summary()
    assert s["profile_fit"] == "spline" and s["forces_status"] == "converged"
    F = tip_pulled.F_axial_pN
    # clean within 1 %; noisy within the closed loop's noisy tolerance (tests/validation)
    tol = 0.01 * abs(F) if noise_nm == 0 else 0.15 * abs(F) + 0.5
    assert abs(s["F_axial_res_pN"] - F) < tol
    gauss = required_force(BARE, profiles=[path], profile_fit="gaussian", **INVERSE)
    assert abs(gauss.balance.F_axial_res_pN - F) > 0.1 * abs(F)  # what auto no longer takes
