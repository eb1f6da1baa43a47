"""3-D inputs -> one meridian (docs/model.md §12.1 "3-D inputs"): surfaces of revolution of a
known meridian, tilted and moved in space, meshed or voxelised, read back through the site axis
fit (forces.meridian.axis.fit_site_axis) and the sector halves (forces.meridian.surface_fit)."""

import json

import numpy as np
import pytest
from tests.conftest import SHARED_DATA
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.app.surface_files import write_mask_mrc, write_mesh
from endoforce.forces.coat import Coat
from endoforce.forces.meridian.axis import SCATTER_FLOOR_NM
from endoforce.forces.meridian.ingest import load_meridians
from endoforce.forces.meridian.quality import QUALITY_FACTOR
from endoforce.forces.meridian.surface_fit import (
    invagination_asymmetry_nm,
    sector_halves,
    surface_scatter_nm,
)
from endoforce.forces.stage import required_force
from endoforce.forces.surface_synthetic import (
    SitePose,
    meridian_distance_nm,
    revolved_mask,
    revolved_mesh,
    u_pit_meridian,
)
from endoforce.forces.surfaces import mask_points, mesh_points
from endoforce.params import Params
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import ForwardProblem
from endoforce.shapes.known import pulled_tube
from endoforce.shapes.loads import ActinLoad

POSE = SitePose.tilted((12.5, -7.0, 31.0), 25.0, 40.0)
TOMO14 = SHARED_DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
R, Z = u_pit_meridian(depth_nm=100.0, radius_nm=20.0, shoulder_nm=20.0, far_nm=150.0)


def _mesh(r=R, z=Z, pose=POSE, n_phi=64, squash=1.0, noise_nm=0.0):
    mesh = revolved_mesh(r, z, n_phi=n_phi, pose=None)
    pts = mesh.points_nm * np.array([squash, 1.0, 1.0])  # squash != 1: not axisymmetric
    pts = pts + np.random.default_rng(1).normal(0.0, noise_nm, pts.shape)
    return mesh_points(pose.to_world(pts), [mesh.triangles])


def test_the_surface_scatter_is_the_points_own_noise_whatever_the_shape():
    """The scatter of 3-D points about their own surface (surface_fit.surface_scatter_nm):
    ~0 on a clean mesh, round or squashed across its axis (it must not grow with the asymmetry
    it is the yardstick for), the noise on a mesh with Gaussian vertex noise (within 5 %:
    measured 0.499 and 0.978 nm at 0.5 and 1 nm, the neighbours of a point favour those whose
    noise brings them near it), the same with every vertex repeated (an STL's), and a mask's
    voxel centres their uniform spread across the 4 nm sheet, thickness / sqrt(12) = 1.155 nm
    (within 5 %: measured 1.188, the median's correction is Gaussian's)."""
    for squash in (1.0, 1.3, 2.0):
        clean = _mesh(squash=squash)
        assert surface_scatter_nm(clean.xyz_nm, clean.area_nm2) < 1e-3 * SCATTER_FLOOR_NM
    for noise in (0.5, 1.0):
        noisy = _mesh(noise_nm=noise)
        assert surface_scatter_nm(noisy.xyz_nm, noisy.area_nm2) == pytest.approx(noise, rel=0.05)
    twice = np.concatenate([noisy.xyz_nm, noisy.xyz_nm])
    assert surface_scatter_nm(twice, np.tile(noisy.area_nm2, 2)) == pytest.approx(
        surface_scatter_nm(noisy.xyz_nm, noisy.area_nm2), rel=1e-6)
    # and the points a sector curve's bin averages count each point once (the curves' scatter)
    once = sector_halves(noisy.xyz_nm, "pit", area_nm2=noisy.area_nm2)
    assert sector_halves(twice, "pit", once[1], area_nm2=np.tile(noisy.area_nm2, 2))[3] == \
        pytest.approx(once[3], rel=1e-9)
    mask = revolved_mask(R, Z, voxel_nm=2.0, thickness_nm=4.0, pose=POSE)
    voxels = mask_points(mask.volume_zyx, mask.voxel_nm, mask.origin_nm, points="voxels")
    assert surface_scatter_nm(voxels.xyz_nm, voxels.area_nm2) == pytest.approx(
        4.0 / np.sqrt(12.0), rel=0.05)
    assert np.isnan(surface_scatter_nm(clean.xyz_nm[:10]))


