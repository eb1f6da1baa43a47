"""The any-depth force balance (docs/model.md §12.6-12.7) reduces to §6 on the paper's dimple."""

from __future__ import annotations

import numpy as np
import pytest

from endoforce.forces.balance import compute_forces, forces_grid, solve_balance
from endoforce.forces.envelope import upper_envelope, wall_on_meridian
from endoforce.forces.meridian import Meridian
from endoforce.forces.shape import GaussianShape
from endoforce.params import Params


@pytest.fixture(scope="module")
def baseline():
    params = Params()
    graph = compute_forces(params, wall="spring")
    shape = GaussianShape.from_params(params)
    meridian = Meridian.from_graph(shape, forces_grid(params.R_A))
    return params, graph, meridian


def test_baseline_dimple_through_the_meridian_path_equals_section_6(baseline):
    """F_A within 1 % and R_W within 0.2 nm is the requirement; the two paths evaluate the
    same equations on the same grid, so they agree to 1e-6 relative and 1e-6 nm."""
    params, graph, meridian = baseline
    b = solve_balance(meridian, params, wall="spring")
    assert b.F_A_pN == pytest.approx(graph.F_A_pN, rel=1e-6)
    assert b.R_W_nm == pytest.approx(graph.R_W_nm, abs=1e-6)
    assert b.peak_pull_mpa == pytest.approx(graph.peak_pull_mpa, rel=1e-6)
    np.testing.assert_allclose(b.state.f_A_n_mpa[1:], graph.f_A_mpa[1:], atol=1e-6)
    assert b.neck_radius_nm is None
    assert b.depth_nm == pytest.approx(params.A * (1 - np.exp(-params.beta * params.R_A**2)))


def test_the_wall_carries_the_turgor_so_the_net_axial_actin_force_is_small(baseline):
    """Eq. 13: the wall balances P0 over the disk, so int f_A . e_z dA is the membrane's
    resultant at R_A, a few pN against F_A ~ 2300 pN (below 1e-3 of F_A)."""
    params, _, meridian = baseline
    b = solve_balance(meridian, params, wall="spring")
    assert abs(b.F_axial_pN) < 1e-3 * b.F_A_pN


def test_without_a_wall_the_actin_holds_the_whole_turgor(baseline):
    """--wall none: nothing else takes P0 pi R_A^2 (15.7 nN at the baseline); the membrane's
    resultant at the edge is a few pN, so F_axial = -P0 pi R^2 within 0.1 %."""
    params, _, meridian = baseline
    b = solve_balance(meridian, params, wall="none")
    turgor = params.P0 * np.pi * meridian.r_nm[-1] ** 2
    assert b.F_axial_pN == pytest.approx(-turgor, rel=1e-3)
    assert b.wall is None and np.all(b.f_W_mpa == 0)


def test_full_coat_doubles_the_central_pull_but_barely_moves_F_A(baseline):
    """The full coat adds -Lap(kappa_i H) (about +0.9 MPa on the axis at the baseline): the
    peak pull more than doubles (measured 0.57 -> 1.43 MPa), F_A moves by under 3 % and R_W
    by under 2 nm."""
    params, _, meridian = baseline
    flat = solve_balance(meridian, params, wall="spring")
    full = solve_balance(meridian, params, wall="spring", coat="full")
    assert full.peak_pull_mpa > 2.0 * flat.peak_pull_mpa
    assert full.F_A_pN == pytest.approx(flat.F_A_pN, rel=0.03)
    assert abs(full.R_W_nm - flat.R_W_nm) < 2.0


def test_axial_and_normal_directions_agree_on_the_shallow_dimple(baseline):
    """The paper's axial assumption and the normal one differ pointwise by O(slope^2) but give
    the same F_A within 0.1 % and R_W within 0.1 nm on the baseline dimple."""
    params, _, meridian = baseline
    normal = solve_balance(meridian, params, wall="spring")
    axial = solve_balance(meridian, params, wall="spring", direction="axial")
    assert axial.F_A_pN == pytest.approx(normal.F_A_pN, rel=1e-3)
    assert abs(axial.R_W_nm - normal.R_W_nm) < 0.1


def _tube(depth_nm: float = 80.0, radius_nm: float = 15.0, n: int = 4001) -> Meridian:
    """A smooth U-shaped tube: psi rises to 90 degrees over the cap, stays vertical, and turns
    back to 0 over a rim of the same radius (psi analytic in s: smoothstep pieces)."""
    cap = 0.5 * np.pi * radius_nm
    wall_len = depth_nm - 2 * radius_nm
    s_end = 2 * cap + wall_len + 60.0
    s = np.linspace(0.0, s_end, n)

    def step(x):
        x = np.clip(x, 0, 1)
        return x**3 * (10 - 15 * x + 6 * x**2)

    psi = 0.5 * np.pi * (step(s / cap) - step((s - cap - wall_len) / cap))
    d1, d2, d3 = (np.gradient(psi, s, edge_order=2),) * 3
    d2 = np.gradient(d1, s, edge_order=2)
    d3 = np.gradient(d2, s, edge_order=2)
    return Meridian.from_psi(s, psi, d1, d2, d3)


def test_upper_envelope_of_a_tube_drops_inside_it_and_the_wall_acts_outside_only():
    m = _tube()
    r = np.linspace(0.0, 100.0, 1001)
    env = upper_envelope(m, r)
    inside = r < 0.5 * m.r_nm[np.argmax(np.cos(m.psi) < 0.01)]
    assert np.all(env[inside] < m.z_nm[0] + 20)  # the tube's bottom, far below the base
    assert env[-1] == pytest.approx(m.z_nm[-1])
    from endoforce.forces.wall.base import WallResult

    wall = WallResult(r_nm=r, f_W_mpa=-np.ones_like(r), delta_nm=0.0, contact_start_nm=0.0,
                      iterations=0, balance_residual=0.0, model="spring")
    f = wall_on_meridian(m, wall)
    # the tube's vertical side (its cap is the only membrane at r < R: on the envelope, and a
    # real wall leaves it alone because the gap to it is the tube's depth)
    side = np.cos(m.psi) < 0.01
    assert side.sum() > 100 and np.all(f[side] == 0.0)
    assert np.all(f[-10:] == -1.0)  # the flat base is on the envelope
