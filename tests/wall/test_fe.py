"""Layer mesh, assembly and condensation of the wall contact model (docs/model.md §5)."""

import numpy as np
import pytest

from endoforce.forces.wall import fe
from endoforce.forces.wall.continuum import model_for, solve_continuum_wall
from endoforce.params import Params


def test_gauss_lobatto_points():
    np.testing.assert_allclose(fe.gauss_lobatto_interior(2), [0.5])
    np.testing.assert_allclose(fe.gauss_lobatto_interior(3), 0.5 + np.array([-1, 1]) * 5**-0.5 / 2)


def test_lame_constants_round_trip():
    mu, lam = fe.lame(110.0, 0.49)
    assert mu == pytest.approx(110 / 2.98)
    assert lam / (2 * (lam + mu)) == pytest.approx(0.49)
    mu, lam = fe.lame_from_bulk(10.0, 20.0)
    assert lam + 2 * mu / 3 == pytest.approx(20.0)


@pytest.fixture(scope="module")
def coarse_model():
    return model_for(Params(), h_contact_nm=2.0)


def test_prescribed_rigid_shift_moves_the_membrane_top_rigidly(coarse_model):
    """u_z = 1 on the lower face with u_r = 0 is a rigid translation: the top moves by 1."""
    ones = np.ones(coarse_model.bottom.r_nm.size)
    np.testing.assert_allclose(coarse_model.load_map @ ones, 1.0, atol=1e-10)


def test_condensed_compliance_is_symmetric_positive_definite(coarse_model):
    C = coarse_model.compliance_nm_per_pn
    np.testing.assert_allclose(C, C.T, atol=1e-12 * np.abs(C).max())
    assert np.linalg.eigvalsh(C).min() > 0


@pytest.mark.parametrize("formulation", ["mixed", "displacement"])
def test_flat_layers_under_turgor_compress_uniaxially(formulation):
    """A = 0: both layers in uniaxial strain, p = P0 everywhere, and
    delta = P0 (h_M / M_M + h_W / M_W) with M = lambda + 2 mu the constrained modulus."""
    p = Params()
    r = np.linspace(0, p.R_A, 501)
    res = solve_continuum_wall(lambda x: 0 * x, p, r, h_contact_nm=2.0, formulation=formulation)
    mu_W, lam_W = fe.lame(p.E_W, p.nu_W)
    mu_M, lam_M = fe.lame_from_bulk(p.mu_M, p.K_M_eff)
    delta = p.P0 * (p.h_M / (lam_M + 2 * mu_M) + p.h_W / (lam_W + 2 * mu_W))
    assert res.delta_nm == pytest.approx(delta, rel=1e-9)
    np.testing.assert_allclose(res.f_W_mpa, -p.P0, rtol=1e-9)
    assert res.contact_start_nm == 0.0
    assert abs(res.balance_residual) < 1e-12


def test_mesh_has_the_requested_contact_face_size():
    mesh = fe.build_layers_mesh(100.0, 6.0, 100.0, 0.5)
    face = fe.face_nodes(mesh, fe.IFACE, 2)
    h = np.diff(face.r_nm[face.facet_nodes[:, [0, -1]]], axis=1)
    assert h.max() <= 0.5 + 1e-9 and face.facet_nodes.shape[0] == 200


@pytest.mark.parametrize("kwargs, match", [
    (dict(h_contact_nm=-1.0), "h_contact"),
    (dict(order=1), "order"),
    (dict(formulation="hybrid"), "formulation"),
])
def test_bad_options_are_rejected_with_a_message(kwargs, match):
    p = Params()
    with pytest.raises(ValueError, match=match):
        solve_continuum_wall(lambda x: 0 * x, p, np.linspace(0, 100, 11), **kwargs)


def test_grid_outside_the_wall_model_is_rejected():
    p = Params()
    with pytest.raises(ValueError, match="outside"):
        solve_continuum_wall(lambda x: 0 * x, p, np.linspace(0, 150, 11))


def test_mixed_form_falls_back_to_displacement_without_a_positive_lambda():
    """nu = 0 (lambda = 0) is a valid wall: nothing can lock, the displacement form is used."""
    p = Params(nu_W=0.0)
    res = solve_continuum_wall(lambda x: 0 * x, p, np.linspace(0, 100, 11), h_contact_nm=2.0)
    mu_W, lam_W = fe.lame(p.E_W, p.nu_W)
    mu_M, lam_M = fe.lame_from_bulk(p.mu_M, p.K_M_eff)
    delta = p.P0 * (p.h_M / (lam_M + 2 * mu_M) + p.h_W / (lam_W + 2 * mu_W))
    assert res.delta_nm == pytest.approx(delta, rel=1e-9)
