"""The required actin force on a membrane of any depth and its headline numbers
(docs/model.md §12.6 and §12.7).

The wall's contact model (§5) is solved on the meridian's upper envelope, its reaction acts on
the outer graph part of the meridian, turgor acts on the whole membrane, and the membrane
mechanics of :mod:`endoforce.meridian.mechanics` give the actin force along s. On a graph with
the flat coat and the normal direction every number equals §6's.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from endoforce.choices import WALLS
from endoforce.meridian.geometry import Meridian, _cumulative
from endoforce.meridian.mechanics import MembraneState, solve_membrane
from endoforce.params import Params
from endoforce.results import Status
from endoforce.wall.base import WallResult

#: Part of the meridian's arc length (fractions of its length) over which the axial stress
#: resultant is averaged for the robust total-force estimate (docs/model.md §12.5): the outer
#: membrane, away from the tip where the force acts and short of the last few nm where a
#: smoothing spline is least certain.
RESULTANT_WINDOW = (0.7, 0.95)


@dataclass(frozen=True)
class MeridianBalance:
    """Required actin force along the meridian and its numbers (docs/model.md §12.7).

    Attributes
    ----------
    meridian : the membrane.
    state : the membrane mechanics (tension, normal operator, force components, F_mem).
    f_W_mpa : wall pressure on the meridian's grid (normal; 0 off its upper envelope).
    wall : the wall solve on the upper envelope (None with ``wall="none"``).
    R_W_nm, s_W_nm : radius and arc length where f_A . e_z first turns from pull to push
        (NaN when it never does, or never pulls).
    F_A_pN : |int f_A . e_z dA| over the pulling region (the whole meridian if it never turns;
        0 when the actin nowhere pulls, a valid answer for a membrane that needs only pushing).
    F_axial_pN : int f_A . e_z dA over the whole traced membrane (< 0: a net pull).
    F_axial_res_pN : the actin force inside the parallel circles of the outer window from the
        axial stress resultant, averaged (robust: needs psi'' only, docs/model.md §12.5).
    peak_pull_mpa : largest pulling force density of the actin, per membrane area.
    depth_nm, neck_radius_nm : of the meridian (neck None on a shape that never folds back).
    """

    meridian: Meridian
    state: MembraneState
    f_W_mpa: np.ndarray
    wall: WallResult | None
    params: Params
    coat: str
    direction: str
    coat_along: str
    wall_model: str
    R_W_nm: float
    s_W_nm: float
    F_A_pN: float
    F_axial_pN: float
    F_axial_res_pN: float
    peak_pull_mpa: float
    depth_nm: float
    neck_radius_nm: float | None
    elapsed_s: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def status(self) -> Status:
        """The wall solve's status (the rest is closed-form); converged without a wall."""
        return Status.CONVERGED if self.wall is None else self.wall.status

    def summary(self) -> dict[str, Any]:
        """The any-depth keys of a forces summary.json (docs/model.md §10 and §12.7)."""
        out = {
            "F_A_pN": self.F_A_pN,
            "R_W_nm": self.R_W_nm,
            "F_axial_pN": self.F_axial_pN,
            "F_axial_res_pN": self.F_axial_res_pN,
            "peak_pull_mpa": self.peak_pull_mpa,
            "depth_nm": self.depth_nm,
            "neck_radius_nm": self.neck_radius_nm,
            "force_direction": self.direction,
            "coat": self.coat,
            "coat_along": self.coat_along,
            "wall_model": self.wall_model,
        }
        if self.wall is not None:
            out.update(self.wall.summary())
            out["delta_nm"] = self.wall.delta_nm
        return out

    def columns(self) -> dict[str, np.ndarray]:
        """forces.csv columns along s (docs/model.md §10): integrate f_A_z_mpa * 2 pi r ds."""
        m, st = self.meridian, self.state
        return {
            "s_nm": m.s_nm, "r_nm": m.r_nm, "z_nm": m.z_nm, "psi_rad": m.psi,
            "f_A_mpa": st.f_A_n_mpa, "f_A_n_mpa": st.f_A_n_mpa, "f_A_z_mpa": st.f_A_z_mpa,
            "f_A_t_mpa": st.f_A_t_mpa, "f_W_mpa": self.f_W_mpa, "f_M_mpa": st.f_M_mpa,
            "f_CGP_mpa": st.f_coat_mpa, "P0_mpa": np.full_like(m.s_nm, self.params.P0),
            "lambda_pn_per_nm": st.lam_pn_per_nm, "F_mem_pN": st.F_mem_pN,
        }


