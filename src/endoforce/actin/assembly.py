"""Vectorised assembly of the growth body's forms at its integration points (docs/growth.md
"Numerics").

Every form of the growth model is an integral over the integration points p of the
``IntegrationRuleSpace`` (weights w_p, including 2 pi R) of the axisymmetric displacement
gradient h = B u (``material.displacement_gradient``) against the material response there:

    E = sum_p w_p Psi_p,   r = sum_p w_p B_p^T P_p,   K = sum_p w_p B_p^T A_p B_p,
    dr/dq (column p) = w_p B_p^T dP/dq_p.

NGSolve's symbolic forms spend most of their time on the five-component operator h itself (a
plain grad-grad form assembles 4-5x faster than the same form on h, benchmarks/RESULTS.md), so
here B_p is taken from NGSolve once, exactly (one mixed form per component of h, against the
integration-point space), and the sums are numpy products over all points at once: the material
law is evaluated by ``material.fung_arrays`` and the tangent is written straight into the value
array of NGSolve's own matrix, so that everything downstream (factorisation, products with
``tangent.mat``) is unchanged. ``GrowthOptions.assembly = "ngsolve"`` keeps NGSolve's forms
(the tests compare the two to round-off).
"""

from __future__ import annotations

from typing import Any

import ngsolve as ngs
import numpy as np
import scipy.sparse as sp

from endoforce.actin.factor import storage


class PointAssembly:
    """B at the integration points of a body and the sums above.

    Parameters
    ----------
    V : the displacement space; irs : the integration-point space; dx : the measure with
        irs's rules; h : callable giving the 5-component gradient of a V function (trial);
    weight : the extra weight of every integral (2 pi R) as a CF; matrix : the NGSolve matrix
        (full or lower-triangle storage) whose value array the tangent fills;
    ip_element : the element number of every integration point (irs dof).
    """

    def __init__(self, V: Any, irs: Any, dx: Any, h: Any, weight: Any, matrix: Any,
                 ip_element: np.ndarray) -> None:
        mesh = V.mesh
        test = irs.TestFunction()
        ones = ngs.LinearForm(irs)
        ones += test * dx
        ones.Assemble()
        w = ones.vec.FV().NumPy().copy()  # int over the point's share: weight x |det J|
        wt = ngs.LinearForm(irs)
        wt += weight * test * dx
        wt.Assemble()
        self.weight = wt.vec.FV().NumPy().copy()
        n_ip, ndof = irs.ndof, V.ndof
        self.el_dofs = np.array([list(V.GetDofNrs(el)) for el in mesh.Elements(ngs.VOL)],
                                dtype=np.int64)
        self.order = np.argsort(ip_element, kind="stable")  # points grouped by element
        n_el, n_loc = self.el_dofs.shape
        if n_ip % n_el or np.any(np.bincount(ip_element, minlength=n_el) != n_ip // n_el):
            raise ValueError("the integration rule differs between elements")
        self.dofs = self.el_dofs[ip_element]  # (n_ip, n_loc)
        rows = np.repeat(np.arange(n_ip), n_loc)
        hv = h(V.TrialFunction())
        B = np.empty((n_ip, 5, n_loc))
        for k in range(5):
            form = ngs.BilinearForm(trialspace=V, testspace=irs)
            form += hv[k] * test * dx
            form.Assemble()
            vals, cols, ptr = form.mat.CSR()
            mk = sp.csr_matrix((np.asarray(vals), np.asarray(cols), np.asarray(ptr)),
                               shape=(n_ip, ndof))
            B[:, k, :] = np.asarray(mk[rows, self.dofs.ravel()]).reshape(n_ip, n_loc)
        self.B = B / w[:, None, None]
        if np.array_equal(self.order, np.arange(n_ip)):
            self.order = slice(None)  # NGSolve numbers the points element by element
        self._Bt_el = self.B[self.order].reshape(n_el, -1, n_loc)  # (n_el, n_q * 5, n_loc)
        self._storage = _storage_map(matrix, self.el_dofs)
        self._n_vals = len(np.asarray(matrix.AsVector().FV().NumPy()))
        self._matrix = matrix
        self._dq_indptr = np.arange(0, n_ip * n_loc + 1, n_loc)

    def gradient(self, u: np.ndarray) -> np.ndarray:
        """h (n_ip, 5) of the displacement dofs u."""
        return np.einsum("pka,pa->pk", self.B, u[self.dofs])

    def integrate(self, density: np.ndarray) -> float:
        """sum_p w_p density_p."""
        return float(self.weight @ density)

    def vector(self, stress: np.ndarray, out: np.ndarray) -> None:
        """out[:] = sum_p w_p B_p^T stress_p (stress (n_ip, 5))."""
        local = np.einsum("pka,pk->pa", self.B, stress * self.weight[:, None])
        out[:] = np.bincount(self.dofs.ravel(), weights=local.ravel(), minlength=len(out))

    def matrix(self, tangent: np.ndarray) -> None:
        """Fill the NGSolve matrix with sum_p w_p B_p^T A_p B_p (tangent A (n_ip, 5, 5))."""
        AB = np.matmul(tangent * self.weight[:, None, None], self.B)  # (n_ip, 5, n_loc)
        n_el, n_loc = self.el_dofs.shape
        K = np.matmul(self._Bt_el.transpose(0, 2, 1),
                      AB[self.order].reshape(n_el, -1, n_loc))  # (n_el, n_loc, n_loc)
        pos, keep = self._storage
        vals = np.bincount(pos, weights=K.reshape(-1)[keep], minlength=self._n_vals)
        self._matrix.AsVector().FV().NumPy()[:] = vals

    def columns(self, dstress: np.ndarray) -> sp.csc_matrix:
        """The sparse (ndof x n_ip) matrix whose column p is w_p B_p^T dstress_p."""
        local = np.einsum("pka,pk->pa", self.B, dstress * self.weight[:, None])
        ndof = self._matrix.height
        return sp.csc_matrix((local.ravel(), self.dofs.ravel(), self._dq_indptr),
                             shape=(ndof, len(self.weight)))


def _storage_map(matrix: Any, el_dofs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position in the matrix's value array, mask) of each element-matrix entry (flattened
    (n_el, n_loc, n_loc)) that the matrix stores (lower triangle only, if it is stored so)."""
    rows, cols, lower = storage(matrix)  # not mirrored: each stored value is summed once
    n = matrix.height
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
