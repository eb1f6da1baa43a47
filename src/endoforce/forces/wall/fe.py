"""Axisymmetric linear-elastic layers for the wall contact model (docs/model.md §5): mesh, assembly,
static condensation onto the contact face.

Geometry in the (r, z) half-plane, z positive toward the wall (docs/model.md §0). The flat reference
layers are a membrane ``-h_M <= z <= 0`` (optional) and a wall (or any elastic block) ``0 <= z <=
h_W``, both ``0 <= r <= R``, meshed by netgen as one mesh whose shared edge ``z = 0`` is the contact
face ("iface"). Each body gets its own H1 space (``definedon`` its region), so the two bodies are
coupled only through the unilateral contact. Everything except the contact is linear, and the
stiffness does not depend on the load, so each body is condensed once onto the z-displacement of
its contact face: a dense compliance matrix over a few hundred nodal values.

Nodal values: NGSolve's high-order H1 basis is hierarchical, so the contact face is described by
the nodal values of the trace at the element vertices plus ``order - 1`` Gauss-Lobatto points per
facet; ``T`` maps the trace dofs to these values (square, invertible).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

#: Boundary names of the meshes built here.
IFACE, MBOTTOM, WTOP, AXIS, OUTER = "iface", "mbottom", "wtop", "axis", "outer"
MEMBRANE, WALL = "membrane", "wall"

#: Step (relative to the smallest facet) at which the trace of a body is sampled inside its region,
#: beyond netgen's point-location tolerance (~1e-6 nm), so that the point lies in that body.
_INSIDE = 1e-2


def lame(E_mpa: float, nu: float) -> tuple[float, float]:
    """(mu, lambda) in MPa from Young's modulus and Poisson ratio."""
    mu = E_mpa / (2.0 * (1.0 + nu))
    lam = E_mpa * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    return mu, lam


def lame_from_bulk(mu_mpa: float, K_mpa: float) -> tuple[float, float]:
    """(mu, lambda) in MPa from shear and bulk moduli (3-D): lambda = K - 2 mu / 3."""
    return mu_mpa, K_mpa - 2.0 * mu_mpa / 3.0


def build_layers_mesh(R_nm: float, h_below_nm: float, h_above_nm: float, h_contact_nm: float,
                      *, refine_to_nm: float | None = None, vertices_at_nm: tuple[float, ...] = (),
                      maxh_nm: float | None = None, grading: float = 0.3):
    """Netgen mesh of the two flat layers, ``h_contact_nm`` on the contact face, graded away.

    Parameters
    ----------
    R_nm : outer radius of both layers.
    h_below_nm : thickness of the lower layer (the membrane, region "membrane"); 0 for none.
    h_above_nm : thickness of the upper layer (the wall, region "wall").
    h_contact_nm : element size on the contact face z = 0.
    refine_to_nm : refine the contact face only on 0 <= r <= refine_to_nm (a mesh vertex is put
        there); None refines the whole face.
    vertices_at_nm : further radii where the contact face gets a mesh vertex (e.g. a punch edge).
    maxh_nm : largest element (default max(R, h_above) / 5).
    grading : netgen grading (smaller = slower growth away from the refined face).

    Boundaries: "iface" (z = 0), "mbottom" (z = -h_below), "wtop" (z = h_above), "axis" (r = 0),
    "outer" (r = R).
    """
    from netgen.occ import Glue, OCCGeometry, Rectangle, X, Y
    from ngsolve import Mesh

    if not (R_nm > 0 and h_above_nm > 0 and h_below_nm >= 0 and h_contact_nm > 0):
        raise ValueError(f"bad layer geometry: R={R_nm}, h_below={h_below_nm}, "
                         f"h_above={h_above_nm}, h_contact={h_contact_nm} (nm, must be > 0)")
    if refine_to_nm is not None and not 0 < refine_to_nm < R_nm:
        raise ValueError(f"refine_to_nm={refine_to_nm} must lie inside (0, R={R_nm})")
    if any(not 0 < v < R_nm for v in vertices_at_nm):
        raise ValueError(f"vertices_at_nm={vertices_at_nm} must lie inside (0, R={R_nm})")
    fine_to = R_nm if refine_to_nm is None else refine_to_nm
    cuts = sorted({0.0, R_nm, fine_to, *map(float, vertices_at_nm)})
    faces = []
    for r0, r1 in zip(cuts[:-1], cuts[1:], strict=True):
        fine = r1 <= fine_to
        layers = [(WALL, 0.0, h_above_nm, WTOP)]
        if h_below_nm > 0:
            layers.append((MEMBRANE, -h_below_nm, 0.0, MBOTTOM))
        for region, z0, z1, far in layers:
            face = Rectangle(r1 - r0, z1 - z0).Face().Move((r0, z0, 0))
            face.faces.name = region
            contact_edge = face.edges.Min(Y) if region == WALL else face.edges.Max(Y)
            far_edge = face.edges.Max(Y) if region == WALL else face.edges.Min(Y)
            contact_edge.name = IFACE
            far_edge.name = far
            if r0 == 0.0:
                face.edges.Min(X).name = AXIS
            if r1 == R_nm:
                face.edges.Max(X).name = OUTER
            if fine:
                contact_edge.maxh = h_contact_nm
            if region == MEMBRANE:
                face.faces.maxh = 2.0 * h_contact_nm
            faces.append(face)
    shape = Glue(faces)
    geo = OCCGeometry(shape, dim=2)
    maxh = maxh_nm or max(R_nm, h_above_nm) / 5.0
    return Mesh(geo.GenerateMesh(maxh=maxh, grading=grading))


