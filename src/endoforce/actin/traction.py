"""Traction of the network on the membrane from the weak-form reaction (docs/model.md §7).

The reaction functional R(v) = int f v 2 pi R dR (the residual at the face u_z dofs) is solved
for f in the trace space of u_z on the face with a face mass matrix, factorised once. That f is
in equilibrium with the discrete body (net force zero to Newton tolerance, exactly) and converges
with the mesh; sampled P2 stresses zig-zag between corner and mid-side nodes and are not in
balance (docs/growth.md compares both).

Spatial frame: a reference face ring of area 2 pi R dR sits at 2 pi x dx, x = R + u_r, so
f_sim(x) = f_ref(R) / (lambda_r lambda_theta), lambda_r = 1 + du_r/dR, lambda_theta = x / R;
where the edge has pulled in (x > x(R_A)), f_sim = 0.

All three sampled quantities (u_r, du_r/dR, the traction) are linear in the dofs, so they are
sparse sampling matrices of the body's discretisation (``Discretisation.face_u_r``,
``face_du_r_dR``, ``face_traction``; built once with NGSolve's own evaluation of unit vectors,
the same numbers as a CF evaluation to round-off):
a state's face fields, and a Jacobian's tens of columns (``sensitivity.py``), are a few matrix
products, in numpy alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from endoforce.actin.factor import Storage, stored_entries, value_gather
from endoforce.actin.result import GrowthConvergenceError
from endoforce.disk import relative_net_force

if TYPE_CHECKING:
    from endoforce.actin.body import GrowthBody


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


class FaceRecovery:
    """Face mass matrix, face dofs and face samples of a body (module docstring); the arrays
    are the body's ``Discretisation``'s, the mass matrix is factorised here once."""

    def __init__(self, body: GrowthBody) -> None:
        self.body = body
        disc = body.disc
        self.face_dofs = disc.face_dofs
        self._mass_cho = sla.cho_factor(disc.face_mass)
        self._face_ones = disc.face_ones
        self.R = disc.face_R_nm
        self._face_rows: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def reaction(self) -> np.ndarray:
        """The assembled residual at the face u_z dofs (call after assembling the residual)."""
        return self.body.residual[self.face_dofs]

    def displacement_samples(self, du: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u_r, du_r/dR) at the face samples from displacement dofs ``du``, (ndof,) or
        (ndof, k)."""
        disc = self.body.disc
        return disc.face_u_r @ du, disc.face_du_r_dR @ du

    def reaction_rows(self) -> sp.csr_matrix:
        """The rows ``face_dofs`` of the body's currently assembled tangent, (n_face_dofs,
        ndof) with the symmetric matrix in full: (K du)[face_dofs] for many columns at once.
        The pattern of these rows in the tangent's storage is found once; each call gathers
        the current values."""
        values = self.body.tangent_values()
        if self._face_rows is None:
            self._face_rows = _face_row_gather(self.body.disc.storage, self.face_dofs,
                                               self.body.ndof)
        gather, indices, indptr = self._face_rows
        return sp.csr_matrix((values[gather], indices, indptr),
                             shape=(len(self.face_dofs), self.body.ndof))

    def face_fields(self, du: np.ndarray, react: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(traction dofs, f_ref, u_r, du_r/dR) at the face samples from displacement dofs
        ``du`` (the state's, or derivatives) and their reactions ``react`` at the face dofs:
        (ndof,) and (n_face_dofs,), or k columns of each (one block solve and three sparse
        products)."""
        coef = sla.cho_solve(self._mass_cho, react)
        ur, dur = self.displacement_samples(du)
        return coef, self.body.disc.face_traction @ coef, ur, dur

    def stretches(self, ur: np.ndarray, dur: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lambda_r, lambda_theta) on the face; lambda_theta -> lambda_r on the axis."""
        R = self.R
        lam_r = 1.0 + dur
        lam_t = np.where(R > 0, 1.0 + ur / np.where(R > 0, R, 1.0), lam_r)
        return lam_r, lam_t

    def recover(self, r_grid: np.ndarray) -> FaceTraction:
        """The traction of the body's current state (after its residual was assembled)."""
        coef, f_ref, ur, dur = self.face_fields(self.body.u_np, self.reaction())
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


def _face_row_gather(pattern: Storage, face_dofs: np.ndarray, ndof: int
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(gather, indices, indptr): the CSR pattern of the rows ``face_dofs`` of a matrix with
    the storage ``pattern`` (``factor.storage``: full or lower-triangle symmetric storage,
    mirrored into full rows) and, per entry, its index in the value array; the pattern is
    fixed, the values are not."""
    r, c, k = stored_entries(pattern)
    local = np.full(ndof, -1)
    local[face_dofs] = np.arange(len(face_dofs))
    keep = local[r] >= 0
    return value_gather(local[r[keep]], c[keep], k[keep], (len(face_dofs), ndof), "csr")
