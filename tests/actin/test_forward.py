"""GrowthModel API: stop rules, fixed-q solves, sensitivities, errors, plain-data results,
output files."""

import csv
import dataclasses
import pickle

import numpy as np
import pytest

from endoforce.actin.body import GrowthBody
from endoforce.actin.forward import (
    GrowthConvergenceError,
    GrowthModel,
    GrowthOptions,
    Stop,
    default_stop,
    tanh_profile,
)
from endoforce.app.actin_figures import growth_figure
from endoforce.app.actin_io import read_growth_profile, write_growth_outputs
from endoforce.params import Params
from endoforce.results import Status

COARSE = GrowthOptions(order=2, h_face_nm=4.0, h_far_nm=20.0)
R_GRID = np.linspace(0.0, 100.0, 201)


@pytest.fixture(scope="module")
def model():
    return GrowthModel(Params(), COARSE)


@pytest.fixture(scope="module")
def grown(model):
    return model.solve(tanh_profile(), Stop(t=2.0), R_GRID)


def test_tanh_profile_is_the_paper_start():
    g = tanh_profile(52.5, 0.16)
    assert g(np.array([52.5]))[0] == pytest.approx(0.5)
    assert g(np.array([0.0]))[0] < 1e-3 and g(np.array([100.0]))[0] > 0.999


def test_stop_needs_a_target():
    with pytest.raises(ValueError, match="at least one"):
        Stop()
    with pytest.raises(ValueError, match="positive"):
        Stop(t=-1.0)


def test_stop_at_peak_pull(model):
    res = model.solve(tanh_profile(), Stop(peak_pull_mpa=0.2), R_GRID)
    assert res.peak_pull_mpa == pytest.approx(0.2, rel=1.01e-3)


def test_stop_at_peak_strain(model):
    res = model.solve(tanh_profile(), Stop(peak_strain=0.1), R_GRID)
    assert res.max_strain == pytest.approx(0.1, rel=1.01e-3)
    assert res.t > 0 and res.steps >= 1


def test_solve_fixed_reproduces_solve_and_warm_starts(model, grown):
    g = tanh_profile()
    cold = model.solve_fixed(lambda R: 2.0 * g(R), R_GRID)
    assert cold.t == 1.0
    assert np.max(np.abs(cold.f_sim_mpa - grown.f_sim_mpa)) < 1e-8
    warm = model.solve_fixed(lambda R: 2.05 * g(R), R_GRID, start=grown)
    assert warm.steps == 1 and warm.newton_iterations <= 3


def test_sensitivity_matches_finite_differences_in_the_spatial_frame(model, grown):
    g = tanh_profile()
    basis = [lambda R, c=c: np.exp(-((R - c) / 12.0) ** 2) for c in (25.0, 55.0, 80.0)]
    S = model.sensitivity(grown, basis)
    S_ref = model.sensitivity(grown, basis, frame="reference")
    S_again, dx_face = model.sensitivity(grown, basis, with_face=True)
    # same numbers up to round-off (threaded assembly sums in a varying order)
    assert np.allclose(S_again, S, rtol=1e-10, atol=1e-14)
    assert dx_face.shape == (len(grown.face_R_nm), 3)
    assert S.shape == (len(R_GRID), 3)
    eps = 1e-4
    for j, b in enumerate(basis):
        plus = model.solve_fixed(lambda R, b=b: 2.0 * g(R) + eps * b(R), R_GRID, start=grown)
        minus = model.solve_fixed(lambda R, b=b: 2.0 * g(R) - eps * b(R), R_GRID, start=grown)
        fd = (plus.f_sim_mpa - minus.f_sim_mpa) / (2 * eps)
        assert np.linalg.norm(S[:, j] - fd) < 1e-5 * np.linalg.norm(fd)
        fd_x = (plus.face_x_nm - minus.face_x_nm) / (2 * eps)
        assert np.linalg.norm(dx_face[:, j] - fd_x) < 1e-5 * np.linalg.norm(fd_x)
        fd_ref = (plus.f_sim_ref_mpa - minus.f_sim_ref_mpa) / (2 * eps)
        assert np.linalg.norm(S_ref[:, j] - fd_ref) < 1e-5 * np.linalg.norm(fd_ref)


def test_sensitivity_rejects_a_result_of_another_discretisation(grown):
    other = GrowthModel(Params(), dataclasses.replace(COARSE, h_face_nm=5.0))
    with pytest.raises(ValueError, match="not produced"):
        other.sensitivity(grown, [lambda R: np.ones_like(R)])


def test_an_identical_model_accepts_a_result_as_warm_start(grown):
    twin = GrowthModel(Params(), COARSE)
    warm = twin.solve_fixed(lambda R: 2.0 * tanh_profile()(R), R_GRID, start=grown)
    assert warm.steps == 1 and np.max(np.abs(warm.f_sim_mpa - grown.f_sim_mpa)) < 1e-8


def test_default_stop_is_the_required_peak_pull_or_the_linear_peak_strain():
    params = Params()
    assert default_stop(params) == Stop(peak_pull_mpa=params.P0)
    f = np.array([-0.4, 0.1, 0.2])
    assert default_stop(params, f) == Stop(peak_pull_mpa=0.4)
    assert default_stop(params, f, linear=True) == Stop(peak_strain=0.1)


