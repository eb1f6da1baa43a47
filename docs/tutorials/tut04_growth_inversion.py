# ruff: noqa: E402  (tutorial cells import what they use)
"""
# 4. The growth inversion and its two frames

Which growth profile g makes the growing actin network pull with the required force f_A?
`endoforce.inverse.invert` answers it (docs/model.md §8). The growth law lives on the
undeformed (reference) network, so **g is a function of the reference radius R**; the membrane
does not move with the network, so the traction is compared where the network touches the
membrane, **at the spatial position x = R + u_r** (docs/model.md §7). This tutorial shows the
difference.

We use the paper's own method at full magnitude (the tanh start profile plus three
corrections, about 5 s) on the default growth mesh; `method="gauss-newton"` (the default of
`endoforce run`) fits better and takes longer.
"""

# %%
# ## The target: the required force at the baseline
#
# The forces stage gives f_A on the grid r = 0..R_A (nm; f_A in MPa, > 0 pushing).
from endoforce import Params
from endoforce.forces.balance import compute_forces

params = Params()
b = compute_forces(params, wall="continuum")
print(f"F_A = {b.F_A_pN:.0f} pN, R_W = {b.R_W_nm:.1f} nm, "
      f"network radius R_A = {params.R_A} nm, mu_A = {params.mu_A} MPa")

# %%
# ## Invert
from endoforce.inverse import invert

fit = invert(b.r_nm, b.f_A_mpa, params, method="paper")
print(f"{fit.method}: E_A = {fit.E_A:.3f} (history {', '.join(f'{e:.2f}' for e in fit.history)}),"
      f" {fit.forward_solves} forward solves, {fit.elapsed_s:.1f} s, status {fit.status}")

# %%
# ## The hole, in both frames
#
# The hole radius is where g first reaches 0.5. In the reference frame that is a radius R of
# the undeformed network; the network slides inward along the membrane as it grows, so the same
# material point ends up at a smaller x on the membrane. The paper's 45–50 nm is the spatial one.
print(f"hole radius, reference frame R: {fit.hole_radius_nm:5.1f} nm")
print(f"hole radius, spatial frame x:   {fit.hole_radius_spatial_nm:5.1f} nm")
print(f"E_A compared at x (spatial): {fit.E_A:.3f}; the same fit compared at R: "
      f"{fit.E_A_reference:.3f}")

# %%
# ## g(R) and the traction in the two frames
#
# Left: the fitted growth profile against the reference radius R. Middle: the required force
# and the simulated traction, once at the membrane point x where it acts (spatial, what E_A
# scores) and once at the reference radius R of the material point (what a reference-frame
# comparison would see). Right: how far each face point has slid, x − R.
from matplotlib.figure import Figure

state = fit.fit  # the fitted forward state: plain arrays, no solver objects
fig = Figure(figsize=(11.0, 3.6), layout="constrained")
ax_g, ax_f, ax_x = fig.subplots(1, 3)
ax_g.plot(fit.r_nm, fit.g, "k")
ax_g.axvline(fit.hole_radius_nm, color="C3", ls="--", lw=0.8,
             label=f"g = 0.5 at R = {fit.hole_radius_nm:.1f} nm")
ax_g.set(xlabel="reference radius R (nm)", ylabel="g", title="Growth profile")
ax_g.legend(fontsize=8)

ax_f.plot(fit.r_nm, fit.f_target_mpa, "k", lw=2, label="required $f_A$")
ax_f.plot(fit.r_nm, fit.f_sim_mpa, "C0", label="simulated, at x (spatial)")
ax_f.plot(fit.r_nm, fit.f_sim_ref_mpa, "C1--", label="simulated, at R (reference)")
ax_f.axhline(0, color="0.6", lw=0.6)
ax_f.set(xlabel="r (nm): x or R", ylabel="force density (MPa)", title="Traction on the membrane")
ax_f.legend(fontsize=8)

ax_x.plot(state.face_R_nm, state.face_x_nm - state.face_R_nm, "C2")
ax_x.axvline(fit.hole_radius_nm, color="C3", ls="--", lw=0.8)
ax_x.axhline(0, color="0.6", lw=0.6)
ax_x.set(xlabel="reference radius R (nm)", ylabel="x − R (nm)", title="Sliding along the membrane")
