"""Stacked slices -> one meridian in space (docs/model.md §12.1 "Stacked slices"): surfaces of
revolution of a known meridian (a forward-solver shape, a U-shaped pit) cut by parallel planes
off the axis, the axis tilted out of the slices, with noise, written as IMOD model2point text
and read back through the slice axis fit (forces.meridian.slice_axis) and the stacked halves
(forces.meridian.stacked)."""

import functools

import numpy as np
import pytest
from tests.conftest import SHARED_DATA

from endoforce.app.cli_options import SlicesChoice
from endoforce.forces.coat import Coat
from endoforce.forces.meridian.ingest import load_meridians
from endoforce.forces.meridian.stacked import (
    SLICE_MODES,
    StackedSlices,
    choose_slices,
    read_stacked,
    resolve_slices,
)
from endoforce.forces.stage import required_force
from endoforce.forces.surface_synthetic import SitePose, sliced_contours, u_pit_meridian
from endoforce.forces.tracings import ProfileError
from endoforce.params import Params
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import ForwardProblem
from endoforce.shapes.loads import ActinLoad

POSE = SitePose.tilted((400.0, 300.0, 120.0), 25.0, 40.0)
VOXEL_NM = 1.3
KB = Params().kappa_B
COATED = Params(sigma=0.02, P0=0.0, kappa_CGP=2.5 * KB, H0=0.02, gamma=0.2,
                s0=float(np.sqrt(2e4 / np.pi)))


def _write(contours, path, voxel_nm=VOXEL_NM):
    """The contours as IMOD model2point text (object contour x y z, voxels)."""
    rows = [np.column_stack([np.ones(len(c)), np.full(len(c), i + 1), c / voxel_nm])
            for i, c in enumerate(contours)]
    np.savetxt(path, np.concatenate(rows), fmt=["%d", "%d", "%.3f", "%.3f", "%.3f"])
    return path


def test_off_axis_slices_of_a_pit_give_its_meridian():
    """A U-pit 100 nm deep, tube radius R = 20 nm, cut at 0..0.8 R, axis 10 degrees out of the
    slices, 0.5 nm noise. Measured: depth 99.94 nm, tube radius 20.00 nm, rms 0.51 nm,
    asymmetry 0.55 nm (scatter 0.53 nm)."""
    r, z = u_pit_meridian(depth_nm=100.0, radius_nm=20.0, shoulder_nm=20.0, far_nm=150.0)
    cs = sliced_contours(r, z, np.linspace(0.0, 0.8, 9) * 20.0, tilt_deg=10.0, pose=POSE,
                         spacing_nm=3.0, noise_nm=0.5)
    stack = StackedSlices("pit", tuple(f"pit:obj1:c{i}" for i in range(len(cs))), tuple(cs))
    assert choose_slices(stack)[0]
    mean = load_meridians([stack]).mean()
    assert str(mean.status) == "converged", mean.message
    m = mean.meridian
    assert m.depth_nm == pytest.approx(100.0, abs=1.0)
    wall = (m.z_nm - m.z_nm[0] > 40.0) & (m.z_nm - m.z_nm[0] < 60.0)
    assert np.median(m.r_nm[wall]) == pytest.approx(20.0, abs=0.5)
    assert mean.rms_residual_nm < 2 * 0.5 and mean.asymmetry_nm < 3 * 0.5


def test_a_tilted_plane_through_a_tube_is_refused_as_one_contour():
    r, z = u_pit_meridian(depth_nm=100.0, radius_nm=20.0, shoulder_nm=20.0, far_nm=150.0)
    with pytest.raises(ValueError, match="more than one curve"):
        sliced_contours(r, z, [0.0], tilt_deg=30.0)


