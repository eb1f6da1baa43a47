"""Where the pull's edge is not resolved (docs/model.md §12.7, "The pull's edge"): the push
lobe a smoothing fit puts just past the edge of a pull, and the pull net of it.

A roughness penalty on psi''' (the force's leading term) cannot follow a force that stops
sharply. Smoothed, the edge of a pull rings: the fitted force pulls on past the true edge,
then pushes over a lobe, then turns back. F_A, the integral of the pull up to the first
crossing x1, takes the overshoot in (the cumulative force of a smoothed plateau overshoots it,
as a smoothed step does); the cumulative force at the end of the push lobe, x2, falls below the
plateau. So where the fitted force pushes just past x1 over a lobe no wider than the one the
fit's own smoothing puts after a sharp edge at x1, the data cannot tell that push from the
pull's edge, and the pull lies between the two: F_A at x1 above, the pull net of the lobe,
F(x2), below.

The fit's own response to a sharp edge is computed exactly on its linearised problem (the
last Gauss-Newton step's normal matrix A, penalty P and weight lam): a change d of the
true psi coefficients moves the fitted ones by (A + lam P)^-1 A d. The truth changed is psi''' =
1 on [0, x1] and 0 beyond (a pull that ends sharply at x1), projected onto the fit's basis;
the response's psi''' turns sign where the response's force would, and its push lobe is the
one the smoothing alone makes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from endoforce.forces.meridian.geometry import cumulative
from endoforce.forces.meridian.psi_model import Basis

if TYPE_CHECKING:
    from endoforce.forces.meridian.spline import PsiFit

#: Points per nm of the grid the sharp edge is projected on and its response read.
RESPONSE_GRID_PER_NM = 20.0


@dataclass(frozen=True)
class PullEdge:
    """The pull's edge of one balance along s (module docstring). nm, pN.

    x1_nm, x2_nm : arc length of the fitted force's first pull-to-push crossing and of the end of
        the push lobe after it (NaN when the force never turns back to pulling).
    lobe_nm : x2 - x1; response_lobe_nm : the push lobe the fit's smoothing puts after a sharp
        edge at x1 (NaN when the response has none).
    F_net_pN : the pull net of the lobe, |int_0^x2 f 2 pi r ds| (0 when the lobe pushes more
        than the pull pulls).
    """

    x1_nm: float
    x2_nm: float
    lobe_nm: float
    response_lobe_nm: float
    F_net_pN: float

    @property
    def unresolved(self) -> bool:
        """The lobe is no wider than the response's: F_net_pN is the pull's lower end."""
        return bool(self.lobe_nm <= self.response_lobe_nm)

    def summary(self) -> dict[str, Any]:
        """summary.json's entries (docs/model.md §10)."""
        return {"F_A_edge_pN": self.F_net_pN if self.unresolved else None,
                "F_A_edge_lobe_nm": _finite(self.lobe_nm),
                "F_A_edge_response_lobe_nm": _finite(self.response_lobe_nm)}


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _sign_changes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Where y changes sign (the grid point before each change; exact zeros skipped)."""
    nz = np.nonzero(y != 0.0)[0]
    flips = np.nonzero(np.diff(np.sign(y[nz])) != 0)[0]
    return x[nz[flips]]


def smoothing_response(fit: PsiFit, s_nm: np.ndarray, delta_psi: np.ndarray) -> np.ndarray:
    """The fitted psi''' on ``s_nm`` moved by a small change ``delta_psi`` of the true psi on
    that grid (from the pole; psi odd), to first order: the change projected onto the fit's
    basis, d, moves the fitted coefficients by (A + lam P)^-1 A d (module docstring)."""
    A, _, P, _, p, _ = fit.linear
    t = fit.spline.t
    basis = Basis(fit.s_model_nm, float(t[1] - t[0]))
    if basis.size != p or not np.allclose(basis.t, t):
        raise ValueError("smoothing_response: the fit's basis cannot be rebuilt")
    coef, *_ = np.linalg.lstsq(basis.design(s_nm), delta_psi, rcond=None)
    d = np.zeros(A.shape[0])
    d[:p] = coef
    moved = np.linalg.solve(A + fit.smoothing * P, A @ d)
    return basis.spline(moved[:p]).derivative(3)(s_nm)


def edge_response_lobe_nm(fit: PsiFit, x1_nm: float) -> float:
    """The width of the push lobe the fit's smoothing puts after a pull whose force ends
    sharply at ``x1_nm`` (psi''' = 1 on [0, x1], 0 beyond; module docstring), nm; NaN when the
    response never turns back."""
    s = np.linspace(0.0, fit.s_model_nm, int(fit.s_model_nm * RESPONSE_GRID_PER_NM) + 2)
    x1 = float(x1_nm)
    after = s - x1
    truth = np.where(s <= x1, s**3 / 6.0, x1**3 / 6.0 + x1**2 / 2.0 * after + x1 / 2.0 * after**2)
    flips = _sign_changes(s, smoothing_response(fit, s, truth))
    return float(flips[1] - flips[0]) if flips.size >= 2 else float("nan")


def _crossing(s: np.ndarray, f: np.ndarray, j: int) -> float:
    """Where f changes sign between grid points j - 1 and j, linearly interpolated."""
    return float(s[j - 1] + (s[j] - s[j - 1]) * f[j - 1] / (f[j - 1] - f[j]))


def pull_edge(x: np.ndarray, s_nm: np.ndarray, r_nm: np.ndarray, f_mpa: np.ndarray,
              fit: PsiFit) -> PullEdge | None:
    """The pull's edge of the balance f (f < 0 pulling) on the balance's grid x (arc length, or
    the radius of a graph; area element 2 pi r dx) of the meridian ``fit`` made (module
    docstring), its lobes measured in arc length ``s_nm``; None where f never pulls or never
    turns from pull to push."""
    from endoforce.forces.headline import pull_to_push_crossing

    x, s, f = np.asarray(x, float), np.asarray(s_nm, float), np.asarray(f_mpa, float)
    if not np.any(f < 0) or (x1 := pull_to_push_crossing(x, f)) is None:
        return None
    F = -cumulative(2.0 * np.pi * np.asarray(r_nm, float) * f, x)
    back = np.nonzero((x > x1) & (f < 0))[0]
    s1 = float(np.interp(x1, x, s))
    if back.size == 0:
        return PullEdge(s1, float("nan"), float("nan"), float("nan"), float("nan"))
    x2 = _crossing(x, f, back[0])
    s2 = float(np.interp(x2, x, s))
    return PullEdge(s1, s2, s2 - s1, edge_response_lobe_nm(fit, s1),
                    max(float(np.interp(x2, x, F)), 0.0))


def balance_edge(balance: Any, fit: PsiFit | None) -> PullEdge | None:
    """:func:`pull_edge` of a :class:`~endoforce.forces.balance.ForceBalance` on its own grid
    (its meridian, force and direction); None without a spline fit to judge it by."""
    from endoforce.forces.balance import pull_grid

    if fit is None or not fit.linear:
        return None
    m = balance.meridian
    x, f = pull_grid(m, balance.state, balance.direction)
    return pull_edge(x, m.s_nm, m.r_nm, f, fit)
