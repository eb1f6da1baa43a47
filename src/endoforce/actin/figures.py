"""Figures of the growth model: G_zz and sigma_zz on the deformed network (the paper's Fig. 5)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import ngsolve as ngs  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from endoforce.actin.forward import GrowthResult  # noqa: E402


def _deformed_triangulation(result: GrowthResult) -> tuple[mtri.Triangulation, np.ndarray]:
    """Triangles on the deformed vertices and, per triangle, its element number."""
    mesh = result.mesh
    u = result.displacement()
    pts = np.array([v.point for v in mesh.vertices])
    disp = u(mesh(pts[:, 0], pts[:, 1]))
    tris, elnr = [], []
    for el in mesh.Elements(ngs.VOL):
        tris.append([v.nr for v in el.vertices])
        elnr.append(el.nr)
    tri = mtri.Triangulation(pts[:, 0] + disp[:, 0], pts[:, 1] + disp[:, 1], np.array(tris))
    return tri, np.array(elnr)


def element_means(result: GrowthResult) -> dict[str, np.ndarray]:
    """G_zz and Cauchy sigma_zz averaged over each element's integration points."""
    fields = result.model.integration_point_fields(result)
    el = fields["element"]
    n = int(el.max()) + 1
    count = np.bincount(el, minlength=n)
    return {k: np.bincount(el, weights=fields[k], minlength=n) / count
            for k in ("G_zz", "sigma_zz")}


def growth_figure(result: GrowthResult) -> Figure:
    """Two panels on the deformed network: G_zz and sigma_zz (MPa), plus f_sim on the membrane.

    Axes: spatial radius x and depth into the cell, nm (depth drawn downward like the paper).
    """
    tri, elnr = _deformed_triangulation(result)
    means = element_means(result)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    flipped = mtri.Triangulation(tri.x, -tri.y, tri.triangles)
    for ax, key, cmap, label in ((axes[0], "G_zz", "viridis", "growth G_zz"),
                                 (axes[1], "sigma_zz", "RdBu_r", "Cauchy sigma_zz (MPa)")):
        vals = means[key][elnr]
        kw = {}
        if key == "sigma_zz":
            lim = float(np.max(np.abs(vals))) or 1.0
            kw = dict(vmin=-lim, vmax=lim)
        pc = ax.tripcolor(flipped, facecolors=vals, cmap=cmap, **kw)
        ax.set_aspect("equal")
        ax.set_xlabel("x (nm)")
        ax.set_ylabel("depth into the cell (nm)")
        ax.set_title(label)
        fig.colorbar(pc, ax=ax, shrink=0.8)
    ax = axes[2]
    ax.plot(result.r_nm, result.f_sim_mpa, label="f_sim (spatial x)")
    ax.plot(result.r_nm, result.f_sim_ref_mpa, "--", label="f_sim (reference R)")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("r (nm)")
    ax.set_ylabel("force density on the membrane (MPa)")
    ax.set_title(f"t = {result.t:.3g}, peak pull {result.peak_pull_mpa:.3g} MPa")
    ax.legend()
    return fig
