"""The numpy point sums of actin/assembly.py against NGSolve's symbolic forms of the same
energy (GrowthOptions.assembly "numpy" against "ngsolve", actin/fe.py), Fung and linear, at a
grown state.

Both evaluate the same closed forms at the same integration points, so they must agree to
round-off: tolerances 1e-12 relative to the largest entry (measured: <= 3e-14).
"""

import dataclasses

import numpy as np
import pytest

from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.actin.material import (
    FungMaterial,
    fung_arrays,
    fung_stress_and_tangent,
)
from endoforce.params import Params

COARSE = GrowthOptions(order=2, h_face_nm=8.0, h_far_nm=30.0)
RTOL = 1e-12


def _bodies(linear: bool):
    """A numpy-assembled and an NGSolve-assembled body at the same grown state."""
    options = dataclasses.replace(COARSE, linear=linear)
    model = GrowthModel(Params(), options)
    stop = Stop(t=1.0) if linear else Stop(t=1.5)
    state = model.solve(tanh_profile(), stop).state
    other = GrowthModel(Params(), dataclasses.replace(options, assembly="ngsolve"))
    for body in (model.body, other.body):
        body.load(state.u, state.q)
    return model.body, other.body


@pytest.fixture(scope="module", params=[False, True], ids=["fung", "linear"])
def bodies(request):
    return _bodies(request.param)


def _close(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return np.max(np.abs(a - b)) <= RTOL * np.max(np.abs(b))


def test_energy_and_residual_agree(bodies):
    fast, ref = bodies
    assert abs(fast.energy() - ref.energy()) <= RTOL * abs(ref.energy())
    assert _close(fast.assemble_residual().copy(), ref.assemble_residual().copy())


def test_tangent_fills_the_same_matrix(bodies):
    fast, ref = bodies
    assert _close(fast.assembler.tangent_values(fast.u_np, fast.q_np),
                  ref.assembler.tangent_values(ref.u_np, ref.q_np))


def test_snapshot_fields_agree(bodies):
    """The Fig. 5 fields at the points (G_zz, sigma_zz, J_e): numpy against NGSolve's CFs."""
    fast, ref = bodies
    mine, theirs = (body.assembler.fields(body.u_np, body.q_np) for body in (fast, ref))
    for name in ("G_zz", "sigma_zz_mpa", "J_e"):
        assert _close(mine[name], theirs[name])


def test_growth_derivative_columns_and_rate_agree(bodies):
    fast, ref = bodies
    assert _close(fast.dresidual_matrix().toarray(), ref.dresidual_matrix().toarray())
    dq = np.random.default_rng(3).standard_normal(fast.q_np.size)
    for body in (fast, ref):
        assert body.factorise()
    assert _close(fast.tangent_rate(dq), ref.tangent_rate(dq))


def test_fung_arrays_equal_the_coefficient_functions():
    """fung_arrays at random deformations and growth equals the CF closed forms, point by
    point (NGSolve evaluates a constant CF anywhere on a mesh)."""
    import ngsolve as ngs
    from netgen.geom2d import unit_square

    mat = FungMaterial(0.3, 0.08, 2.5)
    rng = np.random.default_rng(7)
    f = np.array([1.0, 0.0, 0.0, 1.0, 1.0]) + 0.2 * rng.standard_normal((6, 5))
    G = 1.0 + 0.5 * rng.random(6)
    psi, P, A, dP = fung_arrays(f, G, mat)
    mesh = ngs.Mesh(unit_square.GenerateMesh(maxh=1.0))  # kept alive: points refer to it
    point = mesh(0.3, 0.3)
    for n in range(len(G)):
        Pc, Ac, dPc = fung_stress_and_tangent(ngs.CF(tuple(f[n])), ngs.CF(G[n]), mat)
        assert _close(P[n], np.asarray(Pc(point)).ravel())
        assert _close(A[n], np.asarray(Ac(point)).reshape(5, 5))
        assert _close(dP[n], np.asarray(dPc(point)).ravel())
    assert np.all(np.isfinite(psi))


def test_unknown_assembly_is_refused():
    with pytest.raises(ValueError, match="assembly"):
        GrowthOptions(assembly="fortran")


def test_strain_diagnostics_agree(bodies):
    """min J_e, the peak strain and where it is: numpy at the points against NGSolve's CFs."""
    fast, ref = bodies
    assert np.allclose(fast.diagnostics(), ref.diagnostics(), rtol=RTOL, atol=0.0)
    assert np.allclose(fast.peak_strain_location(), ref.peak_strain_location(), rtol=RTOL)
