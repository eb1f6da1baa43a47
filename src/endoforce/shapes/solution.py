"""A solved forward shape problem (docs/model.md §12.7, §12.8): the result object, the shape
and its fields on a fine grid, and the axial stress resultant (§12.5) that checks it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from scipy.integrate import simpson

from endoforce.forces.meridian.geometry import Meridian
from endoforce.results import Status
from endoforce.shapes.base import FlatPart
from endoforce.shapes.problem import ForwardProblem, _terms

Control = Literal["force", "depth", "arclength"]

#: The returned meridian's smallest step, as a fraction of the length scale l.
POLE_SERIES = 1e-2
#: Solver nodes between two of which the returned meridian gets this many points.
REFINE = 3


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
    depth_nm : depth of the pole below the outer end (the wall plane z = 0 with a base).
    control : "force", "depth" or "arclength" (depth and load both found, continuation).
    nodes_s_nm, state : the solver's mesh and state (7 x n: psi, r, z, H, L, lambda, A), the
        starting point of a continuation step.
    rms_residual : the largest relative rms collocation residual over the mesh intervals.
    flat : with base ``contact``, the membrane on the wall from the contact radius to R_b
        (:class:`endoforce.shapes.base.FlatPart`); the meridian is the free part, pole to r_c.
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
    flat: FlatPart | None = None

    @property
    def neck_radius_nm(self) -> float | None:
        """Smallest r past the widest point (§12.1); None without a neck or a shape."""
        return None if self.meridian is None else self.meridian.neck_radius_nm

    @property
    def psi_max_deg(self) -> float:
        return float("nan") if self.meridian is None else float(
            np.degrees(self.meridian.psi.max()))

    @property
    def contact_radius_nm(self) -> float:
        """r_c, where the membrane meets the wall (base contact); NaN otherwise."""
        return float("nan") if self.flat is None else self.flat.contact_radius_nm

    @property
    def z_max_nm(self) -> float:
        """Highest point of the membrane, nm: > 0 is inside the wall plane z = 0."""
        return float("nan") if self.meridian is None else float(self.meridian.z_nm.max())

    def summary(self) -> dict[str, Any]:
        """Scalars with units, for summary.json."""
        out = {"status": str(self.status), "message": self.message, "control": self.control,
               "depth_nm": self.depth_nm, "F_pN": self.F_pN, "F_axial_pN": self.F_axial_pN,
               "neck_radius_nm": self.neck_radius_nm, "psi_max_deg": self.psi_max_deg,
               "z_max_nm": self.z_max_nm, "n_nodes": int(self.nodes_s_nm.size),
               "rms_residual": self.rms_residual, "elapsed_s": self.elapsed_s}
        if self.flat is not None:
            out.update(contact_radius_nm=self.contact_radius_nm,
                       ring_force_pn_per_nm=self.flat.ring_force_pn_per_nm,
                       wall_force_pN=self.flat.wall_force_pN,
                       wall_pressure_min_mpa=float(self.flat.wall_pressure_mpa.min()))
        return out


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


def base_pull_pN(sol: ShapeSolution) -> float:
    """The pull -int f_A . e_z dA read off the outer end alone (docs/model.md §12.5, §12.8):
    F_mem + P0 pi r^2 at the end of the free membrane (the cap inside it is in balance), and
    with base ``contact`` F_mem + P0 pi R_b^2 at R_b less the wall's reaction on the flat part
    (the pull on the free part plus the actin's on the flat part)."""
    pb = sol.problem
    if sol.flat is not None:
        return sol.flat.F_mem_base_pN + pb.P0 * np.pi * pb.R_far_nm**2 - sol.flat.wall_force_pN
    r = sol.meridian.r_nm[-1]
    return float(axial_resultant(sol)[-1] + pb.P0 * np.pi * r * r)


def with_flat_part(sol: ShapeSolution, spacing_nm: float = 0.5) -> Meridian:
    """The whole membrane of a solution: with base ``contact`` the free part and then the
    membrane lying flat on the wall from the contact radius to R_b (psi = 0, z = 0, every
    derivative 0), as a tomogram would trace it; the meridian itself for the other bases."""
    m = sol.meridian
    if m is None:
        raise ValueError("with_flat_part: the solve failed, there is no shape")
    if sol.flat is None:
        return m
    r_c, R_b = float(m.r_nm[-1]), float(sol.problem.R_far_nm)
    n = max(int(np.ceil((R_b - r_c) / spacing_nm)), 2)
    ds = np.linspace(0.0, R_b - r_c, n + 1)[1:]
    zero = np.zeros_like(ds)
    return Meridian(np.r_[m.s_nm, m.s_nm[-1] + ds], np.r_[m.r_nm, r_c + ds],
                    np.r_[m.z_nm, zero + m.z_nm[-1]], np.r_[m.psi, zero],
                    np.r_[m.psi_s, zero], np.r_[m.psi_ss, zero], np.r_[m.psi_sss, zero])


def _failed(pb, control, value, msg, elapsed, s_nodes=None, state=None, F=np.nan
            ) -> ShapeSolution:
    """A failed solve: no shape; the last iterate's mesh and state when there is one."""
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


def _assemble(pb, control, res, span, F, s_nodes, state, rms, msg, elapsed, flat=None
              ) -> ShapeSolution:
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
                         msg, elapsed, s_nodes, state, rms, flat)
