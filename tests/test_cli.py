"""Command line: outputs of docs/model.md §10 and clear errors for bad input (exit codes)."""

import json

import numpy as np
import pytest
from tests.conftest import EXAMPLE_PROFILES, SHARED_DATA
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.params import Params

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def text(res) -> str:
    """The output with rich's line wrapping undone."""
    return " ".join(res.output.split())


def test_forces_spring_writes_the_contract(tmp_path):
    res = run("forces", "--wall", "spring", "--out", tmp_path)
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("F_A_pN", "R_W_nm", "net_force_residual", "delta_nm", "beta_per_nm2", "params"):
        assert key in summary
    assert abs(summary["net_force_residual"]) < 1e-3
    header = (tmp_path / "forces.csv").read_text().splitlines()[0].split(",")
    assert header[:6] == ["r_nm", "f_A_mpa", "f_W_mpa", "f_M_mpa", "f_CGP_mpa", "P0_mpa"]
    for name in ("s_nm", "z_nm", "f_A_n_mpa", "f_A_z_mpa", "lambda_pn_per_nm"):  # §12 columns
        assert name in header
    data = np.loadtxt(tmp_path / "forces.csv", delimiter=",", skiprows=1)
    col = {n: data[:, i] for i, n in enumerate(header)}
    assert col["f_A_mpa"][0] < 0  # pulling on the axis
    # the file alone integrates: the z-force over the membrane area, 2 pi r ds, equals the
    # projected-area integral 2 pi r dr of f_A (to 1e-4 of the gross force)
    by_area = np.trapezoid(col["f_A_z_mpa"] * 2 * np.pi * col["r_nm"], col["s_nm"])
    by_disk = np.trapezoid(col["f_A_mpa"] * 2 * np.pi * col["r_nm"], col["r_nm"])
    gross = np.trapezoid(np.abs(col["f_A_mpa"]) * 2 * np.pi * col["r_nm"], col["r_nm"])
    assert abs(by_area - by_disk) < 1e-4 * gross
    for png in ("forces.png", "profile.png", "coat_force.png"):
        assert (tmp_path / png).stat().st_size > 1000


def test_forces_from_a_real_tracing_lists_the_skipped_contours(tmp_path):
    tomo14 = SHARED_DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
    res = run("forces", "--wall", "spring", "--profiles", tomo14, "--voxel-nm", "1.0",
              "--profile-fit", "gaussian", "--out", tmp_path)
    assert res.exit_code == 0, res.output
    out = text(res)
    assert out.count("skipped") == 5  # every skipped contour, with its reason
    assert "only 7 points" in out and out.count("no clear axis") == 4
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["A_nm"] == pytest.approx(260.2974, rel=1e-6)  # 58 halves of 29 contours
    assert summary["profile_fit_status"] == "stopped"  # the Gaussian sits on its bound


def test_auto_profile_fit_takes_the_spline_for_a_pit_deeper_than_wide(tmp_path):
    """Tomo14's mean profile rises at up to |dw/dr| = 5 (a 93 nm deep pit): the Gaussian graph
    cannot follow it (its fit ends on a bound), so the default fit is the arc-length spline."""
    tomo14 = SHARED_DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
    res = run("forces", "--wall", "none", "--set", "P0=0", "--profiles", tomo14, "--voxel-nm",
              "1.0", "--no-figures", "--out", tmp_path)
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["profile_fit"] == "spline"
    # an asymmetric site of slices partly off the axis: the fit says one meridian does not
    # describe it, and its depth (71 nm) lies among its halves' (the median half's ~85 nm)
    assert summary["forces_status"] == "stopped" and summary["profile_fit_message"]
    assert 40.0 < summary["depth_nm"] < 130.0


def test_forces_from_profiles_and_selection(tmp_path):
    res = run("forces", "--wall", "spring", "--profiles", EXAMPLE_PROFILES,
              "--selection", "outlier_rejection", "--out", tmp_path)
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["selection"] == "outlier_rejection"
    assert summary["params"]["A"] == pytest.approx(8.5, abs=0.5)


