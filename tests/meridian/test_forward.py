"""The forward shape solver (docs/model.md §12): force -> shape by solve_bvp, continuation."""

import dataclasses
import time

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from endoforce.forces.coat import Coat
from endoforce.params import Params
from endoforce.results import Status
from endoforce.shapes.continuation import continuation
from endoforce.shapes.forward import (
    ForwardProblem,
    axial_resultant,
    solve_depth,
    solve_force,
)
from endoforce.shapes.loads import ActinLoad

P = Params()
#: The tether: flat tense bare membrane, axial point-like force (r_f = 2 nm) at the tip.
TETHER = ForwardProblem(kappa_B=P.kappa_B, lambda_far=P.sigma)
#: A coated pit at low tension (Hassinger et al. 2017's 0.02 pN/nm): kappa_CGP = 2.5 kappa_B,
#: C_i = 0.02 /nm over 2e4 nm^2 of membrane area, pulled over 2e3 nm^2 at the tip.
COATED = ForwardProblem(
    kappa_B=P.kappa_B, lambda_far=0.02, load=ActinLoad(area_nm2=2e3),
    coat=Coat.from_params(P.replace(cgp_variant="tanh", kappa_CGP=2.5 * P.kappa_B, H0=0.02,
                                    gamma=0.2, s0=float(np.sqrt(2e4 / np.pi))), along="area"))


@pytest.fixture(scope="module")
def tether_curve():
    t0 = time.perf_counter()
    curve = continuation(TETHER, np.arange(5.0, 401.0, 5.0))
    print(f"\ntether curve: {curve.n_solves} solves in {time.perf_counter() - t0:.2f} s")
    return curve


@pytest.fixture(scope="module")
def coated_curve():
    return continuation(COATED, np.arange(20.0, 281.0, 20.0), control="arclength")


def _cap_balance(sol, P0):
    """-int_0^s (f.e_z + P0 cos psi) 2 pi r ds (docs/model.md §12.5)."""
    m = sol.meridian
    return -cumulative_simpson((sol.f_z_mpa + P0 * np.cos(m.psi)) * 2 * np.pi * m.r_nm,
                               x=m.s_nm, initial=0.0)


def test_flat_membrane_stays_flat_without_force_or_pressure():
    sol = solve_force(TETHER, 0.0)
    assert sol.status is Status.CONVERGED
    m = sol.meridian
    assert np.abs(m.z_nm).max() < 1e-9 and np.abs(m.psi).max() < 1e-9
    assert np.allclose(sol.lambda_pn_per_nm, P.sigma, rtol=0, atol=1e-12)
    assert m.r_nm[-1] == pytest.approx(TETHER.R_far_nm, rel=1e-9)


def test_tether_force_rises_peaks_and_falls_to_the_plateau(tether_curve):
    c = tether_curve
    F0 = TETHER.tether_force_pN  # 2 pi sqrt(kappa lambda) = 18.01 pN
    R = TETHER.length_scale_nm  # (1/2) sqrt(kappa/lambda) = 14.34 nm
    assert c.status is Status.CONVERGED
    pull = -c.F_pN
    i = c.peak_index
    assert np.all(np.diff(pull[: i + 1]) > 0)  # rises to the peak
    ratio = pull[i] / F0
    print(f"peak/plateau {ratio:.4f} at depth {c.depth_nm[i]:.0f} nm = "
          f"{c.depth_nm[i] / R:.1f} R")
    # Derenyi et al., PRL 88, 028101 (2002): ~13 % overshoot for a point force
    assert 1.10 < ratio < 1.16
    deep = c.depth_nm >= 12 * R
    assert np.all(np.abs(pull[deep] / F0 - 1) < 0.02)
    assert pull[-1] / F0 == pytest.approx(1.0, abs=1e-3)


def test_tether_tube_radius_tends_to_half_sqrt_kappa_over_lambda(tether_curve):
    sol = tether_curve.solutions[-1]  # 400 nm deep
    m = sol.meridian
    mid = np.abs(m.z_nm - (m.z_nm[0] + 0.4 * sol.depth_nm)) < 20
    assert m.r_nm[mid] == pytest.approx(TETHER.length_scale_nm, rel=5e-3)
    assert np.abs(np.degrees(m.psi[mid]) - 90).max() < 0.5


def test_force_control_and_displacement_control_agree():
    by_force = solve_force(TETHER, -12.0)
    by_depth = solve_depth(TETHER, by_force.depth_nm, guess=by_force)
    assert by_depth.status is Status.CONVERGED
    assert by_depth.F_pN == pytest.approx(-12.0, rel=1e-6)


