"""Eq. A5: alpha_T(r), R'_W and its range (endoforce wall-sensitivity, docs/model.md §5, §10)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.forces.wall_sensitivity import wall_sensitivity, zero_crossing_nm
from endoforce.params import Params


def test_cli_writes_the_contract_files(tmp_path):
    res = CliRunner().invoke(app, ["wall-sensitivity", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    header = (tmp_path / "alpha_T.csv").read_text().splitlines()[0]
    assert header == "r_nm,fW_plus_P0_mpa,alpha_T_mpa"
    summary = json.loads((tmp_path / "summary.json").read_text())
    lo, hi = summary["R_W_prime_range_nm"]
    # the baseline wall alone puts R'_W just inside the published R_W = 48 nm (the coat and
    # membrane forces move it by < 1 nm), and the +-0.25 MPa band brackets it
    assert 46.0 < summary["R_W_prime_nm"] < 48.5
    assert lo < summary["R_W_prime_nm"] < hi
    for png in ("wall_sensitivity_a.png", "wall_sensitivity_b.png"):
        assert (tmp_path / png).stat().st_size > 1000


def test_alpha_T_on_the_axis_is_the_pressure_change():
    # no contact over the dimple, f_W = 0 there: f_W + P changes by exactly P_n - P0
    sens = wall_sensitivity(Params(), wall="spring")
    assert sens.alpha_T_mpa[0] == pytest.approx(0.25, abs=1e-12)
    assert sens.fW_plus_P0_mpa[0] == pytest.approx(0.5, abs=1e-12)


def test_band_encloses_every_pressure_and_its_R_W_prime():
    # alpha_T is the largest deviation, so the symmetric band holds every curve f_W + P_n and
    # its R'_W range every R'_W(P_n); more turgor against the same wall moves R'_W inward
    sens = wall_sensitivity(Params(), wall="spring")
    centre, alpha = sens.fW_plus_P0_mpa, sens.alpha_T_mpa
    assert np.all(np.abs(sens.fW_plus_P_mpa - centre) <= alpha + 1e-12)
    per = sens.R_W_prime_per_pressure_nm
    assert per[0] > per[1] > per[2]
    lo, hi = sens.R_W_prime_range_nm
    assert lo <= per[2] + 1e-9 and hi >= per[0] - 1e-9


def test_spring_R_W_prime_is_where_the_bed_pushes_with_P0():
    # spring bed: f_W + P0 = 0 where k (w + delta) = P0, a closed form on the Gaussian
    params = Params()
    sens = wall_sensitivity(params, wall="spring")
    from endoforce.forces.shape import GaussianShape
    from endoforce.forces.wall.spring import solve_spring_wall

    wall = solve_spring_wall(GaussianShape.from_params(params), params, sens.r_nm)
    w_star = params.P0 / params.k_spring_mpa_per_nm - wall.delta_nm
    r_star = np.sqrt(-np.log(-w_star / params.A) / params.beta)
    assert sens.R_W_prime_nm == pytest.approx(r_star, abs=0.01)


@pytest.mark.parametrize("pressures, message", [
    ((0.25, 0.75), "must include the central turgor"),
    ((0.5,), "at least two"),
    ((0.5, -0.1), "must be > 0"),
    ((0.5, 0.5), "repeated"),
])
def test_bad_pressures_are_clear_errors(pressures, message):
    with pytest.raises(ValueError, match=message):
        wall_sensitivity(Params(), pressures=pressures, wall="spring")


def test_no_crossing_is_a_clear_error():
    with pytest.raises(ValueError, match="no R'_W"):
        zero_crossing_nm(np.linspace(0, 10, 11), np.ones(11))


def test_cli_bad_input_exits_2(tmp_path):
    res = CliRunner().invoke(app, ["wall-sensitivity", "--out", str(tmp_path),
                                   "--pressure", "0.3", "--pressure", "0.7"])
    assert res.exit_code == 2
    assert "central turgor" in " ".join(res.output.split())
