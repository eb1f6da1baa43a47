"""Face sampling matrices (``Discretisation.face_u_r`` etc., built by actin/fe.py) and the
column-batched sensitivity: the same numbers as NGSolve's evaluation per column, to
round-off."""

import dataclasses

import ngsolve as ngs
import numpy as np
import pytest
import scipy.sparse as sp

from endoforce.actin.factor import storage
from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.actin.traction import _face_row_gather
from endoforce.params import Params

COARSE = GrowthOptions(order=2, h_face_nm=4.0, h_far_nm=20.0)
R_GRID = np.linspace(0.0, 100.0, 201)
BASIS = [lambda R, c=c: np.exp(-((R - c) / 12.0) ** 2) for c in (10.0, 25.0, 55.0, 80.0, 95.0)]


def _grown(options: GrowthOptions):
    model = GrowthModel(Params(), options)
    stop = Stop(peak_strain=0.05) if options.linear else Stop(t=2.0)
    return model, model.solve(tanh_profile(), stop, R_GRID)


@pytest.fixture(scope="module", params=["nonlinear", "linear"])
def grown(request):
    return _grown(dataclasses.replace(COARSE, linear=request.param == "linear"))


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _ngsolve_face_fields(model, du: np.ndarray, react: np.ndarray):
    """(traction dofs, f_ref, u_r, du_r/dR) at the face samples by NGSolve's evaluation of
    GridFunctions, the reference of the sampling matrices: ``du`` displacement dofs and
    ``react`` their reaction at the face dofs."""
    fe, disc = model.fe_body(), model.body.disc
    coef = np.linalg.solve(disc.face_mass, react)
    gf, traction = ngs.GridFunction(fe.V), ngs.GridFunction(fe.V)
    gf.vec.FV().NumPy()[:] = du
    traction.vec.FV().NumPy()[disc.face_dofs] = coef
    R = disc.face_R_nm
    vals = np.asarray(ngs.CF((gf[0], ngs.Grad(gf)[0, 0], traction[1]))(
        fe.mesh(R, np.zeros_like(R))))
    return coef, vals[:, 2], vals[:, 0], vals[:, 1]


def _per_column_sensitivity(model, result, basis, frame):
    """The per-column reference: one tangent product and one NGSolve evaluation of the face
    fields per basis function."""
    body, recovery = model.body, model.recovery
    body.load(result.state.u, result.state.q)
    body.assemble_residual()
    body.factorise()
    phi = np.column_stack([body.eval_profile(b, "b") for b in basis])
    rhs = np.asarray(body.dresidual_matrix() @ phi)
    du_dc = -body.solve_tangent(rhs)
    fe = model.fe_body()
    fe.tangent.Assemble()
    _, _, ur, dur = _ngsolve_face_fields(model, body.u_np, np.zeros(len(recovery.face_dofs)))
    lam_r, lam_t = recovery.stretches(ur, dur)
    R, xi = recovery.R, result.r_nm
    vec = fe.u.vec.CreateVector()
    out, dx_face = np.zeros((len(xi), len(basis))), np.zeros((len(R), len(basis)))
    for j in range(len(basis)):
        vec.FV().NumPy()[:] = du_dc[:, j]
        dR = (fe.tangent.mat * vec).Evaluate().FV().NumPy()
        react = dR[recovery.face_dofs] + rhs[recovery.face_dofs, j]
        _, df_ref, dur, ddur = _ngsolve_face_fields(model, du_dc[:, j], react)
        dx_face[:, j] = 0.0 if body.options.linear else dur
        if frame == "reference":
            out[:, j] = np.interp(xi, R, df_ref) * (xi <= body.face_length_nm)
        elif body.options.linear:
            out[:, j] = np.interp(xi, R, df_ref, right=0.0) * (xi <= R[-1])
        else:
            dlam_t = np.where(R > 0, dur / np.where(R > 0, R, 1.0), ddur)
            Js = lam_r * lam_t
            df_sp = (df_ref / Js
                     - result.face_f_ref_mpa * (ddur * lam_t + lam_r * dlam_t) / Js ** 2)
            x, f_sp = result.face_x_nm, result.face_f_mpa
            k = np.clip(np.searchsorted(x, xi, side="right") - 1, 0, len(x) - 2)
            dxk = x[k + 1] - x[k]
            s = (xi - x[k]) / dxk
            ds = (-dur[k] * dxk - (xi - x[k]) * (dur[k + 1] - dur[k])) / dxk ** 2
            col = (1 - s) * df_sp[k] + s * df_sp[k + 1] + (f_sp[k + 1] - f_sp[k]) * ds
            col[(xi > x[-1]) | (xi < x[0])] = 0.0
            out[:, j] = col
    return out, dx_face