def test_polynomial_f_M_option(tmp_path):
    res = run("forces", "--wall", "spring", "--fm-from", "polynomial", "--poly-fit-max-nm", 60,
              "--out", tmp_path)
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize("args, message", [
    (["--set", "E_W=-5"], "E_W"),
    (["--set", "nu_W=0.7"], "nu_W"),
    (["--set", "Px=1"], "unknown parameter 'Px'"),
    (["--set", "P0=abc"], "not a number"),
    (["--set", "P0=nan"], "not finite"),
])
def test_bad_parameters_exit_nonzero_with_a_message(tmp_path, args, message):
    res = run("forces", "--wall", "spring", "--out", tmp_path, *args)
    assert res.exit_code == 2
    assert message in text(res)


@pytest.mark.parametrize("content, message", [
    ("", "empty"),
    ("x_nm,q\n1,2\n", "missing column"),
    ("x_nm,z_nm\n" + "".join(f"{i},nan\n" for i in range(20)), "NaN"),
    ("x_nm,z_nm\n" + "".join(f"{i},0\n" for i in range(-30, 30)), "none of the 1 profiles"),
])
def test_bad_profile_files_exit_nonzero(tmp_path, content, message):
    f = tmp_path / "p.csv"
    f.write_text(content)
    res = run("forces", "--wall", "spring", "--profiles", f, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    assert message in text(res)


def test_missing_profile_file(tmp_path):
    res = run("forces", "--wall", "spring", "--profiles", tmp_path / "nope.csv", "--out",
              tmp_path)
    assert res.exit_code == 2 and "no such profile file" in text(res)


def test_growth_command_writes_growth_profile_csv(tmp_path):
    res = run("growth", "--profile", "tanh", "--h-face-nm", 5, "--order", 2, "--no-target",
              "--out", tmp_path)
    assert res.exit_code == 0, res.output
    header = (tmp_path / "growth_profile.csv").read_text().splitlines()[0]
    assert header.startswith("r_nm,g,f_target_mpa,f_sim_mpa,")
    data = np.loadtxt(tmp_path / "growth_profile.csv", delimiter=",", skiprows=1)
    assert data[0, 3] < 0 < data[-200, 3]  # pull in the centre, push in the ring
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["peak_pull_sim_mpa"] == pytest.approx(0.5, rel=2e-3)
    assert (tmp_path / "growth_fig5.png").stat().st_size > 1000
    # the forward run's mass budget (docs/model.md §7) and its figure
    assert 0 < summary["growth_added_volume_ratio"] == pytest.approx(
        summary["growth_added_volume_nm3"] / summary["growth_body_volume_nm3"])
    assert summary["growth_reference_subunits"] == 6000
    assert (tmp_path / "growth_added_volume.png").stat().st_size > 1000


def test_growth_frame_option_reaches_the_model_and_summary(tmp_path):
    """--growth-frame membrane grows in the membrane frame (docs/model.md §7 "Frames") and
    says so in summary.json; with --linear it is refused with a clear error (exit 2)."""
    res = run("growth", "--h-face-nm", 5, "--order", 2, "--no-target", "--no-figures",
              "--t", 1, "--growth-frame", "membrane", "--out", tmp_path)
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["growth_frame"] == "membrane" and summary["growth_status"] == "converged"
    res = run("growth", "--linear", "--growth-frame", "membrane", "--out", tmp_path / "lin")
    assert res.exit_code == 2 and "nonlinear" in text(res)
    for command in ("growth", "invert", "run"):
        assert "--growth-frame" in text(run(command, "--help"))


def test_growth_command_rejects_a_missing_profile(tmp_path):
    res = run("growth", "--profile", tmp_path / "g.csv", "--out", tmp_path)
    assert res.exit_code == 2 and "no such file" in text(res)


def test_study_command_runs_resumes_and_rejects_bad_files(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[study]\nname = "t"\nwall = "spring"\noutputs = ["F_A_pN", "R_W_nm"]\n'
                 '[vary]\nP0 = [0.3, 0.5]\n')
    res = run("study", f, "--out", tmp_path / "o", "--scheduler", "synchronous")
    assert res.exit_code == 0, res.output
    assert "2 computed" in text(res)
    res = run("study", f, "--out", tmp_path / "o", "--scheduler", "synchronous")
    assert "2 reused, 0 computed" in text(res)
    f.write_text('[study]\nname = "t"\n[vary]\nP00 = [1]\n')
    res = run("study", f, "--out", tmp_path / "o2", "--scheduler", "synchronous")
    assert res.exit_code == 2 and "did you mean 'P0'" in text(res)


@pytest.mark.slow
def test_run_end_to_end_writes_every_file_and_key_of_the_output_contract(tmp_path):
    res = run("run", "--out", tmp_path, "--h-face-nm", 4)
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("F_A_pN", "R_W_nm", "net_force_residual", "delta_nm", "beta_per_nm2", "params",
                "E_A", "hole_radius_nm", "hole_radius_spatial_nm", "mu_A_mpa", "iterations",
                "wall_time_s"):
        assert key in summary, key
    assert summary["R_W_nm"] == pytest.approx(48.0, abs=0.2)
    assert summary["E_A"] < 0.1 and 40 < summary["hole_radius_spatial_nm"] < 55
    assert (tmp_path / "forces.csv").read_text().startswith(
        "r_nm,f_A_mpa,f_W_mpa,f_M_mpa,f_CGP_mpa,P0_mpa")
    assert (tmp_path / "growth_profile.csv").read_text().startswith(
        "r_nm,g,f_target_mpa,f_sim_mpa")
    report = (tmp_path / "report.html").read_text()
    assert report.count("data:image/png;base64,") >= 6  # figures embedded: self-contained
    assert "Force per filament" in report and "Euler buckling" in report


def test_command_line_choices_are_the_registered_methods_and_walls():
    import endoforce.choices
    from endoforce.app.cli import InvertMethod, WallChoice
    from endoforce.forces.balance import WALL_MODELS, solve_wall
    from endoforce.forces.profile import PSI_FIT_MAX_NM
    from endoforce.forces.shape import GaussianShape
    from endoforce.inverse import METHODS

    assert [m.value for m in InvertMethod] == list(METHODS)
    assert [w.value for w in WallChoice] == list(WALL_MODELS)
    # the CLI's light copy is the solvers' tuple, and the dispatch knows every name in it
    assert WALL_MODELS is endoforce.choices.WALL_MODELS
    assert PSI_FIT_MAX_NM == endoforce.choices.PSI_FIT_MAX_NM
    shape, r = GaussianShape.from_params(Params()), np.linspace(0.0, 100.0, 11)
    with pytest.raises(ValueError, match="not one of continuum, spring"):
        solve_wall("no-such-wall", shape, Params(), r)


#: Heavy packages that ``import endoforce.app.cli`` (and so ``endoforce --help``) must not load.
HEAVY = ("numpy", "scipy", "scipy.integrate", "ngsolve", "netgen", "matplotlib", "dask",
         "xarray", "h5netcdf", "imodmodel", "pydantic")


@pytest.mark.parametrize("code", ["import endoforce.app.cli",
                                  "import sys; sys.argv = ['endoforce', '--help']\n"
                                  "import endoforce.app.cli\n"
                                  "try:\n    endoforce.app.cli.app()\n"
                                  "except SystemExit:\n    pass"])
def test_importing_the_cli_and_its_help_loads_no_heavy_package(code):
    """Structural start-up check (issue 11), in a fresh interpreter: the command bodies import
    their stages; the module itself only typer, rich and light endoforce modules."""
    import subprocess
    import sys

    probe = code + f"\nimport sys\nprint(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == "[]", res.stdout


def test_no_figures_writes_the_csvs_and_summary_only(tmp_path):
    res = run("forces", "--wall", "spring", "--no-figures", "--out", tmp_path / "f")
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == ["forces.csv", "summary.json"]
    res = run("growth", "--h-face-nm", 5, "--order", 2, "--no-target", "--no-figures",
              "--out", tmp_path / "g")
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "g").iterdir()) == ["growth_profile.csv",
                                                                   "summary.json"]
    for command in ("forces", "growth", "invert", "run"):
        assert "--no-figures" in text(run(command, "--help"))


