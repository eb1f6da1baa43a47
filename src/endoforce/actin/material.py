"""Fung hyperelastic actin network with multiplicative growth (docs/model.md §7): NGSolve CFs
and the same closed forms on numpy arrays.

The axisymmetric deformation gradient in (r, theta, z) is

    F = [[1 + du_r/dR, 0, du_r/dZ], [0, 1 + u_r/R, 0], [du_z/dR, 0, 1 + du_z/dZ]],

stored as the 5-vector ``f = (F_rr, F_rz, F_zr, F_zz, F_tt)``. Growth is G = diag(1, 1, G_zz), so
F_e = F G^-1 divides the z column by G_zz: ``fe = D f`` with D = diag(1, 1/G, 1, 1/G, 1). The energy
per reference volume is Psi(f, G) = det(G) W(F_e) = G W(D f) with the slightly compressible Fung law

    W = (K_A/2)(1 - J_e)^2 + (mu_A/(2 alpha)) [exp(alpha (J_e^(-2/3) I_1 - 3)) - 1].

Its first and second derivatives in f (first Piola stress P and tangent A) and the derivative
of P in G (for parameter sensitivities) are written in closed form here. NGSolve's ``Variation``
of the same energy gives the same residual and tangent by automatic differentiation (the tests
check both against it and against finite differences); the closed forms, evaluated once per
integration point (``CacheCF``), assemble faster and give dP/dG, which ``Variation`` does not.

The linear-elastic mode (the paper's "linear strains" runs) uses the small-strain energy
W_lin = (K_A/2) tr(eps_e)^2 + mu_A |dev eps_e|^2 with eps_e = eps(u) - diag(0, 0, G_zz - 1), the
linearisation of the Fung law about the undeformed state (same K_A and mu_A).

The CF functions import NGSolve when called: the numpy forms (``fung_arrays``,
``linear_arrays``, ``strain_measures``) serve a body that solves without NGSolve (``body.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import ngsolve as ngs

#: Index of each component in the 5-vector f = (F_rr, F_rz, F_zr, F_zz, F_tt).
RR, RZ, ZR, ZZ, TT = range(5)
#: The identity in that storage: F = IDENTITY + h (``displacement_gradient``).
IDENTITY = (1.0, 0.0, 0.0, 1.0, 1.0)


@dataclass(frozen=True)
class FungMaterial:
    """Moduli of the Fung law (docs/model.md §1 and §7): K_A, mu_A in MPa, alpha dimensionless."""

    K_mpa: float
    mu_mpa: float
    alpha: float


def displacement_gradient(w: ngs.CoefficientFunction, r: ngs.CoefficientFunction
                          ) -> ngs.CoefficientFunction:
    """h = (du_r/dR, du_r/dZ, du_z/dR, du_z/dZ, u_r/R) of a (trial, test or grid) function w.

    F = I + h in the 5-vector storage. u_r/R is only evaluated at interior integration points
    (never on the axis R = 0, where it is 0/0).
    """
    import ngsolve as ngs

    g = ngs.Grad(w)
    return ngs.CF((g[0, 0], g[0, 1], g[1, 0], g[1, 1], w[0] / r))


def _jacobian_parts(fe: ngs.CoefficientFunction):
    """J = (F_rr F_zz - F_rz F_zr) F_tt, its gradient dJ and Hessian d2J in fe (5-vectors)."""
    import ngsolve as ngs

    a, b, c, d, t = (fe[i] for i in range(5))
    j2 = a * d - b * c
    J = j2 * t
    dJ = ngs.CF((d * t, -c * t, -b * t, a * t, j2))
    z = ngs.CF(0.0)
    d2J = ngs.CF((z, z, z, t, d,
                  z, z, -t, z, -c,
                  z, -t, z, z, -b,
                  t, z, z, z, a,
                  d, -c, -b, a, z), dims=(5, 5))
    return J, dJ, d2J


def fung_energy_density(f: ngs.CoefficientFunction, G: ngs.CoefficientFunction,
                        mat: FungMaterial) -> ngs.CoefficientFunction:
    """Psi = G W(F_e) per reference volume (docs/model.md §7), MPa."""
    import ngsolve as ngs

    fe = ngs.CF((f[RR], f[RZ] / G, f[ZR], f[ZZ] / G, f[TT]))
    J, _, _ = _jacobian_parts(fe)
    I1 = ngs.InnerProduct(fe, fe)
    Ibar = J ** (-2.0 / 3.0) * I1
    W = (mat.K_mpa / 2) * (1 - J) ** 2 + mat.mu_mpa / (2 * mat.alpha) * (
        ngs.exp(mat.alpha * (Ibar - 3)) - 1)
    return G * W


def fung_stress_and_tangent(f: ngs.CoefficientFunction, G: ngs.CoefficientFunction,
                            mat: FungMaterial):
    """P = dPsi/df, A = d2Psi/df2 and dP/dG of Psi(f, G) = G W(D f), closed form.

    With fe = D f, psi' and psi'' the derivatives of W in fe:
    P = G D psi',  A = G D psi'' D,  dP/dG = D psi' + G D' psi' + G D psi'' D' f,
    D' = dD/dG = diag(0, -1/G^2, 0, -1/G^2, 0).
    """
    import ngsolve as ngs

    K, mu, al = mat.K_mpa, mat.mu_mpa, mat.alpha
    iG = 1 / G
    Dv = ngs.CF((1.0, iG, 1.0, iG, 1.0))
    D = ngs.CF((1.0, 0, 0, 0, 0, 0, iG, 0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 0, iG, 0, 0, 0, 0, 0, 1.0),
               dims=(5, 5))
    dD = ngs.CF((0, 0, 0, 0, 0, 0, -iG * iG, 0, 0, 0, 0, 0, 0, 0, 0,
                 0, 0, 0, -iG * iG, 0, 0, 0, 0, 0, 0), dims=(5, 5))
    fe = ngs.CF((f[RR], f[RZ] * iG, f[ZR], f[ZZ] * iG, f[TT]))
    J, dJ, d2J = _jacobian_parts(fe)
    I1 = ngs.InnerProduct(fe, fe)
    dI1 = 2 * fe
    Jm23 = J ** (-2.0 / 3.0)
    Jm53 = Jm23 / J
    Ibar = Jm23 * I1
    dIbar = Jm23 * dI1 - (2.0 / 3.0) * Jm53 * I1 * dJ
    e = ngs.exp(al * (Ibar - 3))
    eye = ngs.Id(5)
    d2Ibar = (Jm23 * 2 * eye
              - (2.0 / 3.0) * Jm53 * (ngs.OuterProduct(dI1, dJ) + ngs.OuterProduct(dJ, dI1))
              + (10.0 / 9.0) * Jm53 / J * I1 * ngs.OuterProduct(dJ, dJ)
              - (2.0 / 3.0) * Jm53 * I1 * d2J)
    dpsi = -K * (1 - J) * dJ + (mu / 2) * e * dIbar
    d2psi = (K * ngs.OuterProduct(dJ, dJ) - K * (1 - J) * d2J
             + (mu / 2) * e * (al * ngs.OuterProduct(dIbar, dIbar) + d2Ibar))
    P = G * ngs.CF(tuple(Dv[i] * dpsi[i] for i in range(5)))
    A = G * (D * d2psi * D)
    dP_dG = P * iG + G * (dD * dpsi) + G * (D * (d2psi * (dD * f)))
    return P, A, dP_dG


def _outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., :, None] * b[..., None, :]


def fung_arrays(f: np.ndarray, G: np.ndarray, mat: FungMaterial, *, derivatives: int = 2,
                tangent: bool = True, growth: bool = True) -> tuple[np.ndarray | None, ...]:
    """The closed forms of :func:`fung_energy_density` and :func:`fung_stress_and_tangent` on
    arrays of points: (Psi (n,), P (n, 5), A (n, 5, 5), dP/dG (n, 5)) from f (n, 5), G (n,).

    The same formulas as the CFs, written for numpy so that ``actin.assembly`` evaluates them
    at all integration points at once; ``derivatives`` 0 returns (Psi,), 1 (Psi, P); with 2,
    ``tangent=False`` or ``growth=False`` skips A or dP/dG (None in their place). The tests
    check both forms against each other to round-off.
    """
    K, mu, al = mat.K_mpa, mat.mu_mpa, mat.alpha
    iG = 1.0 / G
    Dv = np.ones_like(f)
    Dv[:, RZ] = Dv[:, ZZ] = iG
    fe = f * Dv
    a, b, c, d, t = fe.T
    j2 = a * d - b * c
    J = j2 * t
    dJ = np.stack([d * t, -c * t, -b * t, a * t, j2], axis=1)
    I1 = np.einsum("ni,ni->n", fe, fe)
    Jm23 = J ** (-2.0 / 3.0)
    Jm53 = Jm23 / J
    Ibar = Jm23 * I1
    dIbar = Jm23[:, None] * 2 * fe - ((2.0 / 3.0) * Jm53 * I1)[:, None] * dJ
    e = np.exp(al * (Ibar - 3))
    psi = G * ((K / 2) * (1 - J) ** 2 + mu / (2 * al) * (e - 1))
    if derivatives == 0:
        return (psi,)
    dpsi = (-K * (1 - J))[:, None] * dJ + (mu / 2 * e)[:, None] * dIbar
    P = G[:, None] * Dv * dpsi
    if derivatives == 1:
        return psi, P
    # psi'' = c1 dJ dJ + c3 dIbar dIbar + c5 (fe dJ + dJ fe) + c4 I + c2 d2J (the terms of
    # d2Ibar collected), and A = G D psi'' D with D folded into the vectors
    me = mu / 2 * e
    c1 = K + me * (10.0 / 9.0) * Jm53 / J * I1
    c2 = -K * (1 - J) - me * (2.0 / 3.0) * Jm53 * I1
    c3 = me * al
    c4 = me * 2 * Jm23
    c5 = -me * (4.0 / 3.0) * Jm53
    # d2J: its six symmetric pairs (i, j) with their entries
    pairs = (((RR, ZZ), t), ((RR, TT), d), ((RZ, ZR), -t), ((RZ, TT), -c), ((ZR, TT), -b),
             ((ZZ, TT), a))
    A = dP_dG = None
    if tangent:
        x, y, z = Dv * dJ, Dv * dIbar, Dv * fe
        A = _outer(x * (G * c1)[:, None], x)
        A += _outer(y * (G * c3)[:, None], y)
        zx = _outer(z * (G * c5)[:, None], x)
        A += zx
        A += zx.transpose(0, 2, 1)
        diag = np.arange(5)
        A[:, diag, diag] += (G * c4)[:, None] * Dv * Dv
        for (i, j), v in pairs:
            A[:, i, j] += G * c2 * v * Dv[:, i] * Dv[:, j]
            A[:, j, i] = A[:, i, j]
    if growth:
        w = np.zeros_like(f)  # dD/dG f: D' = -1/G^2 on the z column
        w[:, RZ], w[:, ZZ] = -f[:, RZ] * iG * iG, -f[:, ZZ] * iG * iG
        d2psi_w = (dJ * (c1 * np.einsum("ni,ni->n", dJ, w))[:, None]
                   + dIbar * (c3 * np.einsum("ni,ni->n", dIbar, w))[:, None]
                   + c5[:, None] * (fe * np.einsum("ni,ni->n", dJ, w)[:, None]
                                    + dJ * np.einsum("ni,ni->n", fe, w)[:, None])
                   + c4[:, None] * w)
        for (i, j), v in pairs:
            d2psi_w[:, i] += c2 * v * w[:, j]
            d2psi_w[:, j] += c2 * v * w[:, i]
        dDv = np.zeros_like(f)
        dDv[:, RZ] = dDv[:, ZZ] = -iG * iG
        dP_dG = P * iG[:, None] + G[:, None] * (dDv * dpsi + Dv * d2psi_w)
    return psi, P, A, dP_dG


def _linear_moduli(mat: FungMaterial) -> np.ndarray:
    """Small-strain stiffness C (5x5) acting on the strain-like 5-vector of displacement gradients.

    Cauchy stress sigma = K tr(eps) I + 2 mu dev(eps); the work conjugate of
    h = (u_r,R, u_r,Z, u_z,R, u_z,Z, u_r/R) is (s_rr, s_rz, s_rz, s_zz, s_tt).
    """
    K, mu = mat.K_mpa, mat.mu_mpa
    lam = K - 2.0 * mu / 3.0
    C = np.zeros((5, 5))
    for i in (RR, ZZ, TT):
        for j in (RR, ZZ, TT):
            C[i, j] = lam + (2 * mu if i == j else 0.0)
    # eps_rz = (h_rz + h_zr)/2 enters the energy as 2 mu eps_rz^2 = mu (h_rz + h_zr)^2 / 2
    C[RZ, RZ] = C[RZ, ZR] = C[ZR, RZ] = C[ZR, ZR] = mu
    return C


def linear_stress_and_tangent(h: ngs.CoefficientFunction, growth: ngs.CoefficientFunction,
                              mat: FungMaterial):
    """Small-strain counterparts: energy, P = C (h - g e_zz), A = C, dP/dg = -C e_zz.

    ``growth`` is G_zz - 1, the growth eigenstrain in z.
    """
    import ngsolve as ngs

    C = _linear_moduli(mat)
    Ccf = ngs.CF(tuple(C.ravel()), dims=(5, 5))
    col = ngs.CF(tuple(C[:, ZZ]))
    he = h - growth * ngs.CF((0.0, 0.0, 0.0, 1.0, 0.0))
    P = Ccf * he
    energy = 0.5 * ngs.InnerProduct(P, he)
    return energy, P, Ccf, -1.0 * col


def linear_arrays(h: np.ndarray, growth: np.ndarray, mat: FungMaterial
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`linear_stress_and_tangent` on arrays of points: (energy (n,), P (n, 5),
    A (n, 5, 5), dP/dg (n, 5)) from h (n, 5) and the growth eigenstrain (n,)."""
    C = _linear_moduli(mat)
    he = h.copy()
    he[:, ZZ] -= growth
    P = he @ C
    n = len(h)
    return (0.5 * np.einsum("ni,ni->n", P, he), P, np.broadcast_to(C, (n, 5, 5)),
            np.broadcast_to(-C[:, ZZ], (n, 5)))


