"""Study runner in-process (scheduler="synchronous"): records, failures, resume, tables, NetCDF,
the inversion stage and the bootstrap bands."""

from __future__ import annotations

import csv
import json
import types
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from tests.study._study_fakes import CountingPoint, calls_by_key

from endoforce.actin.budget import MassBudget
from endoforce.study import (
    evaluate_point,
    load_bands,
    load_study,
    plot_study,
    run_study,
)

PROFILES = Path(__file__).resolve().parents[2] / "examples" / "synthetic_profiles.csv"


def sweep(**study):
    return {"study": {"name": "fake", "wall": "spring", **study},
            "vary": {"P0": [0.2, 0.5, 1.0], "E_W": [55.0, 110.0]}}


def test_failing_point_is_recorded_and_the_rest_finish(tmp_path):
    fn = CountingPoint(str(tmp_path / "calls"), fail_P0=(0.5,))
    res = run_study(sweep(), tmp_path / "out", scheduler="synchronous", point_fn=fn,
                    progress=False)
    assert (res.n_points, res.n_ok, res.n_failed) == (6, 4, 2)
    rows = list(csv.DictReader(open(res.results_csv)))
    assert [r["status"] for r in rows] == ["ok", "ok", "error", "error", "ok", "ok"]
    assert rows[2]["error"] == "RuntimeError: injected failure at P0=0.5"
    assert float(rows[5]["F_A_pN"]) == 1000.0 * 1.0 + 110.0
    failed = json.loads((tmp_path / "out" / "points" / f"{rows[2]['key']}.json").read_text())
    assert failed["status"] == "error" and "Traceback" in failed["traceback"]
    assert "injected failure" in failed["traceback"]


def test_rerun_skips_finished_points_and_retries_failed_ones(tmp_path):
    calls = tmp_path / "calls"
    out = tmp_path / "out"
    run_study(sweep(), out, scheduler="synchronous", progress=False,
              point_fn=CountingPoint(str(calls), fail_P0=(0.5,)))
    res = run_study(sweep(), out, scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(calls)))
    assert (res.n_skipped, res.n_computed, res.n_ok, res.n_failed) == (4, 2, 6, 0)
    counts = calls_by_key(calls)
    keys = {p.key: p for p in load_study(sweep()).points()}
    assert {k: counts[k] for k in keys} == {
        k: (2 if p.params.P0 == 0.5 else 1) for k, p in keys.items()}
    third = run_study(sweep(), out, scheduler="synchronous", progress=False,
                      point_fn=CountingPoint(str(calls)))
    assert third.n_computed == 0 and sum(calls_by_key(calls).values()) == 8


def test_extending_a_sweep_computes_only_the_new_points(tmp_path):
    calls, out = tmp_path / "calls", tmp_path / "out"
    run_study(sweep(), out, scheduler="synchronous", progress=False,
              point_fn=CountingPoint(str(calls)))
    bigger = sweep()
    bigger["vary"]["P0"] = [0.2, 0.5, 1.0, 0.35]
    res = run_study(bigger, out, scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(calls)))
    assert (res.n_skipped, res.n_computed) == (6, 2)
    rows = list(csv.DictReader(open(res.results_csv)))
    assert len(rows) == 8  # the table holds this study's points only


def test_dataset_has_parameters_as_coordinates_with_units(tmp_path):
    res = run_study(sweep(), tmp_path / "out", scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(tmp_path / "calls"), fail_P0=(0.5,)))
    with xr.open_dataset(res.results_nc, engine="h5netcdf") as ds:
        assert ds["F_A_pN"].dims == ("P0", "E_W")
        assert ds["P0"].attrs["units"] == "MPa" and ds["E_W"].attrs["units"] == "MPa"
        assert ds["F_A_pN"].attrs["units"] == "pN" and ds["R_W_nm"].attrs["units"] == "nm"
        np.testing.assert_allclose(ds["F_A_pN"].sel(P0=1.0).values, [1055.0, 1110.0])
        assert np.isnan(ds["F_A_pN"].sel(P0=0.5)).all()
        assert ds["status"].sel(P0=0.5, E_W=55.0).item() == "error"
        assert ds.attrs["study"] == "fake" and ds.attrs["wall"] == "spring"
    pngs = plot_study(tmp_path / "out")
    assert {p.name for p in pngs} == {"F_A_pN_vs_P0.png", "F_A_pN_vs_E_W.png",
                                     "R_W_nm_vs_P0.png", "R_W_nm_vs_E_W.png"}
    assert all(p.stat().st_size > 1000 for p in pngs)


