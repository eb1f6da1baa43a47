"""Figures of membranes of any depth (docs/model.md §12): matplotlib Figures from results.

- :func:`membrane_force_figure`: the meridian (both halves) coloured by the required actin force,
  with arrows of the force along it;
- :func:`forces_along_s_figure`: the force components and the tension along the arc length;
- :func:`sites_force_depth_figure`: many sites' required force against their depth, with
  bands, the sites one meridian does not describe marked.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure

from endoforce.app.plots import fixed_margins
from endoforce.forces.balance import ForceBalance

if TYPE_CHECKING:
    from endoforce.forces.meridian.geometry import Meridian

#: Arrows drawn along each half of the membrane picture.
N_ARROWS = 24


def _force_vectors(b: ForceBalance) -> tuple[np.ndarray, np.ndarray]:
    """(r, z) components of the actin force density at each point, MPa."""
    m, st = b.meridian, b.state
    n_r, n_z = -np.sin(m.psi), np.cos(m.psi)
    t_r, t_z = np.cos(m.psi), np.sin(m.psi)
    return st.f_A_n_mpa * n_r + st.f_A_t_mpa * t_r, st.f_A_n_mpa * n_z + st.f_A_t_mpa * t_z


def membrane_force_figure(b: ForceBalance, title: str | None = None,
                          status: str = "converged") -> Figure:
    """The membrane's meridian, mirrored about the axis, coloured by the actin force's axial
    component f_A . e_z (blue: pulling into the cell), with arrows of the force vector; the
    forces stage's ``status``, on a second title line, when it is not converged (a force
    from a meridian that does not describe the site must not read as a trusted one)."""
    m = b.meridian
    warn = status != "converged"
    fig = fixed_margins((6.4, 4.4 if warn else 4.2), left=0.8, bottom=0.55, right=0.2,
                        top=0.55 if warn else 0.35)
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
           title=(title or (f"Required actin force: depth {b.depth_nm:.1f} nm{neck}, "
                            f"F_axial {b.F_axial_pN:.0f} pN"))
           + (f"\nforces {status}: see summary.json" if warn else ""))
    return fig


def meridian_fit_figure(m: Meridian, halves: Sequence[Any], status: str,
                        rms_nm: float) -> Figure:
    """The traced halves (grey points, mirrored to one side) and the fitted mean meridian
    ``m`` (docs/model.md §12.1), with its depth and neck, the fit's rms and its ``status``
    when it is not converged. Plain data, so that the drawing process needs no scipy (the fit
    object holds scipy's splines)."""
    fig = Figure(figsize=(5.8, 4.2), layout="constrained")
    ax = fig.subplots()
    for h in halves:
        ax.plot(np.abs(h.r_nm), h.z_nm, ".", color="0.7", ms=2)
    ax.plot(m.r_nm, m.z_nm, "k", lw=2, label="mean meridian")
    ax.plot(-m.r_nm, m.z_nm, "k", lw=2)
    ax.set_aspect("equal", adjustable="datalim")
    neck = "" if m.neck_radius_nm is None else f", neck radius {m.neck_radius_nm:.1f} nm"
    # a fit one meridian does not describe says so where the reader looks (docs/model.md §12.1)
    stopped = "" if status == "converged" else f"\nfit {status}: see summary.json"
    ax.set(xlabel="r (nm)", ylabel="z (nm)",
           title=f"{len(halves)} halves, depth {m.depth_nm:.1f} nm{neck}, "
                 f"rms {rms_nm:.2f} nm{stopped}")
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


#: Colours of the sites whose fit converged and of those it stopped on (flagged).
SITE_COLOURS = {"converged": "C0", "stopped": "C3"}
#: The forces :func:`sites_force_depth_figure` draws (sites.csv's ``{name}_pN``), and their axis.
SITE_FORCE_LABELS = {"F_A": r"required actin force $F_A$ (pN)",
                     "F_axial": r"total axial actin force $F_{axial}$ (pN)",
                     "F_axial_res": r"axial actin force $F_{axial,res}$ (pN)"}


def _number(row: Mapping[str, Any], key: str) -> float:
    """A row's value as a float (rows of sites.csv read back hold strings; "" is NaN)."""
    try:
        return float(row.get(key))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return float("nan")


def _limits(rows: Sequence[Mapping[str, Any]], name: str) -> np.ndarray:
    """(n, 2) lower and upper limits ``{name}_lo_pN``, ``{name}_hi_pN`` of the rows, NaN where
    a row has none."""
    return np.array([[_number(r, f"{name}_lo_pN"), _number(r, f"{name}_hi_pN")] for r in rows],
                    float).reshape(-1, 2)


def sites_force_depth_figure(rows: Sequence[Mapping[str, Any]], force: str = "F_A") -> Figure:
    """Every site's force against its depth below the far field: sites whose fit converged as
    filled circles, stopped (flagged) sites open, with the range of the force over their sides
    alone; the 5-95 % bootstrap band as error bars where the rows have one (``--bands``).
    Failed sites have no forces: they are left out and counted in the title.

    Parameters
    ----------
    rows : the rows of sites.csv (:func:`endoforce.app.sites.site_row`, or the file read back
        with ``csv.DictReader``).
    force : a key of :data:`SITE_FORCE_LABELS`: F_A, the pull of the pulling region
        (docs/model.md §6 and §12.7, the paper's required actin force; the default), F_axial
        (the integral of f_A · e_z) or F_axial_res (the same from the stress resultant,
        §12.5); ``endoforce sites`` draws :func:`endoforce.app.sites.figure_force`.
    """
    if force not in SITE_FORCE_LABELS:
        raise ValueError(f"force={force!r} is not one of {', '.join(SITE_FORCE_LABELS)}")
    fig = fixed_margins((5.0, 3.6), left=0.8, bottom=0.55, right=0.15, top=0.35)
    ax = fig.subplots()
    failed = sum(r.get("status") == "failed" for r in rows)
    drawn = [r for r in rows if r.get("status") != "failed"
             and np.isfinite(_number(r, "depth_nm")) and np.isfinite(_number(r, f"{force}_pN"))]
    banded = False
    handles = []
    for group, colour in SITE_COLOURS.items():
        members = [r for r in drawn if (r.get("status") == "converged") == (group == "converged")]
        if not members:
            continue
        x = np.array([_number(r, "depth_nm") for r in members])
        y = np.array([_number(r, f"{force}_pN") for r in members])
        band = _limits(members, f"{force}_band")
        yerr = np.abs(np.vstack([y - band[:, 0], band[:, 1] - y]))
        has_band = np.isfinite(yerr).all(axis=0)
        banded |= bool(has_band.any())
        yerr[:, ~has_band] = 0.0
        label = (f"converged ({len(members)})" if group == "converged"
                 else f"stopped: flagged ({len(members)})")
        handles.append(ax.errorbar(
            x, y, yerr=yerr if has_band.any() else None, fmt="o", ms=5, mew=1.2, color=colour,
            mfc=colour if group == "converged" else "white", ecolor=colour, elinewidth=0.8,
            capsize=2.5, zorder=3, label=label))
        if group == "stopped":
            sides = _limits(members, f"{force}_sides")
            ok = np.isfinite(sides).all(axis=1)
            if ok.any():
                handles.append(ax.vlines(x[ok], sides[ok, 0], sides[ok, 1], colors=colour,
                                         linestyles=":", lw=1.2, zorder=2,
                                         label="stopped: each side alone"))
    if not drawn:
        ax.text(0.5, 0.5, "no site has forces", transform=ax.transAxes, ha="center",
                va="center", color="0.4")
    ax.set_xlabel("depth below the far field (nm)")
    ax.set_ylabel(SITE_FORCE_LABELS[force])
    if force == "F_A":  # a size: |the pulling region's force|
        ax.set_ylim(bottom=0.0)
    else:
        ax.axhline(0.0, color="0.6", lw=0.6)
    no_force = len(rows) - failed - len(drawn)
    left_out = (f", {failed} failed" if failed else "") + (
        f", {no_force} without depth or force" if no_force else "")
    ax.set_title(f"{len(rows)} sites: {len(drawn)} shown{left_out}", fontsize=10)
    ax.grid(True, color="0.9", lw=0.6, zorder=0)
    ax.set_axisbelow(True)
    if handles:
        title = "error bars: 5-95 % bootstrap band" if banded else None
        ax.legend(handles=handles, fontsize=8, title=title, title_fontsize=8, frameon=False,
                  loc="best")
    return fig
