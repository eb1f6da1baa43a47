"""The discretised growing network (docs/model.md §7): its state, the Fung energy with
multiplicative growth assembled on it, its factorised tangent and the pointwise diagnostics.

A :class:`GrowthBody` is the finite-element half of the forward model, in numpy: the current
displacement ``u`` and growth amount ``q`` are its working state (arrays), and it offers the
few operations the free functions of ``newton``, ``continuation``, ``traction`` and
``sensitivity`` need. Nothing about load stepping or outputs lives here.

It solves on a :class:`~endoforce.actin.discretisation.Discretisation` (the FE arrays, built
once by NGSolve and cached) with an *assembler* of the forms: ``assembly.PointAssembly``
(numpy sums at the integration points, the default) or ``fe.FEBody`` (NGSolve's symbolic
forms, ``GrowthOptions.assembly = "ngsolve"``). The tangent is factorised by SuperLU in a
fixed order (``factor.TangentFactor``). See docs/growth.md, "Numerics".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, NamedTuple, Protocol

import numpy as np

from endoforce.actin.budget import growth_depth_factor
from endoforce.actin.discretisation import Discretisation
from endoforce.actin.factor import TangentFactor
from endoforce.actin.frame import LowRankTangent, MembraneFrame, profile_derivative
from endoforce.actin.options import GrowthOptions
from endoforce.actin.result import GrowthField
from endoforce.params import Params

Profile = Callable[[np.ndarray], np.ndarray]


class Assembler(Protocol):
    """The forms of the body at a state (u dofs, q at the points): ``assembly.PointAssembly``
    or ``fe.FEBody``."""

    def threads(self) -> Any: ...
    def energy(self, u: np.ndarray, q: np.ndarray) -> float: ...
    def residual_vector(self, u: np.ndarray, q: np.ndarray) -> np.ndarray: ...
    def tangent_values(self, u: np.ndarray, q: np.ndarray) -> np.ndarray: ...
    def dresidual_vector(self, u: np.ndarray, q: np.ndarray, dq: np.ndarray
                         ) -> np.ndarray: ...
    def dresidual_matrix(self, u: np.ndarray, q: np.ndarray) -> Any: ...
    def strain(self, u: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...
    def fields(self, u: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]: ...


class Diagnostics(NamedTuple):
    """Pointwise measures of a state: min J_e, max principal elastic strain, and the volumes
    of the mass budget, nm^3 (``endoforce.actin.budget``): int dV, int (det G - 1) dV and
    int (det F - 1) dV over the reference body."""

    min_Je: float
    max_strain: float
    body_volume_nm3: float
    added_volume_nm3: float
    deformed_added_volume_nm3: float


class GrowthBody:
    """Fung network with growth G_zz = 1 + q(R) exp(-Z^2/Z_p^2) on a fixed mesh (docs/model.md §7).

    Attributes used by the solver functions: ``disc`` (the FE arrays), ``u_np`` and ``q_np``
    (the state: displacement dofs, growth amount at the integration points), ``residual``
    (the last assembled residual), ``free`` (bool mask of free dofs), ``ndof``,
    ``residual_scale`` (Newton's tolerance unit), ``face_length_nm`` and ``R_ip``, ``Z_ip``
    (reference coordinates of the integration points), ``key`` (what a state belongs to).

    With a ``frame`` (``actin.frame``; ``options.growth_frame = "membrane"``) the growth is
    q = q0 + tau (dq + Q(x(u))) (:meth:`set_membrane_growth`): refreshed from u before every
    assembly, and the tangent solves include its derivative, ``q_slope`` = tau dQ/dx at the
    points (None in the material frame: there q is an array the caller sets).
    """

    def __init__(self, params: Params, options: GrowthOptions, disc: Discretisation,
                 assembler: Assembler, frame: MembraneFrame | None = None) -> None:
        self.params = params
        self.options = options
        self.disc = disc
        self.assembler = assembler
        self.ndof = disc.ndof
        self.free = disc.free
        self.R_ip, self.Z_ip = disc.R_ip, disc.Z_ip
        self.face_length_nm = disc.face_length_nm
        self.u_np = np.zeros(disc.ndof)
        self.q_np = np.zeros(len(disc.R_ip))
        self.residual = np.zeros(disc.ndof)
        self.frame = frame
        self.q_slope: np.ndarray | None = None
        self._membrane: tuple[np.ndarray, np.ndarray, float, Profile, Profile] | None = None
        self._low_rank: LowRankTangent | None = None
        self._tangent: np.ndarray | None = None
        self._inv: TangentFactor | None = None
        self._factored_at: tuple[np.ndarray, np.ndarray] | None = None
        self._newton_end: tuple[np.ndarray, np.ndarray] | None = None
        self._depth = growth_depth_factor(self.Z_ip, params.Z_p)
        self.residual_scale = (params.mu_A * 2 * math.pi * self.face_length_nm
                               * options.h_face_nm)
        self.key = (f"{params!r}|{options!r}|ndof={self.ndof}|nip={len(self.R_ip)}|"
                    f"nel={len(disc.triangles)}")

    # ------------------------------------------------------------------ state
    def threads(self) -> Any:
        """Context for assembly: the assembler's (NGSolve's TaskManager for NGSolve's forms
        unless ``options.threads == 1``)."""
        return self.assembler.threads()

    def eval_profile(self, fn: Profile, name: str, at: np.ndarray | None = None) -> np.ndarray:
        """fn(R) at the integration points (or fn(at), one value per point), checked finite."""
        where = self.R_ip if at is None else at
        vals = np.asarray(fn(where), dtype=float)
        if vals.shape != self.R_ip.shape:
            vals = np.broadcast_to(vals, self.R_ip.shape).astype(float)
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"{name}(R) is not finite on 0 <= R <= {self.face_length_nm} nm")
        return vals

    def load(self, u: np.ndarray, q: np.ndarray, q_slope: np.ndarray | None = None) -> None:
        """Set the working state (u dofs, q at the integration points; in the membrane frame
        also dq/dx there, ``q_slope``): q stays fixed until the next growth is set."""
        self.u_np[:] = u
        self.q_np[:] = q
        self._membrane = None
        self.q_slope = None if q_slope is None else np.array(q_slope, dtype=float)

    def set_membrane_growth(self, q0: np.ndarray, dq: np.ndarray, tau: float,
                            fn: Profile) -> None:
        """Membrane frame: q = q0 + tau (dq + fn(x)), x = R + u_r(R, 0) at the current u
        (docs/model.md §7 "Frames"); kept in step with u by every assembly."""
        if self.frame is None:
            raise ValueError("membrane growth needs a body with a membrane frame")
        self._membrane = (q0, dq, float(tau), fn, profile_derivative(fn))
        self._sync_growth()

    def _sync_growth(self) -> None:
        """q and q_slope at the current u (membrane frame only)."""
        if self._membrane is None:
            return
        q0, dq, tau, fn, dfn = self._membrane
        x = self.frame.positions(self.u_np)
        self.q_np[:] = q0 + tau * (dq + self.eval_profile(fn, "q", x))
        self.q_slope = tau * self.eval_profile(dfn, "dq/dx", x)

    def membrane_rate(self, dq: np.ndarray) -> np.ndarray:
        """dq/dtau at fixed u: dq, plus Q(x) in the membrane frame."""
        if self._membrane is None:
            return dq
        return dq + self.eval_profile(self._membrane[3], "q", self.frame.positions(self.u_np))

    # ------------------------------------------------------------------ assembly
    def energy(self) -> float:
        """Total stored energy of the current state (2 pi R weighted)."""
        self._sync_growth()
        return self.assembler.energy(self.u_np, self.q_np)

    def assemble_residual(self) -> np.ndarray:
        """Assemble the residual at the current state; returns it (:attr:`residual`)."""
        self._sync_growth()
        self.residual = self.assembler.residual_vector(self.u_np, self.q_np)
        return self.residual

    def tangent_values(self) -> np.ndarray:
        """The last assembled tangent's values on the storage pattern (``disc.storage``)."""
        if self._tangent is None:
            self._tangent = self.assembler.tangent_values(self.u_np, self.q_np)
        return self._tangent

    def factorise(self) -> bool:
        """Assemble and factorise the tangent; False if it is singular."""
        self._factored_at = self._newton_end = None
        self._low_rank = None
        self._sync_growth()
        self._tangent = self.assembler.tangent_values(self.u_np, self.q_np)
        if self._inv is None:
            self._inv = TangentFactor(self.disc.storage, self.free)
        if not self._inv.factorise(self._tangent):
            return False
        if self.q_slope is not None:  # membrane frame: K + (dr/dq) diag(dq/dx) S (actin.frame)
            C = self.frame.coupling(self.dresidual_matrix(), self.q_slope)
            self._low_rank = LowRankTangent(self._inv.solve, C, self.frame.cols)
            if not self._low_rank.ok:
                return False
        self._factored_at = self._state()
        return True

    def growth_coupling(self, du: np.ndarray) -> np.ndarray | float:
        """(dr/dq)(dq/du) du: the residual's change through the membrane-frame growth, (ndof,)
        or (ndof, k); 0 in the material frame."""
        if self.q_slope is None:
            return 0.0
        dx = self.frame.S @ du
        slope = self.q_slope if np.ndim(du) == 1 else self.q_slope[:, None]
        return np.asarray(self.dresidual_matrix() @ (slope * dx))

    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        """A copy of the current (u, q), to recognise this state later (:meth:`_is_current`)."""
        return self.u_np.copy(), self.q_np.copy()

    def _is_current(self, state: tuple[np.ndarray, np.ndarray] | None) -> bool:
        return (state is not None and np.array_equal(state[0], self.u_np)
                and np.array_equal(state[1], self.q_np))

    def factorised_here(self) -> bool:
        """True if the last factorisation is of the tangent at exactly the current (u, q)."""
        return self._inv is not None and self._is_current(self._factored_at)

    def mark_newton_end(self) -> None:
        """Newton converged here after factorising (at its previous iterate): that tangent is
        close to this state's, see :meth:`factorised_near_here`."""
        if self._factored_at is not None:
            self._newton_end = self._state()

    def factorised_near_here(self) -> bool:
        """True if the last factorisation is of the current state, or of the last Newton
        iterate before it (:meth:`mark_newton_end`): the iterate is within Newton's last,
        quadratically small correction of the state."""
        return self.factorised_here() or self._is_current(self._newton_end)

    def ensure_factorised(self) -> bool:
        """Factorise the tangent at the current state unless that is already done."""
        return self.factorised_here() or self.factorise()

    def solve_tangent(self, rhs: np.ndarray) -> np.ndarray:
        """K^-1 rhs on the free dofs (zero on the others) with the last factorisation; rhs
        (ndof,) or the columns of (ndof, k). In the membrane frame K is the full tangent,
        growth coupling included (Woodbury, ``actin.frame``)."""
        if self._low_rank is not None:
            return self._low_rank.solve(rhs)
        return self._inv.solve(rhs)

    def tangent_rate(self, dq: np.ndarray, refactor: bool = True) -> np.ndarray | None:
        """du/dtau = -K^-1 dr/dq dq, or None. ``refactor=False`` reuses the last factorisation
        (Newton's, one iterate before convergence: accurate enough for a predictor); so does
        ``refactor=True`` where Newton has just converged here (:meth:`factorised_near_here`)."""
        self._sync_growth()
        if (refactor or self._inv is None) and not (self.factorised_near_here()
                                                     or self.ensure_factorised()):
            return None
        rhs = self.assembler.dresidual_vector(self.u_np, self.q_np, self.membrane_rate(dq))
        out = -self.solve_tangent(rhs)
        return out if np.all(np.isfinite(out)) else None

    def dresidual_matrix(self) -> Any:
        """d residual / d q at the current state as a sparse (ndof x n_ip) scipy matrix:
        column k is the residual's derivative by q at integration point k."""
        return self.assembler.dresidual_matrix(self.u_np, self.q_np)

    # ------------------------------------------------------------------ diagnostics
    def _strain_at_ip(self) -> tuple[np.ndarray, np.ndarray]:
        """(J_e, max principal elastic strain) at every integration point."""
        return self.assembler.strain(self.u_np, self.q_np)

    def diagnostics(self) -> Diagnostics:
        """min J_e and max principal elastic strain over the integration points, and the
        volumes of the mass budget (:class:`Diagnostics`)."""
        Je, strain = self._strain_at_ip()
        w = self.disc.weight
        grown = 1.0 + self.q_np * self._depth  # det G = G_zz at the points
        return Diagnostics(min_Je=float(np.min(Je)), max_strain=float(np.max(strain)),
                           body_volume_nm3=float(np.sum(w)),
                           added_volume_nm3=float(w @ (grown - 1.0)),
                           deformed_added_volume_nm3=float(w @ (Je * grown - 1.0)))

    def peak_strain_location(self) -> tuple[float, float, float]:
        """(max principal elastic strain, its reference R, Z in nm) over the integration
        points: where the network is strained most (docs/referee.md)."""
        strain = self._strain_at_ip()[1]
        k = int(np.argmax(strain))
        return float(strain[k]), float(self.R_ip[k]), float(self.Z_ip[k])

    def snapshot(self) -> GrowthField:
        """The current state as plain data: vertices, displacement, element means."""
        disc = self.disc
        el = disc.ip_element
        n = len(disc.triangles)
        count = np.bincount(el, minlength=n)
        at_ip = self.assembler.fields(self.u_np, self.q_np)
        fields = {name: np.bincount(el, weights=values, minlength=n) / count
                  for name, values in at_ip.items()}
        w = disc.weight
        return GrowthField(vertex_R_nm=disc.vertex_R_nm.copy(),
                           vertex_Z_nm=disc.vertex_Z_nm.copy(),
                           u_r_nm=disc.vertex_u_r @ self.u_np, u_z_nm=disc.vertex_u_z @ self.u_np,
                           triangles=disc.triangles.copy(), **fields,
                           volume_nm3=np.bincount(el, weights=w, minlength=n),
                           added_volume_nm3=np.bincount(el, weights=w * (at_ip["G_zz"] - 1.0),
                                                        minlength=n))
