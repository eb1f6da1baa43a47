"""ParaView files of the continuum wall model: displacement and stress of both bodies at the
balanced state (docs/model.md §5, §10 "ParaView export").

The condensed model of :mod:`endoforce.forces.wall.continuum` keeps only the contact face, so the
interior is recovered here by solving each body once more with its boundary data known from the
balance: the membrane layer with u_z = w + delta prescribed on its lower face and the nodal
contact forces -F on its top, the wall with +F on its lower face (F >= 0 compressive, the nodal
forces the contact solve found). This is the same linear problem the condensation solved, so the
recovered fields are the FE solution of the balanced state; :class:`WallFieldCheck` says how well
they reproduce it. Nothing here is kept: the mesh and the forms are rebuilt and dropped.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from endoforce.app.vtu import write_vtu
from endoforce.forces.wall import fe
from endoforce.forces.wall.base import WallResult
from endoforce.params import Params

#: The files, one per body: (file stem, region).
WALL_VTK_FILES = (("wall_membrane", fe.MEMBRANE), ("wall_cell_wall", fe.WALL))
#: The point fields of every wall file (MPa for stresses, nm for the displacement).
WALL_VTK_FIELDS = ("displacement_nm", "sigma_rr_mpa", "sigma_zz_mpa", "sigma_rz_mpa",
                   "sigma_tt_mpa")
#: Step inside a body, relative to the smallest node spacing, where face values are sampled.
_INSIDE = 1e-2


@dataclass(frozen=True)
class WallFieldCheck:
    """How well the recovered fields reproduce the balanced state (plain data).

    face_force_wall_pn, face_force_membrane_pn : int sigma_zz 2 pi r dr over the contact face,
        evaluated on the wall side and on the membrane side, pN (compressive: negative).
    turgor_force_pn : P0 pi R_A^2, pN (eq. 13).
    bottom_error_nm : max |u_z - (w + delta)| at the membrane's lower-face nodes (the trace of
        the recovered field there, exact up to rounding).
    gap_error_nm : max |u_z^wall - u_z^membrane| over the face nodes that carry contact force.
    min_gap_nm : smallest gap over all face nodes (>= 0 up to rounding: no penetration).
    elapsed_s : time the recovery and the files took.
    """

    face_force_wall_pn: float
    face_force_membrane_pn: float
    turgor_force_pn: float
    bottom_error_nm: float
    gap_error_nm: float
    min_gap_nm: float
    elapsed_s: float = 0.0

    @property
    def face_force_rel(self) -> float:
        """(int sigma_zz 2 pi r dr on the wall side + turgor force) / turgor force."""
        return (self.face_force_wall_pn + self.turgor_force_pn) / self.turgor_force_pn


def write_wall_vtk(w: Callable[[np.ndarray], np.ndarray], params: Params, wall: WallResult,
                   out_dir: str | Path) -> tuple[list[Path], WallFieldCheck]:
    """Write wall_membrane.vtu and wall_cell_wall.vtu of a continuum-wall result.

    Parameters
    ----------
    w : the membrane height w(r) the wall was solved for, nm.
    params : the parameters of that solve (R_A, h_M, mu_M, K_M, h_W, E_W, nu_W, P0).
    wall : its :class:`WallResult` (model "continuum"; ``info`` carries the nodal contact
        forces and mesh options).
    out_dir : folder (created).

    Returns
    -------
    The two paths and the :class:`WallFieldCheck` of the recovered fields.

    Each file holds the body's triangles in the reference (r, z) half-plane (z toward the wall,
    docs/model.md §0), subdivided to show the P``order`` fields, with the point fields
    :data:`WALL_VTK_FIELDS`; points are per element, so a stress jump between elements stays.
    """
    import ngsolve as ng

    t0 = time.perf_counter()
    if wall.model != "continuum" or "contact_nodal_force_pn" not in wall.info:
        raise ValueError(f"the {wall.model!r} wall has no finite-element fields to write")
    bodies, check = recover_wall_fields(w, params, wall)
    order = int(wall.info["order"])
    paths = []
    for stem, region in WALL_VTK_FILES:
        mesh, cfs = bodies[region]
        elems = ng.BitArray(mesh.ne)
        elems.Clear()
        for el in mesh.Elements(ng.VOL):
            if el.mat == region:
                elems.Set(el.nr)
        paths.append(write_vtu(mesh, cfs, Path(out_dir) / f"{stem}.vtu",
                               subdivision=max(order - 1, 0), elements=elems))
    return paths, dataclasses.replace(check, elapsed_s=time.perf_counter() - t0)


def recover_wall_fields(w: Callable[[np.ndarray], np.ndarray], params: Params,
                        wall: WallResult) -> tuple[dict[str, tuple[Any, dict[str, Any]]],
                                                   WallFieldCheck]:
    """Solve both bodies with the balanced boundary data; their field CFs by region and the
    :class:`WallFieldCheck`. The NGSolve objects returned are for the caller's use at once."""
    from endoforce.forces.wall.continuum import MEMBRANE_SUPPORTS, WALL_SUPPORTS

    info = wall.info
    order, mixed = int(info["order"]), info["formulation"] == "mixed"
    mesh = fe.build_layers_mesh(params.R_A, params.h_M, params.h_W, float(info["h_contact_nm"]),
                                maxh_nm=info["maxh_nm"], grading=float(info["grading"]),
                                vertices_at_nm=tuple(info["vertices_at_nm"]))
    face = fe.face_nodes(mesh, fe.IFACE, order)
    bottom = fe.face_nodes(mesh, fe.MBOTTOM, order)
    force = np.asarray(info["contact_nodal_force_pn"], dtype=float)
    if force.size != face.r_nm.size:
        raise RuntimeError(f"rebuilt contact face has {face.r_nm.size} nodes, the wall result "
                           f"{force.size}: not the mesh of this result")
    prescribed = np.asarray(w(bottom.r_nm), dtype=float) + wall.delta_nm
    mu_M, lam_M = fe.lame_from_bulk(params.mu_M, params.K_M_eff)
    mu_W, lam_W = fe.lame(params.E_W, params.nu_W)
    membrane = fe.assemble_body(mesh, fe.MEMBRANE, mu_M, lam_M, order, mixed=mixed,
                                **MEMBRANE_SUPPORTS)
    cell_wall = fe.assemble_body(mesh, fe.WALL, mu_W, lam_W, order, mixed=mixed,
                                 **WALL_SUPPORTS)
    u_m, top_m, bottom_uz = _solve(mesh, membrane, fe.MEMBRANE, face, -force, -1.0,
                                   (bottom, -params.h_M, prescribed))
    u_w, bot_w, _ = _solve(mesh, cell_wall, fe.WALL, face, force, 1.0, None)
    cfs_m, cfs_w = _fields(membrane, u_m), _fields(cell_wall, u_w)
    # sample the stress just inside each body (netgen cannot tell the sides of the shared face)
    eps = _INSIDE * float(np.min(np.diff(face.r_nm)))
    gap = bot_w - top_m
    loaded = force > 1e-9 * max(float(np.max(force)), 1e-300)
    check = WallFieldCheck(
        face_force_wall_pn=_face_integral(mesh, cfs_w["sigma_zz_mpa"], face, eps),
        face_force_membrane_pn=_face_integral(mesh, cfs_m["sigma_zz_mpa"], face, -eps),
        turgor_force_pn=float(params.P0 * np.pi * params.R_A ** 2),
        bottom_error_nm=float(np.max(np.abs(bottom_uz - prescribed))),
        gap_error_nm=float(np.max(np.abs(gap[loaded]))) if loaded.any() else 0.0,
        min_gap_nm=float(np.min(gap)))
    return {fe.MEMBRANE: (mesh, cfs_m), fe.WALL: (mesh, cfs_w)}, check


