"""The closed loop under turgor (docs/anydepth.md "The closed loop under turgor"): forward shapes
at yeast turgor (P0 = 0.5 MPa) lying on the wall beyond their contact radius, traced with the
flat membrane on the wall, read back by the forces stage with the rigid wall; the pull F_A
recovered (endoforce.app.turgor_loop has the shapes, the load and the inverse's model).

The tolerances are the issue's (3 % clean, 10 % from 12 noisy contours). On the bare 10 nm
dimple the pull's edge lies 3 nm from the contact line, whose line force the default knots
(2.5 nm apart) spread over both (+4.5 % clean); clean data that ask for no penalty have their
knots refined to 1 nm (docs/model.md §12.1 "Knots"), which resolves it."""

from __future__ import annotations

import pytest

from endoforce.app.turgor_loop import (
    CLEAN,
    LOAD_AREA_NM2,
    LOAD_EDGE_NM2,
    NOISY,
    SHAPES,
    forward_problem,
    forward_shapes,
    imposed_pull_pN,
    recover,
    weight_effect,
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def shapes():
    return forward_shapes()


def test_the_forward_problem_changes_only_the_pulls_patch_and_refuses_one_inside_its_edge():
    """docs/model.md §9, "The paper's network at yeast turgor", spreads the loop's pull wider:
    only the load's area moves; a patch no wider than the tanh edge is refused."""
    base, wide = forward_problem("coated"), forward_problem("coated", 2000.0)
    assert base.load.area_nm2 == LOAD_AREA_NM2 and wide.load.area_nm2 == 2000.0
    assert wide.load.width_nm2 == base.load.width_nm2 == LOAD_EDGE_NM2
    assert (wide.P0, wide.lambda_far, wide.base, wide.R_far_nm) == (
        base.P0, base.lambda_far, base.base, base.R_far_nm)
    assert forward_problem("bare").coat is None and base.coat is not None
    with pytest.raises(ValueError, match="load_area_nm2"):
        forward_problem("coated", LOAD_EDGE_NM2)


def test_the_shapes_lie_on_the_wall_beyond_their_contact_radius_and_the_deep_ones_neck(shapes):
    """Measured: depths 10.0-100 nm, contact radii 15.4-30.2 nm, necks 4.0 and 8.3 nm on the
    coated 40 and 100 nm pits; pulls 186, 682, 423, 155, 170 pN (hundreds, against the few pN
    of the wall-free loop). The pull ends before the contact (the load below 1e-5 of its peak at
    r_c; measured at most 4.2e-6), so the truth is the pull alone."""
    for (membrane, depth), sol in shapes.items():
        assert sol.depth_nm == pytest.approx(depth, rel=0.05)
        assert sol.flat is not None and 10.0 < sol.contact_radius_nm < 35.0
        assert abs(sol.f_n_mpa[-1]) < 1e-5 * abs(sol.f_n_mpa).max()
        assert (sol.neck_radius_nm is not None) == (membrane == "coated" and depth >= 40)
        assert 100.0 < imposed_pull_pN(sol) < 1000.0


@pytest.mark.parametrize(("membrane", "depth"), SHAPES)
def test_clean_tracings_recover_the_pull(shapes, membrane, depth):
    """4 clean contours. Measured: bare 10 nm -0.01 %; coated 10, 20, 40, 100 nm -0.04,
    -0.00, -0.00, -0.00 % (on the default knots alone the bare dimple was +4.53 %: module
    docstring). Tolerance 3 % (the issue's)."""
    sol = shapes[membrane, depth]
    run = recover(sol, membrane, *CLEAN)
    assert str(run.status) == "converged"
    assert run.balance.F_A_pN == pytest.approx(imposed_pull_pN(sol), rel=0.03)


@pytest.mark.parametrize(("membrane", "depth"), SHAPES)
def test_noisy_tracings_recover_the_pull_within_ten_percent(shapes, membrane, depth):
    """12 contours, 0.5 nm noise, seed 1. Measured: -1.4, +9.4, +4.3, -1.9, -0.9 %. Over 10
    seeds the spread and the misses are in docs/anydepth.md (scripts/turgor_loop_numbers.py):
    a seed whose noise moves the first pull-to-push crossing misses by 20-40 %. On the shallow
    coated pits the pull's edge brackets the pull (below)."""
    sol = shapes[membrane, depth]
    run = recover(sol, membrane, *NOISY, seed=1)
    true = imposed_pull_pN(sol)
    assert run.balance.F_A_pN == pytest.approx(true, rel=0.10)
    if membrane == "coated" and depth <= 20.0:
        # docs/model.md §12.7 "The pull's edge": the shallow pits' overshoot is the ringing of
        # the pull's edge, a push lobe narrower than the smoothing's own (measured 8.2 / 9.8 and
        # 8.4 / 8.9 nm), and the pull net of it lies below the pull (595 and 303 pN): the
        # band of the stage reaches it (forces.bands.with_edge, tests/meridian/test_edge.py)
        assert run.edge.unresolved
        assert run.edge.F_net_pN < true < run.balance.F_A_pN


def test_the_shallow_coated_pits_bias_is_the_smoothings(shapes):
    """docs/anydepth.md: the noisy 10 nm coated pit's F_A bias (seed 1, +9.4 %) is mostly the
    smoothing's: the clean contours fitted at the noisy tracing's weight carry +7.5 %, at their
    own (near-interpolating) weight -0.1 %. Asked: at the noisy weight the clean error is more
    than half the noisy one, and at the clean's own weight within 1 %."""
    sol = shapes["coated", 10.0]
    true = imposed_pull_pN(sol)
    w = weight_effect(sol, "coated")
    noisy, at_lam = w["noisy_pN"] / true - 1, w["clean_at_lam_pN"] / true - 1
    assert noisy > 0.04 and at_lam > 0.5 * noisy
    assert w["clean_cv_pN"] == pytest.approx(true, rel=0.01)


def test_the_bare_dimples_clean_error_was_the_knots(shapes):
    """docs/anydepth.md, docs/model.md §12.1 "Knots": on the default knots alone (2.5 nm apart)
    the clean bare dimple's F_A is +4.6 % (12 contours), the knots' spread of the contact line's
    force; the stage's fit, whose knots clean data that ask for no penalty refine to 1 nm,
    gives -0.1 %. Asked: the issue's 3 % from the stage's fit, and the default knots' error
    above it (so the claim can fail both ways)."""
    sol = shapes["bare", 10.0]
    true = imposed_pull_pN(sol)
    w = weight_effect(sol, "bare")
    assert w["clean_cv_pN"] == pytest.approx(true, rel=0.03)
    assert w["clean_default_knots_pN"] / true - 1 > 0.03