def test_result_is_plain_data_that_pickles_and_draws_the_figure(grown):
    assert grown.status is Status.CONVERGED and grown.converged and grown.elapsed_s > 0
    again = pickle.loads(pickle.dumps(grown))
    assert np.array_equal(again.f_sim_mpa, grown.f_sim_mpa)
    net = again.network
    assert net.triangles.shape[1] == 3 and len(net.G_zz) == len(net.triangles)
    assert np.all(net.J_e > 0) and net.G_zz.max() > 1.5
    assert growth_figure(again).axes  # drawn from the unpickled result alone
    summary = grown.summary()
    assert summary["status"] == "converged" and summary["t"] == pytest.approx(2.0)
    assert np.allclose(grown.q_on_r, 2.0 * tanh_profile()(R_GRID))


def test_failure_raises_with_the_last_converged_state(model):
    tight = GrowthModel(Params(), GrowthOptions(**{**COARSE.__dict__, "max_steps": 3,
                                                   "dt_initial": 0.1, "dt_max": 0.1}))
    with pytest.raises(GrowthConvergenceError) as err:
        tight.solve(tanh_profile(), Stop(t=5.0), R_GRID)
    last = err.value.last_result
    assert last is not None and 0 < last.t < 5.0 and last.converged


def test_unreachable_target_raises(model):
    opts = GrowthOptions(**{**COARSE.__dict__, "t_max": 0.5})
    with pytest.raises(GrowthConvergenceError, match="not reached"):
        GrowthModel(Params(), opts).solve(tanh_profile(), Stop(peak_pull_mpa=0.5))


def test_spatial_position_maps_reference_radius_onto_the_membrane(grown):
    assert grown.spatial_position(0.0) == pytest.approx(0.0, abs=1e-12)
    x = grown.spatial_position(np.array([30.0, 52.5, 100.0]))
    assert np.all(np.diff(x) > 0) and x[1] < 52.5  # the hole edge slid inward


def test_edge_beyond_the_network_is_zero(grown):
    beyond = grown.r_nm > grown.face_x_nm[-1]
    assert np.all(grown.f_sim_mpa[beyond] == 0.0)


def test_growth_outputs_have_the_spec_columns(grown, tmp_path):
    g = tanh_profile()
    paths = write_growth_outputs(grown, g, None, tmp_path)
    with open(paths["growth_profile.csv"]) as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0])[:4] == ["r_nm", "g", "f_target_mpa", "f_sim_mpa"]
    assert list(rows[0])[4:] == ["R_nm", "x_nm", "f_sim_face_mpa"]
    assert len(rows) == len(R_GRID)
    assert float(rows[10]["f_sim_mpa"]) == pytest.approx(grown.f_sim_mpa[10], rel=1e-8)
    assert paths["growth_fig5.png"].stat().st_size > 10_000
    profile = read_growth_profile(paths["growth_profile.csv"])
    assert np.allclose(profile(R_GRID), g(R_GRID), atol=1e-9)


def test_growth_profile_csv_spatial_columns_carry_a_force_free_face(grown, tmp_path):
    """Read as a user would, with numpy only: the deformed face is in balance (docs/growth.md)."""
    path = write_growth_outputs(grown, tanh_profile(), None, tmp_path, figure=False)[
        "growth_profile.csv"]
    names = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    col = {n: data[:, i] for i, n in enumerate(names)}
    x, f = col["x_nm"], col["f_sim_face_mpa"]
    assert x[-1] == pytest.approx(grown.face_x_nm[-1], abs=1e-6)  # to the end of the face
    assert x[-1] > col["r_nm"][-1]  # which reaches beyond R_A here
    net = np.trapezoid(2 * np.pi * x * f, x)
    assert abs(net) < 1e-3 * np.trapezoid(2 * np.pi * x * np.abs(f), x)
    assert np.array_equal(col["R_nm"], col["r_nm"])


def test_growth_stage_grows_a_profile_file(tmp_path):
    from endoforce.app.stages import growth

    path = tmp_path / "g.csv"
    r = np.linspace(0.0, 100.0, 51)
    with open(path, "w") as fh:
        fh.write("r_nm,g\n" + "".join(f"{a},{b}\n" for a, b in zip(r, tanh_profile()(r),
                                                                   strict=True)))
    res = growth(Params(), profile=path, stop=Stop(t=1.0), options=COARSE, target=False,
                 out_dir=tmp_path / "out", figures=False)
    assert res.growth.t == pytest.approx(1.0)
    assert (tmp_path / "out" / "growth_profile.csv").exists()
    assert not (tmp_path / "out" / "growth_fig5.png").exists()


def test_integration_points_avoid_the_axis(model):
    assert model.integration_radii_nm.min() > 0.0  # u_r / R is never evaluated at R = 0


def test_a_singular_tangent_is_a_failed_step_that_is_cut_and_retried(monkeypatch):
    model = GrowthModel(Params(), COARSE)
    original = GrowthBody.factorise
    calls = {"n": 0}

    def flaky(self):
        calls["n"] += 1
        return False if calls["n"] in (2, 3) else original(self)  # as if NgException

    monkeypatch.setattr(GrowthBody, "factorise", flaky)
    res = model.solve(tanh_profile(), Stop(t=1.0), R_GRID)
    assert res.converged and res.failed_steps >= 1 and res.t == pytest.approx(1.0)
