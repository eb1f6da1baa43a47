"""The growth body in NGSolve (docs/model.md §7): mesh, spaces, the compiled forms of the Fung
energy with multiplicative growth, and the arrays of its :class:`Discretisation`.

:class:`FEBody` owns the NGSolve objects. It does two jobs:

* it builds the plain arrays that the solver needs (:meth:`FEBody.discretisation`): B at the
  integration points (one mixed form per component of h, against the integration-point
  space: exact), the tangent's storage pattern, the free dofs, the face mass matrix and the
  face and vertex sampling matrices (NGSolve's own evaluation of unit vectors, exact). These
  are kept in memory and on disk (``discretisation.cached_discretisation``), so a fresh
  process with a warm cache never builds a FEBody;
* it assembles the same quantities as ``assembly.PointAssembly`` through NGSolve's symbolic
  forms (``GrowthOptions.assembly = "ngsolve"``, the tests' reference; the same to round-off)
  and gives the fields as CFs for the ParaView export (``actin.vtk``).

q(R) lives in an ``IntegrationRuleSpace``, so its values at the integration points are set from
an array directly (no interpolation error) and changing q never rebuilds a form; residual and
tangent are compiled linear/bilinear forms with the closed-form Fung stress and tangent of
``material.py``.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable
from typing import Any

import ngsolve as ngs
import numpy as np
import scipy.sparse as sp
from ngsolve.comp import IntegrationRuleSpace

from endoforce.actin.discretisation import Discretisation
from endoforce.actin.factor import storage
from endoforce.actin.material import (
    IDENTITY,
    FungMaterial,
    displacement_gradient,
    fung_energy_density,
    fung_stress_and_tangent,
    linear_stress_and_tangent,
    strain_measures,
)
from endoforce.actin.mesh import block_mesh, hemisphere_mesh
from endoforce.actin.options import GrowthOptions
from endoforce.params import Params


def _mesh(params: Params, o: GrowthOptions) -> tuple[ngs.Mesh, float]:
    """The reference mesh and the length of its membrane face, nm."""
    if o.mesh_geometry == "hemisphere":
        mesh = hemisphere_mesh(params.R_A, o.h_face_nm, o.h_far_nm, o.grading,
                               o.curve_order or o.order)
        return mesh, params.R_A
    if o.mesh_geometry.startswith("block:"):
        width, height, h = (float(v) for v in o.mesh_geometry.split(":", 1)[1].split(","))
        return block_mesh(width, height, h), width
    raise ValueError(f"mesh_geometry={o.mesh_geometry!r}: hemisphere or block:W,H,h")


def _compiler(mode: str) -> Callable[[ngs.CoefficientFunction], ngs.CoefficientFunction]:
    if mode == "none":
        return lambda cf: cf
    if mode == "compile":
        return lambda cf: cf.Compile()

    def real(cf: ngs.CoefficientFunction) -> ngs.CoefficientFunction:
        try:
            return cf.Compile(realcompile=True, wait=True)
        except Exception:  # no compiler: compiled interpretation is the fallback
            return cf.Compile()
    return real


def _select(x, above, below):
    """``above`` where x > 0, else ``below``, as a CF."""
    return ngs.IfPos(ngs.IfPos(x, 1, 0) - 0.5, above, below)


class FEBody:
    """Fung network with growth G_zz = 1 + q(R) exp(-Z^2/Z_p^2) on a fixed mesh, in NGSolve
    (docs/model.md §7; module docstring).

    Attributes: ``mesh``, ``V`` (VectorH1, u_r = 0 on the axis and, with ``options.face =
    "bonded"``, on the membrane; u_z = 0 on ``options.dirichlet_z``), ``irs`` and ``dx`` (the
    integration-point space and its measure), ``u``, ``q``, ``dq`` (GridFunctions of the state
    and a growth direction), ``residual``, ``tangent``, ``dresidual`` (the forms),
    ``face_length_nm`` and ``R_ip``, ``Z_ip`` (reference coordinates of the points).
    The assembly methods take the state (u dofs, q at the points) as arrays, as
    ``assembly.PointAssembly``'s do.
    """

    def __init__(self, params: Params, options: GrowthOptions) -> None:
        self.params = params
        self.options = o = options
        self.mesh, self.face_length_nm = _mesh(params, o)
        mesh = self.mesh
        self.material = material = FungMaterial(params.K_A_eff, params.mu_A, params.alpha)
        # u_r = 0 on the axis; a bonded face also holds u_r = 0 on the membrane (no slip)
        dirichlet_r = "axis|membrane" if o.face == "bonded" else "axis"
        self.V = ngs.VectorH1(mesh, order=o.order, dirichletx=dirichlet_r,
                              dirichlety=o.dirichlet_z)
        self.ndof = self.V.ndof
        # IntegrationRuleSpace(order=k) integrates to order 2k: exact for the P_k mass terms
        self.irs = irs = IntegrationRuleSpace(mesh, order=o.quadrature or o.order)
        self.dx = ngs.dx(intrules=irs.GetIntegrationRules())
        coord = ngs.GridFunction(irs)
        coord.Set(ngs.x)
        self.R_ip = coord.vec.FV().NumPy().copy()
        coord.Set(ngs.y)
        self.Z_ip = coord.vec.FV().NumPy().copy()
        self.q = ngs.GridFunction(irs)
        self.dq = ngs.GridFunction(irs)
        self._scratch_ip = ngs.GridFunction(irs)

        R, Z = ngs.x, ngs.y
        self._weight = 2 * math.pi * R
        depth = ngs.exp(-Z * Z / params.Z_p ** 2)
        self.u = ngs.GridFunction(self.V)
        du, v = self.V.TnT()
        h = displacement_gradient(self.u, R)
        hv = displacement_gradient(v, R)
        hdu = displacement_gradient(du, R)
        growth = self.q * depth
        if o.linear:
            energy, P, A, dP_dg = linear_stress_and_tangent(h, growth, material)
            dP_dq = dP_dg * depth
            Fe = None
            G_cf = 1 + growth
            szz = P[3]
            # small strain: P is the Cauchy stress (s_rr, s_rz, s_rz, s_zz, s_tt)
            sigma = (P[0], P[3], P[1], P[4])
        else:
            G = 1 + growth
            f = h + ngs.CF(IDENTITY)
            energy = fung_energy_density(f, G, material)
            P, A, dP_dG = fung_stress_and_tangent(f, G, material)
            dP_dq = dP_dG * depth
            Fe = ngs.CF((f[0], f[1] / G, f[2], f[3] / G, f[4]))
            G_cf = G
            # Cauchy sigma = P F^T / det F: (rr, zz, rz, tt)
            J = (f[0] * f[3] - f[1] * f[2]) * f[4]
            szz = (P[2] * f[2] + P[3] * f[3]) / J
            sigma = ((P[0] * f[0] + P[1] * f[1]) / J, szz, (P[0] * f[2] + P[1] * f[3]) / J,
                     P[4] * f[4] / J)
        cmp = _compiler(o.compile)
        weight = self._weight
        self._energy_cf = cmp(energy * weight)
        self.residual = ngs.LinearForm(self.V)
        # CacheCF: P, A are evaluated once per integration point, not once per proxy component
        self.residual += ngs.InnerProduct(ngs.CacheCF(cmp(P * weight)), hv) * self.dx
        self.tangent = ngs.BilinearForm(self.V, symmetric=True)
        self.tangent += ngs.InnerProduct(ngs.CacheCF(cmp(A * weight)) * hdu, hv) * self.dx
        self.dresidual = ngs.LinearForm(self.V)
        self.dresidual += ngs.InnerProduct(ngs.CacheCF(cmp(dP_dq * self.dq * weight)),
                                           hv) * self.dx
        # the same d residual / d q against every growth direction at once: a mixed form
        # (trial: q at the integration points), one assembly per Jacobian (sensitivity.py)
        self._dP_dq_w = cmp(dP_dq * weight)
        self._dresidual_matrix: ngs.BilinearForm | None = None
        Je, strain = strain_measures(h, Fe, growth, ngs.sqrt, _select)
        # compiled: the snapshot evaluates them at every integration point (uncompiled, the
        # Fung stress tree costs ~0.15 s per field)
        self._Je_cf, self._strain_cf = cmp(Je), cmp(strain)
        self._G_cf, self._szz_cf = cmp(G_cf), cmp(szz)
        self._sigma_cfs = tuple(cmp(cf) for cf in sigma)
        self.tangent.Assemble()  # the sparsity pattern (the discretisation's storage)

    # ------------------------------------------------------------------ state
    def threads(self) -> Any:
        """Context for assembly: NGSolve's TaskManager unless ``options.threads == 1``."""
        return ngs.TaskManager() if self.options.threads is None else contextlib.nullcontext()

    def load(self, u: np.ndarray, q: np.ndarray) -> None:
        """Set the state of the GridFunctions (u dofs, q at the integration points)."""
        self.u.vec.FV().NumPy()[:] = u
        self.q.vec.FV().NumPy()[:] = q

    def matches(self, disc: Discretisation) -> bool:
        """True if this body has the dofs and integration points of ``disc`` (a state of a
        body of ``disc`` can then be loaded here)."""
        return (self.ndof == disc.ndof and np.array_equal(self.R_ip, disc.R_ip)
                and np.array_equal(self.Z_ip, disc.Z_ip))

    # ------------------------------------------------------------------ NGSolve assembly
    def energy(self, u: np.ndarray, q: np.ndarray) -> float:
        """Total stored energy (2 pi R weighted)."""
        self.load(u, q)
        return float(ngs.Integrate(self._energy_cf * self.dx, self.mesh))

    def residual_vector(self, u: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The residual (ndof,)."""
        self.load(u, q)
        self.residual.Assemble()
        return self.residual.vec.FV().NumPy().copy()

    def tangent_values(self, u: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The tangent's value array on its storage pattern."""
        self.load(u, q)
        self.tangent.Assemble()
        return np.asarray(self.tangent.mat.AsVector().FV().NumPy()).copy()

    def dresidual_vector(self, u: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """d residual / d q applied to the growth direction ``dq`` (at the points)."""
        self.load(u, q)
        self.dq.vec.FV().NumPy()[:] = dq
        self.dresidual.Assemble()
        return self.dresidual.vec.FV().NumPy().copy()

    def dresidual_matrix(self, u: np.ndarray, q: np.ndarray) -> sp.csr_matrix:
        """d residual / d q as a sparse (ndof x n_ip) matrix: column k is the derivative by q
        at integration point k."""
        self.load(u, q)
        if self._dresidual_matrix is None:
            dqt = self.irs.TrialFunction()
            hv = displacement_gradient(self.V.TestFunction(), ngs.x)
            form = ngs.BilinearForm(trialspace=self.irs, testspace=self.V)
            form += ngs.InnerProduct(ngs.CacheCF(self._dP_dq_w) * dqt, hv) * self.dx
            self._dresidual_matrix = form
        form = self._dresidual_matrix
        form.Assemble()
        vals, cols, rows = form.mat.CSR()
        return sp.csr_matrix((np.array(vals), np.array(cols), np.array(rows)),
                             shape=(self.ndof, self.irs.ndof))

    def _at_ip(self, cf: ngs.CoefficientFunction) -> np.ndarray:
        gf = self._scratch_ip
        gf.Set(cf)
        return gf.vec.FV().NumPy().copy()

    def strain(self, u: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J_e, max principal elastic strain) at every integration point."""
        self.load(u, q)
        return self._at_ip(self._Je_cf), self._at_ip(self._strain_cf)

    def fields(self, u: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]:
        """G_zz, the Cauchy sigma_zz (MPa) and J_e at every integration point."""
        self.load(u, q)
        return {"G_zz": self._at_ip(self._G_cf), "sigma_zz_mpa": self._at_ip(self._szz_cf),
                "J_e": self._at_ip(self._Je_cf)}

    def field_cfs(self) -> dict[str, ngs.CoefficientFunction]:
        """G_zz, the Cauchy stress (MPa) and J_e of the loaded state, by name; valid at the
        integration points only (q lives there), e.g. under ``self.dx``."""
        names = ("sigma_rr_mpa", "sigma_zz_mpa", "sigma_rz_mpa", "sigma_tt_mpa")
        return {"G_zz": self._G_cf, **dict(zip(names, self._sigma_cfs, strict=True)),
                "J_e": self._Je_cf}

    def membrane_sampling(self) -> sp.csr_matrix:
        """u_r(R_p, 0) on the face below every integration point from the dofs, (n_ip, ndof):
        the membrane position x = R + u_r(R, 0) a body point grows from in the membrane
        frame (``actin.frame``, docs/model.md §7 "Frames")."""
        pts = self.mesh(self.R_ip, np.zeros_like(self.R_ip))
        return _sampling(self.V, pts, lambda g: (g[0],))[0]

    # ------------------------------------------------------------------ the arrays
    def discretisation(self) -> Discretisation:
        """The plain arrays of this body (``discretisation.Discretisation``)."""
        mesh, V, irs = self.mesh, self.V, self.irs
        ip_element = np.empty(irs.ndof, dtype=np.int64)
        triangles = []
        for el in mesh.Elements(ngs.VOL):
            ip_element[list(irs.GetDofNrs(el))] = el.nr
            triangles.append([vert.nr for vert in el.vertices])
        vertices = np.array([vert.point for vert in mesh.vertices])
        el_dofs = np.array([list(V.GetDofNrs(el)) for el in mesh.Elements(ngs.VOL)],
                           dtype=np.int64)
        B, weight = self._gradient_operator(el_dofs, ip_element)
        rows, cols, lower = storage(self.tangent.mat)
        face = self._face_arrays()
        vertex = _sampling(V, mesh(vertices[:, 0], vertices[:, 1]),
                           lambda g: (g[0], g[1]))
        return Discretisation(
            ndof=self.ndof, free=np.array(V.FreeDofs(), dtype=bool), R_ip=self.R_ip.copy(),
            Z_ip=self.Z_ip.copy(), weight=weight, B=B, dofs=el_dofs[ip_element],
            ip_element=ip_element, el_dofs=el_dofs, storage_rows=rows, storage_cols=cols,
            storage_lower=lower, triangles=np.array(triangles, dtype=np.int64),
            vertex_R_nm=vertices[:, 0].copy(), vertex_Z_nm=vertices[:, 1].copy(),
            vertex_u_r=vertex[0], vertex_u_z=vertex[1], face_length_nm=self.face_length_nm,
            **face)

    def _gradient_operator(self, el_dofs: np.ndarray, ip_element: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray]:
        """(B (n_ip, 5, n_loc), the weights (n_ip,) with 2 pi R): h at each point from its
        element's dofs, taken from NGSolve exactly (one mixed form per component of h)."""
        V, irs, dx = self.V, self.irs, self.dx
        test = irs.TestFunction()
        ones = ngs.LinearForm(irs)
        ones += test * dx
        ones.Assemble()
        w = ones.vec.FV().NumPy().copy()  # int over the point's share: weight x |det J|
        wt = ngs.LinearForm(irs)
        wt += self._weight * test * dx
        wt.Assemble()
        weight = wt.vec.FV().NumPy().copy()
        n_ip, ndof = irs.ndof, V.ndof
        n_el, n_loc = el_dofs.shape
        if n_ip % n_el or np.any(np.bincount(ip_element, minlength=n_el) != n_ip // n_el):
            raise ValueError("the integration rule differs between elements")
        dofs = el_dofs[ip_element]
        rows = np.repeat(np.arange(n_ip), n_loc)
        hv = displacement_gradient(V.TrialFunction(), ngs.x)
        B = np.empty((n_ip, 5, n_loc))
        for k in range(5):
            form = ngs.BilinearForm(trialspace=V, testspace=irs)
            form += hv[k] * test * dx
            form.Assemble()
            vals, cols, ptr = form.mat.CSR()
            mk = sp.csr_matrix((np.asarray(vals), np.asarray(cols), np.asarray(ptr)),
                               shape=(n_ip, ndof))
            B[:, k, :] = np.asarray(mk[rows, dofs.ravel()]).reshape(n_ip, n_loc)
        return B / w[:, None, None], weight

    def _face_arrays(self) -> dict[str, Any]:
        """The face traction's dofs, mass matrix and constant, and its samples' matrices."""
        o, mesh, V = self.options, self.mesh, self.V
        face_space = ngs.VectorH1(mesh, order=o.order, dirichlety="membrane")
        face_dofs = np.nonzero(~np.array(face_space.FreeDofs(), dtype=bool))[0]
        du, v = V.TnT()
        on_face = ngs.ds(definedon=mesh.Boundaries("membrane"))
        mass = ngs.BilinearForm(V)
        mass += du[1] * v[1] * self._weight * on_face
        mass.Assemble()
        rows, cols, vals = mass.mat.COO()
        csr = sp.csr_matrix((np.asarray(vals), (np.asarray(rows), np.asarray(cols))),
                            shape=(self.ndof, self.ndof))
        M = csr[face_dofs][:, face_dofs].toarray()
        ones = ngs.LinearForm(V)
        ones += v[1] * self._weight * on_face
        ones.Assemble()
        L = self.face_length_nm
        n_face_el = max(1, int(round(L / o.h_face_nm)))
        R = np.linspace(0.0, L * (1 - 1e-10), n_face_el * o.face_samples_per_element + 1)
        u_r, du_r_dR, u_z = _sampling(V, mesh(R, np.zeros_like(R)),
                                      lambda g: (g[0], ngs.Grad(g)[0, 0], g[1]))
        # the traction lives on the face dofs only: its columns of the u_z sampling
        return {"face_dofs": face_dofs, "face_mass": 0.5 * (M + M.T),
                # int phi_i 2 pi R dR (the constant is not the all-ones vector in a
                # hierarchical basis)
                "face_ones": ones.vec.FV().NumPy()[face_dofs].copy(),
                "face_R_nm": R, "face_u_r": u_r, "face_du_r_dR": du_r_dR,
                "face_traction": u_z[:, face_dofs].tocsr()}


def _sampling(V: Any, pts: Any, probes: Callable[[Any], tuple[Any, ...]]
              ) -> list[sp.csr_matrix]:
    """For each CF of ``probes(g)`` (linear in the function g of V), the exact sparse
    (n_points x ndof) matrix of its values at the mesh points ``pts`` from the dofs: NGSolve's
    own evaluation of a unit vector, in the element that each point lies in.

    Unit vectors are batched by colour: dofs that share no sampled element go into one
    GridFunction (a point's value then comes from the one dof of that GridFunction in its
    element), so as many GridFunctions as an element has dofs (a few more where elements
    share dofs) and one evaluation of a tuple CF cover all of them (~15 ms for the face
    samples of the default P3 mesh). Where a point lies on an element vertex, a derivative is
    that element's, as NGSolve's evaluation of a GridFunction there.
    """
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
    n_probes = len(probes(gfs[0]))
    cf = ngs.CF(tuple(comp for g in gfs for comp in probes(g)))
    vals = np.asarray(cf(pts)).reshape(len(elements), n_colours, n_probes)
    rows = np.concatenate([np.full(len(el_dofs[e]), i) for i, e in enumerate(elements)])
    cols = np.concatenate([el_dofs[e] for e in elements])
    entries = vals[rows, np.array([colour[int(d)] for d in cols], dtype=int)]
    out = []
    for k in range(n_probes):
        m = sp.csr_matrix((entries[:, k], (rows, cols)), shape=(len(elements), V.ndof))
        m.eliminate_zeros()  # e.g. u_r of the u_z dofs
        out.append(m)
    return out
