"""The contact code against closed-form contact mechanics (docs/model.md §5, issue 3).

One elastic layer (thickness = radius = L, top u_z = 0, outer rim and axis u_r = 0) indented
from below by a rigid body, with the same mesh, condensation and active-set code as the wall
model. L = 80 (Hertz) or 200 (punch) contact radii stands in for the half-space; the finite
layer stiffens the punch by ~1% at L = 200 a, ~2% at 80 a (more as nu -> 1/2).
"""

import numpy as np
import pytest

from endoforce.forces.wall import fe
from endoforce.forces.wall.contact import facet_pressure, solve_contact


def _layer(L, h, order, mu, lam, *, refine_to, vertices_at=(), mixed=True):
    mesh = fe.build_layers_mesh(L, 0.0, L, h, refine_to_nm=refine_to, vertices_at_nm=vertices_at)
    face = fe.face_nodes(mesh, fe.IFACE, order)
    body = fe.condense_body(mesh, fe.WALL, mu, lam, order, face, 0.0, dirichlet_r="axis|outer",
                            dirichlet_z="wtop", mixed=mixed)
    return face, body


@pytest.fixture(scope="module")
def hertz():
    """Rigid paraboloid (sphere radius R_s = 100 >> a = 5) pressed delta = 0.25 into the layer:
    Hertz a = sqrt(R_s delta), p0 = 2 E* a / (pi R_s), p = p0 sqrt(1 - r^2/a^2), E* = E/(1-nu^2)."""
    E, nu, R_s, delta = 1.0, 0.3, 100.0, 0.25
    a = np.sqrt(R_s * delta)
    face, body = _layer(80 * a, 0.04 * a, 2, *fe.lame(E, nu), refine_to=2 * a)
    sol = solve_contact(body.compliance_nm_per_pn, delta - face.r_nm ** 2 / (2 * R_s))
    p0 = 2 * E / (1 - nu ** 2) * a / (np.pi * R_s)
    return face, sol, a, p0


def test_hertz_contact_radius_within_3_percent(hertz):
    face, sol, a, _ = hertz
    last = np.nonzero(sol.active)[0][-1]
    a_fe = 0.5 * (face.r_nm[last] + face.r_nm[last + 1])
    assert abs(a_fe / a - 1) < 0.03
    assert sol.method == "active-set" and sol.iterations < 15


def test_hertz_peak_pressure_within_3_percent(hertz):
    face, sol, _, p0 = hertz
    p = facet_pressure(face, sol.force_pn)
    assert abs(p.max() / p0 - 1) < 0.03


def test_hertz_pressure_has_the_elliptic_shape(hertz):
    """|p - p0 sqrt(1 - r^2/a^2)| < 3% of p0 on r < 0.9 a, and ~0 beyond the contact."""
    face, sol, a, p0 = hertz
    p = facet_pressure(face, sol.force_pn)
    rc = face.facet_centre_nm
    inside = rc < 0.9 * a
    assert np.max(np.abs(p[inside] - p0 * np.sqrt(1 - (rc[inside] / a) ** 2))) < 0.03 * p0
    assert np.all(p[rc > 1.05 * a] == 0)
    assert np.all(p >= 0)


@pytest.mark.parametrize("nu", [0.3, 0.49, 0.499])
def test_flat_punch_load_displacement_within_2_percent(nu):
    """Rigid flat punch of radius a: F = 2 a E delta / (1 - nu^2) (Boussinesq); the mixed
    formulation holds it up to nu = 0.499, i.e. it does not lock."""
    E, a, delta = 110.0, 1.0, 0.01
    face, body = _layer(200 * a, 0.05 * a, 2, *fe.lame(E, nu), refine_to=2 * a,
                        vertices_at=(a,))
    d = np.where(face.r_nm <= a * (1 + 1e-12), delta, -1e3)
    sol = solve_contact(body.compliance_nm_per_pn, d)
    F_theory = 2 * a * E * delta / (1 - nu ** 2)
    assert abs(sol.force_pn.sum() / F_theory - 1) < 0.02


def test_displacement_form_stiffens_as_nu_tends_to_half():
    """The check that the default (mixed) form is needed: at nu = 0.499 the pure-displacement P2
    punch is > 2.5% too stiff, the mixed one < 2%."""
    E, nu, a, delta = 110.0, 0.499, 1.0, 0.01
    F_theory = 2 * a * E * delta / (1 - nu ** 2)
    errors = {}
    for mixed in (False, True):
        face, body = _layer(200 * a, 0.05 * a, 2, *fe.lame(E, nu), refine_to=2 * a,
                            vertices_at=(a,), mixed=mixed)
        d = np.where(face.r_nm <= a * (1 + 1e-12), delta, -1e3)
        errors[mixed] = solve_contact(body.compliance_nm_per_pn, d).force_pn.sum() / F_theory - 1
    assert errors[False] > 0.025
    assert abs(errors[True]) < 0.02
