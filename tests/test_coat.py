"""The one coat module (docs/model.md §4, §12.2): every consumer gets its fields from it, and an
unknown variant is refused by each of them."""

import numpy as np
import pytest

from endoforce.choices import COAT_VARIANTS
from endoforce.forces.coat import VARIANTS, Coat, bare_fields, coat_fields
from endoforce.forces.membrane import coat_force, coat_variants
from endoforce.forces.meridian.geometry import Meridian
from endoforce.forces.meridian.mechanics import solve_membrane
from endoforce.forces.shape import GaussianShape
from endoforce.params import Params
from endoforce.shapes.forward import ForwardProblem, solve_depth
from endoforce.shapes.loads import ActinLoad

#: A graph grid of 0.05 nm: the graph path's arc length is a trapezoid sum, the meridian's
#: Simpson's, and their difference (second order in the step) is below 1e-8 MPa here.
R_FINE = np.linspace(0.0, 100.0, 2001)


def unknown_variant() -> Params:
    """Params whose cgp_variant bypassed the validation of Params (a consumer must refuse it)."""
    p = Params()
    object.__setattr__(p, "cgp_variant", "cubic")
    return p


@pytest.mark.parametrize("variant", COAT_VARIANTS.names)
def test_graph_coat_force_is_the_meridian_flat_coat_force(variant):
    """membrane.coat_force (f_CGP = D[kappa_i C_i] on the graph, §4) equals the flat-coat term
    Lap_s(kappa_i C_i) of mechanics.solve_membrane (§12.3) on the paper's Gaussian to 1e-8 MPa
    (max |f_CGP| is 0.04-0.11 MPa)."""
    p = Params(cgp_variant=variant)
    shape = GaussianShape.from_params(p)
    graph = coat_force(shape, p, R_FINE)
    flat = solve_membrane(Meridian.from_graph(shape, R_FINE), p, coat="flat").f_coat_mpa
    assert np.max(np.abs(graph - flat)) <= 1e-8


@pytest.fixture(scope="module")
def coated_pit():
    """A forward solution: a coated pit pulled 60 nm deep (the coat along area)."""
    p = Params(sigma=0.02, kappa_CGP=2.5 * Params().kappa_B, gamma=0.2,
               s0=float(np.sqrt(2e4 / np.pi)))
    problem = ForwardProblem(kappa_B=p.kappa_B, lambda_far=p.sigma,
                             coat=Coat.from_params(p, along="area"),
                             load=ActinLoad(area_nm2=2e3))
    sol = solve_depth(problem, 60.0)
    assert sol.meridian is not None, sol.message
    return p, problem, sol


def test_forward_fields_are_the_inverse_fields_on_the_same_meridian(coated_pit):
    """The forward solver's coat at (s, r, cos psi, A) of a meridian is mechanics' coat_fields
    there, bit for bit; and the kappa, C it reports along its own solution are those of the
    inverse direction on the solved meridian (to 1e-6: its area is a state variable, the
    meridian's a quadrature)."""
    p, problem, sol = coated_pit
    m = sol.meridian
    forward = problem.fields(m.s_nm, m.r_nm, np.cos(m.psi), m.area_nm2)
    inverse = coat_fields(m, p, "area")
    for name in ("kappa_pn_nm", "kappa_s_pn", "kappa_ss_pn_per_nm", "C_per_nm", "C_s_per_nm2",
                 "C_ss_per_nm3"):
        np.testing.assert_array_equal(getattr(forward, name), getattr(inverse, name))
    scale_kappa, scale_C = p.kappa_CGP, p.H0
    assert np.max(np.abs(sol.kappa_pn_nm - inverse.kappa_pn_nm)) <= 1e-6 * scale_kappa
    assert np.max(np.abs(sol.C_per_nm - inverse.C_per_nm)) <= 1e-6 * scale_C


def test_bare_fields_are_the_membrane_alone():
    s = np.linspace(0.0, 10.0, 5)
    f = bare_fields(80.0, s)
    np.testing.assert_array_equal(f.kappa_pn_nm, 80.0)
    for arr in (f.kappa_i_pn_nm, f.C_per_nm, f.C_s_per_nm2, f.kappa_s_pn, *f.coat_moment):
        np.testing.assert_array_equal(arr, 0.0)


def test_the_coat_has_no_numbers_of_its_own():
    """Coat.from_params carries every coat parameter of Params; Coat has no defaults."""
    p = Params(cgp_variant="gaussian", kappa_CGP=100.0, H0=0.03, gamma=0.3, s0=30.0,
               Delta_s=20.0)
    c = Coat.from_params(p, along="area")
    assert (c.variant, c.kappa_CGP, c.H0, c.gamma, c.s0, c.Delta_s, c.along) == (
        "gaussian", 100.0, 0.03, 0.3, 30.0, 20.0, "area")
    with pytest.raises(TypeError):
        Coat()  # type: ignore[call-arg]


def test_the_figures_draw_every_registered_variant():
    p = Params()
    curves = coat_variants(GaussianShape.from_params(p), p, R_FINE[:11])
    assert tuple(curves) == COAT_VARIANTS.names == tuple(VARIANTS)


ALLOWED = "is not one of tanh, gaussian, preferred"


def test_params_refuses_an_unknown_variant():
    with pytest.raises(ValueError, match=f"cgp_variant='cubic' {ALLOWED}"):
        Params(cgp_variant="cubic")


def test_graph_coat_force_refuses_an_unknown_variant():
    p = unknown_variant()
    with pytest.raises(ValueError, match=ALLOWED):
        coat_force(GaussianShape.from_params(Params()), p, R_FINE[:11])


@pytest.mark.parametrize("coat", ["flat", "full"])
def test_inverse_direction_refuses_an_unknown_variant(coat):
    m = Meridian.from_graph(GaussianShape.from_params(Params()), R_FINE[:101])
    with pytest.raises(ValueError, match=ALLOWED):
        solve_membrane(m, unknown_variant(), coat=coat)
    with pytest.raises(ValueError, match=ALLOWED):
        coat_fields(m, unknown_variant(), "area")


def test_forward_coat_refuses_an_unknown_variant():
    """Refused on construction and, if the check was bypassed, on evaluation (never read as
    another variant)."""
    with pytest.raises(ValueError, match=ALLOWED):
        Coat.from_params(unknown_variant())
    coat = Coat.from_params(Params())
    object.__setattr__(coat, "variant", "cubic")
    problem = ForwardProblem(kappa_B=80.0, lambda_far=0.1, coat=coat)
    s = np.linspace(0.1, 10.0, 5)
    with pytest.raises(ValueError, match=ALLOWED):
        problem.fields(s, s, np.ones_like(s), np.pi * s * s)


def test_the_area_coordinate_needs_the_shape():
    with pytest.raises(ValueError, match="along area needs r"):
        Coat.from_params(Params(), along="area").fields(80.0, np.linspace(0.0, 1.0, 3))
