"""Sensitivity of the membrane traction to the growth field (docs/growth.md "Sensitivities").

For q = sum_j c_j phi_j(R): du/dc_j = -K^-1 dr/dq phi_j. dr/dq (closed-form dP/dG of the same
energy, ``material.fung_stress_and_tangent``) is assembled once per state as a sparse
ndof x n_ip matrix (``GrowthBody.dresidual_matrix``), so all right-hand sides are one sparse
product with the basis at the integration points; one factorisation of the tangent serves all
back-solves (forward sensitivities: n_basis solves, where an adjoint would need one per output
point, ~25x more here); the reaction derivative K du/dc_j + dr/dq phi_j gives
d f_ref / dc_j, and the spatial frame adds the stretch and the sliding of the face.
"""

from __future__ import annotations

from collections.abc import Callable

import ngsolve as ngs
import numpy as np

from endoforce.actin.body import GrowthBody
from endoforce.actin.result import GrowthConvergenceError, GrowthResult
from endoforce.actin.traction import FaceRecovery

Profile = Callable[[np.ndarray], np.ndarray]


def _spatial_derivative(body: GrowthBody, recovery: FaceRecovery, result: GrowthResult,
                        dgf: ngs.GridFunction, dreact: np.ndarray,
                        stretches: tuple[np.ndarray, np.ndarray]
                        ) -> tuple[np.ndarray, np.ndarray]:
    """(d f_sim(x_i)/dc at fixed grid points x_i = result.r_nm, d u_r/dc at the face samples):
    the exact derivative of the forward map f_i = interp(x_i; x_k(c), f_sp_k(c)) (the face
    slides with c); ``stretches``: (lambda_r, lambda_theta) of the state at the face samples."""
    _, df_ref, dur_c, ddur_c = recovery.face_fields(dgf, dreact)
    R = recovery.R
    if body.options.linear:
        return np.interp(result.r_nm, R, df_ref, right=0.0) * (result.r_nm <= R[-1]), dur_c
    lam_r, lam_t = stretches
    safe_R = np.where(R > 0, R, 1.0)
    dlam_r = ddur_c
    dlam_t = np.where(R > 0, dur_c / safe_R, ddur_c)
    Js = lam_r * lam_t
    f_ref = result.face_f_ref_mpa
    df_sp = df_ref / Js - f_ref * (dlam_r * lam_t + lam_r * dlam_t) / Js ** 2
    x = result.face_x_nm
    f_sp = result.face_f_mpa
    xi = result.r_nm
    k = np.clip(np.searchsorted(x, xi, side="right") - 1, 0, len(x) - 2)
    dxk = x[k + 1] - x[k]
    s = (xi - x[k]) / dxk
    ds = (-dur_c[k] * dxk - (xi - x[k]) * (dur_c[k + 1] - dur_c[k])) / dxk ** 2
    dfi = (1 - s) * df_sp[k] + s * df_sp[k + 1] + (f_sp[k + 1] - f_sp[k]) * ds
    dfi[(xi > x[-1]) | (xi < x[0])] = 0.0
    return dfi, dur_c


def traction_sensitivity(body: GrowthBody, recovery: FaceRecovery, result: GrowthResult,
                         basis: list[Profile], frame: str = "spatial", with_face: bool = False,
                         newton_tangent: bool = False
                         ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """d f_sim(x_i)/d c_j at the converged state of ``result`` (loaded into ``body`` first).

    Parameters
    ----------
    body, recovery : the model's body and face recovery, with ``result``'s state loaded.
    result : the state to differentiate at (its r_nm is the output grid).
    basis : functions phi_j(R) of the reference radius, nm.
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
        body.assemble_residual()
        if not (newton_tangent and body.factorised_near_here()) and not body.ensure_factorised():
            raise GrowthConvergenceError("singular tangent at the given state", result)
        # every right-hand side at once: dr/dq (one mixed-form assembly) times the basis
        phi = np.column_stack([body.eval_profile(b, f"basis[{j}]") for j, b in enumerate(basis)])
        rhs = np.asarray(body.dresidual_matrix() @ phi)
        du_dc = -body.solve_tangent_many(rhs)  # one factorisation, a block back-solve
        dR = body.u.vec.CreateVector()
        dgf = ngs.GridFunction(body.V)
        out = np.zeros((len(result.r_nm), len(basis)))
        dx_face = np.zeros((len(recovery.R), len(basis)))
        # the state's face stretches: the same for every column
        vals = np.asarray(ngs.CF((body.u[0], ngs.Grad(body.u)[0, 0]))(recovery.pts))
        stretches = recovery.stretches(vals[:, 0], vals[:, 1])
        for j in range(len(basis)):
            dgf.vec.FV().NumPy()[:] = du_dc[:, j]
            dR.data = body.tangent.mat * dgf.vec
            react = dR.FV().NumPy()[recovery.face_dofs] + rhs[recovery.face_dofs, j]
            if frame == "spatial":
                out[:, j], dur_c = _spatial_derivative(body, recovery, result, dgf, react,
                                                       stretches)
                if with_face and not body.options.linear:
                    dx_face[:, j] = dur_c
            else:
                if with_face and not body.options.linear:
                    dx_face[:, j] = np.asarray(dgf(recovery.pts))[:, 0]
                _, df_ref, _, _ = recovery.face_fields(dgf, react)
                col = np.interp(result.r_nm, recovery.R, df_ref)
                col[result.r_nm > body.face_length_nm] = 0.0
                out[:, j] = col
    return (out, dx_face) if with_face else out
