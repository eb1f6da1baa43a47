"""The inversion algorithms on cheap forward models with the ForwardModel interface (no FE)."""

import pickle

import numpy as np
import pytest

from endoforce.app.inverse_io import write_inversion_outputs
from endoforce.inverse import (
    METHODS,
    GaussNewtonOptions,
    GrowthBasis,
    InversionOptions,
    fit_error,
    invert,
    tanh_profile,
)
from endoforce.params import Params
from endoforce.results import Status

from .fakes import SmoothingForward

R = np.linspace(0.0, 100.0, 201)
BASIS = GrowthBasis.uniform(100.0, 16)


def _synthetic(beta=0.0):
    model = SmoothingForward(R, BASIS, beta=beta)
    c_true = 3.0 * BASIS.project_nonnegative(R, tanh_profile(48.0, 0.12)(R))
    f_target = model.solve_coeffs(c_true).f_sim_mpa
    model.solves = 0
    return model, c_true, f_target


@pytest.mark.parametrize("beta", [0.0, 0.5])
def test_gauss_newton_recovers_a_known_growth_profile(beta):
    model, c_true, f_target = _synthetic(beta)
    res = invert(R, f_target, Params(), "gauss-newton", forward=model,
                 options=InversionOptions(start="tanh"))
    assert res.E_A < 0.01
    g_true = BASIS.evaluate(c_true, R) / BASIS.evaluate(c_true, R).max()
    assert res.hole_radius_nm == pytest.approx(48.0, abs=1.0)
    assert np.max(np.abs(res.g - g_true)) < 0.05
    assert res.reachable is True
    assert res.forward_solves == model.solves
    assert res.history[-1] < 0.1 * res.history[0]


def test_gauss_newton_keeps_growth_non_negative():
    # a target that "wants" shrinkage (negative q) in the centre: bounds must hold
    model, _, f_target = _synthetic()
    f_target = f_target - 0.05 * np.exp(-R**2 / 200.0)
    res = invert(R, f_target, Params(), "gauss-newton", forward=model,
                 options=InversionOptions(start="tanh"))
    assert np.all(np.asarray(res.coeffs) >= 0.0)
    assert res.g.min() >= 0.0


def test_paper_iteration_lowers_the_misfit_from_tanh():
    model, _, f_target = _synthetic()
    res = invert(R, f_target, Params(), "paper", forward=model,
                 options=InversionOptions(start="tanh", n_corrections=3, step=0.5))
    assert len(res.history) == 4
    assert res.history[-1] < res.history[0]
    assert res.forward_solves == 1 + 2 * 3 + 1  # start, two signs per correction, regrowth
    assert res.E_A == pytest.approx(min(res.history), rel=1e-12)


def test_linear_mode_compares_normalised_forces():
    model, _, f_target = _synthetic()
    res = invert(R, 0.01 * f_target, Params(), "paper", linear=True, forward=model,
                 options=InversionOptions(n_corrections=2))
    assert res.linear and res.reachable is None
    assert res.E_A == pytest.approx(fit_error(R, res.f_sim_mpa, 0.01 * f_target, True))


def test_gauss_newton_beats_paper_on_the_same_target():
    model, _, f_target = _synthetic(beta=0.5)
    paper = invert(R, f_target, Params(), "paper", forward=model,
                   options=InversionOptions(start="tanh", step=0.5))
    gn = invert(R, f_target, Params(), "gauss-newton", forward=model,
                options=InversionOptions(start="tanh",
                                         gauss_newton=GaussNewtonOptions(max_iterations=15)))
    assert gn.E_A < paper.E_A


def test_methods_are_registered_in_one_place():
    assert list(METHODS) == ["gauss-newton", "paper"]
    with pytest.raises(ValueError, match="gauss-newton, paper"):
        invert(R, np.ones_like(R), Params(), "lm")


