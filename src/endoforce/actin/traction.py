"""Traction of the network on the membrane from the weak-form reaction (docs/model.md §7).

The reaction functional R(v) = int f v 2 pi R dR (the residual at the face u_z dofs) is solved
for f in the trace space of u_z on the face with a face mass matrix, factorised once. That f is
in equilibrium with the discrete body (net force zero to Newton tolerance, exactly) and converges
with the mesh; sampled P2 stresses zig-zag between corner and mid-side nodes and are not in
balance (docs/growth.md compares both).

Spatial frame: a reference face ring of area 2 pi R dR sits at 2 pi x dx, x = R + u_r, so
f_sim(x) = f_ref(R) / (lambda_r lambda_theta), lambda_r = 1 + du_r/dR, lambda_theta = x / R;
where the edge has pulled in (x > x(R_A)), f_sim = 0.

Sensitivities (``sensitivity.py``) need the same face samples for tens of displacement and
reaction columns per Jacobian. All three sampled quantities are linear in the dofs, so
:class:`FaceSampling` holds them as sparse sampling matrices, built once on first use with
NGSolve's own evaluation (the same numbers as one CF evaluation per column, to round-off), and
a Jacobian's face fields are then a few matrix products.
"""

from __future__ import annotations

from dataclasses import dataclass

import ngsolve as ngs
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from endoforce.actin.body import GrowthBody
from endoforce.actin.factor import stored_entries, value_gather
from endoforce.actin.result import GrowthConvergenceError
from endoforce.disk import relative_net_force


class FaceFolded(GrowthConvergenceError):
    """The membrane face folded: x(R) is not monotonic (a failed load step)."""

    def __init__(self, message: str) -> None:
        super().__init__(message, None)


@dataclass(frozen=True)
class FaceTraction:
    """The recovered traction of one state (docs/model.md §7), on the grid and the face samples.

    f_grid : spatial f_sim at x = r_grid (0 beyond the edge); f_ref_grid : reference traction at
    R = r_grid; x, f_sp, f_ref : at the face samples R; peak : max(-f_sp); net, net_sp : relative
    net force in the reference (exact FE integral) and the spatial frame (trapezoid).
    """

    f_grid: np.ndarray
    f_ref_grid: np.ndarray
    x: np.ndarray
    f_sp: np.ndarray
    f_ref: np.ndarray
    peak: float
    net: float
    net_sp: float


@dataclass(frozen=True)
class FaceSampling:
    """Sparse sampling matrices of the face samples (:meth:`FaceRecovery.sampling`).

    u_r, du_r_dR : (n_samples, ndof): u_r and du_r/dR at the samples from displacement dofs;
    traction : (n_samples, n_face_dofs): f_ref at the samples from the face traction dofs.
    """

    u_r: sp.csr_matrix
    du_r_dR: sp.csr_matrix
    traction: sp.csr_matrix