def _solve(mesh, body: fe.AssembledBody, region: str, face: fe.FaceNodes, force_pn: np.ndarray,
           inside: float, prescribed: tuple[fe.FaceNodes, float, np.ndarray] | None):
    """The body's displacement under nodal z-forces ``force_pn`` on the contact face (and the
    prescribed u_z on its lower face); returns it, u_z at the contact-face nodes and u_z at the
    lower-face nodes (None without a prescribed face)."""
    import ngsolve as ng

    gf = ng.GridFunction(body.space)
    a = body.matrix
    face_dofs, T = fe.face_trace(mesh, body, region, fe.IFACE, face, 0.0, inside)
    rhs = gf.vec.CreateVector()
    rhs[:] = 0.0
    # work F.v = lambda.u with v = T u: the dof loads are T^T F (as in fe.condense_body)
    rhs.FV().NumPy()[face_dofs] = T.T @ force_pn
    d_dofs = T_d = None
    if prescribed is not None:
        nodes, z_nm, values = prescribed
        d_dofs, T_d = fe.face_trace(mesh, body, region, fe.MBOTTOM, nodes, z_nm, -inside)
        gf.vec.FV().NumPy()[d_dofs] = np.linalg.solve(T_d, values)
        rhs.data -= a.mat * gf.vec
    inv = a.mat.Inverse(body.space.FreeDofs(), inverse="sparsecholesky")
    gf.vec.data += inv * rhs
    u = gf.vec.FV().NumPy()
    return gf, T @ u[face_dofs], None if T_d is None else T_d @ u[d_dofs]


