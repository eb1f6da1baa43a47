"""ParaView export (docs/model.md §10): the .vtu files read back with meshio hold the named
fields, finite, and the physics of the state they were written from."""

import numpy as np
import pytest
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.params import Params

meshio = pytest.importorskip("meshio")

WALL_FIELDS = {"displacement_nm": 3, "sigma_rr_mpa": 1, "sigma_zz_mpa": 1, "sigma_rz_mpa": 1,
               "sigma_tt_mpa": 1}
ACTIN_FIELDS = {**WALL_FIELDS, "G_zz": 1, "J_e": 1}


def read_fields(path, expected):
    """Points and point fields (scalars flattened) of a .vtu, checked by name, shape, finite."""
    mesh = meshio.read(path)
    assert [c.type for c in mesh.cells] == ["triangle"]
    assert set(mesh.point_data) == set(expected)
    out = {}
    for name, n in expected.items():
        data = mesh.point_data[name]
        assert data.shape == (len(mesh.points), n), name
        assert np.all(np.isfinite(data)), name
        out[name] = data[:, 0] if n == 1 else data
    return mesh.points, out


@pytest.fixture(scope="module")
def baseline_forces(tmp_path_factory):
    from endoforce.app.stages import forces

    out = tmp_path_factory.mktemp("forces")
    lines = []
    run = forces(Params(), out_dir=out, figures=False, vtk=True, progress=lines.append)
    return run, out, lines


def test_wall_vtu_files_are_written_with_their_fields(baseline_forces):
    run, out, lines = baseline_forces
    assert run.balance.F_A_pN == pytest.approx(2787.4, abs=0.05)  # --vtk only adds files
    for name in ("wall_membrane.vtu", "wall_cell_wall.vtu"):
        read_fields(out / name, WALL_FIELDS)
    assert any("wall_membrane.vtu, wall_cell_wall.vtu" in line for line in lines)


def test_recovered_wall_stress_carries_the_turgor_force(baseline_forces):
    """The cell wall's sigma_zz on the contact face integrates (2 pi r) to -P0 pi R_A^2 (eq. 13),
    evaluated from the recovered field and from the points of the file."""
    from endoforce.app.wall_vtk import recover_wall_fields

    run, out, _ = baseline_forces
    b = run.balance
    _, check = recover_wall_fields(b.shape, b.params, b.wall)
    turgor = b.params.P0 * np.pi * b.params.R_A ** 2
    assert check.turgor_force_pn == pytest.approx(turgor)
    assert abs(check.face_force_rel) < 1e-3
    assert check.face_force_membrane_pn == pytest.approx(-turgor, rel=1e-3)
    # the gap is closed wherever contact force acts, and never negative
    assert check.gap_error_nm < 1e-9 and check.min_gap_nm > -1e-9
    points, fields = read_fields(out / "wall_cell_wall.vtu", WALL_FIELDS)
    face = np.abs(points[:, 1]) < 1e-9
    r, inv = np.unique(points[face, 0], return_inverse=True)
    s_zz = np.bincount(inv, weights=fields["sigma_zz_mpa"][face]) / np.bincount(inv)
    # compressive, up to the FE stress's overshoot at the edge of contact
    assert np.all(s_zz <= 0.05 * np.max(np.abs(s_zz)))
    assert np.trapezoid(2 * np.pi * r * s_zz, r) == pytest.approx(-turgor, rel=1e-2)


def test_membrane_bottom_follows_the_profile_shifted_by_delta(baseline_forces):
    """u_z on the membrane's lower face z = -h_M is w(r) + delta (docs/model.md §5)."""
    run, out, _ = baseline_forces
    b = run.balance
    points, fields = read_fields(out / "wall_membrane.vtu", WALL_FIELDS)
    bottom = np.abs(points[:, 1] + b.params.h_M) < 1e-9
    assert bottom.sum() > 100
    expected = b.shape(points[bottom, 0]) + b.delta_nm
    assert np.max(np.abs(fields["displacement_nm"][bottom, 1] - expected)) < 1e-3
    assert np.all(fields["displacement_nm"][:, 2] == 0.0)


def test_spring_wall_writes_no_vtu_and_says_so(tmp_path):
    from endoforce.app.stages import forces

    lines = []
    forces(Params(), wall="spring", out_dir=tmp_path, figures=False, vtk=True,
           progress=lines.append)
    assert not list(tmp_path.glob("*.vtu"))
    assert any("spring wall has no finite-element fields" in line for line in lines)


@pytest.mark.slow
def test_actin_vtu_holds_the_grown_network(tmp_path):
    """actin.vtu of a growth run: J_e in (0, 2], u_z = 0 on the membrane face Z = 0, and
    -sigma_zz there is the traction f_sim the run reports (docs/model.md §7)."""
    from endoforce.app.stages import growth

    run = growth(Params(), target=False, out_dir=tmp_path, figures=False, vtk=True)
    points, fields = read_fields(tmp_path / "actin.vtu", ACTIN_FIELDS)
    J_e = fields["J_e"]
    assert np.all((J_e > 0) & (J_e <= 2))
    assert J_e.min() == pytest.approx(run.growth.min_Je, abs=0.02)
    assert fields["G_zz"].max() > 1.5 and fields["G_zz"].min() > 0.99
    face = np.abs(points[:, 1]) < 1e-9
    assert np.all(fields["displacement_nm"][face, 1] == 0.0)
    g = run.growth
    R = points[face, 0]
    f_face = np.interp(R, g.face_R_nm, g.face_f_mpa)
    touching = R < g.face_R_nm[-1] * 0.98
    peak = np.max(np.abs(g.face_f_mpa))
    err = np.abs(-fields["sigma_zz_mpa"][face] - f_face)[touching]
    assert np.max(err) < 0.01 * peak
    pull = f_face < -0.5 * peak
    assert pull.any() and np.all(fields["sigma_zz_mpa"][face][pull] > 0)  # tension where it pulls


def test_vtk_flag_is_documented_in_the_commands_help():
    runner = CliRunner()
    for command in ("forces", "growth", "run"):
        res = runner.invoke(app, [command, "--help"])
        assert res.exit_code == 0
        assert "--vtk" in res.output and ".vtu" in " ".join(res.output.split())


@pytest.mark.slow
def test_run_writes_the_wall_and_the_regrown_network(tmp_path):
    from endoforce.app.pipeline import run

    result = run(Params(), out_dir=tmp_path, linear_fit=False, figures=False, vtk=True)
    assert result.forces.balance.R_W_nm == pytest.approx(48.00, abs=0.005)
    for name in ("wall_membrane.vtu", "wall_cell_wall.vtu"):
        read_fields(tmp_path / name, WALL_FIELDS)
    _, fields = read_fields(tmp_path / "actin.vtu", ACTIN_FIELDS)
    assert fields["J_e"].min() == pytest.approx(result.inversion.regrown.min_Je, abs=0.02)
    assert result.summary()["timing_s"]["vtk"] > 0
