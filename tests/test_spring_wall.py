"""Spring-bed wall (docs/model.md §5)."""

import numpy as np
import pytest

from endoforce.forces.shape import GaussianShape
from endoforce.forces.wall import solve_spring_wall
from endoforce.params import Params


def test_eq13_holds_to_1e_minus_6(params, r_grid):
    res = solve_spring_wall(GaussianShape(8.8, 2e-3), params, r_grid)
    assert abs(res.balance_residual) < 1e-6
    assert np.all(res.f_W_mpa <= 0)
    assert res.f_W_mpa[0] == 0  # the dimple's bottom does not touch the wall


def test_flat_membrane_feels_uniform_minus_P0(r_grid):
    params = Params(A=0.0)
    res = solve_spring_wall(GaussianShape(0.0, 2e-3), params, r_grid)
    assert np.allclose(res.f_W_mpa, -params.P0, rtol=1e-9)
    assert res.delta_nm == pytest.approx(params.P0 / params.k_spring_mpa_per_nm)


def test_stiffer_bed_moves_the_contact_edge_outward(params, r_grid):
    soft = solve_spring_wall(GaussianShape(8.8, 2e-3), params, r_grid, k_mpa_per_nm=0.5)
    stiff = solve_spring_wall(GaussianShape(8.8, 2e-3), params, r_grid, k_mpa_per_nm=5.0)
    assert stiff.contact_start_nm > soft.contact_start_nm


def test_shipped_spring_factor_is_the_calibrated_one():
    # docs/calibration.md, "The spring bed": the bare spring bed gives R_W = 48 nm at baseline
    from endoforce.forces.calibrate import calibrate_spring
    from endoforce.forces.wall.spring import SPRING_K_FACTOR_CALIBRATED

    cal = calibrate_spring()
    assert cal.k_factor == pytest.approx(SPRING_K_FACTOR_CALIBRATED, rel=1e-5)
    assert cal.R_W_nm == pytest.approx(48.0, abs=1e-6)
    # F_A is a check, not a target: within 2 % of the paper's 2800 pN
    assert cal.F_A_pN == pytest.approx(2800.0, rel=0.02)


def test_spring_bed_depends_on_turgor_and_stiffness_only_through_P0_over_k():
    # f_W = -k max(0, w + delta) with delta from eq. 13: (P0, k) -> (2 P0, 2 k) scales f_W and
    # delta' = delta, so f_A doubles and R_W stays (why E_W x0.25 equals P0 x4 in Table A4)
    from endoforce.forces.balance import compute_forces

    p = Params()
    a = compute_forces(p.replace(P0=2.0), wall="spring", include_membrane=False,
                       include_coat=False)
    b = compute_forces(p.replace(E_W=27.5), wall="spring", include_membrane=False,
                       include_coat=False)
    assert a.R_W_nm == pytest.approx(b.R_W_nm, abs=1e-9)
    assert a.F_A_pN == pytest.approx(4 * b.F_A_pN, rel=1e-9)


@pytest.mark.parametrize("bad", [0.0, -1.0, "stiff", True])
def test_bad_spring_factor_is_a_clear_error(bad):
    from endoforce.forces.balance import compute_forces

    with pytest.raises(ValueError, match="k_factor"):
        compute_forces(Params(), wall="spring", wall_options={"k_factor": bad})