def test_a_tilted_meshed_pit_gives_its_meridian_depth_and_axis():
    ms = load_meridians([_mesh()])
    mean = ms.mean()
    # measured: depth 99.993 nm, rms 0.003 nm, asymmetry 0.01 nm (sectors over the invagination)
    assert str(mean.status) == "converged", mean.message
    assert len(ms.halves) == 8
    assert mean.meridian.depth_nm == pytest.approx(100.0, abs=0.05)
    assert mean.rms_residual_nm < 0.05 and mean.asymmetry_nm < 0.2
    # the tube's radius, 20 nm, where it is vertical
    m = mean.meridian
    wall = (m.z_nm - m.z_nm[0] > 40.0) & (m.z_nm - m.z_nm[0] < 60.0)
    assert np.median(m.r_nm[wall]) == pytest.approx(20.0, abs=0.1)


def test_a_voxelised_mask_of_the_pit_gives_its_depth_within_a_voxel():
    """The mask's mid-surface and its voxel centres (points="voxels", the 4 nm sheet's spread
    across it as noise): both converged as fits. Measured: depth 99.8 nm, asymmetry 0.13 nm
    and 0.28 nm; the scatter of their sectors' curves 0.01 and 0.31 nm (their points' about the
    surface 0.04 and 1.19 nm, over the square root of 8 and 15 points per bin), so the limit
    is 3 times the 0.5 nm floor for both. Both take the weight chosen for the forces
    (force_smoothing), not the sectors' cross-validation, which did not smooth the voxel
    centres at all (F_A 224 pN where the clean mesh gives 1.0): no "no smoothing"."""
    mask = revolved_mask(R, Z, voxel_nm=2.0, thickness_nm=4.0, pose=POSE)
    mean = load_meridians([mask_points(mask.volume_zyx, mask.voxel_nm, mask.origin_nm)]).mean()
    assert str(mean.status) == "converged", mean.message
    assert mean.smoothing_criterion == "forces"
    assert mean.meridian.depth_nm == pytest.approx(100.0, abs=1.0)
    assert mean.asymmetry_nm < 1.0
    voxels = load_meridians([mask_points(mask.volume_zyx, mask.voxel_nm, mask.origin_nm,
                                         points="voxels")]).mean()
    assert voxels.smoothing_criterion == "forces" and not voxels.psi_fit.unsmoothed
    assert voxels.scatter_nm < SCATTER_FLOOR_NM and voxels.asymmetry_nm < 0.5 * limit_nm(voxels)


def test_a_strongly_elliptic_meshed_pit_is_stopped_for_its_asymmetry():
    """An elliptic pit, 20 to 40 nm across (squash 2.0): its sectors' curves lie 8.0 nm rms
    apart over the invagination (measured), far beyond 3 times its scatter, which is the mesh's
    own (~0, taken as the 0.5 nm floor) and not the spread of a 45-degree sector across the
    radii of an ellipse (1.77 nm, which hid the asymmetry before): stopped, and the message
    says it is the asymmetry."""
    strong = load_meridians([_mesh(squash=2.0)]).mean()
    assert strong.scatter_nm < SCATTER_FLOOR_NM
    assert strong.asymmetry_nm > 2.0 * QUALITY_FACTOR * SCATTER_FLOOR_NM
    assert str(strong.status) == "stopped"
    assert "the two sides differ by" in strong.message, strong.message


def test_a_mildly_elliptic_meshed_pit_is_stopped_for_its_asymmetry():
    """20 to 26 nm across (squash 1.3): its radii differ by 6 nm, far beyond what a tomogram
    resolves, so one axisymmetric meridian does not describe it. Its sectors' curves, all pairs
    compared over the invagination (surface_fit.invagination_asymmetry_nm), lie 2.59 nm rms
    apart (measured; 1.13 nm over the whole surface and opposite sectors, which was not
    stopped), 1.7 times the limit of 3 times the 0.5 nm floor: the test asks for 1.3 times."""
    mild = load_meridians([_mesh(squash=1.3)]).mean()
    assert mild.scatter_nm < SCATTER_FLOOR_NM
    assert mild.asymmetry_nm > 1.3 * QUALITY_FACTOR * SCATTER_FLOOR_NM
    assert str(mild.status) == "stopped" and "the two sides differ by" in mild.message


def limit_nm(mean):
    """The quality check's limit on the asymmetry of ``mean``, as quality.asymmetry_limit_nm."""
    return QUALITY_FACTOR * max(mean.scatter_nm, SCATTER_FLOOR_NM)


#: The bare membrane of docs/anydepth.md's closed loop (no turgor, sigma 0.02 pN/nm).
BARE = Params(sigma=0.02, P0=0.0, kappa_CGP=0.0)
WALL_FREE = {"wall": "none", "coat": "full", "coat_along": "area", "force_direction": "normal"}