class FaceRecovery:
    """Face mass matrix, face dofs and face samples of a body, built once (module docstring)."""

    def __init__(self, body: GrowthBody) -> None:
        self.body = body
        o = body.options
        mesh, V = body.mesh, body.V
        face_space = ngs.VectorH1(mesh, order=o.order, dirichlety="membrane")
        self.face_dofs = np.nonzero(~np.array(face_space.FreeDofs(), dtype=bool))[0]
        du, v = V.TnT()
        weight = 2 * np.pi * ngs.x
        on_face = ngs.ds(definedon=mesh.Boundaries("membrane"))
        mass = ngs.BilinearForm(V)
        mass += du[1] * v[1] * weight * on_face
        mass.Assemble()
        rows, cols, vals = mass.mat.COO()
        csr = sp.csr_matrix((np.asarray(vals), (np.asarray(rows), np.asarray(cols))),
                            shape=(body.ndof, body.ndof))
        M = csr[self.face_dofs][:, self.face_dofs].toarray()
        self._mass_cho = sla.cho_factor(0.5 * (M + M.T))
        ones = ngs.LinearForm(V)
        ones += v[1] * weight * on_face
        ones.Assemble()
        # int phi_i 2 pi R dR (the constant is not the all-ones vector in a hierarchical basis)
        self._face_ones = ones.vec.FV().NumPy()[self.face_dofs].copy()

        L = body.face_length_nm
        n_face_el = max(1, int(round(L / o.h_face_nm)))
        n_samples = n_face_el * o.face_samples_per_element + 1
        self.R = np.linspace(0.0, L * (1 - 1e-10), n_samples)
        self.pts = mesh(self.R, np.zeros_like(self.R))
        self._traction = ngs.GridFunction(V)
        u = body.u
        self._face_cf = ngs.CF((u[0], ngs.Grad(u)[0, 0], self._traction[1])).Compile()
        # built on first use (sensitivities only)
        self._sampling: FaceSampling | None = None
        self._face_rows: tuple[int, np.ndarray, np.ndarray, np.ndarray] | None = None

    def reaction(self) -> np.ndarray:
        """The assembled residual at the face u_z dofs (call after assembling the residual)."""
        return self.body.residual.vec.FV().NumPy()[self.face_dofs]

    def face_fields(self, gf_u: ngs.GridFunction, react: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(traction dofs, f_ref, u_r, du_r/dR) at the face samples, from a reaction vector;
        ``gf_u`` is the body's displacement or a displacement derivative."""
        coef = sla.cho_solve(self._mass_cho, react)
        tr = self._traction
        tr.vec[:] = 0.0
        tr.vec.FV().NumPy()[self.face_dofs] = coef
        cf = self._face_cf if gf_u is self.body.u else ngs.CF(
            (gf_u[0], ngs.Grad(gf_u)[0, 0], tr[1]))
        vals = np.asarray(cf(self.pts))  # one vectorised evaluation of all three
        return coef, vals[:, 2], vals[:, 0], vals[:, 1]

    def sampling(self) -> FaceSampling:
        """The face sampling matrices, built on the first call: a plain growth run never
        pays for them."""
        if self._sampling is None:
            self._sampling = _build_sampling(self.body, self.face_dofs, self.pts)
        return self._sampling

    def displacement_samples(self, du: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u_r, du_r/dR) at the face samples from displacement dofs ``du``, (ndof,) or
        (ndof, k): the same numbers as the CF evaluation in :meth:`face_fields`."""
        s = self.sampling()
        return s.u_r @ du, s.du_r_dR @ du

    def reaction_rows(self) -> sp.csr_matrix:
        """The rows ``face_dofs`` of the body's currently assembled tangent, (n_face_dofs,
        ndof) with the symmetric matrix in full: (K du)[face_dofs] for many columns at once.
        The pattern of these rows in the tangent's storage is found once; each call gathers
        the current values."""
        values = self.body.tangent.mat.AsVector().FV().NumPy()
        if self._face_rows is None or self._face_rows[0] != len(values):
            self._face_rows = (len(values), *_face_row_gather(self.body.tangent.mat,
                                                              self.face_dofs, self.body.ndof))
        _, gather, indices, indptr = self._face_rows
        return sp.csr_matrix((values[gather], indices, indptr),
                             shape=(len(self.face_dofs), self.body.ndof))

    def face_fields_many(self, du: np.ndarray, react: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`face_fields` for k columns at once: ``du`` (ndof, k) displacement dofs
        (derivatives), ``react`` (n_face_dofs, k) their reactions; returns (traction dofs,
        f_ref, u_r, du_r/dR), each with k columns: one block solve and three sparse products."""
        coef = sla.cho_solve(self._mass_cho, react)
        ur, dur = self.displacement_samples(du)
        return coef, self.sampling().traction @ coef, ur, dur

    def stretches(self, ur: np.ndarray, dur: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lambda_r, lambda_theta) on the face; lambda_theta -> lambda_r on the axis."""
        R = self.R
        lam_r = 1.0 + dur
        lam_t = np.where(R > 0, 1.0 + ur / np.where(R > 0, R, 1.0), lam_r)
        return lam_r, lam_t

    def recover(self, r_grid: np.ndarray) -> FaceTraction:
        """The traction of the body's current state (after its residual was assembled)."""
        coef, f_ref, ur, dur = self.face_fields(self.body.u, self.reaction())
        R = self.R
        if self.body.options.linear:
            x, f_sp = R.copy(), f_ref.copy()
        else:
            lam_r, lam_t = self.stretches(ur, dur)
            x = R + ur
            f_sp = f_ref / (lam_r * lam_t)
        if np.any(np.diff(x) <= 0):
            raise FaceFolded("the membrane face folded (x(R) not monotonic)")
        f_grid = np.interp(r_grid, x, f_sp)
        f_grid[r_grid > x[-1]] = 0.0
        f_ref_grid = np.interp(r_grid, R, f_ref)
        f_ref_grid[r_grid > self.body.face_length_nm] = 0.0
        net = float(coef @ self._face_ones)
        gross = float(np.trapezoid(2 * np.pi * R * np.abs(f_ref), R)) or 1.0
        return FaceTraction(f_grid=f_grid, f_ref_grid=f_ref_grid, x=x, f_sp=f_sp, f_ref=f_ref,
                            peak=float(np.max(-f_sp)), net=net / gross,
                            net_sp=relative_net_force(x, f_sp))


