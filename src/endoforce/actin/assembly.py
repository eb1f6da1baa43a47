"""Vectorised assembly of the growth body's forms at its integration points (docs/growth.md
"Numerics"), in numpy alone.

Every form of the growth model is an integral over the integration points p (weights w_p,
including 2 pi R) of the axisymmetric displacement gradient h = B u
(``material.displacement_gradient``) against the material response there:

    E = sum_p w_p Psi_p,   r = sum_p w_p B_p^T P_p,   K = sum_p w_p B_p^T A_p B_p,
    dr/dq (column p) = w_p B_p^T dP/dq_p.

NGSolve's symbolic forms spend most of their time on the five-component operator h itself (a
plain grad-grad form assembles 4-5x faster than the same form on h, benchmarks/RESULTS.md), so
B_p is taken from NGSolve once, exactly (``fe.FEBody.discretisation``), and the sums are numpy
products over all points at once: the material law is evaluated by ``material.fung_arrays``
and the tangent is written as the value array of NGSolve's matrix pattern (the
discretisation's storage), which the factorisation reads. ``GrowthOptions.assembly =
"ngsolve"`` assembles the same quantities with ``fe.FEBody`` (the tests compare the two to
round-off). No NGSolve is imported here: with a cached discretisation, a growth run needs none.
"""

from __future__ import annotations

import contextlib
from typing import Any

import numpy as np
import scipy.sparse as sp

from endoforce.actin.discretisation import Discretisation
from endoforce.actin.material import (
    IDENTITY,
    FungMaterial,
    fung_arrays,
    linear_arrays,
    strain_measures,
)
from endoforce.params import Params


