# ruff: noqa: E402  (tutorial cells import what they use)
"""
# 2. Your own IMOD tracings

The baseline uses the paper's Gaussian profile. Here the profile comes from a tomogram instead:
a real cryo-electron-tomography tracing of an early endocytic site, read from IMOD
`model2point` text (`object contour x y z`, coordinates in voxels). The file is third-party
data (RangamaniLabUCSD/actincme, MIT licence; Serwas et al., Dev. Cell 2022) shipped in
`tests/data/actincme/`: human SK-MEL-2 cells, **not yeast and without a cell wall**, so the
forces below show how the pipeline handles real traced data, not a yeast result.

Default meshes; the forces stage takes about a second.
"""

# %%
# ## Read the tracing
#
# Each contour is one tomographic slice through the membrane. The voxel size is not stored in a
# `model2point` file and this data set does not state it, so it must be given: we take
# 1.0 nm per voxel for illustration; use your own tomogram's pixel size.
from pathlib import Path

from endoforce.forces.tracings import read_tracing

DATA = Path("../../tests/data/actincme")  # the gallery runs this script from docs/tutorials
TOMO14 = DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
VOXEL_NM = 1.0

tracing = read_tracing(TOMO14, voxel_nm=VOXEL_NM)
print(len(tracing.profiles), "contours read as profiles")
for skipped in tracing.skipped:
    print("skipped:", skipped)

# %%
# ## The forces from the traced profile
#
# `endoforce.app.stages.forces(profiles=[...], voxel_nm=..., profile_fit="gaussian")` is
# `endoforce forces --profiles FILE --voxel-nm 1.0 --profile-fit gaussian`: the paper's path.
# Each profile is oriented, its axis found and split into two halves; the halves are averaged
# and a Gaussian w = -A exp(-β r²) + B is fitted, which then replaces the baseline's A and β
# (docs/model.md §2). A contour without a clear axis is left out, with its reason, never
# silently:
from endoforce.app.stages import forces

stage = forces(profiles=[TOMO14], voxel_nm=VOXEL_NM, profile_fit="gaussian")
mean = stage.mean_profile
print(f"{len(mean.halves)} halves used; A = {mean.A_nm:.1f} nm, "
      f"beta = {mean.beta_per_nm2:.3e} nm^-2, fit rms {mean.fit_rms_nm:.2f} nm")
for skipped in mean.skipped:
    print("skipped:", skipped)

# %%
# The fit's status is "stopped": this invagination is still about as deep as the mean profile
# at the end of the halves' common range, so the far-field offset B runs to its bound. The
# result is valid but the fit says it ended on a bound, and the stage's status inherits that.
b = stage.balance
print("profile fit:", mean.status, "| forces stage:", stage.status)
print(f"F_A = {b.F_A_pN:.0f} pN, R_W = {b.R_W_nm:.1f} nm (P0 = {b.P0_mpa} MPa, continuum wall)")

# %%
# ## A file that cannot be used is refused, with the reason
#
# The second file of the data set traces the site as a stack of closed rings, one per slice.
# Rings are rotationally averaged into one profile, but this one has no clear minimum, so there
# is no usable profile at all, and the loader says so, naming the file and the contour:
from endoforce.forces.tracings import ProfileError

RINGS = DATA / "Membrane_TomoAugust_27_earlyCME.txt"
try:
    forces(profiles=[RINGS], voxel_nm=VOXEL_NM)
except ProfileError as error:
    print("refused:", error)

# %%
# ## The traced profile and its forces
#
# The halves as traced (grey); their mean over the halves' common range (black) and the Gaussian
# fit (dashed), both drawn with the far-field offset B removed, so that w -> 0 far from the
# axis. Then the force balance on that Gaussian: a profile this deep and wide (A above, at
# 1 nm per voxel, against the yeast baseline's A = 8.8 nm, docs/model.md §1) needs a far
# larger pull than the yeast baseline's 2800 pN.
from endoforce.app import plots

profile_fig = plots.profile_figure(b.shape, mean)
forces_fig = plots.forces_figure(b)


# %%
# ## The same site at any depth, wall-free
#
# This pit is about 90 nm deep with walls steeper than 60°: a Gaussian graph cannot follow it
# (its fit ends on a bound, above). By default (`profile_fit="auto"`) endoforce therefore reads
# such tracings by arc length and fits one smooth ψ(s) to all halves (docs/model.md §12.1), and
# the cell has no wall and no turgor: `--wall none` with the wall-free parameter preset
# `presets/mammalian.toml` (P0 = 0, κ_B = 320 pN·nm, σ = 0.02 pN/nm; sources in the file).
# The total axial force is given twice: the integral of the distributed force and the
# membrane's stress resultant, the robust one on traced data (docs/model.md §12.5).
from endoforce.app.meridian_figures import membrane_force_figure
from endoforce.params import Params

mammalian = Params.from_toml(Path("../../presets/mammalian.toml"))
deep = forces(mammalian, profiles=[TOMO14], voxel_nm=VOXEL_NM, wall="none")
summary = deep.summary()
print(f"profile fit {summary['profile_fit']}: depth {summary['depth_nm']:.1f} nm, "
      f"{summary['halves_used']} halves, fit rms {summary['profile_fit_rms_nm']:.1f} nm")
print(f"F_axial = {summary['F_axial_pN']:.1f} pN (integral), "
      f"{summary['F_axial_res_pN']:.1f} pN (stress resultant)")
membrane_fig = membrane_force_figure(deep.balance)