def test_sampling_matrices_reproduce_the_ngsolve_evaluation(grown):
    model, _ = grown
    body, recovery = model.body, model.recovery
    rng = np.random.default_rng(3)
    du = rng.standard_normal((body.ndof, 3))
    react = rng.standard_normal((len(recovery.face_dofs), 3))
    coef, f_ref, ur, dur = recovery.face_fields(du, react)
    for j in range(3):
        c_j, f_j, ur_j, dur_j = _ngsolve_face_fields(model, du[:, j], react[:, j])
        assert _relative(coef[:, j], c_j) < 1e-13
        assert _relative(f_ref[:, j], f_j) < 1e-13
        assert _relative(ur[:, j], ur_j) < 1e-13
        assert _relative(dur[:, j], dur_j) < 1e-13


def test_vertex_sampling_reproduces_the_ngsolve_evaluation(grown):
    """The snapshot's vertex displacement (Fig. 5) is NGSolve's u at the mesh vertices."""
    model, result = grown
    model.load_state(result)
    fe, disc = model.fe_body(), model.body.disc
    vals = np.asarray(fe.u(fe.mesh(disc.vertex_R_nm, disc.vertex_Z_nm)))
    snap = model.body.snapshot()
    assert _relative(snap.u_r_nm, vals[:, 0]) < 1e-13
    assert _relative(snap.u_z_nm, vals[:, 1]) < 1e-13


def test_reaction_rows_are_the_face_rows_of_the_tangent(grown):
    model, result = grown
    body, recovery = model.body, model.recovery
    body.load(result.state.u, result.state.q)
    body.factorise()
    fe = model.fe_body()
    fe.tangent.Assemble()
    du = np.random.default_rng(4).standard_normal((body.ndof, 2))
    vec = fe.u.vec.CreateVector()
    for j in range(2):
        vec.FV().NumPy()[:] = du[:, j]
        out = (fe.tangent.mat * vec).Evaluate().FV().NumPy()
        assert _relative((recovery.reaction_rows() @ du)[:, j],
                         out[recovery.face_dofs]) < 1e-13


def test_face_rows_of_a_matrix_in_lower_triangle_storage_are_mirrored_in_full():
    from netgen.geom2d import unit_square

    V = ngs.H1(ngs.Mesh(unit_square.GenerateMesh(maxh=0.3)), order=2)
    u, v = V.TnT()
    form = ngs.BilinearForm(V, symmetric=True, symmetric_storage=True)
    form += (ngs.grad(u) * ngs.grad(v) + (1 + ngs.x) * u * v) * ngs.dx
    form.Assemble()
    rows = np.array([0, 5, 17, V.ndof - 1])
    gather, indices, indptr = _face_row_gather(storage(form.mat), rows, V.ndof)
    _, cols, indptr_all = form.mat.CSR()
    stored_row = np.repeat(np.arange(V.ndof), np.diff(np.asarray(indptr_all).astype(int)))
    assert np.all(np.asarray(cols).astype(int) <= stored_row)  # really the lower triangle only
    values = form.mat.AsVector().FV().NumPy()
    K_rows = sp.csr_matrix((values[gather], indices, indptr), shape=(len(rows), V.ndof))
    x = np.random.default_rng(5).standard_normal(V.ndof)
    vec, out = form.mat.CreateColVector(), form.mat.CreateColVector()
    vec.FV().NumPy()[:] = x
    out.data = form.mat * vec  # NGSolve multiplies with both triangles
    assert _relative(K_rows @ x, out.FV().NumPy()[rows]) < 1e-14


@pytest.mark.parametrize("frame", ["spatial", "reference"])
def test_batched_sensitivity_matches_the_per_column_evaluation(grown, frame):
    model, result = grown
    ref, ref_dx = _per_column_sensitivity(model, result, BASIS, frame)
    S, dx_face = model.sensitivity(result, BASIS, frame=frame, with_face=True)
    assert S.shape == ref.shape and dx_face.shape == ref_dx.shape
    for j in range(len(BASIS)):
        assert np.max(np.abs(S[:, j] - ref[:, j])) <= 1e-10 * np.max(np.abs(ref[:, j]))
        assert np.max(np.abs(dx_face[:, j] - ref_dx[:, j])) <= 1e-10 * max(
            np.max(np.abs(ref_dx[:, j])), 1e-300)
