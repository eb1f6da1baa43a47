"""The forward shape problem at any depth: force -> shape (docs/model.md §12).

The axisymmetric membrane with energy kappa (H - C)^2 + lambda (§12.2) under turgor P0 along n
and an actin force density f balances, in arc length s from the pole (§12.3, §12.4), with the
state y = (psi, r, z, H, L, lambda, A), L = r M', M = kappa (H - C):

    psi' = 2H - sin(psi)/r,  r' = cos psi,  z' = sin psi,  A' = 2 pi r,
    H'   = (L/r - kappa' (H - C)) / kappa + C',
    L'   = r [f.n + P0 - 2 kappa (H - C)(2H^2 - K) + 2H (kappa (H - C)^2 + lambda)],
    lambda' = -kappa' (H - C)^2 + 2 kappa (H - C) C' - f.t,

K = (2H - sin psi / r) sin psi / r. L'/r = Lap_s M, so the second-to-last line is the normal
balance f.n + P0 = N of §12.3, and the last the tangential balance of §12.4 (the same form as
in Hassinger et al., PNAS 114, E1118 (2017)). The pole is singular (r = 0): the solve starts at
s_eps with the series limits r = s, psi = H s, L = Q s^2/2 (Q = L'/r there), A = pi s^2, all to
O(s_eps^3); the far field is flat and level, psi(S) = 0, z(S) = 0, at tension
lambda(S) = lambda_far and radius r(S) = R_far (the arc length S is an unknown parameter, so
the far-field radius is held as the invagination takes up membrane).

**Force control** gives the load F and finds the shape; **displacement control** gives the
depth (-z of the pole) and finds F as a second unknown parameter. Both use
:func:`scipy.integrate.solve_bvp` (4th-order collocation, adaptive mesh) in variables scaled by
kappa_B and a length l (the tether radius (1/2) sqrt(kappa_B/lambda_far) when lambda_far > 0).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy.integrate import simpson, solve_bvp

from endoforce.forces.coat import Coat, CoatFields, bare_fields
from endoforce.forces.meridian.geometry import Meridian
from endoforce.results import Status
from endoforce.shapes.loads import ActinLoad

Control = Literal["force", "depth", "arclength"]

#: Length scale of the scaled variables when there is no tension, nm.
DEFAULT_LENGTH_NM = 10.0
#: The returned meridian's smallest step, as a fraction of the length scale l.
POLE_SERIES = 1e-2
#: Solver nodes between two of which the returned meridian gets this many points.
REFINE = 3


@dataclass(frozen=True)
class ForwardProblem:
    """Everything but the load's size: moduli, tension, pressure, coat, force region, domain.

    Parameters
    ----------
    kappa_B : bare bending modulus, pN nm.
    lambda_far : far-field tension, pN/nm (docs/model.md §12.4).
    P0 : pressure along n, MPa (turgor; 0 for a tension-dominated cell).
    coat : the coat (None: bare membrane; the full coat of §12.3, its rigidity included).
    load : where and along which direction the actin force acts.
    R_far_nm : radius of the far-field edge, nm.
    s_eps_nm : where the solve starts off the pole, nm (the series limits bridge 0..s_eps).
    tol : solve_bvp's relative collocation tolerance (on the scaled variables).
    max_nodes : solve_bvp's node limit.
    """

    kappa_B: float
    lambda_far: float
    P0: float = 0.0
    coat: Coat | None = None
    load: ActinLoad = field(default_factory=ActinLoad)
    R_far_nm: float = 400.0
    s_eps_nm: float = 1e-3
    tol: float = 1e-5
    max_nodes: int = 20_000

    def __post_init__(self) -> None:
        for name in ("kappa_B", "R_far_nm", "s_eps_nm", "tol"):
            if not getattr(self, name) > 0:
                raise ValueError(f"ForwardProblem: {name}={getattr(self, name)} must be > 0")
        if self.lambda_far < 0:
            raise ValueError(f"ForwardProblem: lambda_far={self.lambda_far} must be >= 0")
        if self.s_eps_nm >= 0.01 * self.R_far_nm:
            raise ValueError(f"ForwardProblem: s_eps_nm={self.s_eps_nm} must be << R_far_nm")

    @property
    def length_scale_nm(self) -> float:
        """l: the tether radius (1/2) sqrt(kappa_B/lambda_far), or DEFAULT_LENGTH_NM."""
        if self.lambda_far > 0:
            return 0.5 * float(np.sqrt(self.kappa_B / self.lambda_far))
        return DEFAULT_LENGTH_NM

    @property
    def tether_force_pN(self) -> float:
        """Plateau force of a bare tether, 2 pi sqrt(kappa_B lambda_far) (docs/model.md §12.5)."""
        return 2 * np.pi * float(np.sqrt(self.kappa_B * self.lambda_far))

    def _scales(self) -> np.ndarray:
        ell, k = self.length_scale_nm, self.kappa_B
        return np.array([1.0, ell, ell, 1 / ell, k / ell, k / ell**2, ell**2])

    def fields(self, s, r, cos, A) -> CoatFields:
        if self.coat is None:
            return bare_fields(self.kappa_B, s)
        return self.coat.fields(self.kappa_B, s, r, cos, A)


@dataclass(frozen=True)
class _Terms:
    """Right-hand side of the state equations and the pieces it is made of (all along s)."""

    dy: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    coat: CoatFields
    f_n: np.ndarray
    f_t: np.ndarray
    f_z: np.ndarray


def _terms(pb: ForwardProblem, s: np.ndarray, y: np.ndarray, F_pN: float) -> _Terms:
    """The state equations of the module docstring (dimensional)."""
    psi, r, _z, H, L, lam, A = y
    sin, cos = np.sin(psi), np.cos(psi)
    c2 = sin / r
    c1 = 2 * H - c2
    K = c1 * c2
    cf = pb.fields(s, r, cos, A)
    dH = H - cf.C_per_nm
    g = F_pN * pb.load.weight(A)
    if pb.load.direction == "axial":
        f_n, f_t, f_z = g * cos, g * sin, g
    else:
        f_n, f_t, f_z = g, np.zeros_like(g), g * cos
    k = cf.kappa_pn_nm
    dy = np.empty_like(y)
    dy[0] = c1
    dy[1] = cos
    dy[2] = sin
    dy[3] = (L / r - cf.kappa_s_pn * dH) / k + cf.C_s_per_nm2
    dy[4] = r * (f_n + pb.P0 - 2 * k * dH * (2 * H * H - K) + 2 * H * (k * dH * dH + lam))
    dy[5] = -cf.kappa_s_pn * dH * dH + 2 * k * dH * cf.C_s_per_nm2 - f_t
    dy[6] = 2 * np.pi * r
    return _Terms(dy, c1, c2, cf, f_n, f_t, f_z)


@dataclass(frozen=True)
class ShapeSolution:
    """A solved forward problem (docs/model.md §12.7 for the names).

    Attributes
    ----------
    meridian : the shape on a fine grid from the pole (None when the solve failed).
    lambda_pn_per_nm : total tension along s (§12.2: equal to lambda_far outside the coat).
    f_z_mpa, f_n_mpa : the applied actin force density, axial (f . e_z) and normal (f . n)
        components, MPa (< 0 on the tip: a pull into the cell).
    kappa_pn_nm, kappa_s, C_per_nm, C_s : the coat fields kappa, C and their s-derivatives.
    F_pN : the load parameter (given for force control, found for displacement control).
    F_axial_pN : int f . e_z dA (equals F_pN for an axial force).
    depth_nm : height of the far field above the pole.
    control : "force", "depth" or "arclength" (depth and load both found, continuation).
    nodes_s_nm, state : the solver's mesh and state (7 x n: psi, r, z, H, L, lambda, A), the
        starting point of a continuation step.
    rms_residual : the largest relative rms collocation residual over the mesh intervals.
    """

    problem: ForwardProblem
    meridian: Meridian | None
    lambda_pn_per_nm: np.ndarray
    f_z_mpa: np.ndarray
    f_n_mpa: np.ndarray
    kappa_pn_nm: np.ndarray
    kappa_s: np.ndarray
    C_per_nm: np.ndarray
    C_s: np.ndarray
    F_pN: float
    F_axial_pN: float
    depth_nm: float
    control: Control
    status: Status
    message: str
    elapsed_s: float
    nodes_s_nm: np.ndarray
    state: np.ndarray
    rms_residual: float

    @property
    def neck_radius_nm(self) -> float | None:
        """Smallest r past the widest point (§12.1); None without a neck or a shape."""
        return None if self.meridian is None else self.meridian.neck_radius_nm

    @property
    def psi_max_deg(self) -> float:
        return float("nan") if self.meridian is None else float(
            np.degrees(self.meridian.psi.max()))

    def summary(self) -> dict[str, Any]:
        """Scalars with units, for summary.json."""
        return {"status": str(self.status), "message": self.message, "control": self.control,
                "depth_nm": self.depth_nm, "F_pN": self.F_pN, "F_axial_pN": self.F_axial_pN,
                "neck_radius_nm": self.neck_radius_nm, "psi_max_deg": self.psi_max_deg,
                "n_nodes": int(self.nodes_s_nm.size), "rms_residual": self.rms_residual,
                "elapsed_s": self.elapsed_s}


def axial_resultant(sol: ShapeSolution) -> np.ndarray:
    """F_mem(s) = 2 pi r [(lambda + kappa (H-C)^2 - M c1) sin psi - M' cos psi], pN
    (docs/model.md §12.5), on the solution's grid; F_mem(s) = -int_0^s (f.e_z + P0 cos psi) dA."""
    m = sol.meridian
    if m is None:
        raise ValueError("axial_resultant: the solve failed, there is no shape")
    dH = m.H_per_nm - sol.C_per_nm
    M = sol.kappa_pn_nm * dH
    M_s = sol.kappa_s * dH + sol.kappa_pn_nm * (m.H_s - sol.C_s)
    lam = sol.lambda_pn_per_nm
    return 2 * np.pi * m.r_nm * ((lam + sol.kappa_pn_nm * dH * dH - M * m.c1_per_nm)
                                 * np.sin(m.psi) - M_s * np.cos(m.psi))


# ---------------------------------------------------------------------------- the solve


def _flat_guess(pb: ForwardProblem, depth_nm: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes s and a state near a flat membrane (a shallow Gaussian dimple of the depth)."""
    span = pb.R_far_nm - pb.s_eps_nm
    s = pb.s_eps_nm + span * np.linspace(0.0, 1.0, 400) ** 2
    w = max(2 * pb.length_scale_nm, 20.0)
    z = -depth_nm * np.exp(-(s / w) ** 2)
    psi = np.arctan(2 * depth_nm * s / w**2 * np.exp(-(s / w) ** 2))
    y = np.array([psi, s, z, np.zeros_like(s), np.zeros_like(s),
                  np.full_like(s, pb.lambda_far), np.pi * s * s])
    return s, y


def _pole_residuals(pb: ForwardProblem, ya: np.ndarray, F_pN: float) -> list[float]:
    """Series limits at s_eps (module docstring): r = s, psi = H s, L = Q s^2/2, A = pi s^2."""
    e = pb.s_eps_nm
    Q = _terms(pb, np.array([e]), ya[:, None], F_pN).dy[4, 0] / ya[1]
    return [ya[1] - e, ya[0] - ya[3] * e, ya[4] - 0.5 * Q * e * e, ya[6] - np.pi * e * e]


@dataclass(frozen=True)
class ArcStep:
    """A pseudo-arclength step in the (depth, load) plane, scaled by l and kappa_B/l: the next
    point is the one at distance ``step`` from (depth_nm, F_pN) along the unit ``tangent``
    (d/l, F l/kappa_B), i.e. tangent . ((d - d0)/l, (F - F0) l/kappa_B) = step."""

    depth_nm: float
    F_pN: float
    tangent: tuple[float, float]
    step: float


def solve_shape(problem: ForwardProblem, control: Control, value: float,
                guess: ShapeSolution | None = None, F_guess_pN: float | None = None,
                predictor: tuple[np.ndarray, np.ndarray, float, float, float] | None = None,
                arc: ArcStep | None = None) -> ShapeSolution:
    """Solve the forward problem at load ``value`` (pN, control="force"), at depth ``value``
    (nm, control="depth"), or one pseudo-arclength step ``arc`` (control="arclength", ``value``
    the starting depth, both load and depth unknown).

    Parameters
    ----------
    guess : a converged solution to start from (continuation); None: a flat start.
    F_guess_pN : the starting load for displacement control (default: that of ``guess``, or
        -2 pi lambda_far depth / ln(R_far / l), the small-depth stiffness of a tense membrane).
    predictor : (nodes_s_nm, state, span_nm, F_pN, depth_nm), overrides ``guess`` (an
        extrapolated start from the continuation).

    Returns
    -------
    ShapeSolution, with status FAILED and solve_bvp's message when it does not converge.
    """
    if control not in ("force", "depth", "arclength") or (control == "arclength") != (
            arc is not None):
        raise ValueError(f"solve_shape: control={control!r} is not 'force' or 'depth', or "
                         "'arclength' with an ArcStep")
    t0 = time.perf_counter()
    pb, sc = problem, problem._scales()
    ell, kB = pb.length_scale_nm, pb.kappa_B
    F_sc = kB / ell
    d0 = value
    if predictor is not None:
        s_nodes, y0, span, F0, d0 = predictor
    elif guess is not None:
        s_nodes, y0, F0 = guess.nodes_s_nm, guess.state, guess.F_pN
        span = s_nodes[-1] - pb.s_eps_nm
    else:
        s_nodes, y0 = _flat_guess(pb, value if control != "force" else 0.0)
        span = s_nodes[-1] - pb.s_eps_nm
        F0 = -2 * np.pi * pb.lambda_far * value / np.log(pb.R_far_nm / ell)
    if control == "force":
        F0 = value
    elif F_guess_pN is not None:
        F0 = F_guess_pN
    t_nodes = (s_nodes - pb.s_eps_nm) / span
    p0 = [span / ell]
    if control != "force":
        p0.append(F0 / F_sc)
    if control == "arclength":
        p0.append(d0 / ell)

    def unpack(p):
        F = value if control == "force" else p[1] * F_sc
        depth = p[2] * ell if control == "arclength" else value
        return p[0] * ell, F, depth

    def fun(t, ys, p):
        span_, F, _ = unpack(p)
        s = pb.s_eps_nm + span_ * t
        return span_ * _terms(pb, s, ys * sc[:, None], F).dy / sc[:, None]

    def bc(ya_s, yb_s, p):
        _, F, depth = unpack(p)
        ya, yb = ya_s * sc, yb_s * sc
        res = [*(np.array(_pole_residuals(pb, ya, F)) / sc[[1, 0, 4, 6]]),
               yb[0], yb[2] / ell, (yb[5] - pb.lambda_far) / sc[5], (yb[1] - pb.R_far_nm) / ell]
        if control != "force":
            z_pole = ya[2] - 0.5 * ya[3] * pb.s_eps_nm**2
            res.append((z_pole + depth) / ell)
        if arc is not None:
            res.append(arc.tangent[0] * (depth - arc.depth_nm) / ell
                       + arc.tangent[1] * (F - arc.F_pN) / F_sc - arc.step)
        return np.array(res)

    try:
        with np.errstate(all="ignore"):
            res = solve_bvp(fun, bc, t_nodes, y0 / sc[:, None], np.array(p0), tol=pb.tol,
                            max_nodes=pb.max_nodes)
        ok, msg = bool(res.success), str(res.message)
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
        res, ok, msg = None, False, f"solve_bvp raised {type(exc).__name__}: {exc}"
    if res is None:
        return _failed(pb, control, value, msg, time.perf_counter() - t0)
    span, F, _ = unpack(res.p)
    s_nodes = pb.s_eps_nm + span * res.x
    state = res.y * sc[:, None]
    if ok:
        bad = _implausible(pb, state)
        ok, msg = (False, bad) if bad else (True, msg)
    if not ok:
        return _failed(pb, control, value, msg, time.perf_counter() - t0, s_nodes, state, F)
    rms = float(np.max(res.rms_residuals)) if res.rms_residuals.size else 0.0
    return _assemble(pb, control, res, span, F, s_nodes, state, rms, msg,
                     time.perf_counter() - t0)


def _implausible(pb: ForwardProblem, state: np.ndarray) -> str:
    """Why a converged state is not a membrane (empty when it is one)."""
    if not np.all(np.isfinite(state)):
        return "the solution contains NaN or inf"
    if np.any(state[1] <= 0):
        return "the meridian crosses the axis (r <= 0)"
    return ""


def _failed(pb, control, value, msg, elapsed, s_nodes=None, state=None, F=np.nan
            ) -> ShapeSolution:
    e = np.empty(0)
    return ShapeSolution(pb, None, e, e, e, e, e, e, e,
                         value if control == "force" else float(F), float("nan"),
                         value if control == "depth" else float("nan"), control,
                         Status.FAILED, f"{control} control at {value:g}: {msg}", elapsed,
                         e if s_nodes is None else s_nodes,
                         np.empty((7, 0)) if state is None else state, float("nan"))


def _fine_grid(pb: ForwardProblem, s_nodes: np.ndarray) -> np.ndarray:
    """The pole, then the solver's nodes with REFINE points per interval, no two closer than
    POLE_SERIES l / 2: off the pole the curvatures of a Meridian divide by r, and a point at
    r << l would turn the solver's tolerance into a large error there."""
    t = np.linspace(0.0, 1.0, REFINE + 1)[:-1]
    fine = (s_nodes[:-1, None] + np.diff(s_nodes)[:, None] * t).ravel()
    h = 0.5 * POLE_SERIES * pb.length_scale_nm
    keep = [0.0]
    for x in fine:
        if x - keep[-1] >= h:
            keep.append(float(x))
    if s_nodes[-1] - keep[-1] < h:
        keep.pop()
    return np.array([*keep, s_nodes[-1]])


def _assemble(pb, control, res, span, F, s_nodes, state, rms, msg, elapsed) -> ShapeSolution:
    """The meridian and the fields on the fine grid, from the solver's continuous solution."""
    sc = pb._scales()
    s = _fine_grid(pb, s_nodes)
    off = s[1:]
    y = res.sol((off - pb.s_eps_nm) / span) * sc[:, None]
    tm = _terms(pb, off, y, F)
    psi, r, _z, H, L, lam, _A = y
    sin, cos = np.sin(psi), np.cos(psi)
    c1, c2, cf = tm.c1, tm.c2, tm.coat
    H_s = tm.dy[3]
    c2_s = cos * (c1 - c2) / r
    psi_ss = 2 * H_s - c2_s
    d, d_s = c1 - c2, psi_ss - c2_s
    c2_ss = (-sin * c1 * d + cos * d_s - cos * c2_s) / r
    u = L / r - cf.kappa_s_pn * (H - cf.C_per_nm)
    u_s = (tm.dy[4] / r - L * cos / r**2 - cf.kappa_ss_pn_per_nm * (H - cf.C_per_nm)
           - cf.kappa_s_pn * (H_s - cf.C_s_per_nm2))
    H_ss = (u_s * cf.kappa_pn_nm - u * cf.kappa_s_pn) / cf.kappa_pn_nm**2 + cf.C_ss_per_nm3
    psi_sss = 2 * H_ss - c2_ss
    # the pole: psi = 0, c1 = c2 = H, psi'' = 0 (psi odd in s); the rest as at s_eps
    pole = state[:, 0]  # at s_eps: H, lambda and z there are the pole's to O(s_eps^2)
    z_pole = pole[2] - 0.5 * pole[3] * pb.s_eps_nm**2
    # on the axis c2'' = psi'''/3 (§12.1), so psi''' = (3/2) H''; H'' is even in s:
    # extrapolated in s^2 from the first two points
    H_ss0 = H_ss[0] - (H_ss[1] - H_ss[0]) * off[0] ** 2 / (off[1] ** 2 - off[0] ** 2)
    mer = Meridian.from_psi(s, np.r_[0.0, psi], np.r_[pole[3], c1], np.r_[0.0, psi_ss],
                            np.r_[1.5 * H_ss0, psi_sss], z_pole_nm=z_pole)
    zero = np.zeros(1)
    g0 = pb.fields(zero, zero, np.ones(1), zero)
    g = F * pb.load.weight(zero)  # on the pole n = e_z: both components are g

    def col(pole, arr):
        return np.r_[pole[0], arr]

    f_z, f_n = col(g, tm.f_z), col(g, tm.f_n)
    F_axial = float(simpson(f_z * 2 * np.pi * mer.r_nm, x=s))
    return ShapeSolution(pb, mer, col(pole[5:6], lam), f_z, f_n,
                         col(g0.kappa_pn_nm, cf.kappa_pn_nm), col(g0.kappa_s_pn, cf.kappa_s_pn),
                         col(g0.C_per_nm, cf.C_per_nm), col(g0.C_s_per_nm2, cf.C_s_per_nm2),
                         float(F), F_axial, mer.depth_nm, control, Status.CONVERGED,
                         msg, elapsed, s_nodes, state, rms)


def solve_force(problem: ForwardProblem, F_pN: float, guess: ShapeSolution | None = None
                ) -> ShapeSolution:
    """The shape under the load F_pN (< 0: a pull into the cell); force control."""
    return solve_shape(problem, "force", F_pN, guess)


def solve_depth(problem: ForwardProblem, depth_nm: float, guess: ShapeSolution | None = None,
                F_guess_pN: float | None = None) -> ShapeSolution:
    """The shape of the given depth and the load that holds it; displacement control."""
    return solve_shape(problem, "depth", depth_nm, guess, F_guess_pN)
