"""The rigid wall (docs/model.md §12.6): where the membrane lies on the wall plane the wall takes
its whole normal balance, and the actin force elsewhere is the balance's. Checked on exact
forward shapes lying on the wall beyond their contact radius (``base="contact"``, §12.8), whose
applied force is known pointwise."""

from __future__ import annotations

import numpy as np
import pytest

from endoforce.forces.balance import solve_balance
from endoforce.forces.coat import Coat
from endoforce.forces.meridian import Meridian
from endoforce.forces.shape import GaussianShape
from endoforce.forces.wall.rigid import RIGID_TOL_NM, on_wall
from endoforce.params import Params
from endoforce.shapes.forward import solve_depth
from endoforce.shapes.loads import ActinLoad
from endoforce.shapes.problem import ForwardProblem
from endoforce.shapes.solution import with_flat_part

PARAMS = Params()  # yeast: P0 = 0.5 MPa, sigma = 0.1 pN/nm, the coat


def pit(depth_nm: float):
    """A coated pit at yeast turgor on the wall beyond its contact radius, pulled along n by a
    compact tanh profile over 300 nm^2 of the tip (0.3 s)."""
    pb = ForwardProblem(kappa_B=PARAMS.kappa_B, lambda_far=PARAMS.sigma, P0=PARAMS.P0,
                        coat=Coat.from_params(PARAMS, along="area"),
                        load=ActinLoad(area_nm2=300.0, profile="tanh", width_nm2=100.0,
                                       direction="normal"),
                        base="contact", R_far_nm=150.0)
    sol = solve_depth(pb, depth_nm)
    assert str(sol.status) == "converged", sol.message
    return sol


@pytest.fixture(scope="module")
def coated_pit():
    """The pit 20 nm deep."""
    return pit(20.0)


def test_on_the_exact_shape_the_rigid_wall_gives_back_the_applied_force(coated_pit):
    """Pointwise on the free part the recovered f_A is the applied force (measured: within
    1.4e-4 MPa at the pole, the forward's series, and 9e-5 elsewhere, of a 2.3 MPa peak), zero
    on the wall; the pull F_A is the applied one (measured 1.2e-5 relative) and the wall's
    pressure on the flat part is the forward solver's p_W (measured within 2.2e-4 MPa, the
    interpolation between the two grids); the wall nowhere pulls (beyond 1.4e-6 MPa)."""
    sol = coated_pit
    m = with_flat_part(sol)
    b = solve_balance(m, PARAMS, wall="rigid", coat="full", coat_along="area")
    n = sol.meridian.s_nm.size
    np.testing.assert_allclose(b.state.f_A_n_mpa[:n], sol.f_n_mpa, atol=5e-4)
    assert np.all(b.state.f_A_n_mpa[b.wall.on_wall] == 0.0)
    true = float(np.trapezoid(-sol.f_z_mpa * 2 * np.pi * sol.meridian.r_nm, sol.meridian.s_nm))
    assert b.F_A_pN == pytest.approx(true, rel=1e-4)
    flat = slice(n, None)
    p_W = np.interp(m.r_nm[flat], sol.flat.r_nm, sol.flat.wall_pressure_mpa)
    np.testing.assert_allclose(-b.f_W_mpa[flat], p_W, atol=1e-3)
    # the wall pushes only (f_W <= 0, to round-off)
    assert b.wall.max_pull_mpa < 1e-4
    assert b.summary()["wall_model"] == "rigid"


def test_the_contact_starts_where_the_membrane_comes_within_the_tolerance_of_the_plane(
        coated_pit):
    """The contact is the membrane within RIGID_TOL_NM of the plane and flat: on the exact
    shape it starts inside the true contact radius (28.5 nm), by the distance over which the
    free membrane rises the last 0.5 nm (measured 3.7 nm), and covers the whole flat part."""
    sol = coated_pit
    m = with_flat_part(sol)
    mask = on_wall(m)
    n = sol.meridian.s_nm.size
    assert mask[n:].all()
    r_c = float(m.r_nm[mask].min())
    assert sol.contact_radius_nm - 5.0 < r_c <= sol.contact_radius_nm
    assert np.all(m.z_nm[mask] >= -RIGID_TOL_NM)


def test_a_flat_membrane_on_the_wall_needs_no_actin_force():
    """Every point on the wall: the wall carries the turgor, f_W = -P0, f_A = 0, F_A = 0."""
    s = np.linspace(0.0, 100.0, 201)
    zero = np.zeros_like(s)
    m = Meridian(s, s.copy(), zero, zero, zero, zero, zero)
    b = solve_balance(m, Params(kappa_CGP=0.0), wall="rigid", coat="none")
    np.testing.assert_allclose(b.f_W_mpa, -0.5, atol=1e-12)
    np.testing.assert_allclose(b.state.f_A_n_mpa, 0.0, atol=1e-12)
    assert b.F_A_pN == 0.0


def test_the_axial_force_is_driven_to_zero_on_the_contact(coated_pit):
    """With the actin force along z the tension depends on f_W (§12.4): the fixed point leaves
    f_A . e_z on the contact below 1e-8 MPa. A shallow graph (the baseline Gaussian, which the
    axial force can balance: it is nowhere vertical) reaches the plane within 0.5 nm at its
    outer part."""
    shape = GaussianShape.from_params(PARAMS)
    m = Meridian.from_graph(shape, np.linspace(0.0, 100.0, 1001))
    b = solve_balance(m, PARAMS, wall="rigid", coat="flat", direction="axial")
    assert np.max(np.abs(b.state.f_A_z_mpa[b.wall.on_wall])) < 1e-8
    assert b.wall.contact_radius_nm > 30.0


def test_a_membrane_that_never_reaches_the_wall_plane_is_refused():
    """A pit whose traced part ends 5 nm below its far-field level: no point lies on the wall,
    and the error names the problem and the way out."""
    s = np.linspace(0.0, 50.0, 101)
    zero = np.zeros_like(s)
    m = Meridian(s, s.copy(), zero - 5.0, zero, zero, zero, zero, far_field_z_nm=0.0)
    with pytest.raises(ValueError, match="no point of the membrane lies on the wall plane"):
        solve_balance(m, Params(kappa_CGP=0.0), wall="rigid", coat="none")


def test_auto_takes_the_full_coat_where_the_flat_coats_pull_differs_from_it():
    """A coated pit 10 nm deep at yeast turgor: the coat's edge lies on the flat membrane on the
    wall, so the slope under the flat coat's force is small (measured 0.001 <= 0.05), yet the
    flat coat's pull is far from the full coat's (measured 1021 against 681 pN, the forward
    truth). "auto" takes the full coat on a traced meridian and says why (docs/model.md §4)."""
    m = with_flat_part(pit(10.0))
    auto = solve_balance(m, PARAMS, wall="rigid", coat="auto", coat_along="area")
    flat = solve_balance(m, PARAMS, wall="rigid", coat="flat", coat_along="area")
    full = solve_balance(m, PARAMS, wall="rigid", coat="full", coat_along="area")
    assert auto.coat_model.slope < 0.05 and auto.coat == "full"
    assert "differs from the full coat's" in auto.coat_model.reason
    assert auto.F_A_pN == full.F_A_pN
    assert flat.F_A_pN > 1.3 * full.F_A_pN
