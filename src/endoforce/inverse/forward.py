"""What the inversion needs from a forward growth model, independent of how it is solved.

The solvers of this package see a forward model only through :class:`ForwardModel`: grow a
normalised profile g(R) along q = t g until a :class:`~endoforce.actin.options.Stop` (the paper's
runs, the regrowth check of docs/model.md §8), solve at a fixed growth field
q(R) = sum_j c_j phi_j(R) from a warm start, and the Jacobian d f_sim(x_i) / d c_j in the spatial
frame. Every evaluation is a :class:`~endoforce.actin.result.GrowthResult` on the inversion grid
(``q_on_r`` and, for fixed-q solves, ``coeffs`` set). :mod:`endoforce.inverse.fe` adapts the
finite-element :class:`endoforce.actin.forward.GrowthModel`; tests use cheap linear fakes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.interpolate import BSpline
from scipy.optimize import nnls

from endoforce.actin.options import Stop
from endoforce.actin.result import GrowthResult


class ForwardModel(Protocol):
    """Forward growth model seen by the solvers (see module docstring)."""

    r_nm: np.ndarray
    basis: GrowthBasis

    def grow(self, g: np.ndarray | Callable[[np.ndarray], np.ndarray], stop: Stop
             ) -> GrowthResult:
        """Grow q = t g (g on r_nm or a function of the reference radius) from t = 0 until
        ``stop``."""

    def solve_coeffs(self, coeffs: np.ndarray, initial: GrowthResult | None = None
                     ) -> GrowthResult:
        """Solve at q = sum_j coeffs_j phi_j(R), starting from ``initial`` if given."""

    def jacobian(self, state: GrowthResult) -> np.ndarray:
        """d f_sim_mpa / d coeffs at ``state``: (len(r_nm), n_basis), spatial frame.

        A model may also offer ``jacobian_and_edge(state) -> (J, d x_edge / d coeffs)`` (the
        sliding of the network edge); the Gauss-Newton fit then counts the uncovered strip.
        """


def as_function(g: Callable[[np.ndarray], np.ndarray] | np.ndarray, r_nm: np.ndarray
                ) -> Callable[[np.ndarray], np.ndarray]:
    """A growth profile as a function of the radius: ``g`` itself when callable, else its
    values on ``r_nm`` interpolated linearly."""
    if callable(g):
        return g
    g_arr = np.asarray(g, dtype=float)
    return lambda x: np.interp(x, r_nm, g_arr)


class ForwardFailure(RuntimeError):
    """A forward solve did not converge (Newton failed or an element inverted).

    ``last`` is the last converged state on the way, if the model reports one.
    """

    def __init__(self, message: str, last: GrowthResult | None = None) -> None:
        super().__init__(message)
        self.last = last


@dataclass(frozen=True)
class GrowthBasis:
    """Cubic B-splines on [0, R_max] with clamped knots: q(R) = sum_j c_j phi_j(R).

    Non-negative coefficients give q >= 0 (docs/model.md §8: growth is non-negative); the spline is
    C2, so the growth field has no kinks for the FE model to resolve.
    """

    knots_nm: np.ndarray
    degree: int = 3

    @classmethod
    def uniform(cls, r_max_nm: float, n_basis: int, degree: int = 3) -> GrowthBasis:
        n_interior = n_basis - degree - 1
        if n_interior < 0:
            raise ValueError(f"n_basis={n_basis} is below degree + 1 = {degree + 1}")
        inner = np.linspace(0.0, r_max_nm, n_interior + 2)
        knots = np.r_[np.zeros(degree), inner, np.full(degree, r_max_nm)]
        return cls(knots_nm=knots, degree=degree)

    @property
    def n(self) -> int:
        return len(self.knots_nm) - self.degree - 1

    def matrix(self, R_nm: np.ndarray) -> np.ndarray:
        """Design matrix phi_j(R_i), shape (len(R), n); R clipped into the knot span."""
        R = np.clip(np.asarray(R_nm, dtype=float), self.knots_nm[0], self.knots_nm[-1])
        return BSpline.design_matrix(R, self.knots_nm, self.degree).toarray()

    def derivative_matrix(self, R_nm: np.ndarray) -> np.ndarray:
        """d phi_j / dR at R_i, shape (len(R), n); 0 outside the knot span (where
        :meth:`matrix` clips, the basis is constant)."""
        R = np.asarray(R_nm, dtype=float)
        inside = (R >= self.knots_nm[0]) & (R <= self.knots_nm[-1])
        spline = BSpline(self.knots_nm, np.eye(self.n), self.degree).derivative()
        return spline(np.clip(R, self.knots_nm[0], self.knots_nm[-1])) * inside[:, None]

    def __call__(self, R_nm: np.ndarray) -> np.ndarray:
        return self.matrix(R_nm)

    def evaluate(self, coeffs: np.ndarray, R_nm: np.ndarray) -> np.ndarray:
        return self.matrix(R_nm) @ np.asarray(coeffs, dtype=float)

    def project_nonnegative(self, R_nm: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Non-negative least-squares coefficients of q(R) (q >= 0 start values)."""
        coeffs, _ = nnls(self.matrix(R_nm), np.asarray(q, dtype=float))
        return coeffs
