"""Axisymmetric membrane shapes w(r) (docs/model.md §2): the fitted Gaussian and the psi(s) odd
polynomial, behind one interface (``shape(r)``, ``shape.derivative(r, order)``).

z is positive toward the cell wall; the dimple has w <= 0 (docs/model.md §0).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from endoforce.params import Params

#: Odd powers of the psi(s) polynomial (docs/model.md §2 step 5: k = 1, 3, .., 11).
PSI_POWERS = (1, 3, 5, 7, 9, 11)


@dataclass(frozen=True)
class GaussianShape:
    """w(r) = -A exp(-beta r^2) (docs/model.md §2 step 4, offset B dropped)."""

    A_nm: float
    beta_per_nm2: float

    @classmethod
    def from_params(cls, params: Params) -> GaussianShape:
        return cls(params.A, params.beta)

    def __call__(self, r_nm: np.ndarray) -> np.ndarray:
        return self.derivative(r_nm, 0)

    def derivative(self, r_nm: np.ndarray, order: int) -> np.ndarray:
        """d^n w / dr^n, exact, n = 0..4."""
        r = np.asarray(r_nm, dtype=float)
        b = self.beta_per_nm2
        e = -self.A_nm * np.exp(-b * r * r)
        x = b * r * r
        poly = {
            0: 1.0,
            1: -2 * b * r,
            2: b * (4 * x - 2),
            3: b * b * r * (12 - 8 * x),
            4: b * b * (16 * x * x - 48 * x + 12),
        }
        if order not in poly:
            raise ValueError(f"derivative order {order} not in 0..4")
        return e * poly[order]


@dataclass(frozen=True)
class PsiPolynomial:
    """psi(s) = sum_k c_k s^k over odd k (docs/model.md §2 step 5) and its back-transform.

    psi and psi'' vanish at s = 0 by construction. Valid on 0 <= s <= s_max_nm only.
    """

    coefficients: tuple[float, ...]  # c_1, c_3, ..., c_11 in powers of (s / s_scale)
    s_scale_nm: float
    s_max_nm: float

    def psi(self, s_nm: np.ndarray, order: int = 0) -> np.ndarray:
        x = np.asarray(s_nm, float) / self.s_scale_nm
        poly = np.polynomial.Polynomial(self._dense())
        return poly.deriv(order)(x) / self.s_scale_nm**order if order else poly(x)

    def _dense(self) -> np.ndarray:
        dense = np.zeros(max(PSI_POWERS) + 1)
        dense[list(PSI_POWERS)] = self.coefficients
        return dense

    def back_transform(self, n: int = 2001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s, r(s) = int cos psi ds, w(s) = w0 + int sin psi ds with w0 chosen so w -> 0 at the
        end is not assumed: w is returned relative to w(0) = 0."""
        # scipy is imported on use: the figures are drawn without it
        from scipy.integrate import cumulative_trapezoid

        s = np.linspace(0.0, self.s_max_nm, n)
        p = self.psi(s)
        return s, cumulative_trapezoid(np.cos(p), s, initial=0.0), \
            cumulative_trapezoid(np.sin(p), s, initial=0.0)


