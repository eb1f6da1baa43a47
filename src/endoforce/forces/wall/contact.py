"""Frictionless unilateral contact on a condensed face: a primal-dual active set (semismooth
Newton) solver, and the per-facet pressure recovery (docs/model.md §5).

The condensed contact problem is the linear complementarity problem

    g = C F - d >= 0,   F >= 0,   F_j g_j = 0,

with C the (symmetric positive definite) compliance of both bodies on the contact nodes, F the
nodal contact forces (pN, compressive positive), d the gap closure the load would produce without
contact (nm) and g the gap. It is the optimality system of min 1/2 F.C F - d.F over F >= 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.optimize import nnls

from endoforce.forces.wall.fe import FaceNodes


@dataclass(frozen=True)
class ContactSolution:
    """Nodal contact forces (pN), gaps (nm), active set and the iterations the solve took."""

    force_pn: np.ndarray
    gap_nm: np.ndarray
    active: np.ndarray
    iterations: int
    method: str


def solve_contact(C: np.ndarray, d: np.ndarray, *, active0: np.ndarray | None = None,
                  max_iter: int = 50, tol: float = 1e-12) -> ContactSolution:
    """Solve the contact LCP by the primal-dual active set method (Hintermueller, Ito, Kunisch,
    SIAM J. Optim. 13, 865 (2002)): A = {j : F_j - c g_j > 0}, solve C_AA F_A = d_A, repeat
    until A is unchanged; then F >= 0 and g >= 0 hold exactly. Each step is a dense Cholesky
    solve on the active nodes. Should the active set cycle (it cannot for an M-matrix C; our C
    is only SPD, and near a singular punch edge the nodal forces of P3 alternate in sign), the
    solution falls back to Lawson-Hanson NNLS, also an active-set method with finite
    termination; ``method`` says which one answered.

    Parameters
    ----------
    C : (n, n) SPD compliance, nm/pN.
    d : (n,) free gap closure, nm.
    active0 : initial active set (warm start), default {d > 0}.
    """
    C = np.asarray(C, dtype=float)
    d = np.asarray(d, dtype=float)
    n = d.size
    if C.shape != (n, n):
        raise ValueError(f"compliance shape {C.shape} does not match {n} contact nodes")
    c = 1.0 / float(np.mean(np.diag(C)))
    scale = max(float(np.max(np.abs(d))), 1e-300)
    active = (d > 0) if active0 is None else np.asarray(active0, dtype=bool).copy()
    seen = {active.tobytes()}
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 (it is reported after the loop)
        F = np.zeros(n)
        if active.any():
            F[active] = sla.cho_solve(sla.cho_factor(C[np.ix_(active, active)]), d[active])
        g = C @ F - d
        new = (F - c * g) > tol * c * scale
        if np.array_equal(new, active):
            return ContactSolution(F, np.where(active, 0.0, g), active, it, "active-set")
        if new.tobytes() in seen:
            break
        seen.add(new.tobytes())
        active = new
    L = sla.cholesky(C, lower=True)
    F, _ = nnls(L.T, sla.solve_triangular(L, d, lower=True), maxiter=50 * n)
    g = C @ F - d
    if np.min(g) < -1e-8 * scale:
        raise RuntimeError(f"contact solve failed: active set did not settle in {max_iter} "
                           f"steps and NNLS left a penetration of {-np.min(g):.3g} nm")
    return ContactSolution(F, np.maximum(g, 0.0), F > 0, it, "nnls")


def facet_pressure(face: FaceNodes, force_pn: np.ndarray) -> np.ndarray:
    """Contact pressure per facet (MPa) from the nodal contact forces.

    A facet gets all the force of its interior nodes and the share of each corner's force that
    its own side contributed to it: corner force * w_(a,e) / sum_e' w_(a,e'), with w_(j,e) =
    int_e phi_j 2 pi r dr; divided by the facet area int_e 2 pi r dr. A uniform pressure is
    recovered exactly, and the corner/mid-side zig-zag of raw P2 nodal forces disappears.
    """
    nodes, wts = face.facet_nodes, face.facet_weights
    corner_total = np.zeros(face.r_nm.size)
    np.add.at(corner_total, nodes[:, 0], wts[:, 0])
    np.add.at(corner_total, nodes[:, -1], wts[:, -1])
    # On the axis int phi_a 2 pi r dr vanishes (P2: exactly): such a corner carries no force.
    safe = np.where(corner_total > 1e-14 * np.max(corner_total), corner_total, np.inf)
    share = np.ones_like(wts)
    share[:, 0] = wts[:, 0] / safe[nodes[:, 0]]
    share[:, -1] = wts[:, -1] / safe[nodes[:, -1]]
    return np.sum(share * force_pn[nodes], axis=1) / face.facet_area_nm2


def pressure_on_grid(face: FaceNodes, pressure_mpa: np.ndarray, r_nm: np.ndarray) -> np.ndarray:
    """Per-facet pressure resampled on ``r_nm``: linear between facet centres, constant beyond the
    first and last centre."""
    return np.interp(r_nm, face.facet_centre_nm, pressure_mpa)
