"""Continuum wall model at baseline (docs/model.md §5 and §6, 9; issue 3): flat membrane, baseline
numbers, mesh and order convergence, locking check."""

import numpy as np
import pytest

from endoforce.forces.balance import compute_forces
from endoforce.forces.shape import GaussianShape
from endoforce.forces.wall.continuum import solve_continuum_wall
from endoforce.params import BETA_DEFAULT, Params


@pytest.fixture(scope="module")
def baseline():
    return compute_forces(Params(), wall="continuum")


def test_flat_membrane_is_in_contact_everywhere_and_needs_no_actin():
    """A = 0: contact over the whole disk, f_W = -P0 uniform, so f_A = -(P0 + f_W) = 0 without the
    coat (f_M = 0 on a flat membrane)."""
    p = Params(A=0.0)
    r = np.linspace(0.0, p.R_A, 1001)
    wall = solve_continuum_wall(GaussianShape(0.0, p.beta), p, r)
    assert wall.contact_start_nm == 0.0
    np.testing.assert_allclose(wall.f_W_mpa, -p.P0, rtol=1e-9)
    f_A = -(p.P0 + wall.f_W_mpa)
    F_A = abs(np.trapezoid(2 * np.pi * r * f_A, r))
    assert F_A < 1e-6 * np.pi * p.R_A ** 2 * p.P0


def test_baseline_reproduces_the_paper(baseline):
    """Calibrated beta gives R_W = 48 nm (the calibration); F_A is then physics: paper 2800 pN,
    accepted within 10% (we get ~2790)."""
    assert baseline.beta_per_nm2 == BETA_DEFAULT
    assert baseline.R_W_nm == pytest.approx(48.0, abs=0.05)
    assert baseline.F_A_pN == pytest.approx(2800.0, rel=0.10)
    assert abs(baseline.net_force_residual) < 2e-3


def test_baseline_wall_state_is_physical(baseline):
    wall = baseline.wall
    assert np.all(wall.f_W_mpa <= 0)
    assert abs(wall.balance_residual) < 1e-4  # eq. 13 on the forces grid
    assert wall.info["contact_force_pn"] == pytest.approx(wall.info["turgor_force_pn"],
                                                          rel=1e-9)
    assert 40 < wall.contact_start_nm < baseline.R_W_nm  # contact starts inside R_W
    assert np.all(wall.f_W_mpa[wall.r_nm < wall.contact_start_nm - 1.0] == 0)
    assert 0 < wall.delta_nm < 1
    assert wall.info["contact_method"] == "active-set"
    # the pull peaks close to P0 (docs/model.md §9; the coat adds ~0.08 MPa just inside s0)
    assert baseline.peak_pull_mpa == pytest.approx(0.5, rel=0.2)


def test_recovered_wall_pressure_does_not_zig_zag(baseline):
    """No false sign changes of f_A from corner/mid-side oscillation: one pull-to-push crossing,
    and the wall force is monotone through the contact edge region."""
    f_A = baseline.f_A_mpa
    r = baseline.r_nm
    band = (r > baseline.wall.contact_start_nm) & (r < 55)  # p peaks at ~57 nm
    assert np.all(np.diff(baseline.f_W_mpa[band]) <= 1e-12)
    signs = np.sign(f_A[(r > 1) & (r < 70)])
    assert np.count_nonzero(np.diff(signs[signs != 0])) == 1


def test_order_three_agrees_with_order_two(baseline):
    p3 = compute_forces(Params(), wall="continuum", wall_options={"order": 3})
    assert abs(p3.R_W_nm - baseline.R_W_nm) < 0.05
    assert p3.F_A_pN == pytest.approx(baseline.F_A_pN, rel=2e-3)


def test_wall_does_not_lock_at_nu_049(baseline):
    """Displacement-only and mixed (u/p) forms agree at nu_W = 0.49 on the baseline: locking
    would make the displacement form too stiff and move R_W."""
    disp = compute_forces(Params(), wall="continuum",
                          wall_options={"formulation": "displacement"})
    assert abs(disp.R_W_nm - baseline.R_W_nm) < 0.05
    assert disp.F_A_pN == pytest.approx(baseline.F_A_pN, rel=2e-3)


@pytest.mark.slow
def test_mesh_convergence_of_R_W_and_F_A(baseline):
    """Default 1 nm contact faces vs refined twice (0.25 nm): R_W and F_A change < 1%, and R_W
    is stable to 0.2 nm (docs/model.md §5)."""
    fine = compute_forces(Params(), wall="continuum", wall_options={"h_contact_nm": 0.25})
    assert abs(fine.R_W_nm - baseline.R_W_nm) < 0.2
    assert abs(fine.R_W_nm / baseline.R_W_nm - 1) < 0.01
    assert abs(fine.F_A_pN / baseline.F_A_pN - 1) < 0.01


@pytest.mark.parametrize("shift_nm", [0.25, 0.5])
def test_R_W_does_not_depend_on_where_the_nodes_fall(baseline, shift_nm):
    """An extra contact-face vertex at r = shift moves every node near R_W by ~shift (1 nm
    faces); with per-facet pressure recovery R_W moves by < 0.05 nm (issue 3 saw ~0.8 nm from
    raw nodal values at 2 nm)."""
    moved = compute_forces(Params(), wall="continuum",
                           wall_options={"vertices_at_nm": (shift_nm,)})
    assert abs(moved.R_W_nm - baseline.R_W_nm) < 0.05
    assert moved.F_A_pN == pytest.approx(baseline.F_A_pN, rel=1e-3)