def test_pole_offset_does_not_change_the_solution():
    depths = [solve_force(ForwardProblem(kappa_B=P.kappa_B, lambda_far=P.sigma, s_eps_nm=e),
                          -15.0).depth_nm for e in (1e-3, 1e-2, 1e-1)]
    assert depths[1] == pytest.approx(depths[0], rel=1e-6)
    assert depths[2] == pytest.approx(depths[0], rel=1e-4)


def test_resultant_of_the_solution_balances_the_applied_force(tether_curve):
    sol = tether_curve.nearest(200.0)
    F_mem = axial_resultant(sol)
    assert np.abs(F_mem - _cap_balance(sol, 0.0)).max() < 1e-4 * abs(sol.F_pN)
    assert F_mem[-1] == pytest.approx(-sol.F_axial_pN, rel=1e-5)
    assert sol.F_axial_pN == pytest.approx(sol.F_pN, rel=1e-5)


def test_resultant_identity_with_coat_pressure_and_normal_force():
    pb = ForwardProblem(kappa_B=COATED.kappa_B, lambda_far=0.02, P0=1e-4, coat=COATED.coat,
                        load=ActinLoad(area_nm2=2e3, direction="normal"))
    sol = continuation(pb, np.arange(20.0, 101.0, 20.0)).solutions[-1]
    F_mem = axial_resultant(sol)
    assert np.abs(F_mem - _cap_balance(sol, pb.P0)).max() < 1e-4 * abs(sol.F_pN)
    r = sol.meridian.r_nm[-1]
    assert F_mem[-1] + pb.P0 * np.pi * r * r == pytest.approx(-sol.F_axial_pN, rel=1e-5)


def test_normal_force_leaves_the_bare_tension_uniform():
    """f . t = 0 and no coat: lambda' = 0 (docs/model.md §12.4)."""
    pb = ForwardProblem(kappa_B=P.kappa_B, lambda_far=P.sigma,
                        load=ActinLoad(direction="normal"))
    sol = solve_force(pb, -15.0)
    assert np.abs(sol.lambda_pn_per_nm - P.sigma).max() < 1e-9


def test_returned_meridian_satisfies_the_shape_equation(tether_curve):
    """N of §12.3 computed by the Meridian from psi''' equals f.n + P0 (the inverse direction)."""
    sol = tether_curve.nearest(200.0)
    m, k, lam = sol.meridian, sol.kappa_pn_nm, sol.lambda_pn_per_nm
    H = m.H_per_nm
    N = k * m.laplacian(m.H_s, m.H_ss) + 2 * k * H * (2 * H * H - m.K_per_nm2) \
        - 2 * H * (k * H * H + lam)
    assert np.abs(N - sol.f_n_mpa).max() < 1e-4 * np.abs(sol.f_n_mpa).max()


def test_coated_pit_passes_a_neck_under_depth_continuation(coated_curve):
    c = coated_curve
    assert c.status is Status.CONVERGED, c.message
    assert c.depth_nm[0] == pytest.approx(20.0) and c.depth_nm[-1] >= 280.0
    assert np.all(np.diff(c.depth_nm) > 0)
    deep = c.nearest(270.0)
    assert deep.psi_max_deg > 90 and deep.neck_radius_nm is not None
    assert 10 < deep.neck_radius_nm < 60
    shallow = c.nearest(100.0)
    assert shallow.neck_radius_nm is None and shallow.meridian.is_graph()
    assert np.all(c.F_pN[c.depth_nm > 100] < 0)  # held by a pull


def test_force_beyond_the_tether_peak_is_reported_failed():
    cheap = dataclasses.replace(TETHER, max_nodes=3000)
    curve = continuation(cheap, [-10.0, -20.0, -21.0], control="force", max_halvings=2)
    assert curve.status is Status.FAILED
    assert "force control" in curve.message
    assert curve.F_pN.min() >= -21.0 and curve.F_pN.min() < -19.9
    sol = solve_force(cheap, -40.0)
    assert sol.status is Status.FAILED and sol.meridian is None and sol.message


def test_invalid_inputs_are_refused():
    with pytest.raises(ValueError, match="lambda_far"):
        ForwardProblem(kappa_B=80.0, lambda_far=-1.0)
    with pytest.raises(ValueError, match="direction"):
        ActinLoad(direction="sideways")
    with pytest.raises(ValueError, match="along"):
        Coat.from_params(P, along="volume")
    with pytest.raises(ValueError, match="cgp_variant='cubic' is not one of tanh, gaussian"):
        Coat("cubic", P.kappa_CGP, P.H0, P.gamma, P.s0, P.Delta_s)