def tube_mesh(noise_nm):
    """The bare tube pulled to ~120 nm by an actin load on 2000 nm^2 (the forward solver;
    F_axial -7.54 pN imposed), cropped at r = 300 nm, its meridian every 2 nm revolved (64
    azimuths), tilted, with Gaussian vertex noise; and the imposed force."""
    r, z, imposed = pulled_tube(BARE.kappa_B, BARE.sigma)
    return _mesh(r, z, noise_nm=noise_nm), imposed


def _forces_or_stopped(run, imposed: float, converged: bool, rel: tuple[float, float, float]):
    """Converged with F_A, F_axial and F_axial_res within ``rel`` of the imposed force, or
    stopped, naming the smoothing."""
    fit, b = run.meridian_fit, run.balance
    if converged:
        assert str(run.status) == "converged", fit.message
        assert b.F_A_pN == pytest.approx(-imposed, rel=rel[0])
        assert b.F_axial_pN == pytest.approx(imposed, rel=rel[1])
        assert b.F_axial_res_pN == pytest.approx(imposed, rel=rel[2])
    else:
        assert str(run.status) == "stopped"
        assert "the forces depend on the smoothing" in fit.message, fit.message


@pytest.mark.slow
def test_noisy_meshes_give_the_forward_force_or_are_stopped():
    """Noisy 3-D inputs take the weight chosen for their forces (force_smoothing: Lepskii's
    balancing principle on the running force, each curve point weighted by the points of its
    bin), and the stage stops a fit whose forces move by more than 10 % (0.5 pN at least) with
    the weight a factor 3.2 either way (force_smoothing.smoothing_spread). The forward tube
    with 0.5 nm vertex noise: converged, F_A, F_axial within 5 % and F_axial_res within 3 % of
    the imposed force (measured 7.69, -7.30, -7.65 pN for -7.54; the sectors'
    cross-validation gave F_A 22 pN, F_axial -110 pN, converged). With 1 nm noise its forces
    are not pinned (measured F_A 81 pN): stopped, naming the smoothing. So is the round pit
    with 0.5 nm noise (measured F_A 5.6 pN, F_axial -168 pN for 0): its cap, tube and
    shoulder meet with jumps of curvature (f_A has derivatives of delta functions there), and
    even its clean mesh's F_A moves between 0.0 and 8.7 pN over decades of the weight."""
    for noise, converged in ((0.5, True), (1.0, False)):
        points, imposed = tube_mesh(noise)
        run = required_force(BARE, profiles=[points], **WALL_FREE)
        assert run.meridian_fit.smoothing_criterion == "forces"
        _forces_or_stopped(run, imposed, converged, rel=(0.05, 0.05, 0.03))
    run = required_force(BARE, profiles=[_mesh(noise_nm=0.5)], **WALL_FREE)
    fit = run.meridian_fit
    assert str(run.status) == "stopped"
    assert "the forces depend on the smoothing" in fit.message
    # symmetric: two independent curves of the curves' scatter lie sqrt(2) times it apart
    # (measured 0.10 against 0.088 nm), a quarter of the limit
    assert "the two sides differ by" not in fit.message
    assert fit.asymmetry_nm == pytest.approx(np.sqrt(2.0) * fit.scatter_nm, rel=0.25)
    assert fit.asymmetry_nm < 0.25 * limit_nm(fit)


@pytest.mark.slow
def test_a_voxelised_mask_of_the_forward_tube_gives_back_its_force_or_is_stopped(tmp_path):
    """The forward tube (F_axial -7.54 pN imposed) voxelised as MemBrain-seg would give it (a
    4 nm sheet, tilted), written as MRC and read back by the forces stage from the file. At 1 nm
    voxels its mid-surface pins the forces: converged, F_A 7.64, F_axial -7.58, F_axial_res
    -7.54 pN measured, asked within 3 %, 3 % and 1 %. At 2 nm voxels (a sheet two voxels
    thick) F_axial moves by 1.0 pN with the weight a factor 3.2 either way: stopped, naming
    the smoothing (its F_axial_res, -7.64 pN, still within 3 %)."""
    r, z, imposed = pulled_tube(BARE.kappa_B, BARE.sigma)
    for voxel_nm, converged in ((1.0, True), (2.0, False)):
        mask = revolved_mask(r, z, voxel_nm=voxel_nm, thickness_nm=4.0, pose=POSE)
        path = write_mask_mrc(mask, tmp_path / f"tube_{voxel_nm:g}nm.mrc")
        run = required_force(BARE, profiles=[path], **WALL_FREE)
        assert run.balance.F_axial_res_pN == pytest.approx(imposed, rel=0.03)
        _forces_or_stopped(run, imposed, converged, rel=(0.03, 0.03, 0.01))


