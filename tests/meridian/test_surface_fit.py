"""3-D inputs -> one meridian (docs/model.md §12.1 "3-D inputs"): surfaces of revolution of a
known meridian, tilted and moved in space, meshed or voxelised, read back through the site axis
fit (forces.meridian.axis.fit_site_axis) and the sector halves (forces.meridian.surface_fit)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.app.surface_files import write_mesh
from endoforce.forces.coat import Coat
from endoforce.forces.meridian.ingest import load_meridians
from endoforce.forces.meridian.quality import QUALITY_FACTOR
from endoforce.forces.stage import required_force
from endoforce.forces.surface_synthetic import (
    SitePose,
    revolved_mask,
    revolved_mesh,
    u_pit_meridian,
)
from endoforce.forces.surfaces import mask_points, mesh_points
from endoforce.params import Params
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import ForwardProblem
from endoforce.shapes.loads import ActinLoad

POSE = SitePose.tilted((12.5, -7.0, 31.0), 25.0, 40.0)
R, Z = u_pit_meridian(depth_nm=100.0, radius_nm=20.0, shoulder_nm=20.0, far_nm=150.0)


def _mesh(r=R, z=Z, pose=POSE, n_phi=64, squash=1.0):
    mesh = revolved_mesh(r, z, n_phi=n_phi, pose=None)
    pts = mesh.points_nm * np.array([squash, 1.0, 1.0])  # squash != 1: not axisymmetric
    return mesh_points(pose.to_world(pts), [mesh.triangles])


def test_a_tilted_meshed_pit_gives_its_meridian_depth_and_axis():
    ms = load_meridians([_mesh()])
    mean = ms.mean()
    # measured: depth 99.993 nm, rms 0.003 nm, asymmetry 0.06 nm
    assert str(mean.status) == "converged", mean.message
    assert len(ms.halves) == 8
    assert mean.meridian.depth_nm == pytest.approx(100.0, abs=0.05)
    assert mean.rms_residual_nm < 0.05 and mean.asymmetry_nm < 0.2
    # the tube's radius, 20 nm, where it is vertical
    m = mean.meridian
    wall = (m.z_nm - m.z_nm[0] > 40.0) & (m.z_nm - m.z_nm[0] < 60.0)
    assert np.median(m.r_nm[wall]) == pytest.approx(20.0, abs=0.1)


def test_a_voxelised_mask_of_the_pit_gives_its_depth_within_a_voxel():
    mask = revolved_mask(R, Z, voxel_nm=2.0, thickness_nm=4.0, pose=POSE)
    mean = load_meridians([mask_points(mask.volume_zyx, mask.voxel_nm, mask.origin_nm)]).mean()
    # measured: depth 99.82 nm, rms 0.04 nm, asymmetry 0.15 nm, scatter 0.14 nm (2 nm voxels)
    assert str(mean.status) == "converged", mean.message
    assert mean.meridian.depth_nm == pytest.approx(100.0, abs=1.0)
    assert mean.asymmetry_nm < 1.0


def test_an_elliptic_meshed_pit_reports_its_asymmetry_and_a_strong_one_is_stopped():
    """An elliptic pit, 20 to 26 nm across (squash 1.3): its sectors a quarter turn apart
    differ by 1.13 nm rms (measured), reported; that is within 3 times the sectors' scatter
    (0.50 nm), so the fit is converged (before the spline's warm-start rule it ran out of its
    steps and was stopped for that alone). At 20 to 40 nm (squash 2.0) the fit does not
    converge and is stopped. Known gap: on meshes the sectors' scatter grows with the
    ellipticity (1.77 nm at 2.0), so the asymmetry test itself does not fire."""
    mild = load_meridians([_mesh(squash=1.3)]).mean()
    assert mild.asymmetry_nm > 1.0
    assert str(mild.status) == ("stopped" if mild.asymmetry_nm > QUALITY_FACTOR * max(
        mild.scatter_nm, 0.5) else "converged"), mild.message
    strong = load_meridians([_mesh(squash=2.0)]).mean()
    assert str(strong.status) == "stopped" and strong.message
    assert strong.asymmetry_nm > mild.asymmetry_nm


def test_a_meshed_forward_shape_with_a_neck_gives_back_its_force(tmp_path):
    """The closed loop of tests/validation/test_closed_loop.py through a mesh: the coated pit
    pulled to ~250 nm with a neck, revolved (96 azimuths), tilted, written as .stl and read
    back by endoforce forces."""
    kb = Params().kappa_B
    p = Params(sigma=0.02, P0=0.0, kappa_CGP=2.5 * kb, H0=0.02, gamma=0.2,
               s0=float(np.sqrt(2e4 / np.pi)))
    problem = ForwardProblem(kappa_B=p.kappa_B, lambda_far=p.sigma, P0=0.0,
                             coat=Coat.from_params(p, along="area"),
                             load=ActinLoad(area_nm2=2e3))
    curve = continuation(problem, [20, 60, 100, 140, 180, 220, 250, 270], control="arclength")
    sol = curve.nearest(250)
    m = sol.meridian
    keep = m.r_nm <= 300.0
    mesh = revolved_mesh(m.r_nm[keep], m.z_nm[keep] - m.z_nm[-1], n_phi=96, pose=None)
    path = write_mesh(type(mesh)(POSE.to_world(mesh.points_nm), mesh.triangles),
                      tmp_path / "pit.stl")
    run = required_force(p, profiles=[path], wall="none", coat="full", coat_along="area",
                         force_direction="normal")
    s = run.summary()
    assert s["forces_status"] == "converged", s.get("profile_fit_message")
    # measured: F_axial_res -7.24 vs -7.24 pN, neck 38.4 vs 38.4 nm
    assert s["F_axial_res_pN"] == pytest.approx(sol.F_axial_pN, rel=0.03)
    assert s["neck_radius_nm"] == pytest.approx(sol.neck_radius_nm, abs=1.0)
    # the CLI takes the same file
    out = tmp_path / "cli"
    got = CliRunner().invoke(app, ["forces", "--profiles", str(path), "--wall", "none",
                                   "--coat", "full", "--coat-along", "area", "--set",
                                   f"kappa_CGP={p.kappa_CGP}", "--set", "H0=0.02", "--set",
                                   "gamma=0.2", "--set", f"s0={p.s0}", "--set", "sigma=0.02",
                                   "--set", "P0=0", "--no-figures", "--out", str(out)])
    assert got.exit_code == 0, got.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["asymmetry_nm"] < 0.5
    assert summary["F_axial_res_pN"] == pytest.approx(s["F_axial_res_pN"], rel=1e-9)