def fung_cauchy_stress_diag(lam_r: float, lam_t: float, lam_z_e: float, mat: FungMaterial
                            ) -> np.ndarray:
    """Cauchy stress (s_rr, s_tt, s_zz), MPa, of the Fung law for a diagonal F_e (numpy, exact).

    sigma = (1/J) dW/dF_e F_e^T; for F_e = diag(l1, l2, l3):
    sigma_ii = -K (1 - J) + (mu/J) e J^(-2/3) (l_i^2 - I_1/3),  e = exp(alpha (Ibar - 3)).
    """
    lam = np.array([lam_r, lam_t, lam_z_e], dtype=float)
    J = float(np.prod(lam))
    I1 = float(np.sum(lam ** 2))
    Ibar = J ** (-2.0 / 3.0) * I1
    e = np.exp(mat.alpha * (Ibar - 3.0))
    return -mat.K_mpa * (1 - J) + mat.mu_mpa / J * e * J ** (-2.0 / 3.0) * (lam ** 2 - I1 / 3.0)


def confined_block_stress(G_zz: float, mat: FungMaterial) -> tuple[float, float]:
    """Exact homogeneous state of a block grown by G_zz between two frictionless plates.

    F = diag(lam, lam, 1), F_e = diag(lam, lam, 1/G_zz), lam from sigma_rr = 0. Returns
    (lam, sigma_zz in MPa): the homogeneous-patch reference of the tests.
    """
    def srr(lam: float) -> float:
        return float(fung_cauchy_stress_diag(lam, lam, 1.0 / G_zz, mat)[0])

    from scipy.optimize import brentq

    lam = brentq(srr, 0.2, 5.0, xtol=1e-14)
    return lam, float(fung_cauchy_stress_diag(lam, lam, 1.0 / G_zz, mat)[2])


