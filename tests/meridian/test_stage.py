"""The forces stage and ``endoforce sites`` on membranes of any depth (docs/model.md §10, §12)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tests.meridian.test_ingest import omega
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.app.files import write_synthetic_tracings

runner = CliRunner()


@pytest.fixture(scope="module")
def neck_tracing(tmp_path_factory):
    """Clean tracings (4 contours) of a 99 nm deep Omega-shaped pit with an 11 nm neck."""
    path = tmp_path_factory.mktemp("neck") / "neck.csv"
    return write_synthetic_tracings(omega(np.linspace(0.0, 300.0, 3001)), path, n_contours=4,
                                    noise_nm=0.0)


def _csv(path):
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {n: data[:, i] for i, n in enumerate(header)}


def test_forces_accepts_a_membrane_with_a_neck_and_writes_the_any_depth_contract(neck_tracing,
                                                                               tmp_path):
    res = runner.invoke(app, ["forces", "--profiles", str(neck_tracing), "--wall", "none",
                              "--set", "P0=0", "--no-figures", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["profile_fit"] == "spline"
    assert summary["depth_nm"] == pytest.approx(98.95, abs=0.1)
    assert summary["neck_radius_nm"] == pytest.approx(11.1, abs=0.2)
    for key in ("F_A_pN", "R_W_nm", "F_axial_pN", "F_axial_res_pN", "force_direction", "coat"):
        assert key in summary
    col = _csv(tmp_path / "forces.csv")
    for name in ("s_nm", "r_nm", "z_nm", "f_A_mpa", "f_A_z_mpa", "f_W_mpa", "f_M_mpa",
                 "f_CGP_mpa", "P0_mpa", "lambda_pn_per_nm"):
        assert name in col
    assert np.all(np.diff(col["s_nm"]) > 0) and np.any(np.diff(col["r_nm"]) < 0)  # folds back
    # the file alone integrates to the summary's total (trapezoid on the file's 0.2 nm rows)
    total = np.trapezoid(col["f_A_z_mpa"] * 2 * np.pi * col["r_nm"], col["s_nm"])
    assert total == pytest.approx(summary["F_axial_pN"], rel=1e-6, abs=1e-6)
    # without turgor, wall or a pull from outside the site the membrane's own forces sum to
    # zero (docs/model.md §4, §12.5): the coat "auto" is the full coat on this pit, and both
    # totals, the resultant estimate (psi'' only) and the integral of the distributed force
    # (psi'''), vanish to 1e-3 of the pull F_A (measured 2e-4 and 6e-4 pN against 37 pN; the
    # flat coat gives 97 pN of its own: tests/meridian/test_coat_limit.py)
    assert summary["coat"] == "auto" and summary["coat_model"] == "full"
    assert abs(summary["F_axial_res_pN"]) < 1e-3 * summary["F_A_pN"]
    assert abs(summary["F_axial_pN"]) < 1e-3 * summary["F_A_pN"]


def test_the_graph_path_refuses_the_neck_but_auto_takes_the_spline(neck_tracing, tmp_path):
    res = runner.invoke(app, ["forces", "--profiles", str(neck_tracing), "--profile-fit",
                              "gaussian", "--wall", "spring", "--no-figures", "--out",
                              str(tmp_path)])
    assert res.exit_code == 2
    assert "overhang" in " ".join(res.output.split())


def test_axial_direction_is_refused_where_the_membrane_is_vertical(neck_tracing, tmp_path):
    res = runner.invoke(app, ["forces", "--profiles", str(neck_tracing), "--wall", "none",
                              "--force-direction", "axial", "--no-figures", "--out",
                              str(tmp_path)])
    assert res.exit_code == 2
    assert "vertical" in " ".join(res.output.split())


def test_bands_by_default_take_the_envelope_of_both_methods(tmp_path):
    """--bands N without --band-method: N draws of each method, the band their envelope, each
    method's own band and the parametric draws' noise beside it (docs/model.md §12.7)."""
    path = write_synthetic_tracings(omega(np.linspace(0.0, 300.0, 3001)), tmp_path / "n.csv",
                                    n_contours=6, noise_nm=0.3, seed=1)
    res = runner.invoke(app, ["forces", "--profiles", str(path), "--wall", "none", "--set",
                              "P0=0", "--bands", "4", "--no-figures", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["bands_method"] == "both" and summary["bands_n_draws"] == 8
    assert summary["bands_noise_nm"] == pytest.approx(0.3, rel=0.1)
    for key in ("F_A_band_pN", "F_axial_band_pN", "F_axial_res_band_pN"):
        lo, hi = summary[key]
        (rlo, rhi), (plo, phi) = (summary[key.replace("_pN", f"_{m}_pN")]
                                  for m in ("resample", "parametric"))
        # F_A's reaches down to the pull net of an unresolved push lobe (§12.7 "The pull's
        # edge"; here one that pushes more than the pull pulls: down to 0)
        edge = summary["F_A_edge_pN"] if key == "F_A_band_pN" else None
        low = min(rlo, plo) if edge is None else min(rlo, plo, edge)
        assert np.isfinite(lo) and (lo, hi) == (low, max(rhi, phi))


def test_parametric_bands_re_trace_the_fit(tmp_path):
    path = write_synthetic_tracings(omega(np.linspace(0.0, 300.0, 3001)), tmp_path / "n.csv",
                                    n_contours=4, noise_nm=0.3, seed=1)
    res = runner.invoke(app, ["forces", "--profiles", str(path), "--wall", "none", "--set",
                              "P0=0", "--bands", "3", "--band-method", "parametric",
                              "--no-figures", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["bands_n_draws"] == 3 and summary["bands_method"] == "parametric"
    # the tracing's 0.3 nm, estimated from the fit's residuals (~1300 points: 10 % is > 5 SE)
    assert summary["bands_noise_nm"] == pytest.approx(0.3, rel=0.1)
    for key in ("F_A_band_pN", "F_axial_band_pN", "F_axial_res_band_pN"):
        lo, hi = summary[key]
        assert np.isfinite(lo) and lo <= hi


def test_bands_need_traced_profiles(tmp_path):
    res = runner.invoke(app, ["forces", "--bands", "3", "--out", str(tmp_path)])
    assert res.exit_code == 2 and "bands need traced profiles" in " ".join(res.output.split())


def test_sites_one_row_a_site_resumable_and_a_bad_site_keeps_its_row(neck_tracing, tmp_path):
    bad = tmp_path / "flat.csv"
    x = np.linspace(-100, 100, 80)
    bad.write_text("x_nm,z_nm\n" + "\n".join(f"{a},{0.01 * np.sin(a)}" for a in x) + "\n")
    args = ["sites", str(neck_tracing), str(bad), "--wall", "none", "--set", "P0=0",
            "--scheduler", "synchronous", "--out", str(tmp_path / "out")]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    rows = (tmp_path / "out" / "sites.csv").read_text().splitlines()
    assert rows[0].startswith("site,file,object,status,flag,depth_nm,neck_radius_nm,F_A_pN")
    assert len(rows) == 3
    good = dict(zip(rows[0].split(","), rows[1].split(","), strict=True))
    assert float(good["depth_nm"]) == pytest.approx(98.95, abs=0.1)
    assert "failed" in rows[2] and "usable" in rows[2]
    assert (tmp_path / "out" / "sites_force_depth.png").stat().st_size > 1000
    again = runner.invoke(app, args)
    assert again.exit_code == 0 and "1 reused" in " ".join(again.output.split())


def test_shape_command_writes_the_forward_solution_and_refuses_bad_depths(tmp_path):
    """endoforce shape --base far --set P0=0: a 60 nm tether-like pit (bare membrane, default
    tension); the file's resultant at the far field equals the applied force (docs/model.md
    §12.5) to 1e-4."""
    res = runner.invoke(app, ["shape", "--depth", "30", "--depth", "60", "--base", "far",
                              "--set", "P0=0", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "converged"
    assert summary["depth_nm"] == pytest.approx(60.0, abs=1e-6)
    assert summary["F_pN"] < 0  # a pull into the cell holds the pit
    col = _csv(tmp_path / "shape.csv")
    assert col["F_mem_pN"][-1] == pytest.approx(-summary["F_axial_pN"], rel=1e-4)
    for name in ("force_depth.csv", "shapes.csv", "shape.png"):
        assert (tmp_path / name).stat().st_size > 100
    bad = runner.invoke(app, ["shape", "--depth", "60", "--depth", "30", "--out",
                              str(tmp_path / "bad")])
    assert bad.exit_code == 2 and "increasing" in " ".join(bad.output.split())


def test_shape_command_takes_the_turgor_of_the_parameters_and_says_what_fails(tmp_path):
    """--set P0 is the one pressure: the default base contact holds it; base far refuses it
    (exit 2, named); a base radius <= 0 is refused; a depth the wall's base cannot reach exits
    3 with the points before it on disk (docs/model.md §12.8)."""
    res = runner.invoke(app, ["shape", "--depth", "20", "--set", "P0=0.2", "--no-figures",
                              "--out", str(tmp_path / "ok")])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "ok" / "summary.json").read_text())
    assert summary["P0_mpa"] == 0.2 and summary["base"] == "contact"
    assert summary["params"]["P0"] == 0.2
    far = runner.invoke(app, ["shape", "--base", "far", "--out", str(tmp_path / "far")])
    assert far.exit_code == 2 and "no wall" in " ".join(far.output.split())
    radius = runner.invoke(app, ["shape", "--base", "fixed", "--base-radius-nm", "-5",
                                 "--out", str(tmp_path / "radius")])
    assert radius.exit_code == 2 and "base_radius_nm=-5.0 must be > 0" in " ".join(
        radius.output.split())
    short = runner.invoke(app, ["shape", "--depth", "40", "--base-radius-nm", "11",
                                "--no-figures", "--out", str(tmp_path / "short")])
    assert short.exit_code == 3 and "reached the base radius" in " ".join(short.output.split())
    rows = (tmp_path / "short" / "force_depth.csv").read_text().splitlines()
    assert rows[0].startswith("depth_nm,F_pN,") and len(rows) >= 2


def test_the_paper_stage_with_the_full_coat_runs_the_any_depth_path_on_the_gaussian(tmp_path):
    """--coat full on the baseline dimple: no §6 balance, the §12 one on the Gaussian; F_A
    within 3 % of the flat coat's and the central pull more than doubled (docs/anydepth.md)."""
    out = {}
    for coat in ("flat", "full"):
        res = runner.invoke(app, ["forces", "--wall", "spring", "--coat", coat, "--no-figures",
                                  "--out", str(tmp_path / coat)])
        assert res.exit_code == 0, res.output
        out[coat] = json.loads((tmp_path / coat / "summary.json").read_text())
    assert out["full"]["coat"] == "full" and out["flat"]["coat"] == "flat"
    assert out["full"]["F_A_pN"] == pytest.approx(out["flat"]["F_A_pN"], rel=0.03)
    assert out["full"]["peak_pull_mpa"] > 2 * out["flat"]["peak_pull_mpa"]
    assert out["full"]["neck_radius_nm"] is None


def test_bands_on_graph_profiles_bootstrap_the_gaussian_fit(tmp_path):
    from tests.conftest import EXAMPLE_PROFILES

    res = runner.invoke(app, ["forces", "--profiles", str(EXAMPLE_PROFILES), "--wall", "spring",
                              "--bands", "5", "--no-figures", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    lo, hi = summary["F_A_band_pN"]
    assert lo <= hi and lo > 0
    assert summary["bands_n_draws"] == 5 and "f_M_from" in summary
    # the default "both": the Gaussian fit has no parametric draws, so resampled halves only
    assert summary["bands_method"] == "resample" and "F_A_band_resample_pN" not in summary