# ------------------------------------------------------------------------------ the wall


def upper_envelope(meridian: Meridian, r_nm: np.ndarray) -> np.ndarray:
    """w(r) = the largest z of the membrane at radius r (docs/model.md §12.6), nm.

    The meridian is cut into pieces monotone in r; each is interpolated at the radii it covers,
    and the largest value is taken. Radii beyond the meridian's reach take its last height (the
    flat far field); radii inside a tube that no piece reaches take the pole's height.
    """
    r_grid = np.asarray(r_nm, dtype=float)
    out = np.full(r_grid.shape, -np.inf)
    r, z = meridian.r_nm, meridian.z_nm
    dr = np.diff(r)
    sign = np.sign(dr)
    breaks = np.nonzero(sign[1:] != sign[:-1])[0] + 1
    for lo, hi in zip(np.r_[0, breaks], np.r_[breaks, dr.size], strict=True):
        rp, zp = r[lo:hi + 1], z[lo:hi + 1]
        if rp[-1] < rp[0]:
            rp, zp = rp[::-1], zp[::-1]
        if rp[-1] <= rp[0]:
            continue
        inside = (r_grid >= rp[0]) & (r_grid <= rp[-1])
        out[inside] = np.maximum(out[inside], np.interp(r_grid[inside], rp, zp))
    out[r_grid > r.max()] = z[-1]
    out[~np.isfinite(out)] = z[0]
    return out


#: A meridian point is on the upper envelope (seen by the wall) when it is this close to it, nm.
ENVELOPE_TOL_NM = 1e-6
#: The wall, a nearly flat surface pressed along z, cannot press on membrane steeper than this
#: (cos psi below it: within 3 degrees of vertical, the side of a tube), docs/model.md §12.6.
WALL_MIN_COS = 0.05


def on_envelope(meridian: Meridian) -> np.ndarray:
    """Which points of the meridian the wall can touch: those on its upper envelope, the
    highest membrane at their radius (all of a graph; the base, not the tube's side or a bulb
    under a neck)."""
    env = upper_envelope(meridian, meridian.r_nm)
    return (meridian.z_nm >= env - ENVELOPE_TOL_NM) & (np.cos(meridian.psi) >= WALL_MIN_COS)


def wall_on_meridian(meridian: Meridian, wall: WallResult) -> np.ndarray:
    """The wall's pressure f_W(r) moved onto the meridian's points on its upper envelope (0
    elsewhere and beyond the wall model's radius), MPa (docs/model.md §12.6)."""
    r = meridian.r_nm
    f = np.where(r <= wall.r_nm[-1], np.interp(r, wall.r_nm, wall.f_W_mpa), 0.0)
    return np.where(on_envelope(meridian), f, 0.0)


def solve_envelope_wall(meridian: Meridian, params: Params, model: str,
                        height: Callable[[np.ndarray], np.ndarray] | None = None,
                        wall_options: dict[str, Any] | None = None) -> WallResult:
    """§5's wall model on the meridian's upper envelope over 0..R_A (``height`` replaces the
    envelope, e.g. the exact Gaussian of a graph)."""
    from endoforce.balance import forces_grid, solve_wall

    r_grid = forces_grid(params.R_A)
    if height is None:
        env = upper_envelope(meridian, r_grid)

        def height(x: np.ndarray) -> np.ndarray:
            return np.interp(np.abs(x), r_grid, env)

    return solve_wall(model, _Height(height), params, r_grid, wall_options)