class PointAssembly:
    """The forms of the growth body from its :class:`Discretisation` (module docstring).

    The methods take the state as arrays: u (ndof,) the displacement dofs, q (n_ip,) the
    growth amount at the integration points; ``linear`` selects the small-strain law.
    """

    def __init__(self, disc: Discretisation, params: Params, linear: bool) -> None:
        self.disc = disc
        self.material = FungMaterial(params.K_A_eff, params.mu_A, params.alpha)
        self.linear = linear
        self.depth = np.exp(-disc.Z_ip ** 2 / params.Z_p ** 2)
        self.B, self.weight, self.dofs = disc.B, disc.weight, disc.dofs
        n_el, n_loc = disc.el_dofs.shape
        order = np.argsort(disc.ip_element, kind="stable")  # points grouped by element
        # NGSolve numbers the points element by element: then no reordering at all
        self._order = slice(None) if np.array_equal(order, np.arange(len(order))) else order
        self._Bt_el = self.B[self._order].reshape(n_el, -1, n_loc)  # (n_el, n_q * 5, n_loc)
        self._storage = _storage_map(disc.storage, disc.el_dofs, disc.ndof)
        self._n_vals = len(disc.storage_rows)
        self._dq_indptr = np.arange(0, self.dofs.size + 1, n_loc)

    @staticmethod
    def threads() -> Any:
        """No threads to manage (numpy's BLAS is limited by the callers)."""
        return contextlib.nullcontext()

    # ------------------------------------------------------------------ the sums
    def gradient(self, u: np.ndarray) -> np.ndarray:
        """h (n_ip, 5) of the displacement dofs u."""
        return np.einsum("pka,pa->pk", self.B, u[self.dofs])

    def _vector(self, stress: np.ndarray) -> np.ndarray:
        """sum_p w_p B_p^T stress_p (stress (n_ip, 5)), (ndof,)."""
        local = np.einsum("pka,pk->pa", self.B, stress * self.weight[:, None])
        return np.bincount(self.dofs.ravel(), weights=local.ravel(), minlength=self.disc.ndof)

    # ------------------------------------------------------------------ the material
    def _response(self, u: np.ndarray, q: np.ndarray, derivatives: int, *,
                  tangent: bool = True, growth: bool = True) -> tuple[np.ndarray | None, ...]:
        """(Psi, P, A, dP/dq) at the integration points, up to the given derivative order
        (0: Psi only, 1: Psi and P, 2: all; ``tangent`` / ``growth`` False leave A / dP/dq
        out, None, in the Fung law)."""
        return self._law(self.gradient(u), q * self.depth, derivatives, tangent=tangent,
                         growth=growth)

    def _law(self, h: np.ndarray, growth_ip: np.ndarray, derivatives: int, *,
             tangent: bool = True, growth: bool = True) -> tuple[np.ndarray | None, ...]:
        """:meth:`_response` from the gradient h (n_ip, 5) and the growth q * depth."""
        if self.linear:
            psi, P, A, dP_dg = linear_arrays(h, growth_ip, self.material)
            return psi, P, A, dP_dg * self.depth[:, None]
        f = h + np.asarray(IDENTITY)
        # a trial state with J_e <= 0 gives NaN or inf here, which Newton's line search reads as
        # a failed trial (as NGSolve's forms do, silently): no warning for the user
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            out = fung_arrays(f, 1.0 + growth_ip, self.material, derivatives=derivatives,
                              tangent=tangent, growth=growth)
        if derivatives < 2 or out[3] is None:
            return out
        psi, P, A, dP_dG = out
        return psi, P, A, dP_dG * self.depth[:, None]

    def energy(self, u: np.ndarray, q: np.ndarray) -> float:
        """Total stored energy (2 pi R weighted)."""
        return float(self.weight @ self._response(u, q, 0)[0])

    def residual_vector(self, u: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The residual (ndof,)."""
        return self._vector(self._response(u, q, 1)[1])

    def tangent_values(self, u: np.ndarray, q: np.ndarray) -> np.ndarray:
        """sum_p w_p B_p^T A_p B_p as the value array on the storage pattern."""
        A = self._response(u, q, 2, growth=False)[2]
        AB = np.matmul(A * self.weight[:, None, None], self.B)  # (n_ip, 5, n_loc)
        n_el, n_loc = self.disc.el_dofs.shape
        K = np.matmul(self._Bt_el.transpose(0, 2, 1),
                      AB[self._order].reshape(n_el, -1, n_loc))  # (n_el, n_loc, n_loc)
        pos, keep = self._storage
        return np.bincount(pos, weights=K.reshape(-1)[keep], minlength=self._n_vals)

    def dresidual_vector(self, u: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """d residual / d q applied to the growth direction ``dq`` (at the points)."""
        return self._vector(self._response(u, q, 2, tangent=False)[3] * dq[:, None])

    def dresidual_matrix(self, u: np.ndarray, q: np.ndarray) -> sp.csc_matrix:
        """The sparse (ndof x n_ip) matrix whose column p is w_p B_p^T dP/dq_p."""
        dstress = self._response(u, q, 2, tangent=False)[3]
        local = np.einsum("pka,pk->pa", self.B, dstress * self.weight[:, None])
        return sp.csc_matrix((local.ravel(), self.dofs.ravel(), self._dq_indptr),
                             shape=(self.disc.ndof, len(self.weight)))

    def _elastic(self, h: np.ndarray, growth: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """(h, F_e or None in the linear mode, both components first; the growth) from the
        gradient h (n_ip, 5) and the growth q * depth."""
        if self.linear:
            return h.T, None, growth
        Fe = (h + np.asarray(IDENTITY)).T
        Fe[1] /= 1.0 + growth
        Fe[3] /= 1.0 + growth
        return h.T, Fe, growth

    def strain(self, u: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(J_e, max principal elastic strain) at every integration point."""
        return self._strain(self.gradient(u), q * self.depth)

    def _strain(self, h: np.ndarray, growth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return strain_measures(*self._elastic(h, growth), np.sqrt,
                               lambda x, above, below: np.where(x > 0, above, below))

    def fields(self, u: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]:
        """G_zz, the Cauchy sigma_zz (MPa) and J_e at every integration point."""
        h, growth = self.gradient(u), q * self.depth
        P = self._law(h, growth, 1)[1]
        if self.linear:  # small strain: P is the Cauchy stress (s_rr, s_rz, s_rz, s_zz, s_tt)
            szz = P[:, 3]
        else:
            f = h + np.asarray(IDENTITY)
            J = (f[:, 0] * f[:, 3] - f[:, 1] * f[:, 2]) * f[:, 4]
            szz = (P[:, 2] * f[:, 2] + P[:, 3] * f[:, 3]) / J
        return {"G_zz": 1.0 + growth, "sigma_zz_mpa": szz, "J_e": self._strain(h, growth)[0]}


def _storage_map(pattern: tuple[np.ndarray, np.ndarray, bool], el_dofs: np.ndarray, n: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(position in the value array, mask) of each element-matrix entry (flattened
    (n_el, n_loc, n_loc)) that the storage ``pattern`` holds (lower triangle only, if it is
    stored so); n the matrix size."""
    rows, cols, lower = pattern  # not mirrored: each stored value is summed once
    keys = rows * n + cols
    order = np.argsort(keys, kind="stable")  # CSR keys are sorted already: the identity
    r = np.repeat(el_dofs, el_dofs.shape[1], axis=1).ravel()  # row dof of entry (e, a, b)
    c = np.tile(el_dofs, (1, el_dofs.shape[1])).ravel()
    keep = c <= r if lower else np.ones(len(r), dtype=bool)
    want = r[keep] * n + c[keep]
    idx = np.searchsorted(keys[order], want)
    if np.any(idx >= len(keys)) or np.any(keys[order][np.minimum(idx, len(keys) - 1)] != want):
        raise ValueError("an element-matrix entry is outside the matrix's sparsity pattern")
    return order[idx], keep
