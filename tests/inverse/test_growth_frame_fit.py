"""The fit's descriptors in the membrane growth frame (docs/model.md §7 "Frames", §8): g is read
on the membrane, normalised over the part the network covers; the material hole radius is the
material point that sits at the membrane's hole edge. On a cheap forward model (no FE)."""

import dataclasses

import numpy as np
import pytest

from endoforce.actin.options import GrowthOptions
from endoforce.app.inverse_figures import plot_growth_profile
from endoforce.inverse import GrowthBasis, InversionOptions, invert, tanh_profile
from endoforce.inverse.metrics import hole_radius
from endoforce.params import Params

from .fakes import SmoothingForward

R = np.linspace(0.0, 100.0, 201)
BASIS = GrowthBasis.uniform(100.0, 16)
SLIDE = 0.8  # the fake face sits at x = 0.8 R: the network covers the membrane to 80 nm


class MembraneFrameForward(SmoothingForward):
    """SmoothingForward reporting its states in the membrane frame, with the face at x = 0.8 R
    and q beyond the covered membrane raised (no material point reads it there)."""

    def _eval(self, q, t, coeffs):
        res = super()._eval(q, t, coeffs)
        q_out = np.where(R > SLIDE * R[-1], q + 50.0, q)
        return dataclasses.replace(res, face_x_nm=SLIDE * R, q_on_r=q_out,
                                   growth_frame="membrane")


def test_membrane_frame_hole_radii_and_normalisation():
    """hole x: where g (normalised over x <= 80 nm) reaches 0.5, the synthetic profile's 48 nm
    within 1 nm; hole R = x / 0.8 exactly (the fake's face); t is max q over the covered
    membrane, not the raised values beyond it (>= 50)."""
    model = MembraneFrameForward(R, BASIS)
    c_true = 3.0 * BASIS.project_nonnegative(R, tanh_profile(48.0, 0.12)(R))
    f_target = model.solve_coeffs(c_true).f_sim_mpa
    res = invert(R, f_target, Params(), "gauss-newton", forward=model,
                 options=InversionOptions(start="tanh", check_reachability=False))
    assert res.growth_frame == "membrane" and res.summary()["growth_frame"] == "membrane"
    covered = R <= SLIDE * R[-1]
    assert res.t == pytest.approx(float(res.q[covered].max()), rel=1e-12) and res.t < 50.0
    assert res.hole_radius_spatial_nm == pytest.approx(hole_radius(R, res.g), rel=1e-12)
    assert res.hole_radius_spatial_nm == pytest.approx(48.0, abs=1.0)
    assert res.hole_radius_nm == pytest.approx(res.hole_radius_spatial_nm / SLIDE, rel=1e-9)
    ax = plot_growth_profile(res).axes[0]  # growth_profile.png reads g on the membrane
    assert ax.get_xlabel() == "membrane position x (nm)"
    assert ax.lines[-1].get_xdata()[0] == pytest.approx(res.hole_radius_spatial_nm)


def test_paper_method_refuses_the_membrane_frame():
    options = InversionOptions(growth=GrowthOptions(growth_frame="membrane"))
    with pytest.raises(ValueError, match="gauss-newton"):
        invert(R, np.zeros_like(R), Params(), "paper", options=options)
