"""The growth body's finite-element discretisation as plain arrays (docs/growth.md "Numerics"
and "Cache").

Everything the solver needs from the finite elements is linear algebra on fixed arrays: the
axisymmetric displacement gradient h = B u at every integration point (with its weight, 2 pi R
included), the storage pattern of the tangent, the free dofs, the face's mass matrix and its
sampling matrices, and the mesh tables of the Fig. 5 snapshot. NGSolve builds them once
(``fe.FEBody.discretisation``); a :class:`Discretisation` then serves the
numpy body (``body.GrowthBody`` with ``assembly.PointAssembly``) and the face recovery
(``traction.FaceRecovery``).

It depends on R_A and the discretisation options only (:func:`discretisation_key`), never on
the material, the growth profile or the solver's tolerances, so :func:`cached_discretisation`
keeps it in this process's memory and on disk (:mod:`endoforce.cache`): a fresh process whose
cache is warm grows the network without importing NGSolve. Read back, the arrays are bit for
bit the ones built (tests/actin/test_discretisation.py), so a result does not depend on where
the discretisation came from.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from endoforce import cache
from endoforce.actin.options import GrowthOptions
from endoforce.params import Params

#: Name of the entries in :mod:`endoforce.cache`.
CACHE_NAME = "growth-mesh"
#: Options of the solver, not of the discretisation: left out of the key.
SOLVER_OPTIONS = frozenset({
    "linear", "newton_rtol", "newton_utol_nm", "max_newton", "line_search_halvings",
    "max_steps", "dt_initial", "dt_max", "dt_min", "grow_factor", "cut_factor",
    "easy_iterations", "hard_iterations", "t_max", "stop_rtol", "predictor", "compile",
    "threads", "assembly", "growth_frame"})
#: The sparse sampling matrices, by field name (CSR).
_SPARSE = ("vertex_u_r", "vertex_u_z", "face_u_r", "face_du_r_dR", "face_traction")
_SCALARS = ("ndof", "face_length_nm", "storage_lower")


@dataclass(frozen=True, eq=False)
class Discretisation:
    """The growth body's FE arrays (module docstring); n_ip integration points, n_loc dofs per
    element, n_el triangles, n_s face samples, n_f face traction dofs.

    ndof : displacement dofs; free : (ndof,) bool, the dofs without a Dirichlet condition.
    R_ip, Z_ip : (n_ip,) reference coordinates of the integration points, nm.
    weight : (n_ip,) the integration weight of each point, 2 pi R included, nm^3.
    B : (n_ip, 5, n_loc) h = B_p u[dofs[p]] at point p (``material.displacement_gradient``).
    dofs : (n_ip, n_loc) the dofs of each point's element; ip_element : (n_ip,) its element.
    el_dofs : (n_el, n_loc) the dofs of each element.
    storage_rows, storage_cols, storage_lower : the pattern of the tangent's value array
        (``factor.storage``).
    triangles : (n_el, 3) vertex numbers; vertex_R_nm, vertex_Z_nm : (n_vertex,) reference
        vertex coordinates; vertex_u_r, vertex_u_z : (n_vertex, ndof) u_r, u_z at the vertices.
    face_length_nm : the membrane face's reference length (R_A for the hemisphere).
    face_dofs : (n_f,) the u_z dofs on the membrane face; face_mass : (n_f, n_f) their mass
        matrix under 2 pi R dR; face_ones : (n_f,) int phi_i 2 pi R dR.
    face_R_nm : (n_s,) the face samples; face_u_r, face_du_r_dR : (n_s, ndof) u_r and du_r/dR
        there; face_traction : (n_s, n_f) the traction from its face dofs there.
    """

    ndof: int
    free: np.ndarray
    R_ip: np.ndarray
    Z_ip: np.ndarray
    weight: np.ndarray
    B: np.ndarray
    dofs: np.ndarray
    ip_element: np.ndarray
    el_dofs: np.ndarray
    storage_rows: np.ndarray
    storage_cols: np.ndarray
    storage_lower: bool
    triangles: np.ndarray
    vertex_R_nm: np.ndarray
    vertex_Z_nm: np.ndarray
    vertex_u_r: Any
    vertex_u_z: Any
    face_length_nm: float
    face_dofs: np.ndarray
    face_mass: np.ndarray
    face_ones: np.ndarray
    face_R_nm: np.ndarray
    face_u_r: Any
    face_du_r_dR: Any
    face_traction: Any

    @property
    def storage(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """The tangent's storage pattern (row, col, lower), as ``factor.storage``."""
        return self.storage_rows, self.storage_cols, self.storage_lower

    def to_arrays(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """(arrays, header) for :mod:`endoforce.cache`; :meth:`from_arrays` inverts it."""
        arrays: dict[str, np.ndarray] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in _SPARSE:
                arrays |= {f"{f.name}.{part}": getattr(value, part)
                           for part in ("data", "indices", "indptr")}
            elif f.name not in _SCALARS:
                arrays[f.name] = value
        header = {name: getattr(self, name) for name in _SCALARS}
        header["shapes"] = {name: list(getattr(self, name).shape) for name in _SPARSE}
        return arrays, header

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], header: dict[str, Any]
                    ) -> Discretisation | None:
        """The discretisation of :meth:`to_arrays`' output; None for arrays that are missing,
        of inconsistent shapes or not finite (a damaged or foreign entry)."""
        import scipy.sparse as sp

        try:
            values: dict[str, Any] = {name: arrays[name] for name in
                                      (f.name for f in dataclasses.fields(cls))
                                      if name not in _SPARSE and name not in _SCALARS}
            for name in _SPARSE:
                values[name] = sp.csr_matrix(
                    tuple(arrays[f"{name}.{part}"] for part in ("data", "indices", "indptr")),
                    shape=tuple(int(n) for n in header["shapes"][name]))
            disc = cls(ndof=int(header["ndof"]),
                       face_length_nm=float(header["face_length_nm"]),
                       storage_lower=bool(header["storage_lower"]), **values)
            ok = disc.consistent()
        except (KeyError, TypeError, ValueError, AttributeError):
            return None
        return disc if ok else None

    def consistent(self) -> bool:
        """The shapes fit together and every number is finite."""
        n_ip, n_loc = self.dofs.shape
        n_el = len(self.el_dofs)
        n_vertex, n_s, n_f = len(self.vertex_R_nm), len(self.face_R_nm), len(self.face_dofs)
        shapes = (self.free.shape == (self.ndof,) and self.B.shape == (n_ip, 5, n_loc)
                  and all(a.shape == (n_ip,) for a in (self.R_ip, self.Z_ip, self.weight,
                                                       self.ip_element))
                  and self.el_dofs.shape == (n_el, n_loc) and self.triangles.shape == (n_el, 3)
                  and self.storage_rows.shape == self.storage_cols.shape
                  and self.vertex_Z_nm.shape == (n_vertex,)
                  and self.vertex_u_r.shape == self.vertex_u_z.shape == (n_vertex, self.ndof)
                  and self.face_mass.shape == (n_f, n_f) and self.face_ones.shape == (n_f,)
                  and self.face_u_r.shape == self.face_du_r_dR.shape == (n_s, self.ndof)
                  and self.face_traction.shape == (n_s, n_f))
        if not shapes:
            return False
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        arrays = [v.data if name in _SPARSE else v for name, v in values.items()
                  if name in _SPARSE or isinstance(v, np.ndarray)]
        indices_ok = all(np.all((a >= 0) & (a < n)) for a, n in
                         ((self.dofs, self.ndof), (self.el_dofs, self.ndof),
                          (self.storage_rows, self.ndof), (self.storage_cols, self.ndof),
                          (self.face_dofs, self.ndof), (self.ip_element, n_el),
                          (self.triangles, n_vertex)))
        return indices_ok and all(np.all(np.isfinite(a)) for a in arrays
                                  if np.issubdtype(a.dtype, np.number))