def _build_sampling(body: GrowthBody, face_dofs: np.ndarray, pts: np.ndarray) -> FaceSampling:
    """The sampling matrices of :class:`FaceSampling`, exact: the value of a dof at a sample is
    NGSolve's own evaluation of a unit vector there, in the element that the sample lies in.

    Unit vectors are batched by colour: dofs that share no sampled element go into one
    GridFunction (a sample's value then comes from the one dof of that GridFunction in its
    element), so as many GridFunctions as an element has dofs and one evaluation of a tuple CF
    cover all of them (20 for the ~820 dofs of the default P3 mesh, ~15 ms once).
    Where a sample lies on an element vertex, its du_r/dR is that element's, as in
    :meth:`FaceRecovery.face_fields`.
    """
    V = body.V
    elements = np.asarray(pts["nr"], dtype=int)
    el_dofs = {int(e): np.array([d for d in V.GetDofNrs(ngs.ElementId(ngs.VOL, int(e)))
                                 if d >= 0], dtype=int) for e in np.unique(elements)}
    dof_elements: dict[int, list[int]] = {}
    for e, dofs in el_dofs.items():
        for d in dofs:
            dof_elements.setdefault(int(d), []).append(e)
    colour: dict[int, int] = {}  # greedy colouring of the dofs by shared sampled elements
    for d in sorted(dof_elements):
        used = {colour[o] for e in dof_elements[d] for o in el_dofs[e] if o in colour}
        colour[d] = next(c for c in range(len(used) + 1) if c not in used)
    n_colours = max(colour.values()) + 1
    gfs = [ngs.GridFunction(V) for _ in range(n_colours)]
    units = [g.vec.FV().NumPy() for g in gfs]
    for d, c in colour.items():
        units[c][d] = 1.0
    cf = ngs.CF(tuple(comp for g in gfs for comp in (g[0], ngs.Grad(g)[0, 0], g[1])))
    vals = np.asarray(cf(pts)).reshape(len(elements), n_colours, 3)
    rows = np.concatenate([np.full(len(el_dofs[e]), i) for i, e in enumerate(elements)])
    cols = np.concatenate([el_dofs[e] for e in elements])
    cols_colour = np.array([colour[int(d)] for d in cols], dtype=int)
    entries = vals[rows, cols_colour]  # (nnz, 3): u_r, du_r/dR, u_z of each unit vector

    def matrix(values: np.ndarray, row: np.ndarray, col: np.ndarray,
               n_cols: int) -> sp.csr_matrix:
        m = sp.csr_matrix((values, (row, col)), shape=(len(elements), n_cols))
        m.eliminate_zeros()  # e.g. u_r of the u_z dofs
        return m
    # the traction lives on the face dofs only (FaceRecovery.face_fields sets no others)
    face_pos = np.full(body.ndof, -1)
    face_pos[face_dofs] = np.arange(len(face_dofs))
    on_face = face_pos[cols] >= 0
    return FaceSampling(u_r=matrix(entries[:, 0], rows, cols, body.ndof),
                        du_r_dR=matrix(entries[:, 1], rows, cols, body.ndof),
                        traction=matrix(entries[on_face, 2], rows[on_face],
                                        face_pos[cols[on_face]], len(face_dofs)))


def _face_row_gather(mat, face_dofs: np.ndarray, ndof: int
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(gather, indices, indptr): the CSR pattern of the rows ``face_dofs`` of the assembled
    NGSolve matrix ``mat`` (full or lower-triangle symmetric storage, mirrored into full rows)
    and, per entry, its index in ``mat.AsVector()``; the pattern is fixed, the values are not."""
    r, c, k = stored_entries(mat)
    local = np.full(ndof, -1)
    local[face_dofs] = np.arange(len(face_dofs))
    keep = local[r] >= 0
    return value_gather(local[r[keep]], c[keep], k[keep], (len(face_dofs), ndof), "csr")
