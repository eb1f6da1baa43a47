"""Continuum cell-wall contact model (docs/model.md §5): two axisymmetric elastic layers in
frictionless unilateral contact, delta from the turgor balance (eq. 13).

Formulation (exact in linear elasticity): flat reference layers, membrane -h_M <= z <= 0
(mu_M, K_M), wall 0 <= z <= h_W (E_W, nu_W), radius R_A, zero initial gap. Membrane lower face:
u_z = w(r) + delta, u_r = 0; wall top: u_z = 0, u_r free; r = R_A and the axis: u_r = 0 for both.
Contact on z = 0: gap = u_z^wall - u_z^membrane >= 0, pressure p >= 0, p gap = 0, no friction.

Both bodies are assembled once (NGSolve, P``order``) and condensed onto the nodal z-displacements
of the contact face (:mod:`endoforce.forces.wall.fe`); delta enters as a rigid shift of the
membrane, so every delta and every active-set step is a small dense problem
(:mod:`endoforce.forces.wall.contact`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq
from threadpoolctl import threadpool_limits

from endoforce import cache
from endoforce.forces.wall import fe
from endoforce.forces.wall.base import WallResult, turgor_balance_residual
from endoforce.forces.wall.contact import (
    ContactSolution,
    facet_pressure,
    pressure_on_grid,
    solve_contact,
)
from endoforce.params import Params

#: Default element size on the contact faces, nm. At 2 nm R_W moves by ~0.8 nm with where the
#: nodes fall (issue 3); 1 nm keeps R_W and F_A within 1% of a twice-refined mesh (docs/wall.md).
H_CONTACT_DEFAULT_NM = 1.0
#: Default netgen grading away from the contact face.
GRADING_DEFAULT = 0.3
#: A gap below this fraction of the closure range (>= 1 nm) counts as closed.
_CLOSED_GAP = 1e-10
#: Element formulations: "mixed" (Taylor-Hood u/p, locking-free, the default) or "displacement".
FORMULATIONS = ("mixed", "displacement")
#: The arrays of each face of the model (FaceNodes fields), as stored by :meth:`to_arrays`.
_FACE_FIELDS = ("r_nm", "facet_nodes", "facet_weights", "facet_area_nm2")
#: Held displacements of each body (docs/model.md §5): u_r on the axis and r = R_A (and the
#: membrane's lower face), u_z on the membrane's lower face (w + delta) and the wall's top (0).
MEMBRANE_SUPPORTS = {"dirichlet_r": f"{fe.AXIS}|{fe.OUTER}|{fe.MBOTTOM}", "dirichlet_z": fe.MBOTTOM}
WALL_SUPPORTS = {"dirichlet_r": f"{fe.AXIS}|{fe.OUTER}", "dirichlet_z": fe.WTOP}


@dataclass(frozen=True)
class ContinuumWallModel:
    """Both layers condensed onto the contact face; independent of w and delta.

    Attributes
    ----------
    face : contact-face nodes (z = 0).
    bottom : membrane lower-face nodes (z = -h_M), where w + delta is prescribed.
    compliance_nm_per_pn : C_membrane + C_wall on the face nodes.
    load_map : membrane-top displacement per unit prescribed lower-face displacement.
    full_contact_stiffness_pn_per_nm : 1.C^-1 1, total force per nm of uniform closure.
    n_dofs : free dofs of both bodies.
    info : sizes and build timings.
    """

    face: fe.FaceNodes
    bottom: fe.FaceNodes
    compliance_nm_per_pn: np.ndarray
    load_map: np.ndarray
    full_contact_stiffness_pn_per_nm: float
    n_dofs: int
    info: dict[str, Any] = field(default_factory=dict)

    def free_closure_nm(self, w: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """Membrane-top z-displacement with delta = 0 and no contact, on the face nodes."""
        return self.load_map @ np.asarray(w(self.bottom.r_nm), dtype=float)

    def to_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """(arrays, JSON header) of the model, as :mod:`endoforce.cache` stores them."""
        arrays = {f"{side}_{f}": getattr(getattr(self, side), f)
                  for side in ("face", "bottom") for f in _FACE_FIELDS}
        arrays.update(compliance_nm_per_pn=self.compliance_nm_per_pn, load_map=self.load_map)
        header = {"n_dofs": int(self.n_dofs),
                  "full_contact_stiffness_pn_per_nm": float(self.full_contact_stiffness_pn_per_nm),
                  "info": {k: v for k, v in self.info.items()
                           if v is None or isinstance(v, (str, int, float, bool))}}
        return arrays, header

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], header: dict[str, Any]
                    ) -> ContinuumWallModel | None:
        """The model of :meth:`to_arrays`' output; None for arrays that are missing, of
        inconsistent shapes or not finite (a damaged or foreign entry)."""
        try:
            face, bottom = (fe.FaceNodes(**{f: arrays[f"{side}_{f}"] for f in _FACE_FIELDS})
                            for side in ("face", "bottom"))
            model = cls(face=face, bottom=bottom,
                        compliance_nm_per_pn=arrays["compliance_nm_per_pn"],
                        load_map=arrays["load_map"],
                        full_contact_stiffness_pn_per_nm=float(
                            header["full_contact_stiffness_pn_per_nm"]),
                        n_dofs=int(header["n_dofs"]), info=dict(header["info"]))
        except (KeyError, TypeError, ValueError):
            return None
        n, m = face.r_nm.size, bottom.r_nm.size
        finite = all(np.all(np.isfinite(a)) for a in arrays.values()
                     if np.issubdtype(a.dtype, np.number))
        shapes = model.compliance_nm_per_pn.shape == (n, n) and model.load_map.shape == (n, m)
        ok = finite and shapes and np.isfinite(model.full_contact_stiffness_pn_per_nm)
        return model if ok else None


def build_continuum_model(R_A_nm: float, h_M_nm: float, mu_M_mpa: float, K_M_mpa: float,
                          h_W_nm: float, E_W_mpa: float, nu_W: float, h_contact_nm: float,
                          order: int, maxh_nm: float | None = None,
                          grading: float = GRADING_DEFAULT, formulation: str = "mixed",
                          vertices_at_nm: tuple[float, ...] = ()) -> ContinuumWallModel:
    """Mesh, assemble and condense both layers (pure: :func:`model_for` caches it)."""
    if order < 2:
        raise ValueError(f"element order {order} must be >= 2 (P1 locks at nu_W ~ 0.5)")
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation {formulation!r} is not one of {', '.join(FORMULATIONS)}")
    mixed = formulation == "mixed"
    t0 = time.perf_counter()
    mesh = fe.build_layers_mesh(R_A_nm, h_M_nm, h_W_nm, h_contact_nm, maxh_nm=maxh_nm,
                                grading=grading, vertices_at_nm=vertices_at_nm)
    t_mesh = time.perf_counter() - t0
    face = fe.face_nodes(mesh, fe.IFACE, order)
    bottom = fe.face_nodes(mesh, fe.MBOTTOM, order)
    mu_M, lam_M = fe.lame_from_bulk(mu_M_mpa, K_M_mpa)
    mu_W, lam_W = fe.lame(E_W_mpa, nu_W)
    membrane = fe.condense_body(mesh, fe.MEMBRANE, mu_M, lam_M, order, face, 0.0,
                                **MEMBRANE_SUPPORTS, prescribed=bottom,
                                prescribed_boundary=fe.MBOTTOM, prescribed_z_nm=-h_M_nm,
                                mixed=mixed)
    wall = fe.condense_body(mesh, fe.WALL, mu_W, lam_W, order, face, 0.0, **WALL_SUPPORTS,
                            mixed=mixed)
    C = membrane.compliance_nm_per_pn + wall.compliance_nm_per_pn
    stiffness = float(np.sum(np.linalg.solve(C, np.ones(face.r_nm.size))))
    info = {
        "n_dofs": membrane.n_dofs + wall.n_dofs,
        "n_dofs_membrane": membrane.n_dofs,
        "n_dofs_wall": wall.n_dofs,
        "n_interface_dofs": membrane.n_face_dofs + wall.n_face_dofs,
        "n_contact_nodes": int(face.r_nm.size),
        "n_vertices": int(mesh.nv),
        "n_elements": int(mesh.ne),
        "h_contact_nm": h_contact_nm,
        "order": order,
        "formulation": formulation,
        "t_mesh_s": t_mesh,
        "t_assemble_s": membrane.info["t_assemble_s"] + wall.info["t_assemble_s"],
        "t_condense_s": membrane.info["t_condense_s"] + wall.info["t_condense_s"],
        "t_build_s": time.perf_counter() - t0,
    }
    return ContinuumWallModel(face=face, bottom=bottom, compliance_nm_per_pn=C,
                              load_map=membrane.load_map,
                              full_contact_stiffness_pn_per_nm=stiffness,
                              n_dofs=membrane.n_dofs + wall.n_dofs, info=info)


def model_key(params: Params, *, h_contact_nm: float = H_CONTACT_DEFAULT_NM, order: int = 2,
              maxh_nm: float | None = None, grading: float = GRADING_DEFAULT,
              formulation: str = "mixed", vertices_at_nm: tuple[float, ...] = ()
              ) -> tuple[Any, ...]:
    """The arguments of :func:`build_continuum_model` for the wall/membrane parameters of
    ``params`` and these mesh options: everything the condensed model depends on."""
    return (float(params.R_A), float(params.h_M), float(params.mu_M), float(params.K_M_eff),
            float(params.h_W), float(params.E_W), float(params.nu_W), float(h_contact_nm),
            int(order), None if maxh_nm is None else float(maxh_nm), float(grading),
            str(formulation), tuple(float(v) for v in vertices_at_nm))


#: Condensed models of this process by key (the most recent :data:`_KEPT`).
_MODELS: dict[tuple[Any, ...], ContinuumWallModel] = {}
_KEPT = 16
#: Name of the model's entries in :mod:`endoforce.cache`.
CACHE_NAME = "wall-model"


def _stamp() -> str:
    """The code that builds a model: this module and :mod:`endoforce.forces.wall.fe`."""
    return cache.code_stamp(str(Path(fe.__file__).resolve()), str(Path(__file__).resolve()))


def stored_model(key: tuple[Any, ...]) -> ContinuumWallModel | None:
    """The model of ``key`` from :mod:`endoforce.cache`, or None."""
    got = cache.load(CACHE_NAME, key, _stamp())
    return None if got is None else ContinuumWallModel.from_arrays(*got)


def cached_model(key: tuple[Any, ...]) -> tuple[ContinuumWallModel, str]:
    """(model, where it came from): "memory" (this process built or read it before), "disk"
    (:mod:`endoforce.cache`, written by an earlier process) or "built" (now, then stored
    there)."""
    return cache.fetch(CACHE_NAME, key, _stamp(), _MODELS, lambda: build_continuum_model(*key),
                       ContinuumWallModel.to_arrays, ContinuumWallModel.from_arrays, _KEPT)


def model_for(params: Params, **mesh_options: Any) -> ContinuumWallModel:
    """The (cached) condensed model for the wall/membrane parameters of ``params``;
    ``mesh_options`` as :func:`model_key`."""
    return cached_model(model_key(params, **mesh_options))[0]


@dataclass(frozen=True)
class TurgorBalance:
    """delta from eq. 13 and the contact state there."""

    delta_nm: float
    contact: ContactSolution
    iterations: int
    evaluations: int


def balance_turgor(C: np.ndarray, closure_nm: np.ndarray, target_force_pn: float,
                   full_contact_stiffness_pn_per_nm: float, *, xtol_nm: float = 1e-11
                   ) -> TurgorBalance:
    """Find delta with sum of contact forces = target (eq. 13) by bracketed root finding.

    The total contact force of ``solve_contact(C, closure + delta)`` is continuous and
    non-decreasing in delta, zero at delta = -max(closure); brentq on a bracket that is widened
    until the force exceeds the target. Active sets are warm-started from the previous delta.
    """
    if target_force_pn < 0:
        raise ValueError(f"turgor force {target_force_pn} pN must be >= 0")
    state: dict[str, Any] = {"active": None, "iterations": 0, "evaluations": 0}

    def solve(delta: float) -> ContactSolution:
        sol = solve_contact(C, closure_nm + delta, active0=state["active"])
        state["active"] = sol.active
        state["iterations"] += sol.iterations
        state["evaluations"] += 1
        return sol

    def excess(delta: float) -> float:
        return float(np.sum(solve(delta).force_pn)) - target_force_pn

    lo = -float(np.max(closure_nm))
    if target_force_pn == 0:
        sol = solve(lo)
        return TurgorBalance(lo, sol, state["iterations"], state["evaluations"])
    step = float(np.ptp(closure_nm)) + 1.5 * target_force_pn / full_contact_stiffness_pn_per_nm
    hi = lo + step
    for _ in range(60):
        if excess(hi) > 0:
            break
        lo, hi, step = hi, hi + 2 * step, 2 * step
    else:
        raise RuntimeError("eq. 13: no delta found whose wall force balances the turgor")
    delta = brentq(excess, lo, hi, xtol=xtol_nm, rtol=4 * np.finfo(float).eps, maxiter=200)
    sol = solve(delta)
    return TurgorBalance(float(delta), sol, state["iterations"], state["evaluations"])


def solve_continuum_wall(w: Callable[[np.ndarray], np.ndarray], params: Params,
                         r_nm: np.ndarray, *, h_contact_nm: float = H_CONTACT_DEFAULT_NM,
                         order: int = 2, maxh_nm: float | None = None,
                         grading: float = GRADING_DEFAULT, formulation: str = "mixed",
                         vertices_at_nm: tuple[float, ...] = (), xtol_nm: float = 1e-11
                         ) -> WallResult:
    """Continuum wall reaction f_W(r) with delta from eq. 13 (docs/model.md §5).

    int_0^R_A 2 pi r P0 dr = -int 2 pi r f_W dr over the whole contact region, f_W = -p <= 0,
    p the frictionless contact pressure recovered per facet from the nodal contact forces.

    Parameters
    ----------
    w : membrane height w(r), nm (<= 0 in the dimple), vectorised.
    params : h_M, mu_M, K_M, h_W, E_W, nu_W, R_A, P0 are used.
    r_nm : forces grid 0 .. R_A, nm.
    h_contact_nm : element size on the contact face.
    order : polynomial order of the elements (>= 2).
    maxh_nm, grading : mesh coarsening away from the contact face.
    formulation : "mixed" (Taylor-Hood u/p, does not lock at nu_W = 0.49) or "displacement".
    vertices_at_nm : extra mesh vertices on the contact face (moves where the nodes fall).
    xtol_nm : brentq tolerance on delta.

    Returns
    -------
    WallResult with model "continuum"; ``info`` holds n_dofs, n_interface_dofs, h_contact_nm,
    order, the per-facet pressure, timings, whether the condensed model came from the cache,
    and the nodal contact forces and mesh options from which :mod:`endoforce.app.wall_vtk`
    recovers the fields of both bodies.
    """
    t0 = time.perf_counter()
    r_nm = np.asarray(r_nm, dtype=float)
    if r_nm.ndim != 1 or r_nm.size < 2 or np.any(np.diff(r_nm) <= 0):
        raise ValueError("r_nm must be an increasing 1-D grid 0 .. R_A")
    if r_nm[0] < 0 or r_nm[-1] > params.R_A * (1 + 1e-12):
        raise ValueError(f"r_nm spans [{r_nm[0]}, {r_nm[-1]}] nm, outside 0 .. R_A = "
                         f"{params.R_A} nm of the wall model")
    if not h_contact_nm > 0:
        raise ValueError(f"h_contact_nm={h_contact_nm} must be positive")
    # The dense work is on a few hundred unknowns: BLAS threads only contend with each other.
    with threadpool_limits(limits=1, user_api="blas"):
        model, source = cached_model(model_key(
            params, h_contact_nm=h_contact_nm, order=order, maxh_nm=maxh_nm, grading=grading,
            formulation=formulation, vertices_at_nm=tuple(vertices_at_nm)))
        t_model = time.perf_counter() - t0

        t1 = time.perf_counter()
        closure = model.free_closure_nm(w)
        if not np.all(np.isfinite(closure)):
            raise ValueError("w(r) is not finite on the membrane lower face")
        target = params.P0 * np.pi * params.R_A ** 2
        bal = balance_turgor(model.compliance_nm_per_pn, closure, target,
                             model.full_contact_stiffness_pn_per_nm, xtol_nm=xtol_nm)
        t_balance = time.perf_counter() - t1

    face = model.face
    p_facet = facet_pressure(face, bal.contact.force_pn)
    f_W = -pressure_on_grid(face, p_facet, r_nm)
    # In contact = gap closed (the axis node carries no force under the 2 pi r weight, P2).
    closed = bal.contact.gap_nm <= _CLOSED_GAP * max(float(np.ptp(closure)), 1.0)
    touching = np.nonzero(bal.contact.active | closed)[0]
    start = float(face.r_nm[touching[0]]) if touching.size else float("nan")
    info = dict(model.info)
    info.update({
        "cached_model": source != "built",
        "model_source": source,
        "contact_method": bal.contact.method,
        "balance_evaluations": bal.evaluations,
        "contact_force_pn": float(np.sum(bal.contact.force_pn)),
        "turgor_force_pn": float(target),
        "facet_centre_nm": face.facet_centre_nm,
        "facet_pressure_mpa": p_facet,
        # what endoforce.app.wall_vtk needs to rebuild the bodies and recover their fields
        "contact_nodal_force_pn": bal.contact.force_pn,
        "maxh_nm": maxh_nm,
        "grading": grading,
        "vertices_at_nm": tuple(float(v) for v in vertices_at_nm),
        "t_model_s": t_model,
        "t_balance_s": t_balance,
    })
    return WallResult(r_nm=r_nm, f_W_mpa=f_W, delta_nm=bal.delta_nm, contact_start_nm=start,
                      iterations=bal.iterations,
                      balance_residual=turgor_balance_residual(r_nm, f_W, params.P0),
                      model="continuum", elapsed_s=time.perf_counter() - t0, info=info)
