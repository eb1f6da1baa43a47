"""Growth where the nucleators are: the membrane frame (GrowthOptions.growth_frame, actin.frame,
docs/model.md §7 "Frames") against the paper's material frame.

q = Q(x), x = R + u_r(R, 0), makes the residual depend on u through the growth: its Newton tangent
(K plus the low-rank growth coupling, solved by Woodbury) against central differences of the
residual, Newton's quadratic convergence, the Jacobian d f_sim / d c of the fit against central
differences of fixed-q solves, and the two checks that hold in both frames: uniform growth is
force free, and at zero displacement the frames are the same body.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from endoforce.actin.factor import stored_entries
from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.inverse import GrowthBasis
from endoforce.inverse.fe import FEForwardModel
from endoforce.params import Params

R_GRID = np.linspace(0.0, 100.0, 201)
COARSE = dict(order=2, h_face_nm=4.0, h_far_nm=20.0)
BASELINE_PEAK_MPA = 0.5  # the baseline peak pull (tests/validation/test_growth_uniform.py)


@pytest.fixture(scope="module")
def membrane():
    """A membrane-frame model grown to t = 2 with the tanh profile (the face slides by nm)."""
    model = GrowthModel(Params(), GrowthOptions(growth_frame="membrane", **COARSE))
    return model, model.solve(tanh_profile(), Stop(t=2.0), R_GRID)


def _tangent_matrix(body):
    rows, cols, k = stored_entries(body.disc.storage)
    return sp.csr_matrix((body.tangent_values()[k], (rows, cols)),
                         shape=(body.ndof, body.ndof))


@pytest.mark.parametrize("frame", ["material", "membrane"])
def test_uniform_growth_is_force_free_in_both_frames(frame):
    """g = 1: Q(x) is the same constant wherever the face sits, so both frames grow the
    network stress free: traction below 1e-3 of the baseline peak on P3 4/20 nm (measured
    4.3e-5 MPa in both, as tests/actin/test_face_condition.py's slip face)."""
    model = GrowthModel(Params(), GrowthOptions(growth_frame=frame, order=3, h_face_nm=4.0,
                                                h_far_nm=20.0))
    res = model.solve(lambda R: np.ones_like(R), Stop(t=4.27), R_GRID)
    assert res.growth_frame == frame
    assert np.max(np.abs(res.f_sim_mpa)) < 1e-3 * BASELINE_PEAK_MPA


def test_frames_are_the_same_body_at_zero_displacement():
    """At u = 0 the face point below every body point sits at x = R: the growth, residual,
    tangent and d r / d q of the two frames are equal bit for bit."""
    g = tanh_profile()
    bodies = []
    for frame in ("material", "membrane"):
        body = GrowthModel(Params(), GrowthOptions(growth_frame=frame, **COARSE)).body
        body.u_np[:] = 0.0
        if frame == "material":
            body.q_np[:] = 2.0 * body.eval_profile(g, "g")
        else:
            zero = np.zeros_like(body.R_ip)
            body.set_membrane_growth(zero, zero, 2.0, g)
        bodies.append(body)
    mat, mem = bodies
    assert np.array_equal(mat.q_np, mem.q_np)
    assert np.array_equal(mat.assemble_residual(), mem.assemble_residual())
    assert np.array_equal(mat.tangent_values(), mem.tangent_values())
    assert (mat.dresidual_matrix() != mem.dresidual_matrix()).nnz == 0
    assert mat.q_slope is None and mem.q_slope is not None


def test_membrane_tangent_matches_finite_differences_of_the_residual(membrane):
    """At the grown state (t = 2): K v + (dr/dq)(dq/du) v against the central difference of the
    residual (eps = 1e-6 nm) within 1e-7 relative (measured 2.4e-10); K alone misses it by more
    than 1e-3 (measured 1.9e-2): the growth coupling is what the frame adds. The Woodbury solve
    inverts the full tangent to 1e-10 (measured 1e-14)."""
    model, res = membrane
    body = model.body
    body.load(res.state.u, res.state.q)
    zero = np.zeros_like(body.R_ip)
    body.set_membrane_growth(zero, zero, res.t, tanh_profile())
    u0 = body.u_np.copy()
    assert body.factorise()
    K = _tangent_matrix(body)
    free = body.free
    v = np.random.default_rng(0).standard_normal(body.ndof) * free
    Jv = K @ v + body.growth_coupling(v)
    eps = 1e-6
    body.u_np[:] = u0 + eps * v
    r_plus = body.assemble_residual().copy()
    body.u_np[:] = u0 - eps * v
    r_minus = body.assemble_residual().copy()
    fd = (r_plus - r_minus) / (2 * eps)
    size = np.linalg.norm(fd[free])
    assert np.linalg.norm((fd - Jv)[free]) < 1e-7 * size
    assert np.linalg.norm((fd - K @ v)[free]) > 1e-3 * size
    body.u_np[:] = u0
    assert body.factorise()
    b = np.random.default_rng(1).standard_normal(body.ndof) * free
    x = body.solve_tangent(b)
    assert np.linalg.norm((K @ x + body.growth_coupling(x) - b)[free]) < 1e-10 * np.linalg.norm(b)


def test_newton_converges_quadratically_in_the_membrane_frame(membrane):
    """Every load step of the t = 2 run ends quadratically: in residuals relative to the
    step's first, rho_k = r_k / r_0, the last update gives rho_n <= rho_n-1^2 (measured at most
    0.31 rho_n-1^2; the material frame's steps 0.38). A tangent without the growth coupling
    would converge linearly, its update missing by ~2e-2 of the step (the miss above), far
    above rho_n-1 (5e-7 to 1e-4 here)."""
    _, res = membrane
    for norms in res.newton_history:
        rho = np.array(norms) / norms[0]
        assert len(rho) >= 3, norms
        assert rho[-1] <= rho[-2] ** 2, norms


def test_membrane_jacobian_matches_central_finite_differences():
    """d f_sim / d c of q = sum c_j phi_j(x) (the fit's Jacobian in the membrane frame) against
    central differences of warm-started fixed-q solves at a strongly deformed state (tanh,
    t = 3): disk-weighted L2 error below 1e-3 (measured ~1e-5), as the material frame's
    tests/validation/test_inversion_fe.py; the edge's sliding within 1e-5 relative."""
    R = np.linspace(0.0, 100.0, 501)
    model = FEForwardModel(R, Params(), GrowthBasis.uniform(100.0, 12),
                           GrowthOptions(h_face_nm=4.0, growth_frame="membrane"))
    ev = model.grow(tanh_profile()(R), Stop(t=3.0))
    c0 = model.basis.project_nonnegative(R, ev.q_on_r)
    ev0 = model.solve_coeffs(c0, ev)
    J, dx_edge = model.jacobian_and_edge(ev0)
    w = 2 * np.pi * R * np.gradient(R)
    eps = 1e-4
    for j in (3, 6, 9):
        dc = np.zeros_like(c0)
        dc[j] = eps
        plus, minus = model.solve_coeffs(c0 + dc, ev0), model.solve_coeffs(c0 - dc, ev0)
        fd = (plus.f_sim_mpa - minus.f_sim_mpa) / (2 * eps)
        fd_edge = (plus.face_x_nm[-1] - minus.face_x_nm[-1]) / (2 * eps)
        assert dx_edge[j] == pytest.approx(fd_edge, rel=1e-5, abs=1e-8)
        err = np.sqrt(np.sum(w * (fd - J[:, j]) ** 2) / np.sum(w * fd ** 2))
        assert err < 1e-3, (j, err)


def test_basis_derivative_matches_finite_differences():
    """GrowthBasis.derivative_matrix (the membrane tangent's dQ/dx of a fit) against central
    differences within 1e-6 of its scale, and 0 outside the knot span."""
    basis = GrowthBasis.uniform(100.0, 12)
    x = np.linspace(0.5, 99.5, 50)
    h = 1e-5
    fd = (basis.matrix(x + h) - basis.matrix(x - h)) / (2 * h)
    d = basis.derivative_matrix(x)
    assert np.max(np.abs(d - fd)) < 1e-6 * np.max(np.abs(d))
    assert np.all(basis.derivative_matrix(np.array([-1.0, 101.0])) == 0.0)


def test_growth_frame_options_are_checked():
    with pytest.raises(ValueError, match="growth_frame='reference'"):
        GrowthOptions(growth_frame="reference")
    with pytest.raises(ValueError, match="nonlinear"):
        GrowthOptions(growth_frame="membrane", linear=True)


def test_low_rank_tangent_solves_exactly_and_reports_a_singular_matrix():
    """Woodbury on a dense 6 x 6 K with a rank-2 column update K + C E^T: the solution to
    1e-12, and an update that zeroes a column is reported singular (ok False), not raised."""
    from endoforce.actin.frame import LowRankTangent

    rng = np.random.default_rng(2)
    A = rng.standard_normal((6, 6))
    K = A @ A.T + 6 * np.eye(6)
    cols = np.array([1, 4])
    C = rng.standard_normal((6, 2))
    full = K.copy()
    full[:, cols] += C
    lr = LowRankTangent(lambda b: np.linalg.solve(K, b), C, cols)
    b = rng.standard_normal(6)
    assert lr.ok and np.allclose(full @ lr.solve(b), b, rtol=0, atol=1e-12)
    singular = -K[:, cols]  # K + C E^T then has zero columns 1 and 4
    assert not LowRankTangent(lambda b: np.linalg.solve(K, b), singular, cols).ok