def test_zip_study_dataset_has_a_point_dimension(tmp_path):
    spec = {"study": {"name": "z", "mode": "zip", "wall": "spring"},
            "vary": {"P0": [0.2, 0.5], "cgp_variant": ["tanh", "gaussian"]}}
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(tmp_path / "calls")))
    with xr.open_dataset(res.results_nc, engine="h5netcdf") as ds:
        assert ds["F_A_pN"].dims == ("point",)
        assert list(ds["cgp_variant"].values) == ["tanh", "gaussian"]
    assert len(plot_study(tmp_path / "out")) == 4


def test_default_point_function_runs_the_spring_bed_forces(tmp_path):
    spec = {"study": {"name": "turgor", "wall": "spring",
                      "outputs": ["F_A_pN", "R_W_nm", "peak_pull_mpa"]},
            "vary": {"P0": [0.5, 1.0]}}
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 2
    from endoforce.forces.balance import compute_forces
    from endoforce.params import Params

    direct = compute_forces(Params(P0=1.0), wall="spring")
    rows = list(csv.DictReader(open(res.results_csv)))
    assert float(rows[1]["F_A_pN"]) == pytest.approx(direct.F_A_pN, rel=1e-12)
    assert float(rows[1]["R_W_nm"]) == pytest.approx(direct.R_W_nm, rel=1e-12)
    # doubling turgor needs more pull (docs/model.md §9: F_A grows with P0)
    assert float(rows[1]["F_A_pN"]) > float(rows[0]["F_A_pN"])


def test_invert_stage_calls_the_inversion_with_the_required_force(tmp_path, monkeypatch):
    seen = []

    def fake_invert(r_nm, f_target_mpa, params, **options):
        seen.append((float(params.Z_p), options, float(np.min(f_target_mpa))))
        # a fitted state that adds Z_p / 10 body volumes (docs/model.md §7, "Mass budget")
        budget = MassBudget(added_volume_nm3=params.Z_p / 10 * 2e6, body_volume_nm3=2e6,
                            hemisphere_volume_nm3=2e6)
        return types.SimpleNamespace(E_A=0.1 + params.Z_p / 1000, hole_radius_nm=47.5,
                                     r_nm=r_nm, g=(r_nm > 47.5).astype(float), budget=budget,
                                     status="converged" if params.Z_p < 20 else "stopped")

    import endoforce.inverse

    monkeypatch.setattr(endoforce.inverse, "invert", fake_invert)
    spec = {"study": {"name": "zp", "wall": "spring", "run": ["forces", "invert"],
                      "outputs": ["F_A_pN", "E_A", "hole_radius_nm", "growth_added_volume_ratio",
                                  "growth_added_subunits", "invert_converged"]},
            "invert": {"method": "paper"}, "vary": {"Z_p": [15.0, 40.0]}}
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 2, res.failures
    assert [s[:2] for s in seen] == [(15.0, {"method": "paper"}), (40.0, {"method": "paper"})]
    assert all(s[2] < 0 for s in seen)  # the target is f_A, which pulls at the centre
    rows = list(csv.DictReader(open(res.results_csv)))
    assert [float(r["E_A"]) for r in rows] == pytest.approx([0.115, 0.14])
    assert [float(r["hole_radius_nm"]) for r in rows] == [47.5, 47.5]
    assert [float(r["invert_converged"]) for r in rows] == [1.0, 0.0]
    # the fit's mass budget under its summary.json names, subunits at 6000 in the body
    assert [float(r["growth_added_volume_ratio"]) for r in rows] == pytest.approx([1.5, 4.0])
    assert [float(r["growth_added_subunits"]) for r in rows] == pytest.approx([9000, 24000])


def test_bootstrap_samples_are_deterministic_and_bands_are_percentiles(tmp_path):
    spec = {"study": {"name": "u", "mode": "bootstrap", "wall": "spring"},
            "bootstrap": {"samples": 200, "seed": 7, "resample": "none",
                          "sample": {"P0": [0.0, 1.0]}}}
    pts = load_study(spec).points()
    assert [p.key for p in pts] == [p.key for p in load_study(spec).points()]
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(tmp_path / "calls")))
    assert res.n_ok == 201
    bands = load_bands(tmp_path / "out")["outputs"]["R_W_nm"]
    # R_W = 40 + 10 P0 with P0 ~ U(0, 1): 5/50/95 % = 40.5 / 45 / 49.5; sampling error of a
    # 200-sample percentile is ~ sqrt(p(1-p)/n) * 10 = 0.15 (5 %) and 0.35 (50 %): allow 3x.
    assert bands["low"] == pytest.approx(40.5, abs=0.46)
    assert bands["median"] == pytest.approx(45.0, abs=1.06)
    assert bands["high"] == pytest.approx(49.5, abs=0.46)
    assert bands["nominal"] == pytest.approx(45.0)  # the nominal point uses the base P0 = 0.5


