"""Closed-form Fung stress and tangent (material.py) against NGSolve Variation and finite
differences."""

import math

import ngsolve as ngs
import numpy as np
import pytest

from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.actin.material import (
    FungMaterial,
    confined_block_stress,
    displacement_gradient,
    fung_cauchy_stress_diag,
    fung_energy_density,
)
from endoforce.params import Params

COARSE = GrowthOptions(order=2, h_face_nm=8.0, h_far_nm=30.0)


@pytest.fixture(scope="module")
def grown():
    """The NGSolve body (actin/fe.py) of a coarse model at a grown (t = 1.5) state: its forms
    are the CFs of material.py (the numpy forms equal them, tests/actin/test_assembly.py)."""
    model = GrowthModel(Params(), COARSE)
    result = model.solve(tanh_profile(), Stop(t=1.5))
    model.load_state(result)
    return model.fe_body(), result


def _variation_form(fe):
    u = fe.V.TrialFunction()
    f = displacement_gradient(u, ngs.x) + ngs.CF((1.0, 0.0, 0.0, 1.0, 1.0))
    G = 1 + fe.q * ngs.exp(-ngs.y ** 2 / fe.params.Z_p ** 2)
    energy = fung_energy_density(f, G, fe.material) * 2 * math.pi * ngs.x
    a = ngs.BilinearForm(fe.V, symmetric=True)
    a += ngs.Variation(energy.Compile() * fe.dx)
    return a


def _tangent_product(fe, u, q, x):
    """K(u, q) x with NGSolve's assembled matrix."""
    fe.load(u, q)
    fe.tangent.Assemble()
    vec = fe.u.vec.CreateVector()
    vec.FV().NumPy()[:] = x
    return (fe.tangent.mat * vec).Evaluate().FV().NumPy().copy()


def test_closed_form_residual_and_tangent_equal_variation(grown):
    fe, result = grown
    u, q = result.state.u, result.state.q
    a = _variation_form(fe)
    fe.load(u, q)
    r_var = fe.u.vec.CreateVector()
    a.Apply(fe.u.vec, r_var)
    r_own = fe.residual_vector(u, q)
    # a grown, non-equilibrium-free residual: compare all entries incl. reactions
    scale = np.max(np.abs(r_own))
    assert np.max(np.abs(r_var.FV().NumPy() - r_own)) < 1e-10 * scale
    fe.load(u, q)
    a.AssembleLinearization(fe.u.vec)
    x = np.random.default_rng(1).standard_normal(fe.ndof)
    xv = fe.u.vec.CreateVector()
    xv.FV().NumPy()[:] = x
    y_var = (a.mat * xv).Evaluate().FV().NumPy()
    y_own = _tangent_product(fe, u, q, x)
    assert np.max(np.abs(y_var - y_own)) < 1e-10 * np.max(np.abs(y_var))


def test_tangent_matches_finite_differences_of_residual(grown):
    """K v = (r(u + e v) - r(u - e v)) / 2e, central differences, O(e^2) error."""
    fe, result = grown
    u0, q = result.state.u, result.state.q
    v = np.random.default_rng(2).standard_normal(fe.ndof) * 1e-2
    kv = _tangent_product(fe, u0, q, v)
    eps = 1e-4
    fd = (fe.residual_vector(u0 + eps * v, q) - fe.residual_vector(u0 - eps * v, q)) / (2 * eps)
    assert np.max(np.abs(fd - kv)) < 1e-6 * np.max(np.abs(kv))


def test_growth_derivative_matches_finite_differences(grown):
    """dr/dq (closed-form dP/dG) against central differences of the residual in q."""
    fe, result = grown
    u, q0 = result.state.u, result.state.q
    b = np.exp(-((fe.R_ip - 50.0) / 15.0) ** 2)
    d = fe.dresidual_vector(u, q0, b)
    eps = 1e-5
    fd = (fe.residual_vector(u, q0 + eps * b) - fe.residual_vector(u, q0 - eps * b)) / (2 * eps)
    assert np.max(np.abs(fd - d)) < 1e-6 * np.max(np.abs(d))


def test_fung_cauchy_stress_is_zero_at_identity_and_pressure_under_dilation():
    mat = FungMaterial(K_mpa=0.8, mu_mpa=0.08, alpha=0.01)
    assert np.allclose(fung_cauchy_stress_diag(1.0, 1.0, 1.0, mat), 0.0, atol=1e-15)
    s = fung_cauchy_stress_diag(1.1, 1.1, 1.1, mat)
    J = 1.1 ** 3
    assert np.allclose(s, -0.8 * (1 - J), rtol=1e-12)  # isochoric part vanishes


def test_confined_block_reference_is_compressive_and_laterally_free():
    mat = FungMaterial(K_mpa=0.8, mu_mpa=0.08, alpha=0.01)
    lam, szz = confined_block_stress(1.5, mat)
    assert lam > 1.0 and szz < 0.0
    assert abs(fung_cauchy_stress_diag(lam, lam, 1 / 1.5, mat)[0]) < 1e-12
