"""Figures of an inversion (the paper's Figs. 7-9): g(R), and f_sim against f_target.

Built with ``matplotlib.figure.Figure`` (no pyplot, no backend switch); each function returns
the Figure for the caller to save or restyle. No layout engine: ``inverse.io`` saves them with
``bbox_inches="tight"``, which already takes in every label (a ``tight_layout`` before it drew
each figure once more for nothing, 0.05-0.1 s).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from endoforce.inverse.inversion import InversionResult


def plot_growth_profile(result: InversionResult) -> Figure:
    """g against the reference radius R (the membrane position x in the membrane growth frame,
    docs/model.md §7 "Frames"), with the hole radius (g = 0.5) marked."""
    fig = Figure(figsize=(5, 3.5))
    ax = fig.subplots()
    ax.plot(result.r_nm, result.g, color="C0")
    membrane = result.growth_frame == "membrane"
    R, x = result.hole_radius_nm, result.hole_radius_spatial_nm
    ax.axvline(x if membrane else R, color="0.5", ls="--", lw=0.8,
               label=(f"g = 0.5 at x = {x:.1f} nm (R = {R:.1f} nm)" if membrane else
                      f"g = 0.5 at R = {R:.1f} nm (x = {x:.1f} nm)"))
    ax.set_xlabel("membrane position x (nm)" if membrane else "reference radius R (nm)")
    ax.set_ylabel("normalised growth g")
    ax.set_title(f"growth profile ({result.method}, mu_A = {result.mu_A_mpa * 1e3:.0f} kPa)")
    ax.legend(fontsize=8, loc="lower right")
    return fig


def plot_force_fit(result: InversionResult) -> Figure:
    """Simulated against required force on the membrane (spatial frame); linear-strain fits
    are drawn normalised, as they are compared (docs/model.md §8)."""
    fig = Figure(figsize=(5, 3.5))
    ax = fig.subplots()
    f_t, f_s, f_r = result.f_target_mpa, result.f_sim_mpa, result.f_sim_ref_mpa
    unit = "MPa"
    if result.linear:
        f_t = f_t / np.max(np.abs(f_t))
        f_s = f_s / max(np.max(np.abs(f_s)), 1e-300)
        f_r = f_r / max(np.max(np.abs(f_r)), 1e-300)
        unit = "normalised"
    ax.plot(result.r_nm, f_t, color="k", label="required f_A")
    ax.plot(result.r_nm, f_s, color="C3", label=f"simulated, spatial (E_A = {result.E_A:.3f})")
    ax.plot(result.r_nm, f_r, color="C3", ls=":",
            label=f"simulated at reference R (E_A = {result.E_A_reference:.3f})")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel("r (nm)")
    ax.set_ylabel(f"force density ({unit})")
    ax.legend(fontsize=8)
    return fig