def test_bootstrap_resamples_the_selected_halves_with_replacement(tmp_path):
    spec = {"study": {"name": "u", "mode": "bootstrap", "wall": "spring",
                      "profiles": str(PROFILES), "selection": "outlier_rejection",
                      "outputs": ["F_A_pN", "R_W_nm", "beta_per_nm2"]},
            "bootstrap": {"samples": 12, "seed": 3, "sample": {"P0": [0.4, 0.6]}}}
    pts = load_study(spec).points()
    n = len(pts[0].halves)
    assert n == 10  # docs/model.md §2: the Outlier Rejection set keeps 3 x 2 + 4 x 1 halves
    assert pts[0].halves == tuple(range(n))
    assert all(len(p.halves) == n and max(p.halves) < n for p in pts[1:])
    assert any(len(set(p.halves)) < n for p in pts[1:])  # with replacement
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False,
                    point_fn=evaluate_point)
    assert res.n_ok == 13, res.failures
    with xr.open_dataset(res.results_nc, engine="h5netcdf") as ds:
        assert ds["f_A_mpa_band"].dims == ("percentile", "r_nm")
        lo, mid, hi = ds["f_A_mpa_band"].values
        assert np.all(lo <= mid + 1e-12) and np.all(mid <= hi + 1e-12)
        assert np.ptp(ds["beta_per_nm2"].values) > 0  # resampling changes the fitted shape
        assert ds["P0"].attrs["units"] == "MPa"
    names = {p.name for p in plot_study(tmp_path / "out")}
    assert {"F_A_pN_bootstrap.png", "R_W_nm_bootstrap.png", "f_A_mpa_band.png"} <= names


def test_interrupt_keeps_finished_points_and_writes_partial_results(tmp_path):
    class Interrupting(CountingPoint):
        def __call__(self, point):
            if point.index == 3:
                raise KeyboardInterrupt
            return super().__call__(point)

    fn = Interrupting(str(tmp_path / "calls"))
    with pytest.raises(KeyboardInterrupt, match="3 of 6 points finished"):
        run_study(sweep(), tmp_path / "out", scheduler="synchronous", point_fn=fn,
                  progress=False)
    rows = list(csv.DictReader(open(tmp_path / "out" / "results.csv")))
    assert [r["status"] for r in rows] == ["ok", "ok", "ok", "missing", "missing", "missing"]
    res = run_study(sweep(), tmp_path / "out", scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(tmp_path / "calls")))
    assert (res.n_skipped, res.n_computed, res.n_ok) == (3, 3, 6)


def test_invert_options_go_to_invert_and_inversion_options(tmp_path, monkeypatch):
    import endoforce.inverse as inverse

    seen = {}

    def fake_invert(r_nm, f_target_mpa, params, method="gauss-newton", *, linear=False,
                    options=inverse.InversionOptions()):
        seen.update(method=method, linear=linear, options=options)
        return types.SimpleNamespace(E_A=0.2, hole_radius_nm=46.0, reachable=True,
                                     r_nm=r_nm, g=np.ones_like(r_nm), budget=None,
                                     status="converged")

    monkeypatch.setattr(inverse, "invert", fake_invert)
    spec = {"study": {"name": "a", "wall": "spring", "run": ["forces", "invert"],
                      "outputs": ["E_A", "reachable"]},
            "invert": {"method": "paper", "linear": True, "n_basis": 8, "start": "lgt"},
            "vary": {"alpha": [0.01]}}
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 1, res.failures
    assert seen["method"] == "paper" and seen["linear"] is True
    assert seen["options"] == inverse.InversionOptions(n_basis=8, start="lgt")
    row = next(csv.DictReader(open(res.results_csv)))
    assert float(row["E_A"]) == 0.2 and float(row["reachable"]) == 1.0


def test_unknown_invert_option_is_a_clear_error():
    from endoforce.study import StudyError

    spec = {"study": {"name": "a", "run": ["forces", "invert"]},
            "invert": {"nbasis": 8}, "vary": {"alpha": [0.01]}}
    with pytest.raises(StudyError, match=r"unknown key in \[invert\] 'nbasis'.*'n_basis'"):
        load_study(spec)
    spec["invert"] = {"method": "magic"}
    with pytest.raises(StudyError, match=r"method='magic' is not one of"):
        load_study(spec)


