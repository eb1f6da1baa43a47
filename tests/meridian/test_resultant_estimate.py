"""Which axial force the stress resultant gives, and where it is not reported (docs/model.md
§12.5): F_axial_res is the actin's total only where nothing but the membrane acts in the outer
window (no wall, no turgor, no coat edge); elsewhere it is NaN (null in summary.json) with the
reason, and F_A and F_axial answer."""

import dataclasses

import numpy as np
import pytest

from endoforce.forces.balance import forces_grid, solve_balance
from endoforce.forces.coat import Coat
from endoforce.forces.meridian import Meridian
from endoforce.forces.shape import GaussianShape
from endoforce.forces.stage import ForcesResult, required_force
from endoforce.jsonio import to_jsonable
from endoforce.params import Params
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import ForwardProblem
from endoforce.shapes.loads import ActinLoad


def dimple(params: Params) -> Meridian:
    return Meridian.from_graph(GaussianShape.from_params(params), forces_grid(params.R_A))


@pytest.mark.parametrize("wall", ["continuum", "spring"])
def test_with_a_wall_the_resultant_estimate_is_not_reported(wall):
    """The paper's dimple with its wall: the wall presses on the whole outer window and the
    actin pushes beside it out to R_A, so the window's mean (-1034 pN with the continuum wall,
    before) is the actin force inside those circles, not its total; F_axial (-2.2 pN, eq. 13)
    and F_A answer. summary.json: null and the reason."""
    run = required_force(wall=wall)
    b = run.balance
    assert np.isnan(b.F_axial_res_pN) and "the wall presses" in b.F_axial_res_reason
    assert abs(b.F_axial_pN) < 5.0 and b.F_A_pN > 2000.0
    s = to_jsonable(run.summary())
    assert s["F_axial_res_pN"] is None and s["F_axial_res_reason"] == b.F_axial_res_reason


def test_turgor_without_a_wall_leaves_the_resultant_estimate_undefined():
    """wall none with P0 = 0.5 MPa: the actin holds the turgor out to the far field
    (F_axial = -P0 pi R_A^2 and more), and the estimate is not reported."""
    b = solve_balance(dimple(Params()), Params(), wall="none")
    assert np.isnan(b.F_axial_res_pN) and "turgor (P0 = 0.5 MPa)" in b.F_axial_res_reason
    assert b.F_axial_pN < -np.pi * Params().R_A**2 * Params().P0


def test_the_coat_edge_in_the_window_leaves_it_undefined_until_the_meridian_is_longer():
    """No wall, no turgor, the paper's dimple: on its 100 nm the coat's edge reaches the
    window (2.1 % of its gross force beyond 70 nm; the window's mean was +0.96 pN against the
    total -2.06 pN). On 300 nm of the same dimple the window (210-285 nm) is free and the
    estimate is the total, F_axial, to 1e-3 pN (measured -2.06 pN: the flat coat's own axial
    force, docs/model.md §4)."""
    p = Params(P0=0.0)
    # the paper's flat coat, asked for (without turgor "auto" takes the full coat here: the
    # flat coat's pull differs from it by more than 5 %)
    short = solve_balance(dimple(p), p, wall="none", coat="flat")
    assert np.isnan(short.F_axial_res_pN) and "the coat's edge" in short.F_axial_res_reason
    long = solve_balance(dimple(p.replace(R_A=300.0)), p, wall="none", coat="flat")
    assert long.F_axial_res_reason is None
    assert long.F_axial_res_pN == pytest.approx(long.F_axial_pN, abs=1e-3)
    assert long.F_axial_res_pN == pytest.approx(-long.coat_model.flat_axial_pN, abs=0.05)


def test_on_a_wall_free_pit_the_estimate_is_the_imposed_force():
    """A forward pit pulled by -4.05 pN (the closed loop's coat, 125 nm deep), no wall, no
    turgor: the estimate is defined and is the imposed force to 1e-4 (the closed loop tests
    it through tracings, tests/validation/test_closed_loop.py)."""
    p = Params(sigma=0.02, P0=0.0, kappa_CGP=2.5 * Params().kappa_B, H0=0.02, gamma=0.2,
               s0=float(np.sqrt(2e4 / np.pi)))
    problem = ForwardProblem(kappa_B=p.kappa_B, lambda_far=p.sigma,
                             coat=Coat.from_params(p, along="area"),
                             load=ActinLoad(area_nm2=2e3))
    sol = continuation(problem, [20, 60, 100, 125], control="arclength").nearest(125)
    b = solve_balance(sol.meridian, p, wall="none", coat_along="area")
    assert b.F_axial_res_reason is None
    assert b.F_axial_res_pN == pytest.approx(sol.F_axial_pN, rel=1e-4)


def test_sides_give_their_range_over_the_sides_that_define_it():
    """The range over a site's sides leaves out a side without an estimate, and is null when
    none has one."""
    b = solve_balance(dimple(Params()), Params(), wall="spring")
    finite = dataclasses.replace(b, F_axial_res_pN=3.0, F_axial_res_reason=None)
    mixed = ForcesResult(balance=b, sides={"left": b, "right": finite}).summary()
    assert mixed["F_axial_res_sides_pN"] == [3.0, 3.0]
    none = ForcesResult(balance=b, sides={"left": b, "right": b}).summary()
    assert none["F_axial_res_sides_pN"] == [None, None]
    assert none["F_A_sides_pN"] == [b.F_A_pN, b.F_A_pN]