def test_outputs_have_the_spec_columns(tmp_path):
    model, _, f_target = _synthetic()
    res = invert(R, f_target, Params(), "gauss-newton", forward=model)
    paths = write_inversion_outputs(res, tmp_path)
    header = (tmp_path / "growth_profile.csv").read_text().splitlines()[0]
    assert header == "r_nm,g,f_target_mpa,f_sim_mpa,R_nm,x_nm,f_sim_face_mpa"
    assert all(p.exists() for p in paths)
    assert res.status is Status.CONVERGED and res.fit is not None
    # the reachability check keeps its regrown state: a caller draws it without solving again
    assert res.regrown is not None and res.E_A_regrown == pytest.approx(res.E_A, rel=1e-6)
    assert pickle.loads(pickle.dumps(res)).E_A == res.E_A
    assert {"E_A", "hole_radius_nm", "hole_radius_spatial_nm", "mu_A_mpa", "iterations",
            "elapsed_s"} <= set(res.summary())


def test_gauss_newton_pushes_the_network_edge_over_the_uncovered_strip():
    from .fakes import EdgeForward

    model = EdgeForward(R, BASIS)
    c_true = 3.0 * BASIS.project_nonnegative(R, tanh_profile(48.0, 0.12)(R))
    c_true[-1] = 3.0  # edge at 101 nm: the whole membrane covered
    f_target = model.solve_coeffs(c_true).f_sim_mpa
    c0 = c_true.copy()
    c0[-1] = 0.5  # edge at 96 nm: a 4 nm strip uncovered
    from endoforce.inverse.gauss_newton import gauss_newton_fit

    start = model.solve_coeffs(c0)
    assert fit_error(R, start.f_sim_mpa, f_target, False) > 0.05
    run = gauss_newton_fit(model, f_target, c0, linear=False,
                           options=GaussNewtonOptions(smoothness=0.0))
    assert run.state.face_x_nm[-1] >= 100.0
    assert fit_error(R, run.state.f_sim_mpa, f_target, False) < 0.01


def test_on_fit_sees_the_fitted_result_before_its_regrowth():
    """invert's on_fit gets the fit without its reachability check; the final result differs
    only by that check (what endoforce run draws during the regrowth is the final figure)."""
    model, _, f_target = _synthetic()
    seen = []
    res = invert(R, f_target, Params(), "gauss-newton", forward=model,
                 options=InversionOptions(start="tanh"), on_fit=seen.append)
    (early,) = seen
    assert early.reachable is None and early.regrown is None and early.E_A_regrown is None
    assert res.reachable is True and res.forward_solves == early.forward_solves + 1
    for name in ("E_A", "E_A_reference", "hole_radius_nm", "hole_radius_spatial_nm", "t"):
        assert getattr(early, name) == getattr(res, name)
    for name in ("g", "f_sim_mpa", "f_sim_ref_mpa", "f_target_mpa"):
        assert np.array_equal(getattr(early, name), getattr(res, name))


def test_gauss_newton_stops_unreachable_after_the_allowed_failed_iterations():
    """A forward model that cannot solve past a wall (q above 1.5, where the target needs
    about 3): with ``max_failed_iterations`` = 1 (the deep fit's) the fit stops at the first
    iteration whose solve failed from the warm and the cold start, exactly those two failed
    solves, unreachable and not converged, saying why, at a state inside the wall."""
    from endoforce.inverse.forward import ForwardFailure
    from endoforce.inverse.gauss_newton import gauss_newton_fit

    class WallForward(SmoothingForward):
        failed = 0

        def solve_coeffs(self, coeffs, initial=None):
            if np.max(self.Phi @ coeffs) > 1.5:
                self.failed += 1
                raise ForwardFailure("past the wall")
            return super().solve_coeffs(coeffs, initial)

    _, c_true, f_target = _synthetic()
    model = WallForward(R, BASIS)
    run = gauss_newton_fit(model, f_target, 0.3 * c_true, linear=False,
                           options=GaussNewtonOptions(max_failed_iterations=1, irls_rounds=0))
    assert model.failed == 2
    assert not run.converged and run.unreachable is not None
    assert "failed from the warm and the cold start in 1 iteration" in run.message
    assert np.max(BASIS.evaluate(run.coeffs, R)) <= 1.5