@pytest.mark.slow
def test_stacked_slices_of_a_forward_shape_give_back_its_force(tmp_path):
    """The coated forward shape of tests/validation/test_closed_loop.py at ~120 nm, sliced at
    0..0.8 of its radius at half depth, axis 8 degrees out of the slices, 0.5 nm noise,
    through ``required_force`` (slices auto -> stacked). Measured: depth 119.09 vs 119.36 nm
    (the traced far field at r = 300 nm), F_axial_res -4.07 vs -4.05 pN."""
    problem = ForwardProblem(kappa_B=COATED.kappa_B, lambda_far=COATED.sigma, P0=0.0,
                             coat=Coat.from_params(COATED, along="area"),
                             load=ActinLoad(area_nm2=2e3))
    sol = continuation(problem, [20, 40, 60, 80, 100, 120], control="arclength").nearest(120)
    m = sol.meridian
    keep = m.r_nm <= 300.0
    r, z = m.r_nm[keep], m.z_nm[keep] - m.z_nm[keep][-1]
    radius = float(r[np.argmax(z > 0.5 * z[0])])
    cs = sliced_contours(r, z, np.linspace(0.0, 0.8, 9) * radius, tilt_deg=8.0, pose=POSE,
                         spacing_nm=3.0, noise_nm=0.5, seed=2)
    path = _write(cs, tmp_path / "slices.txt")
    assert isinstance(resolve_slices([path], VOXEL_NM)[0], StackedSlices)
    run = required_force(COATED, profiles=[path], voxel_nm=VOXEL_NM, wall="none", coat="full",
                         coat_along="area", force_direction="normal")
    s = run.summary()
    assert s["forces_status"] == "converged", s.get("profile_fit_message")
    # summary.json says how the file was read, and why
    (reading,) = s["slices_read_as"]
    assert reading.startswith(f"{path}: stacked slices: 9 open contours in 9 parallel slices")
    assert s["depth_nm"] == pytest.approx(-z[0], rel=0.02)  # to the traced far field
    assert s["F_axial_res_pN"] == pytest.approx(sol.F_axial_pN, rel=0.05)
    # the same file through the axis: each slice a cut through it, shallower off the axis
    through = required_force(COATED, profiles=[path], voxel_nm=VOXEL_NM, wall="none",
                             coat="full", coat_along="area", slices="through-axis")
    assert through.summary()["depth_nm"] < s["depth_nm"]
    assert through.summary()["slices_read_as"] == [
        f"{path}: cuts through the axis: asked for (slices='through-axis')"]


def test_slices_choice_and_its_errors(tmp_path):
    r, z = u_pit_meridian(depth_nm=60.0, radius_nm=20.0, shoulder_nm=20.0, far_nm=150.0)
    cs = sliced_contours(r, z, [0.0, 5.0, 10.0], spacing_nm=3.0)
    path = _write(cs, tmp_path / "three.txt")
    assert choose_slices(read_stacked(path, VOXEL_NM))[0]
    # one slice: through the axis
    one = _write(cs[:1], tmp_path / "one.txt")
    assert resolve_slices([one], VOXEL_NM) == [one]
    assert resolve_slices([path], VOXEL_NM, "through-axis") == [path]
    # a slice thickness of its own scales the third column only
    thick = read_stacked(path, VOXEL_NM, slice_nm=2 * VOXEL_NM)
    plain = read_stacked(path, VOXEL_NM)
    assert thick.contours[0][:, :2] == pytest.approx(plain.contours[0][:, :2])
    assert thick.contours[0][:, 2] == pytest.approx(2 * plain.contours[0][:, 2])
    assert [c.value for c in SlicesChoice] == list(SLICE_MODES)  # the CLI's choices
    with pytest.raises(ValueError, match="not one of"):
        resolve_slices([path], VOXEL_NM, "sideways")
    with pytest.raises(ProfileError, match="slice thickness"):
        read_stacked(path, VOXEL_NM, slice_nm=-1.0)
    with pytest.raises(ProfileError, match="stacked slices"):
        resolve_slices([one], VOXEL_NM, "through-axis", slice_nm=2.0)
    # TomoAugust traces closed rings at 6 heights: not stacked slices, whatever is asked
    rings = SHARED_DATA / "Membrane_TomoAugust_27_earlyCME.txt"
    readings: list[str] = []
    assert resolve_slices([rings], 1.0, readings=readings) == [rings]
    assert readings == [f"{rings}: cuts through the axis: no open contour (closed rings)"]
    with pytest.raises(ProfileError, match="6 closed ring"):
        resolve_slices([rings], 1.0, "stacked")