def discretisation_key(params: Params, options: GrowthOptions) -> tuple[Any, ...]:
    """What the discretisation depends on: R_A (the mesh; no other parameter enters it) and
    every option that is not a solver option (:data:`SOLVER_OPTIONS`), by name, so an option
    added later is part of the key unless it is declared a solver option."""
    fields = tuple((f.name, getattr(options, f.name)) for f in dataclasses.fields(options)
                   if f.name not in SOLVER_OPTIONS)
    return (float(params.R_A), fields)


#: Discretisations of this process by key (the most recent :data:`_KEPT`).
_DISCRETISATIONS: dict[tuple[Any, ...], Discretisation] = {}
_KEPT = 8


def _stamp() -> str:
    """The code that builds a discretisation: the FE modules and this one."""
    here = Path(__file__).resolve().parent
    return cache.code_stamp(*(str(here / name) for name in
                              ("fe.py", "mesh.py", "material.py", "factor.py",
                               "discretisation.py")))


def cached_discretisation(params: Params, options: GrowthOptions,
                          build: Callable[[], Discretisation]) -> tuple[Discretisation, str]:
    """(discretisation, where it came from): "memory", "disk" (:mod:`endoforce.cache`) or
    "built" (now, by ``build()``, then stored): see :func:`endoforce.cache.fetch`. The builder
    is NGSolve's (``forward.discretisation_for`` passes ``fe.FEBody``'s), given by the caller
    so that this module never imports the finite elements."""
    return cache.fetch(CACHE_NAME, discretisation_key(params, options), _stamp(),
                       _DISCRETISATIONS, build, Discretisation.to_arrays,
                       Discretisation.from_arrays, _KEPT)