def strain_measures(h, Fe, growth, sqrt, select):
    """(J_e, max principal elastic strain) at a point, from h (linear mode: small strain of
    u minus the growth eigenstrain) or from F_e (Green-Lagrange strain of F_e). Generic in its
    algebra: NGSolve CFs or numpy arrays of the integration points (components first), with
    ``sqrt`` and ``select(x, above, below)`` (``above`` where x > 0) of that algebra."""
    if Fe is None:
        err, erz, ezz, ett = h[0], (h[1] + h[2]) / 2, h[3] - growth, h[4]
        Je = 1 + err + ezz + ett
    else:
        a, b, c, d, t = (Fe[i] for i in range(5))
        Je = (a * d - b * c) * t
        err = (a * a + c * c - 1) / 2
        ezz = (b * b + d * d - 1) / 2
        erz = (a * b + c * d) / 2
        ett = (t * t - 1) / 2
    mean = (err + ezz) / 2
    rad = sqrt(((err - ezz) / 2) ** 2 + erz * erz)
    return Je, select(sqrt(ett * ett) - sqrt(mean * mean) - rad, sqrt(ett * ett),
                      sqrt(mean * mean) + rad)


__all__ = [
    "IDENTITY", "FungMaterial", "confined_block_stress", "displacement_gradient",
    "fung_arrays", "fung_cauchy_stress_diag", "fung_energy_density", "fung_stress_and_tangent",
    "linear_arrays", "linear_stress_and_tangent", "strain_measures",
]
