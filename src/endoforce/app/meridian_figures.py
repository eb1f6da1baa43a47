"""Figures of membranes of any depth (docs/model.md §12): matplotlib Figures from results.

- :func:`membrane_force_figure`: the meridian (both halves) coloured by the required actin force,
  with arrows of the force along it;
- :func:`forces_along_s_figure`: the force components and the tension along the arc length;
- :func:`sites_figure`: many sites' total force against their depth, with bands.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure

from endoforce.app.plots import fixed_margins
from endoforce.forces.balance import ForceBalance

#: Arrows drawn along each half of the membrane picture.
N_ARROWS = 24


def _force_vectors(b: ForceBalance) -> tuple[np.ndarray, np.ndarray]:
    """(r, z) components of the actin force density at each point, MPa."""
    m, st = b.meridian, b.state
    n_r, n_z = -np.sin(m.psi), np.cos(m.psi)
    t_r, t_z = np.cos(m.psi), np.sin(m.psi)
    return st.f_A_n_mpa * n_r + st.f_A_t_mpa * t_r, st.f_A_n_mpa * n_z + st.f_A_t_mpa * t_z


def membrane_force_figure(b: ForceBalance, title: str | None = None) -> Figure:
    """The membrane's meridian, mirrored about the axis, coloured by the actin force's axial
    component f_A . e_z (blue: pulling into the cell), with arrows of the force vector."""
    m = b.meridian
    fig = fixed_margins((6.4, 4.2), left=0.8, bottom=0.55, right=0.2, top=0.35)
    ax = fig.subplots()
    fz = b.state.f_A_z_mpa
    lim = float(np.max(np.abs(fz))) or 1.0
    norm = TwoSlopeNorm(vcenter=0.0, vmin=-lim, vmax=lim)
    for sign in (1.0, -1.0):
        pts = np.column_stack([sign * m.r_nm, m.z_nm]).reshape(-1, 1, 2)
        segs = np.concatenate([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="coolwarm", norm=norm, linewidths=3)
        lc.set_array(0.5 * (fz[1:] + fz[:-1]))
        ax.add_collection(lc)
    fr, fzv = _force_vectors(b)
    idx = np.linspace(0, m.s_nm.size - 1, N_ARROWS).astype(int)
    span = max(float(np.ptp(m.r_nm)), float(np.ptp(m.z_nm)), 1.0)
    scale = 0.12 * span / max(float(np.max(np.hypot(fr, fzv))), 1e-12)
    for sign in (1.0, -1.0):
        ax.quiver(sign * m.r_nm[idx], m.z_nm[idx], sign * fr[idx] * scale, fzv[idx] * scale,
                  angles="xy", scale_units="xy", scale=1.0, width=0.003, color="k")
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    fig.colorbar(lc, ax=ax, label=r"$f_A\cdot e_z$ (MPa)")
    neck = "" if b.neck_radius_nm is None else f", neck {b.neck_radius_nm:.1f} nm"
    ax.set(xlabel="r (nm)", ylabel="z (nm)",
           title=title or (f"Required actin force: depth {b.depth_nm:.1f} nm{neck}, "
                           f"F_axial {b.F_axial_pN:.0f} pN"))
    return fig


def meridian_fit_figure(mean: Any) -> Figure:
    """The traced halves (grey points, mirrored to one side) and the fitted mean meridian
    (docs/model.md §12.1), with its depth and neck."""
    m = mean.meridian
    fig = Figure(figsize=(5.8, 4.2), layout="constrained")
    ax = fig.subplots()
    for h in mean.halves:
        ax.plot(np.abs(h.r_nm), h.z_nm, ".", color="0.7", ms=2)
    ax.plot(m.r_nm, m.z_nm, "k", lw=2, label="mean meridian")
    ax.plot(-m.r_nm, m.z_nm, "k", lw=2)
    ax.set_aspect("equal", adjustable="datalim")
    neck = "" if m.neck_radius_nm is None else f", neck radius {m.neck_radius_nm:.1f} nm"
    ax.set(xlabel="r (nm)", ylabel="z (nm)",
           title=f"{len(mean.halves)} halves, depth {m.depth_nm:.1f} nm{neck}, "
                 f"rms {mean.rms_residual_nm:.2f} nm")
    ax.legend(fontsize=8)
    return fig


def forces_along_s_figure(b: ForceBalance) -> Figure:
    """Along s: the actin force (normal and axial components), the parts of the balance
    (membrane, coat, wall, turgor) and the tension lambda(s)."""
    m, st = b.meridian, b.state
    fig = Figure(figsize=(6.0, 6.4), layout="constrained")
    ax, ax2, ax3 = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2, 1.4]})
    s = m.s_nm[1:]
    sl = slice(1, None)
    ax.plot(s, st.f_A_n_mpa[sl], "k", lw=2, label=r"$f_A\cdot n$")
    ax.plot(s, st.f_A_z_mpa[sl], "C3--", lw=1.2, label=r"$f_A\cdot e_z$")
    if not np.isnan(b.s_W_nm):
        ax.axvline(b.s_W_nm, color="0.5", ls="--", lw=0.8)
    ax.set(ylabel="actin force (MPa)",
           title=f"{b.direction} actin force, {b.coat} coat, wall {b.wall_model}")
    ax.legend(fontsize=7)
    ax2.plot(s, st.f_M_mpa[sl], "C1", label=r"$f_M$")
    ax2.plot(s, st.f_coat_mpa[sl], "C2", label="coat")
    ax2.plot(s, b.f_W_mpa[sl], "C0", label=r"$f_W$")
    ax2.axhline(b.params.P0, color="C4", lw=1, label=r"$P_0$")
    ax2.set(ylabel="MPa")
    ax2.legend(fontsize=7)
    ax3.plot(s, st.lam_pn_per_nm[sl], "C5")
    ax3.set(xlabel="s (nm)", ylabel=r"$\lambda$ (pN/nm)")
    for a in (ax, ax2):
        a.axhline(0, color="0.6", lw=0.6)
    return fig


def sites_figure(rows: Sequence[dict[str, Any]]) -> Figure:
    """Each site's total axial force (and F_A) against its depth, 5-95 % bands as error bars."""
    fig = Figure(figsize=(5.8, 4.0), layout="constrained")
    ax = fig.subplots()
    ok = [r for r in rows if r.get("status") != "failed" and np.isfinite(r.get("depth_nm", np.nan))]
    x = np.array([r["depth_nm"] for r in ok], float)
    # F_A is the size of a pull: drawn with the axial force's sign (< 0 pulls into the cell)
    for key, band, sign, style, label in (
            ("F_axial_res_pN", "F_axial_res_band_pN", 1.0, "o", r"$F_{axial}$ (resultant)"),
            ("F_A_pN", "F_A_band_pN", -1.0, "s", r"$F_A$ (pulling region)")):
        y = sign * np.array([r.get(key, np.nan) for r in ok], float)
        limits = np.sort(sign * np.array([r.get(band) or (r.get(key, np.nan),) * 2 for r in ok],
                                         float).reshape(-1, 2), axis=1)
        yerr = np.vstack([y - limits[:, 0], limits[:, 1] - y])
        yerr[~np.isfinite(yerr)] = 0.0
        ax.errorbar(x, y, yerr=np.abs(yerr), fmt=style, ms=4, capsize=2, label=label)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set(xlabel="depth (nm)", ylabel="force (pN), < 0 pulls into the cell",
           title=f"{len(ok)} sites")
    ax.legend(fontsize=8)
    return fig