def test_result_describe_names_counts_and_first_failure(tmp_path):
    res = run_study(sweep(), tmp_path / "out", scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(tmp_path / "calls"), fail_P0=(0.5,)))
    text = res.describe()
    assert "4/6 points ok, 2 failed (0 reused, 6 computed)" in text
    assert "first failure: point 2: RuntimeError: injected failure at P0=0.5" in text


def test_growth_stage_grows_the_tanh_profile_to_the_required_peak_pull(tmp_path, monkeypatch):
    import endoforce.actin.forward as forward
    seen = []

    class FakeModel:
        def __init__(self, params, options):
            seen.append(("init", params.alpha, options.h_face_nm))

        def solve(self, g, stop, r_nm, network=True):
            seen.append(("solve", float(g(np.array([52.5]))[0]), stop.peak_pull_mpa))
            f_sim = np.where(r_nm < 48.0, -stop.peak_pull_mpa, 0.0)
            return types.SimpleNamespace(f_sim_mpa=f_sim, f_sim_ref_mpa=f_sim, t=4.2,
                                         peak_pull_mpa=stop.peak_pull_mpa, max_strain=0.3,
                                         min_Je=0.8, converged=True, newton_iterations=40,
                                         added_volume_nm3=3e6, body_volume_nm3=2e6,
                                         deformed_added_volume_nm3=2.9e6)

    monkeypatch.setattr(forward, "GrowthModel", FakeModel)
    spec = {"study": {"name": "g", "wall": "spring", "run": ["forces", "growth"],
                      "outputs": ["growth_E_A", "growth_t", "peak_pull_mpa",
                                  "growth_forward_added_volume_ratio",
                                  "growth_forward_added_subunits"]},
            "growth": {"h_face_nm": 4.0}, "vary": {"alpha": [0.01, 0.1]}}
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 2, res.failures
    rows = list(csv.DictReader(open(res.results_csv)))
    peak = float(rows[0]["peak_pull_mpa"])
    assert seen[0] == ("init", 0.01, 4.0)
    # the paper's start g = (1/2)(tanh(eta (R - r0)) + 1) is 1/2 at r0 = 52.5 nm; the stop is
    # the required peak pull (docs/model.md §8)
    assert seen[1] == ("solve", 0.5, pytest.approx(peak))
    assert float(rows[0]["growth_t"]) == 4.2
    assert float(rows[0]["growth_forward_added_volume_ratio"]) == pytest.approx(1.5)
    assert float(rows[0]["growth_forward_added_subunits"]) == pytest.approx(9000)
    assert 0 < float(rows[0]["growth_E_A"]) < 1
    with pytest.raises(Exception, match=r"unknown key in \[growth\] 'h_face'"):
        load_study(dict(spec, growth={"h_face": 4.0}))


def test_forces_options_reach_the_forces_stage(tmp_path, monkeypatch):
    """A point runs endoforce.forces.stage.required_force (the function of `endoforce
    forces`) with its [forces] options; the mesh options go to the continuum wall only."""
    import endoforce.forces.balance as balance
    import endoforce.forces.stage as forces_stage
    from endoforce.forces.wall.spring import solve_spring_wall

    seen = []
    real = forces_stage.required_force

    def spy(params, **kwargs):
        seen.append(kwargs)
        return real(params, **{k: v for k, v in kwargs.items() if k != "wall_options"})

    monkeypatch.setattr(forces_stage, "required_force", spy)
    spec = {"study": {"name": "m", "wall": "continuum"},
            "forces": {"include_coat": False, "h_contact_nm": 0.5, "order": 3},
            "vary": {"wall": ["continuum", "spring"]}}
    monkeypatch.setattr(balance, "solve_wall", lambda model, shape, params, r_nm, options:
                        solve_spring_wall(shape, params, r_nm))
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 2, res.failures
    common = {"include_coat": False}
    assert seen[0] == {"wall": "continuum", **common,
                       "wall_options": {"h_contact_nm": 0.5, "order": 3}}
    assert seen[1] == {"wall": "spring", **common}  # mesh options: continuum only


def test_spring_factor_reaches_the_spring_bed_only(tmp_path):
    spec = {"study": {"name": "k", "outputs": ["R_W_nm"]},
            "forces": {"include_coat": False, "include_membrane": False,
                       "k_factor": "calibrated"},
            "vary": {"wall": ["spring"], "P0": [0.5]}}
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 1, res.failures
    import csv

    row = next(csv.DictReader((tmp_path / "out" / "results.csv").open()))
    # the calibrated spring bed gives R_W = 48 nm at baseline by construction (to 1e-4 nm)
    assert abs(float(row["R_W_nm"]) - 48.0) < 1e-4