def _fields(body: fe.AssembledBody, gf) -> dict[str, Any]:
    """Displacement (u_r, u_z, 0) and the Cauchy stress sigma = 2 mu eps + lambda tr(eps) I
    (mixed: 2 mu eps - p I), MPa, of a solved body (docs/model.md §5)."""
    import ngsolve as ng

    ur, uz = gf.components[0], gf.components[1]
    e_rr, _, e_zz, e_rz = fe.strain(ur, uz)
    # u_r / r -> du_r/dr on the axis (u_r = 0 there), where the points of the files include r = 0
    e_tt = ng.IfPos(ng.x - 1e-12, ur / ng.x, ng.grad(ur)[0])
    mu = body.mu_mpa
    iso = -gf.components[2] if body.mixed else body.lam_mpa * (e_rr + e_tt + e_zz)
    return {"displacement_nm": ng.CF((ur, uz, 0.0)),
            "sigma_rr_mpa": 2 * mu * e_rr + iso, "sigma_zz_mpa": 2 * mu * e_zz + iso,
            "sigma_rz_mpa": 2 * mu * e_rz, "sigma_tt_mpa": 2 * mu * e_tt + iso}


def _sample(mesh, cf, r_nm: np.ndarray, z_nm: float) -> np.ndarray:
    return np.asarray(cf(mesh(r_nm, np.full(r_nm.size, z_nm)))).ravel()


def _face_integral(mesh, cf, face: fe.FaceNodes, z_nm: float) -> float:
    """int cf 2 pi r dr over the contact face, sampled at height z_nm (just inside one body),
    Gauss-Legendre per facet."""
    gx, gw = np.polynomial.legendre.leggauss(8)
    ra = face.r_nm[face.facet_nodes[:, 0]]
    h = face.r_nm[face.facet_nodes[:, -1]] - ra
    r = (ra[:, None] + h[:, None] * 0.5 * (gx[None, :] + 1.0)).ravel()
    vals = _sample(mesh, cf, r, z_nm).reshape(h.size, gx.size)
    return float(np.sum(vals * 2 * np.pi * r.reshape(vals.shape) * 0.5 * gw[None, :]
                        * h[:, None]))
