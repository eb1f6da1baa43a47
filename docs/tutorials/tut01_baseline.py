# ruff: noqa: E402  (tutorial cells import what they use)
"""
# 1. The baseline run

The whole pipeline of `endoforce run` as one Python call, at the paper's baseline: the mean
early-endocytic profile, turgor P0 = 0.5 MPa, the continuum cell wall (docs/model.md §1 for
every parameter). We compare the headline numbers with Tweten, Bayly & Carlsson (2017) and draw
the required actin force f_A(r) with its parts.

Default meshes throughout (this run takes about 15 s on two cores).
"""

# %%
# ## Run it
#
# `endoforce.run` does what `endoforce run --out DIR` does: the forces stage, the paper's
# linear-strain growth fit, the full-magnitude growth fit (Gauss-Newton) and the estimates,
# writing every file (`summary.json`, `forces.csv`, `growth_profile.csv`, figures,
# `report.html`) into `out_dir` as each stage finishes.
import tempfile
from pathlib import Path

import endoforce

out_dir = Path(tempfile.mkdtemp()) / "endoforce-out"
result = endoforce.run(out_dir=out_dir)
print(result.status, f"in {result.elapsed_s:.1f} s")
print(sorted(p.name for p in out_dir.iterdir()))

# %%
# The run's `status` is the worst of its stages. "stopped" means a valid result whose solver
# ran out of budget before its own tolerance; the message says which budget:
print("forces     ", result.forces.status)
print("linear fit ", result.linear_fit.status, "-", result.linear_fit.message)
print("growth fit ", result.inversion.status, "-", result.inversion.message,
      "- reachable by growth:", result.inversion.reachable)

# %%
# ## The headline numbers against the paper
#
# R_W, where the actin force turns from pulling to pushing, is the one calibrated number (the
# Gaussian's β is chosen so that R_W = 48 nm, docs/model.md §9). The total pull F_A then
# follows from the physics with nothing tuned. The hole radius of the growth profile is where
# g reaches 0.5, measured where that material point sits on the membrane (the spatial frame;
# tutorial 4 shows why the frame matters).
b = result.forces.balance
fit = result.inversion
rows = [
    ("R_W (nm)", b.R_W_nm, "48"),
    ("F_A (pN)", b.F_A_pN, "2800"),
    ("peak pull (MPa)", b.peak_pull_mpa, "about P0 = 0.5"),
    ("net-force residual", b.net_force_residual, "-"),
    ("growth fit E_A (Gauss-Newton)", fit.E_A, "0.11 (paper's method)"),
    ("hole radius, spatial (nm)", fit.hole_radius_spatial_nm, "45-50"),
]
print(f"{'quantity':32s} {'endoforce':>10s}   paper")
for name, value, paper in rows:
    print(f"{name:32s} {value:10.4g}   {paper}")

# %%
# ## Where F_A comes from
#
# f_A(r) balances the other force densities on the membrane point by point,
# f_A + f_M + f_CGP + f_W + P0 = 0 (docs/model.md §6). Inside R_W the actin pulls
# (f_A < 0, a force density in MPa = pN/nm²); F_A is its integral over the disk 0..R_W.
# The integral of each part over the same disk says who is pulled against:
import numpy as np

from endoforce.disk import disk_force_pn

inside = b.r_nm <= b.R_W_nm
r = b.r_nm[inside]
for name, f in [("turgor P0", np.full(r.size, b.P0_mpa)), ("wall f_W", b.f_W_mpa[inside]),
                ("coat f_CGP", b.f_CGP_mpa[inside]), ("membrane f_M", b.f_M_mpa[inside])]:
    print(f"{name:14s} {disk_force_pn(r, f):8.0f} pN over 0..R_W")

# %%
# ## f_A(r) and its parts
#
# The figure of `endoforce forces` (the paper's Fig. 6): on top the required force with and
# without the coat, and the spring-bed wall's f_A for comparison; below, the parts f_W, f_M and
# f_CGP. `endoforce.app.plots` returns plain matplotlib `Figure` objects:
# `fig.savefig("forces.png")` to keep one, or restyle it for a paper.
from endoforce.app import plots

others = [("$f_A$ spring bed", result.forces.spring)] if result.forces.spring else []
fig = plots.forces_figure(b, others)