def test_help_prints_bracketed_text_literally():
    res = run("forces", "--help")
    assert res.exit_code == 0, res.output
    out = text(res)
    assert "h_W [nm]" in out and "[params]" in out and "kappa_CGP [pN*nm]" in out


def test_growth_help_states_the_stop_rule():
    out = text(run("growth", "--help"))
    assert "required peak max(-f_A)" in out and "P0" in out and "--no-target" in out


def test_study_errors_keep_table_names_on_one_line(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[study]\nname = "t"\n')
    res = run("study", f, "--out", tmp_path / "o", "--scheduler", "synchronous")
    assert res.exit_code == 2
    errors = [ln for ln in res.output.splitlines() if ln.startswith("error:")]
    assert errors == [f"error: {f}: nothing to vary: add a [vary] table"]


def test_version():
    import endoforce

    res = run("--version")
    assert res.exit_code == 0
    assert res.output.strip() == f"endoforce {endoforce.__version__}" == "endoforce 0.1.0"


def test_info_lists_versions_threads_and_cores():
    import os

    import ngsolve
    import numpy

    res = run("info")
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    assert lines[0] == "endoforce 0.1.0" and lines[1].startswith("python 3.")
    for name, version in (("ngsolve", ngsolve.__version__), ("numpy", numpy.__version__)):
        assert f"{name} {version}" in lines
    for name in ("scipy", "dask", "matplotlib", "xarray"):
        assert any(ln.startswith(f"{name} ") for ln in lines), name
    assert f"cores: {len(os.sched_getaffinity(0))} usable of {os.cpu_count()}" in lines
    assert any(ln.startswith("ngsolve threads: ") and "TaskManager" in ln for ln in lines)
    assert any(ln.startswith("blas: ") and " threads " in ln for ln in lines)
    # the suite's own cache folder (tests/conftest.py)
    assert any(ln.startswith(f"cache: {os.environ['ENDOFORCE_CACHE_DIR']} (")
               for ln in lines)


def test_citation_cff_names_the_package_version_and_the_paper():
    import re

    from tests.conftest import REPO

    import endoforce

    cff = (REPO / "CITATION.cff").read_text()
    version = re.search(r"^version:\s*['\"]?([^'\"\s]+)", cff, re.MULTILINE)
    assert version is not None and version.group(1) == endoforce.__version__
    assert "cff-version: 1.2.0" in cff and "license: MIT" in cff
    assert "doi: 10.1103/PhysRevE.95.052414" in cff
    assert "MIT License" in (REPO / "LICENSE").read_text()


@pytest.mark.parametrize("target", [True, False])
def test_growth_stops_at_the_required_peak_with_a_target_else_at_P0(monkeypatch, target):
    """docs/model.md §10: with --target the stop is the inversion's, max(-f_A); without, P0."""
    import types

    import endoforce.actin.forward as forward
    import endoforce.app.stages as stages
    from endoforce.params import Params

    r = np.linspace(0.0, 100.0, 201)
    f_A = np.where(r < 48.0, -0.57, 0.2)
    fake_forces = types.SimpleNamespace(balance=types.SimpleNamespace(r_nm=r, f_A_mpa=f_A))
    monkeypatch.setattr(stages, "forces", lambda *a, **k: fake_forces)
    stops = []

    class FakeModel:
        def __init__(self, params, options):
            pass

        def solve(self, g, stop, r_nm, network=True):
            stops.append(stop)
            return types.SimpleNamespace(t=1.0, steps=1, newton_iterations=1,
                                         peak_pull_mpa=stop.peak_pull_mpa, min_Je=1.0)

    monkeypatch.setattr(forward, "GrowthModel", FakeModel)
    log = []
    stages.growth(Params(), target=target, figures=False, progress=log.append)
    assert stops[0].peak_pull_mpa == pytest.approx(0.57 if target else Params().P0)
    rule = "required peak max(-f_A)" if target else "P0 (no target force)"
    assert any(rule in line for line in log), log


def test_report_captions_number_the_figures_as_the_paper():
    """Fig. 7: the linear-strain normalised fit; Fig. 9 (a) g, (b) forces: the full-magnitude
    fit (docs/model.md §10, Files)."""
    from pathlib import Path

    from endoforce.app.report import CAPTIONS, figure_order

    assert CAPTIONS["linear_growth_profile"].startswith("Fig. 7 ")
    assert CAPTIONS["linear_growth_force_fit"].startswith("Fig. 7 ")
    assert CAPTIONS["growth_profile"].startswith("Fig. 9a ")
    assert CAPTIONS["growth_force_fit"].startswith("Fig. 9b ")
    assert not any(c.startswith("Fig. 8") for c in CAPTIONS.values())
    names = [Path(f"{k}.png") for k in ("growth_force_fit", "x", "growth_profile", "profile")]
    assert [p.stem for p in figure_order(names)] == ["profile", "growth_profile",
                                                      "growth_force_fit", "x"]
