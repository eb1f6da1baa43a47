"""Newton's method on the growth body (docs/model.md §11; docs/growth.md "Numerics").

A free function in the FElupe style: it works on the body's current displacement and returns a
small result; load stepping is elsewhere (``continuation``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from endoforce.actin.options import GrowthOptions

if TYPE_CHECKING:
    from endoforce.actin.body import GrowthBody


@dataclass(frozen=True)
class NewtonResult:
    """converged : the free residual fell below tolerance (or the update stagnated);
    iterations : Newton updates taken; residual_norms : |r_free| at each iterate."""

    converged: bool
    iterations: int
    residual_norms: tuple[float, ...]


def newton(body: GrowthBody, options: GrowthOptions) -> NewtonResult:
    """Solve r(u) = 0 from the body's current u with the analytic tangent.

    Energy back-tracking (halving the step until the stored energy does not rise); a singular
    tangent, a non-finite residual or energy, or ``options.max_newton`` iterations count as
    failure (u is then garbage). Converged when |r_free| <= newton_rtol * body.residual_scale
    or when the update max |du| falls below newton_utol_nm.
    """
    o = options
    u = body.u_np  # the body's state, updated in place
    free = body.free
    norms: list[float] = []

    def failed(it: int) -> NewtonResult:
        return NewtonResult(False, it, tuple(norms))

    energy = body.energy()
    if not math.isfinite(energy):
        return failed(0)
    for it in range(o.max_newton + 1):
        r = body.assemble_residual()
        rnorm = float(np.linalg.norm(r[free]))
        norms.append(rnorm)
        if not math.isfinite(rnorm):
            return failed(it)
        if rnorm <= o.newton_rtol * body.residual_scale:
            if it > 0:
                body.mark_newton_end()
            return NewtonResult(True, it, tuple(norms))
        if it == o.max_newton or not body.factorise():
            return failed(it)
        du = body.solve_tangent(r)
        step = float(np.max(np.abs(du)))
        u_old = u.copy()
        alpha = 1.0
        for _ in range(o.line_search_halvings + 1):
            np.subtract(u_old, alpha * du, out=u)
            trial = body.energy()
            if math.isfinite(trial) and (trial <= energy + 1e-12 * abs(energy)
                                         or alpha * step < 1e3 * o.newton_utol_nm):
                break
            alpha *= 0.5
        else:
            return failed(it)
        energy = trial
        if alpha * step <= o.newton_utol_nm:
            norms.append(float(np.linalg.norm(body.assemble_residual()[free])))
            body.mark_newton_end()
            return NewtonResult(True, it + 1, tuple(norms))
    return failed(o.max_newton)