class _Height:
    """A height function w(r) as the wall solvers' Shape (they use w itself only)."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray]) -> None:
        self._fn = fn

    def __call__(self, r_nm: np.ndarray) -> np.ndarray:
        return self._fn(np.asarray(r_nm, dtype=float))

    def derivative(self, r_nm: np.ndarray, order: int) -> np.ndarray:
        if order == 0:
            return self(r_nm)
        raise ValueError("the wall's upper envelope provides w only")


# ------------------------------------------------------------------------------ numbers


def pull_to_push(s_nm: np.ndarray, f_mpa: np.ndarray) -> float:
    """First arc length where f goes from < 0 to > 0, interpolated; NaN when it never does.

    Raises ValueError when f never pulls.
    """
    from endoforce.balance import pull_to_push_crossing

    crossing = pull_to_push_crossing(s_nm, f_mpa)
    return float("nan") if crossing is None else crossing


def _integral_to(s: np.ndarray, y: np.ndarray, s_end: float) -> float:
    """int_0^s_end y ds (trapezoid, the last partial cell linear)."""
    j = int(np.searchsorted(s, s_end))
    total = float(np.trapezoid(y[:j], s[:j])) if j > 1 else 0.0
    if 0 < j < s.size and s_end > s[j - 1]:
        total += 0.5 * (y[j - 1] + np.interp(s_end, s, y)) * (s_end - s[j - 1])
    return total


def resultant_estimate(meridian: Meridian, state: MembraneState, f_W_mpa: np.ndarray,
                       P0_mpa: float, window: tuple[float, float] = RESULTANT_WINDOW) -> float:
    """The actin force inside the parallel circles of ``window`` from the stress resultant,
    -(F_mem + P0 pi r^2 + F_W(s)), averaged over the window (docs/model.md §12.5), pN."""
    m = meridian
    F_W = _cumulative(f_W_mpa * np.cos(m.psi) * 2.0 * np.pi * m.r_nm, m.s_nm)
    inside = -(state.F_mem_pN + P0_mpa * np.pi * m.r_nm**2 + F_W)
    s_max = m.s_nm[-1]
    sel = (m.s_nm >= window[0] * s_max) & (m.s_nm <= window[1] * s_max)
    return float(np.mean(inside[sel]))


def meridian_balance(meridian: Meridian, params: Params, *, wall: str = "continuum",
                     coat: str = "flat", direction: str = "normal", coat_along: str = "arc",
                     wall_result: WallResult | None = None,
                     height: Callable[[np.ndarray], np.ndarray] | None = None,
                     wall_options: dict[str, Any] | None = None) -> MeridianBalance:
    """The whole any-depth forces stage on a meridian (docs/model.md §12).

    Parameters
    ----------
    meridian : the membrane, from the pole.
    params : model parameters (P0, sigma, kappa_B, the coat, the wall's).
    wall : "continuum", "spring" or "none".
    coat : "flat" (the paper's f_CGP) or "full" (the coat's rigidity in the shape equation).
    direction : "normal" or "axial" (the paper's) actin force.
    coat_along : the coat given along arc length ("arc") or membrane area ("area").
    wall_result : an already solved wall for this membrane (it is not solved again).
    height : exact height function for the wall (a graph's w(r)); default the upper envelope.
    wall_options : options of the wall solver.
    """
    t0 = time.perf_counter()
    WALLS.check(wall)  # the graph walls of endoforce.balance.WALL_SOLVERS and "none"
    if wall == "none":
        wall_result = None
        f_W = np.zeros_like(meridian.s_nm)
    else:
        if wall_result is None:
            wall_result = solve_envelope_wall(meridian, params, wall, height, wall_options)
        f_W = wall_on_meridian(meridian, wall_result)
    state = solve_membrane(meridian, params, f_W, coat=coat, direction=direction,
                           along=coat_along)
    m = meridian
    fz = state.f_A_z_mpa
    y = fz * 2.0 * np.pi * m.r_nm
    pulls = bool(np.any(fz < 0))
    s_W = pull_to_push(m.s_nm, fz) if pulls else float("nan")
    s_end = m.s_nm[-1] if np.isnan(s_W) else s_W
    pull = -state.f_A_n_mpa if direction == "normal" else -fz
    return MeridianBalance(
        meridian=m, state=state, f_W_mpa=f_W, wall=wall_result, params=params, coat=coat,
        direction=direction, coat_along=coat_along, wall_model=wall,
        R_W_nm=float("nan") if np.isnan(s_W) else float(np.interp(s_W, m.s_nm, m.r_nm)),
        s_W_nm=s_W, F_A_pN=abs(_integral_to(m.s_nm, y, s_end)) if pulls else 0.0,
        F_axial_pN=float(np.trapezoid(y, m.s_nm)),
        F_axial_res_pN=resultant_estimate(m, state, f_W, params.P0),
        peak_pull_mpa=float(np.max(pull)), depth_nm=m.depth_nm,
        neck_radius_nm=m.neck_radius_nm, elapsed_s=time.perf_counter() - t0)
