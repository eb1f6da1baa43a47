"""The cell wall on a membrane of any depth (docs/model.md §5 and §12.6).

The wall's contact model (§5) is a graph model: it is solved on the meridian's upper envelope
w(r), the highest membrane at each radius (all of a graph), and its reaction acts on the
meridian's points of that envelope. :func:`solve_wall` is the one place that maps a wall name
(:data:`endoforce.choices.WALL_MODELS`) to its solver.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from endoforce.choices import WALL_MODELS, WALLS
from endoforce.forces.meridian.geometry import Meridian
from endoforce.forces.wall.base import WallResult
from endoforce.params import Params

#: A meridian point is on the upper envelope (seen by the wall) when it is this close to it, nm.
ENVELOPE_TOL_NM = 1e-6
#: The wall, a nearly flat surface pressed along z, cannot press on membrane steeper than this
#: (cos psi below it: within 3 degrees of vertical, the side of a tube), docs/model.md §12.6.
WALL_MIN_COS = 0.05


def _continuum_wall(shape: Any, params: Params, r_nm: np.ndarray, **options: Any) -> WallResult:
    # imported on use: the finite-element wall (and NGSolve on a cache miss) only when chosen
    from endoforce.forces.wall.continuum import solve_continuum_wall

    return solve_continuum_wall(shape, params, r_nm, **options)


def _spring_wall(shape: Any, params: Params, r_nm: np.ndarray, **options: Any) -> WallResult:
    from endoforce.forces.wall.spring import solve_spring_wall

    return solve_spring_wall(shape, params, r_nm, **options)


#: The wall solvers, keyed by the names of :data:`endoforce.choices.WALL_MODELS` (docs/model.md
#: §5): the one place that maps a wall's name to its model ("none" needs no solver).
WALL_SOLVERS: dict[str, Callable[..., WallResult]] = {
    "continuum": _continuum_wall, "spring": _spring_wall}


def solve_wall(model: str, shape: Any, params: Params, r_nm: np.ndarray,
               options: dict[str, Any] | None = None) -> WallResult:
    """The wall reaction f_W(r) of ``model`` under the graph ``shape`` (docs/model.md §5)."""
    solver = WALL_SOLVERS[WALLS.check(model, WALL_MODELS)]
    return solver(shape, params, r_nm, **dict(options or {}))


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


def solve_envelope_wall(meridian: Meridian, params: Params, model: str, r_grid: np.ndarray,
                        height: Callable[[np.ndarray], np.ndarray] | None = None,
                        wall_options: dict[str, Any] | None = None) -> WallResult:
    """§5's wall model on the meridian's upper envelope over the radii ``r_grid`` (0..R_A);
    ``height`` replaces the envelope, e.g. the exact Gaussian of a graph."""
    r_grid = np.asarray(r_grid, dtype=float)
    if height is None:
        env = upper_envelope(meridian, r_grid)

        def height(x: np.ndarray) -> np.ndarray:
            return np.interp(np.abs(x), r_grid, env)

        height = _Height(height)
    return solve_wall(model, height, params, r_grid, wall_options)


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