def gauss_lobatto_interior(order: int) -> np.ndarray:
    """Interior Gauss-Lobatto points on [0, 1] for polynomial degree ``order`` (order-1 points)."""
    if order < 1:
        raise ValueError(f"element order {order} must be >= 1")
    if order == 1:
        return np.zeros(0)
    # Interior GLL points are the roots of P'_order on [-1, 1].
    coef = np.polynomial.legendre.Legendre.basis(order).deriv()
    x = np.sort(coef.roots().real)
    return 0.5 * (x + 1.0)


@dataclass(frozen=True)
class FaceNodes:
    """Nodal points of a straight face z = const (vertices + interior GLL points per facet).

    Attributes
    ----------
    r_nm : radii of all nodes, increasing.
    facet_nodes : (n_facets, order + 1) indices into ``r_nm``, corners first and last.
    facet_weights : (n_facets, order + 1) integrals int_facet phi_j 2 pi r dr of the nodal
        Lagrange basis, nm^2 (so that a pressure p gives nodal forces p * weights).
    facet_area_nm2 : int_facet 2 pi r dr.
    """

    r_nm: np.ndarray
    facet_nodes: np.ndarray
    facet_weights: np.ndarray
    facet_area_nm2: np.ndarray

    @property
    def facet_centre_nm(self) -> np.ndarray:
        return 0.5 * (self.r_nm[self.facet_nodes[:, 0]] + self.r_nm[self.facet_nodes[:, -1]])


def face_nodes(mesh, boundary: str, order: int) -> FaceNodes:
    """Nodal points and facet integration weights of the straight boundary ``boundary``."""
    verts = set()
    for el in mesh.Boundaries(boundary).Elements():
        verts.update(v.nr for v in el.vertices)
    if not verts:
        raise ValueError(f"mesh has no boundary named {boundary!r}")
    rv = np.unique(np.array([_vertex_r(mesh, k) for k in verts]))
    n_f = rv.size - 1
    xi = gauss_lobatto_interior(order)
    r_all = [rv]
    nodes = np.empty((n_f, order + 1), dtype=int)
    nodes[:, 0] = np.arange(n_f)
    nodes[:, -1] = np.arange(1, n_f + 1)
    for j, x in enumerate(xi):
        r_all.append(rv[:-1] + x * np.diff(rv))
        nodes[:, j + 1] = rv.size + j * n_f + np.arange(n_f)
    r_flat = np.concatenate(r_all)
    order_idx = np.argsort(r_flat, kind="stable")
    rank = np.empty_like(order_idx)
    rank[order_idx] = np.arange(order_idx.size)
    nodes = rank[nodes]
    r_sorted = r_flat[order_idx]
    weights, area = facet_weights(r_sorted[nodes[:, 0]], r_sorted[nodes[:, -1]], order)
    return FaceNodes(r_nm=r_sorted, facet_nodes=nodes, facet_weights=weights,
                     facet_area_nm2=area)


def _vertex_r(mesh, k: int) -> float:
    return float(mesh.vertices[k].point[0])