def fit_psi_polynomial(r_nm: np.ndarray, w_nm: np.ndarray,
                       r_fit_max_nm: float | None = None) -> PsiPolynomial:
    """Fit psi(s) = arctan(dw/dr) with the odd polynomial by constrained least squares.

    The constraint (equality, solved through the KKT system) makes the polynomial's total
    depth int_0^s_max sin(psi) ds match the data's to first order in the fit: the back-transform
    then lands on the data's end height, which unconstrained fits miss at the data's edge.
    """
    # scipy is imported on use: the figures are drawn without it
    from scipy.integrate import cumulative_trapezoid
    from scipy.interpolate import CubicSpline

    r = np.asarray(r_nm, float)
    w = np.asarray(w_nm, float)
    if r_fit_max_nm is not None:
        keep = r <= r_fit_max_nm + 1e-9
        r, w = r[keep], w[keep]
    spline = CubicSpline(r, w)
    dw = spline(r, 1)
    s = cumulative_trapezoid(np.sqrt(1 + dw * dw), r, initial=0.0)
    psi = np.arctan(dw)
    scale = float(s[-1])
    x = s / scale
    M = np.column_stack([x**k for k in PSI_POWERS])
    # Linearised depth constraint: sin(psi) ~ psi, int psi ds = sum c_k scale x^(k+1)/(k+1).
    C = np.array([[scale / (k + 1) for k in PSI_POWERS]])
    d = np.array([np.trapezoid(psi, s)])
    n = len(PSI_POWERS)
    kkt = np.block([[M.T @ M, C.T], [C, np.zeros((1, 1))]])
    rhs = np.concatenate([M.T @ psi, d])
    sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    return PsiPolynomial(tuple(float(c) for c in sol[:n]), scale, scale)


@dataclass(frozen=True)
class PsiPolynomialShape:
    """w(r) from a psi(s) polynomial, as a Shape for the membrane forces (docs/model.md §3's
    alternative); outside the fitted range it falls back on ``outside`` (the Gaussian)."""

    poly: PsiPolynomial
    outside: GaussianShape
    w_offset_nm: float

    @property
    def valid_max_nm(self) -> float:
        """Largest r covered by the polynomial's back-transform."""
        return float(self._tables[1][-1])

    @property
    def curve_nm(self) -> tuple[np.ndarray, np.ndarray]:
        """(r, w) of the back-transform on its own arc-length grid, nm: the curve the profile
        figure draws beside the Gaussian."""
        _, r, w = self._tables
        return r, w

    @cached_property
    def _tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Back-transform s, r(s), w(s), computed once (every derivative call reads it)."""
        s, r, w = self.poly.back_transform()
        return s, r, w + self.w_offset_nm

    def __call__(self, r_nm: np.ndarray) -> np.ndarray:
        return self.derivative(r_nm, 0)

    def derivative(self, r_nm: np.ndarray, order: int) -> np.ndarray:
        r = np.abs(np.asarray(r_nm, float))
        s_tab, r_tab, w_tab = self._tables
        inside = r <= r_tab[-1]
        out = np.asarray(self.outside.derivative(r, order), float).copy()
        s = np.interp(r[inside], r_tab, s_tab)
        psi = self.poly.psi(s)
        if order == 0:
            out[inside] = np.interp(r[inside], r_tab, w_tab)
        elif order == 1:
            out[inside] = np.tan(psi)
        elif order in (2, 3, 4):
            out[inside] = _graph_derivative(order, psi, *(self.poly.psi(s, k) for k in (1, 2, 3)))
        else:
            raise ValueError("PsiPolynomialShape provides derivatives of order 0..4")
        return out


def _graph_derivative(order: int, psi: np.ndarray, psi_s: np.ndarray, psi_ss: np.ndarray,
                      psi_sss: np.ndarray) -> np.ndarray:
    """The r-derivative of order 2, 3 or 4 of the graph w(r) whose tangent angle is psi(s), by
    the chain rule d/dr = sec(psi) d/ds from w_r = tan psi (primes are d/ds):
    w_rr = psi' sec^3, w_rrr = sec^4 (psi'' + 3 psi'^2 tan),
    w_rrrr = sec^5 [psi''' + 10 psi' psi'' tan + psi'^3 (12 tan^2 + 3 sec^2)]."""
    sec, tan = 1.0 / np.cos(psi), np.tan(psi)
    if order == 2:
        return psi_s * sec**3
    if order == 3:
        return sec**4 * (psi_ss + 3.0 * psi_s**2 * tan)
    return sec**5 * (psi_sss + 10.0 * psi_s * psi_ss * tan
                     + psi_s**3 * (12.0 * tan**2 + 3.0 * sec**2))
