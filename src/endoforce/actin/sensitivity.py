"""Sensitivity of the membrane traction to the growth field (docs/growth.md "Sensitivities").

For q = sum_j c_j phi_j(R): du/dc_j = -K^-1 dr/dq phi_j. dr/dq (closed-form dP/dG of the same
energy, ``material.fung_stress_and_tangent``) is assembled once per state as a sparse
ndof x n_ip matrix (``GrowthBody.dresidual_matrix``), so all right-hand sides are one sparse
product with the basis at the integration points; one factorisation of the tangent serves all
back-solves (forward sensitivities: n_basis solves, where an adjoint would need one per output
point, ~25x more here); the reaction derivative K du/dc_j + dr/dq phi_j gives
d f_ref / dc_j, and the spatial frame adds the stretch and the sliding of the face. Every step
takes all columns at once: the face rows of K, the face mass solve and the face samples are
matrix products (the face sampling matrices of ``discretisation.Discretisation``), with no
NGSolve evaluation per column.

Membrane frame (``actin.frame``): q = sum_j c_j phi_j(x), x = R + u_r(R, 0), so the basis is
evaluated where the face points sit now, the tangent solve includes the growth coupling
(``GrowthBody.solve_tangent``) and so does the reaction: K du/dc + (dr/dq)(dq/du) du/dc + dr/dc.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from endoforce.actin.result import GrowthConvergenceError, GrowthResult

if TYPE_CHECKING:
    from endoforce.actin.body import GrowthBody
    from endoforce.actin.traction import FaceRecovery

Profile = Callable[[np.ndarray], np.ndarray]


def _interp_weights(xi: np.ndarray, xp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(k, s): linear interpolation at xi between xp[k] and xp[k + 1] with weight s, constant
    beyond the ends (as ``np.interp``); column j of interp(xi; xp, fp) is
    (1 - s) fp[k, j] + s fp[k + 1, j] for all columns at once."""
    k = np.clip(np.searchsorted(xp, xi, side="right") - 1, 0, len(xp) - 2)
    s = np.clip((xi - xp[k]) / (xp[k + 1] - xp[k]), 0.0, 1.0)
    return k, s


def _interp_columns(xi: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``np.interp(xi, xp, fp[:, j])`` for every column j of ``fp`` at once."""
    k, s = _interp_weights(xi, xp)
    return (1 - s)[:, None] * fp[k] + s[:, None] * fp[k + 1]


def _spatial_derivative(body: GrowthBody, recovery: FaceRecovery, result: GrowthResult,
                        df_ref: np.ndarray, dur_c: np.ndarray, ddur_c: np.ndarray,
                        stretches: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """d f_sim(x_i)/dc at fixed grid points x_i = result.r_nm for all columns at once: the
    exact derivative of the forward map f_i = interp(x_i; x_k(c), f_sp_k(c)) (the face slides
    with c). ``df_ref``, ``dur_c``, ``ddur_c``: d f_ref, d u_r and d (du_r/dR) by c at the face
    samples, (n_samples, n_basis); ``stretches``: (lambda_r, lambda_theta) of the state there."""
    R = recovery.R
    xi = result.r_nm
    if body.options.linear:
        dfi = _interp_columns(xi, R, df_ref)
        dfi[xi > R[-1]] = 0.0
        return dfi
    lam_r, lam_t = (a[:, None] for a in stretches)
    safe_R = np.where(R > 0, R, 1.0)[:, None]
    dlam_r = ddur_c
    dlam_t = np.where(R[:, None] > 0, dur_c / safe_R, ddur_c)
    Js = lam_r * lam_t
    f_ref = result.face_f_ref_mpa[:, None]
    df_sp = df_ref / Js - f_ref * (dlam_r * lam_t + lam_r * dlam_t) / Js ** 2
    x = result.face_x_nm
    f_sp = result.face_f_mpa
    # s = (xi - x_k) / (x_k+1 - x_k), and x moves with c by u_r: ds/dc (s is clipped only
    # outside [x_0, x_end], where the derivative is 0)
    k, s = _interp_weights(xi, x)
    dxk = (x[k + 1] - x[k])[:, None]
    s = s[:, None]
    ds = (-dur_c[k] - s * (dur_c[k + 1] - dur_c[k])) / dxk
    dfi = (1 - s) * df_sp[k] + s * df_sp[k + 1] + (f_sp[k + 1] - f_sp[k])[:, None] * ds
    dfi[(xi > x[-1]) | (xi < x[0])] = 0.0
    return dfi


def traction_sensitivity(body: GrowthBody, recovery: FaceRecovery, result: GrowthResult,
                         basis: list[Profile], frame: str = "spatial", with_face: bool = False,
                         newton_tangent: bool = False
                         ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """d f_sim(x_i)/d c_j at the converged state of ``result`` (loaded into ``body`` first).

    Parameters
    ----------
    body, recovery : the model's body and face recovery, with ``result``'s state loaded.
    result : the state to differentiate at (its r_nm is the output grid).
    basis : functions phi_j(R) of the reference radius, nm (of the membrane position x in
        the membrane frame).
    frame : "spatial" (d result.f_sim_mpa / dc at fixed x_i = r_nm, including the face
        sliding; points beyond the network edge get 0) or "reference" (d f_sim_ref_mpa / dc).
    with_face : also return d face_x_nm / dc, shape (len(face_R_nm), len(basis)); its last
        row moves the network edge x(R_A); zeros in the linear mode.
    newton_tangent : where Newton has just converged to this state, use the tangent it last
        factorised (at its previous iterate) instead of factorising again: derivatives good to
        Newton's last correction, for a Gauss-Newton step (docs/growth.md "Sensitivities").

    Returns
    -------
    ndarray or tuple of ndarray
        d f_sim / dc, shape (len(r_nm), len(basis)); with ``with_face`` also d face_x_nm / dc.
    """
    if frame not in ("spatial", "reference"):
        raise ValueError(f"frame={frame!r}: use 'spatial' or 'reference'")
    with body.threads():
        if not (newton_tangent and body.factorised_near_here()) and not body.ensure_factorised():
            raise GrowthConvergenceError("singular tangent at the given state", result)
        # every right-hand side at once: dr/dq (one mixed-form assembly) times the basis
        at = None if body.frame is None else body.frame.positions(body.u_np)
        phi = np.column_stack([body.eval_profile(b, f"basis[{j}]", at)
                               for j, b in enumerate(basis)])
        rhs = np.asarray(body.dresidual_matrix() @ phi)
        du_dc = -body.solve_tangent(rhs)  # one factorisation, a block back-solve
        # the reaction derivative K du/dc + dr/dc at the face dofs, then every column's face
        # fields: sparse products with the discretisation's face sampling matrices
        react = recovery.reaction_rows() @ du_dc + rhs[recovery.face_dofs]
        if body.q_slope is not None:
            react = react + body.growth_coupling(du_dc)[recovery.face_dofs]
        _, df_ref, dur_c, ddur_c = recovery.face_fields(du_dc, react)
        if frame == "spatial":
            stretches = recovery.stretches(*recovery.displacement_samples(body.u_np))
            out = _spatial_derivative(body, recovery, result, df_ref, dur_c, ddur_c, stretches)
        else:
            out = _interp_columns(result.r_nm, recovery.R, df_ref)
            out[result.r_nm > body.face_length_nm] = 0.0
    if not with_face:
        return out
    return out, (np.zeros_like(dur_c) if body.options.linear else dur_c)