def facet_weights(ra: np.ndarray, rb: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """int_facet phi_j 2 pi r dr for the Lagrange basis on [corner, GLL interior..., corner]."""
    xs = np.concatenate([[0.0], gauss_lobatto_interior(order), [1.0]])
    gx, gw = np.polynomial.legendre.leggauss(order + 2)
    gx = 0.5 * (gx + 1.0)
    gw = 0.5 * gw
    # Lagrange basis on the reference facet at the quadrature points.
    phi = np.ones((xs.size, gx.size))
    for j in range(xs.size):
        for m in range(xs.size):
            if m != j:
                phi[j] *= (gx - xs[m]) / (xs[j] - xs[m])
    h = (rb - ra)[:, None]
    r_q = ra[:, None] + h * gx[None, :]
    weights = np.einsum("jq,fq->fj", phi * gw[None, :], 2 * np.pi * r_q) * h
    area = np.pi * (rb ** 2 - ra ** 2)
    return weights, area


@dataclass(frozen=True)
class CondensedBody:
    """One elastic body condensed onto the z-displacement nodal values of its contact face.

    ``v_face = compliance @ F_face + load_map @ v_prescribed`` where ``F_face`` are the nodal
    z-forces applied to the face (pN, +z) and ``v_prescribed`` the nodal z-displacements of the
    Dirichlet face ``prescribed`` (nm); both faces in the node order of their :class:`FaceNodes`.
    """

    compliance_nm_per_pn: np.ndarray
    load_map: np.ndarray | None
    n_dofs: int
    n_face_dofs: int
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class AssembledBody:
    """One body's assembled stiffness (NGSolve objects: built and used inside one function,
    never kept in a result).

    ``space`` is the product space (u_r, u_z[, p]); ``offset`` the first u_z dof in it; ``Vz``
    the u_z component space; ``mixed`` whether the pressure component is there.
    """

    space: Any
    matrix: Any
    Vz: Any
    offset: int
    mixed: bool
    mu_mpa: float
    lam_mpa: float


def assemble_body(mesh, region: str, mu_mpa: float, lam_mpa: float, order: int, *,
                  dirichlet_r: str, dirichlet_z: str, mixed: bool = False) -> AssembledBody:
    """Assemble axisymmetric linear elasticity on ``region`` (weak form of :func:`condense_body`).

    ``mixed`` is dropped for lambda <= 0 (nu <= 0: nothing to lock).
    """
    import ngsolve as ng

    Vr = ng.Compress(ng.H1(mesh, order=order, definedon=region, dirichlet=dirichlet_r))
    Vz = ng.Compress(ng.H1(mesh, order=order, definedon=region, dirichlet=dirichlet_z))
    spaces = [Vr, Vz]
    # Without a positive lambda (nu <= 0) there is nothing to lock: use the displacement form.
    mixed = mixed and lam_mpa > 0
    if mixed:
        spaces.append(ng.Compress(ng.H1(mesh, order=order - 1, definedon=region)))
    X = ng.FESpace(spaces)
    trial, test = X.TnT()
    e_u, e_v = strain(trial[0], trial[1]), strain(test[0], test[1])
    tr_u, tr_v = e_u[0] + e_u[1] + e_u[2], e_v[0] + e_v[1] + e_v[2]
    energy = 2 * mu_mpa * (e_u[0] * e_v[0] + e_u[1] * e_v[1] + e_u[2] * e_v[2]
                           + 2 * e_u[3] * e_v[3])
    if mixed:
        p, q = trial[2], test[2]
        energy += -p * tr_v - q * tr_u - p * q / lam_mpa
    else:
        energy += lam_mpa * tr_u * tr_v
    a = ng.BilinearForm(X, symmetric=False)
    a += energy * 2 * np.pi * ng.x * ng.dx(definedon=mesh.Materials(region),
                                           bonus_intorder=1)
    a.Assemble()
    return AssembledBody(space=X, matrix=a, Vz=Vz, offset=Vr.ndof, mixed=mixed,
                         mu_mpa=mu_mpa, lam_mpa=lam_mpa)


def strain(a_r, a_z) -> tuple:
    """(eps_rr, eps_tt, eps_zz, eps_rz) of an axisymmetric displacement (u_r, u_z) in (r, z)."""
    import ngsolve as ng

    return (ng.grad(a_r)[0], a_r / ng.x, ng.grad(a_z)[1],
            0.5 * (ng.grad(a_r)[1] + ng.grad(a_z)[0]))


def condense_body(mesh, region: str, mu_mpa: float, lam_mpa: float, order: int,
                  face: FaceNodes, face_z_nm: float, *, dirichlet_r: str, dirichlet_z: str,
                  prescribed: FaceNodes | None = None, prescribed_boundary: str | None = None,
                  prescribed_z_nm: float = 0.0, mixed: bool = False) -> CondensedBody:
    """Assemble axisymmetric linear elasticity on ``region`` and condense onto the contact face.

    Weak form (docs/model.md §5): int [2 mu eps:eps + lambda (tr eps)^2] 2 pi r dr dz with
    eps = (du_r/dr, u_r/r, du_z/dz, (du_r/dz + du_z/dr)/2) in (r, theta, z); forces in pN.
    ``dirichlet_r`` / ``dirichlet_z``: boundaries ("a|b") where u_r / u_z are held; u_z on
    ``prescribed_boundary`` is the prescribed (non-homogeneous) one, every other held value 0.

    ``mixed=True``: displacement-pressure (Taylor-Hood P``order`` / P``order-1``) form, which
    does not lock as nu -> 1/2: int 2 mu eps:eps - p tr eps(v) - q tr eps(u) - p q / lambda; the
    pressure is condensed out with everything else (the matrix is quasi-definite, so the
    LDL^T factorisation needs no pivoting). For lambda <= 0 (nu <= 0) the displacement form is
    used instead.
    """
    import ngsolve as ng

    t0 = time.perf_counter()
    body = assemble_body(mesh, region, mu_mpa, lam_mpa, order, dirichlet_r=dirichlet_r,
                         dirichlet_z=dirichlet_z, mixed=mixed)
    X, a, Vz, mixed = body.space, body.matrix, body.Vz, body.mixed
    t_asm = time.perf_counter() - t0

    offset = body.offset
    free_mask = np.asarray(list(X.FreeDofs()), dtype=bool)
    iface_dofs = _face_dofs(Vz, mesh, IFACE) + offset
    if not np.all(free_mask[iface_dofs]):
        raise ValueError(f"contact-face dofs of {region!r} are held by a Dirichlet condition")
    inside = 1.0 if region == WALL else -1.0
    T_face = _trace_map(mesh, Vz, iface_dofs - offset, face, face_z_nm, region, inside, IFACE)
    t1 = time.perf_counter()
    # Sparse Cholesky of the free block, then one solve per contact-face dof (a few hundred):
    # column k of Xs = K_FF^-1 e_k, zero on held dofs.
    K_inv = a.mat.Inverse(X.FreeDofs(), inverse="sparsecholesky")
    units = ng.MultiVector(a.mat.CreateColVector(), iface_dofs.size)
    sols = ng.MultiVector(a.mat.CreateColVector(), iface_dofs.size)
    for k, dof in enumerate(iface_dofs):
        units[k][:] = 0.0
        units[k][int(dof)] = 1.0
    sols[:] = K_inv * units
    Xs = np.column_stack([sols[k].FV().NumPy() for k in range(iface_dofs.size)])
    C_dof = Xs[iface_dofs, :]
    C_dof = 0.5 * (C_dof + C_dof.T)
    # v = T u and work F.v = lambda.u  ->  lambda = T^T F  ->  v = T C T^T F.
    compliance = T_face @ C_dof @ T_face.T
    load_map = None
    if prescribed is not None:
        d_dofs = _face_dofs(Vz, mesh, prescribed_boundary) + offset
        T_d = _trace_map(mesh, Vz, d_dofs - offset, prescribed, prescribed_z_nm, region, -inside,
                         prescribed_boundary)
        rows, cols, vals = a.mat.COO()
        K = sp.csr_matrix((np.asarray(vals), (np.asarray(rows), np.asarray(cols))),
                          shape=(X.ndof, X.ndof))
        # u_I = -[K_FF^-1]_{I,F} K_FD u_D = -Xs^T K_FD u_D (K_FF symmetric, Xs = 0 off F).
        G = -(K[:, d_dofs].T @ Xs).T
        load_map = T_face @ G @ np.linalg.inv(T_d)
    t_cond = time.perf_counter() - t1
    return CondensedBody(compliance_nm_per_pn=compliance, load_map=load_map,
                         n_dofs=int(free_mask.sum()), n_face_dofs=int(iface_dofs.size),
                         info={"t_assemble_s": t_asm, "t_condense_s": t_cond, "mixed": mixed})


def face_trace(mesh, body: AssembledBody, region: str, boundary: str, face: FaceNodes,
               z_nm: float, inside: float) -> tuple[np.ndarray, np.ndarray]:
    """(u_z dofs of ``boundary`` in ``body.space``, the square map T from them to the nodal
    values on ``face``); ``inside`` is the side of the face where ``region`` lies (+1 / -1)."""
    dofs = _face_dofs(body.Vz, mesh, boundary)
    T = _trace_map(mesh, body.Vz, dofs, face, z_nm, region, inside, boundary)
    return dofs + body.offset, T


def _face_dofs(V, mesh, boundary: str) -> np.ndarray:
    dofs = np.nonzero(np.asarray(list(V.GetDofs(mesh.Boundaries(boundary)))))[0]
    if dofs.size == 0:
        raise ValueError(f"no dofs on boundary {boundary!r}")
    return dofs


def _trace_map(mesh, V, dofs: np.ndarray, face: FaceNodes, z_nm: float, region: str,
               inside: float, boundary: str) -> np.ndarray:
    """T[i, k] = value at face node i of the basis function of dof ``dofs[k]`` (square).

    Netgen's point location cannot tell which side of a shared face a point on it belongs to, so
    the trace is sampled at z_nm + inside m eps (m = 1 .. order + 1), in ``region``, extrapolated
    to the face by Lagrange extrapolation, exact for the degree-``order`` polynomial in z.
    On the face a basis function lives on one facet (edge dofs) or two (vertex dofs), so
    order + 1 evaluations suffice: the even vertices, the odd vertices, and each edge-dof slot of
    all facets at once.
    """
    import ngsolve as ng

    if dofs.size != face.r_nm.size:
        raise RuntimeError(f"{dofs.size} trace dofs but {face.r_nm.size} face nodes on "
                           f"{region!r}: the face is not a straight, conforming line")
    col = {int(d): k for k, d in enumerate(dofs)}
    n_nodes = face.facet_nodes.shape[1]
    corners = face.r_nm[face.facet_nodes[:, 0]]
    elements = []  # (facet index, dof of lower corner, dof of upper corner, edge dofs)
    for el in mesh.Boundaries(boundary).Elements():
        dn = V.GetDofNrs(el)
        va, vb = (float(mesh[v].point[0]) for v in el.vertices)
        if va > vb:
            va, vb = vb, va
            dn = (dn[1], dn[0], *dn[2:])
        e = int(np.searchsorted(corners, va - 1e-9 * (vb - va)))
        if not np.isclose(corners[e], va, rtol=0, atol=1e-9 * (vb - va)):
            raise RuntimeError(f"boundary element at r = {va} nm is not a facet of the face")
        if len(dn) != n_nodes:
            raise RuntimeError(f"boundary element has {len(dn)} dofs, expected {n_nodes}")
        elements.append((e, dn[0], dn[1], dn[2:]))
    eps = _INSIDE * float(np.min(np.diff(face.r_nm))) * np.sign(inside)
    m = np.arange(1, n_nodes + 1, dtype=float)
    extrap = np.array([np.prod([-mm / (k - mm) for mm in m if mm != k]) for k in m])
    pts = [mesh(face.r_nm, np.full(face.r_nm.size, z_nm + k * eps)) for k in m]
    gf = ng.GridFunction(V)
    vec = gf.vec.FV().NumPy()

    def trace(active: list[int]) -> np.ndarray:
        vec[:] = 0.0
        vec[active] = 1.0
        return sum(c * gf(p).ravel() for c, p in zip(extrap, pts, strict=True))

    # Edge dofs are ordered along the edge from its first vertex; sampling gives their values
    # whatever the orientation, since every evaluation reads the trace on the facet itself.
    sets = [("lo", 0), ("lo", 1)] + [("edge", j) for j in range(n_nodes - 2)]
    T = np.zeros((face.r_nm.size, dofs.size))
    for kind, j in sets:
        if kind == "lo":
            picked = {}
            for e, da, db, _ in elements:
                for dof, rank in ((da, e), (db, e + 1)):
                    if rank % 2 == j:
                        picked[dof] = rank
            values = trace(list(picked))
            for e, da, db, _ in elements:
                for dof, rank in ((da, e), (db, e + 1)):
                    if rank % 2 == j:
                        T[face.facet_nodes[e], col[dof]] = values[face.facet_nodes[e]]
        else:
            values = trace([ed[j] for *_, ed in elements])
            for e, *_, ed in elements:
                T[face.facet_nodes[e], col[ed[j]]] = values[face.facet_nodes[e]]
    T[np.abs(T) < 1e-12] = 0.0
    return T
