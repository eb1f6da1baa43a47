"""The figure of a deep growth fit (docs/model.md §12.9): the growth profile g and the
required and fitted normal force along the membrane's arc length s. Built with
``matplotlib.figure.Figure`` (no pyplot, no scipy: drawn in the figures' worker)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure


def plot_deep_growth(s_nm: np.ndarray, g: np.ndarray, f_target_mpa: np.ndarray,
                     f_sim_mpa: np.ndarray, E_A: float, status: str) -> Figure:
    """g(s) above, f_target and f_sim along s below."""
    fig = Figure(figsize=(5.5, 5.0))
    ax_g, ax_f = fig.subplots(2, 1, sharex=True)
    ax_g.plot(s_nm, g, color="C0")
    ax_g.set_ylabel("growth profile g (normalised q)")
    ax_g.set_title(f"deep growth fit, bonded face ({status}, E_A = {E_A:.3f})", fontsize=9)
    ax_f.plot(s_nm, f_target_mpa, color="k", label="required f_A . n")
    ax_f.plot(s_nm, f_sim_mpa, color="C3", ls="--", label="simulated")
    ax_f.axhline(0.0, color="0.7", lw=0.6)
    ax_f.set_xlabel("arc length s from the pole (nm)")
    ax_f.set_ylabel("normal force (MPa)")
    ax_f.legend(fontsize=8)
    return fig