@pytest.mark.slow
def test_a_mesh_and_a_mask_of_the_shipped_tomo14_site_give_its_meridian_back(tmp_path):
    """The shipped Tomo14 tracing's mean meridian (docs/anydepth.md), revolved about a tilted
    axis, written as a .vtp mesh (64 azimuths) and as an MRC mask (1 nm voxels, a 4 nm sheet),
    read back from the files: each 3-D fit gives the tracing's meridian back, converged (the
    revolved site is axisymmetric, where the tracing's own sides are not). Compared from the
    pole (the far-field plane is each fit's own: the tracing's meridian ends rising 3.5 nm, and
    the 3-D fits stop short of that end). Measured: at most 0.03 nm (mesh) and 0.17 nm (mask)
    from it; asked 0.1 nm and half a voxel."""
    m = load_meridians(TOMO14, voxel_nm=1.0).mean().meridian
    r, z = m.r_nm[::10], m.z_nm[::10] - m.z_nm[-1]  # 2 nm apart, far end at z = 0
    mesh = revolved_mesh(r, z, n_phi=64, pose=None)
    files = {0.1: write_mesh(type(mesh)(POSE.to_world(mesh.points_nm), mesh.triangles),
                             tmp_path / "tomo14.vtp"),
             0.5: write_mask_mrc(revolved_mask(r, z, voxel_nm=1.0, thickness_nm=4.0,
                                               pose=POSE), tmp_path / "tomo14.mrc")}
    for tol_nm, path in files.items():
        fit = load_meridians([path]).mean()
        got = fit.meridian
        assert str(fit.status) == "converged", fit.message
        inside = got.s_nm <= m.s_nm[-1] - 20.0
        d = meridian_distance_nm(got.r_nm[inside], got.z_nm[inside] - got.z_nm[0], m.r_nm,
                                 m.z_nm - m.z_nm[0])
        assert np.max(d) < tol_nm, path.name


@pytest.mark.slow
def test_a_noisy_mildly_elliptic_meshed_pit_is_stopped_for_its_asymmetry():
    """The 20 x 26 nm pit with 0.5 and 1 nm vertex noise: its sectors' curves lie 2.57 and
    2.52 nm apart (measured), as without noise, and the limit is the floor's, 1.5 nm (the
    curves' scatter, 0.09 and 0.18 nm, is under it): stopped, for the asymmetry. With the
    points' own scatter as the yardstick (0.98 nm at 1 nm noise, a limit of 2.95 nm) the noisy
    one was not flagged asymmetric (it stopped only for the fit's iteration limit)."""
    for noise in (0.5, 1.0):
        points = _mesh(squash=1.3, noise_nm=noise)
        mean = load_meridians([points]).mean()
        assert str(mean.status) == "stopped" and "the two sides differ by" in mean.message
        assert mean.asymmetry_nm > 1.3 * limit_nm(mean)
    assert mean.asymmetry_nm < QUALITY_FACTOR * surface_scatter_nm(points.xyz_nm,
                                                                   points.area_nm2)


@pytest.mark.slow
def test_the_asymmetry_of_3d_points_does_not_depend_on_the_crop():
    """The 20 x 26 nm pit cropped at 100 and at 300 nm from its axis: the flat far field,
    which agrees on every side, is left out of the asymmetry (the invagination only, where the
    curves lie more than surface_fit.INVAGINATION_NM below the far field), so the two agree to
    0.1 nm (measured 2.568 and 2.545 nm; the whole-surface rms of the axis fit fell from 1.52 to
    0.71 nm with the larger crop)."""
    got = []
    for far_nm in (100.0, 300.0):
        r, z = u_pit_meridian(depth_nm=100.0, radius_nm=20.0, shoulder_nm=20.0, far_nm=far_nm)
        pts = _mesh(r, z, squash=1.3)
        halves, _, _, _ = sector_halves(pts.xyz_nm, "pit", area_nm2=pts.area_nm2)
        got.append(invagination_asymmetry_nm(halves))
    assert got[0] == pytest.approx(got[1], abs=0.1)
    assert min(got) > QUALITY_FACTOR * SCATTER_FLOOR_NM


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
    # measured: 0.018 nm (its sectors over the invagination); asked: under a third of 1.5 nm
    assert summary["asymmetry_nm"] < 0.5
    assert summary["asymmetry_limit_nm"] == pytest.approx(
        QUALITY_FACTOR * max(summary["scatter_nm"], SCATTER_FLOOR_NM), rel=1e-12)
    assert summary["F_axial_res_pN"] == pytest.approx(s["F_axial_res_pN"], rel=1e-9)
