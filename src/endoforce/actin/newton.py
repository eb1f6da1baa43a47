"""Newton's method on the growth body (docs/model.md §11; docs/growth.md "Numerics").

The growth body's side of the shared :func:`endoforce.newton.newton`: the residual, the
energy (the line search's merit: the residual is its gradient) and the tangent solve of a
:class:`~endoforce.actin.body.GrowthBody`, as callables on the displacement dofs. What the body
keeps is kept here, not in the shared function: the tangent is factorised by the body and
reused for other right-hand sides after convergence (:meth:`GrowthBody.mark_newton_end`, the
predictor and the sensitivities), and a singular tangent is a failed step. Load stepping is
elsewhere (``continuation``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from endoforce.actin.options import GrowthOptions
from endoforce.newton import NewtonResult
from endoforce.newton import newton as _newton

if TYPE_CHECKING:
    from endoforce.actin.body import GrowthBody

__all__ = ["NewtonResult", "newton"]


def newton(body: GrowthBody, options: GrowthOptions) -> NewtonResult:
    """Solve r(u) = 0 from the body's current u with the analytic tangent.

    Energy back-tracking (halving the step, ``options.line_search_halvings`` times at most,
    until the stored energy does not rise); a singular tangent, a non-finite residual or energy,
    or ``options.max_newton`` iterations count as failure (the body's u is then garbage).
    Converged when |r_free| <= newton_rtol * body.residual_scale or when the update max |du|
    falls below newton_utol_nm; the body then holds the converged u and its residual.

    In the membrane frame (``body.frame``) the growth depends on u and the residual is no
    longer the gradient of the energy: the merit is then |r_free|^2 / 2, which the exact
    Newton step (tangent with the growth coupling, ``actin.frame``) decreases.
    """
    u = body.u_np  # the body's state: every callable evaluates at x by loading it here
    free = body.free
    last: list[tuple[np.ndarray, np.ndarray]] = []  # the membrane merit's last residual

    def residual(x: np.ndarray) -> np.ndarray:
        if last and np.array_equal(last[0][0], x):  # the body is at x: the merit was just here
            return last[0][1]
        np.copyto(u, x)
        r = body.assemble_residual()
        if last:
            last[:] = [(x.copy(), r)]
        return r

    def energy(x: np.ndarray) -> float:
        np.copyto(u, x)
        return body.energy()

    def residual_merit(x: np.ndarray) -> float:
        np.copyto(u, x)
        r = body.assemble_residual()
        last[:] = [(x.copy(), r)]
        return 0.5 * float(np.dot(r[free], r[free]))

    def tangent_step(x: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        np.copyto(u, x)
        return -body.solve_tangent(r) if body.factorise() else None

    def free_norm(r: np.ndarray) -> float:
        return float(np.linalg.norm(r[free]))

    res = _newton(residual, tangent_step, u, tol=options.newton_rtol * body.residual_scale,
                  max_iter=options.max_newton, norm=free_norm,
                  merit=energy if body.frame is None else residual_merit,
                  line_search_halvings=options.line_search_halvings,
                  step_tol=options.newton_utol_nm)
    if res.success and res.iterations > 0:
        body.mark_newton_end()
    return res