@pytest.mark.slow
def test_tomo14_is_not_a_surface_of_revolution_whichever_way_its_slices_are_read(tmp_path):
    """Tomo14's 33 open contours lie in parallel slices 2 voxels apart; on the best axis in
    space they stay far apart (measured 7.0 nm rms vs scatter 1.22 nm), so auto reads them
    through the axis, and the stacked reading is stopped as well."""
    import json

    from typer.testing import CliRunner

    from endoforce.app.cli import app

    tomo14 = SHARED_DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
    stack = read_stacked(tomo14, 1.0)
    stacked, why, axis = choose_slices(stack)
    assert not stacked and "no surface of revolution" in why
    assert resolve_slices([tomo14], 1.0) == [tomo14]
    out = tmp_path / "stacked"
    got = CliRunner().invoke(app, ["forces", "--profiles", str(tomo14), "--voxel-nm", "1.0",
                                   "--wall", "none", "--set", "P0=0", "--slices", "stacked",
                                   "--no-figures", "--out", str(out)])
    assert got.exit_code == 0, got.output
    s = json.loads((out / "summary.json").read_text())
    assert s["forces_status"] == "stopped" and s["profile_fit_message"]
    assert s["asymmetry_nm"] > 3 * s["scatter_nm"]
    assert s["asymmetry_nm"] == pytest.approx(axis.asymmetry_nm, rel=1e-9)
    assert s["slices_read_as"] == [f"{tomo14}: stacked slices: asked for (slices='stacked')"]


@functools.lru_cache(maxsize=1)
def _necked():
    """The coated forward shape pulled to ~250 nm (neck ~37 nm), its meridian to r = 300 nm."""
    problem = ForwardProblem(kappa_B=COATED.kappa_B, lambda_far=COATED.sigma, P0=0.0,
                             coat=Coat.from_params(COATED, along="area"),
                             load=ActinLoad(area_nm2=2e3))
    sol = continuation(problem, [20, 60, 100, 140, 180, 220, 250, 270],
                       control="arclength").nearest(250)
    m = sol.meridian
    keep = m.r_nm <= 300.0
    return sol, m.r_nm[keep], m.z_nm[keep] - m.z_nm[keep][-1]


@pytest.mark.slow
def test_slices_parallel_to_a_necked_axis_that_cv_does_not_smooth_are_stopped(tmp_path):
    """Slices exactly parallel to the axis of the necked shape, noise seed 2: the contour CV's
    score is flat at small weights and it picks 2e-7 of the data/penalty scale (edf 164, where
    seed 3 picks ~1e3 of it), so the meridian follows the noise: F_axial_res +20 pN against the
    imposed -7.25 pN, F_axial -1.8e4 pN. It is reported stopped, "no smoothing", never
    converged; seed 3 of the same slices converges to the imposed force within 3 %."""
    sol, r, z = _necked()
    for seed, status in ((2, "stopped"), (3, "converged")):
        cs = sliced_contours(r, z, np.linspace(0.0, 0.8, 9) * sol.neck_radius_nm, tilt_deg=0.0,
                             pose=POSE, spacing_nm=3.0, noise_nm=0.5, seed=seed)
        run = required_force(COATED, profiles=[_write(cs, tmp_path / f"parallel{seed}.txt")],
                             voxel_nm=VOXEL_NM, wall="none", coat="full", coat_along="area",
                             force_direction="normal")
        s = run.summary()
        assert s["forces_status"] == status, (seed, s.get("profile_fit_message"))
        if status == "stopped":
            assert "no smoothing" in s["profile_fit_message"]
        else:
            assert s["F_axial_res_pN"] == pytest.approx(sol.F_axial_pN, rel=0.03)


@pytest.mark.slow
def test_stacked_slices_of_a_necked_forward_shape_give_its_neck_and_force(tmp_path):
    """The coated shape pulled to ~250 nm, with a neck of ~37 nm (as in test_surface_fit), cut
    at 0..0.8 of its neck radius (planes beyond the neck would cut the bulb apart), axis 3
    degrees out of the slices. Measured: depth 257.97 vs 258.23 nm, neck 36.80 vs 36.77 nm,
    F_axial_res -7.33 vs -7.25 pN. (Slices 5 degrees off the axis stop: the fit leaves 24.5 nm
    rms; exactly parallel to it, see the test above; docs/model.md §12.1 "Stacked slices".)"""
    sol, r, z = _necked()
    cs = sliced_contours(r, z, np.linspace(0.0, 0.8, 9) * sol.neck_radius_nm, tilt_deg=3.0,
                         pose=POSE, spacing_nm=3.0, noise_nm=0.5, seed=2)
    path = _write(cs, tmp_path / "necked.txt")
    run = required_force(COATED, profiles=[path], voxel_nm=VOXEL_NM, wall="none", coat="full",
                         coat_along="area", force_direction="normal")
    s = run.summary()
    assert s["forces_status"] == "converged", s.get("profile_fit_message")
    assert s["depth_nm"] == pytest.approx(-z[0], rel=0.02)
    assert s["neck_radius_nm"] == pytest.approx(sol.neck_radius_nm, abs=1.0)
    assert s["F_axial_res_pN"] == pytest.approx(sol.F_axial_pN, rel=0.03)
