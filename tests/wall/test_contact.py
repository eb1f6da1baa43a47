"""Active-set contact solver and per-facet pressure recovery (docs/model.md §5)."""

import numpy as np
import pytest

from endoforce.forces.wall.contact import facet_pressure, pressure_on_grid, solve_contact
from endoforce.forces.wall.fe import facet_weights, gauss_lobatto_interior


def _face(r_vertices, order):
    """A FaceNodes on the given vertices without a mesh (same construction as fe.face_nodes)."""
    from endoforce.forces.wall.fe import FaceNodes

    rv = np.asarray(r_vertices, float)
    n_f = rv.size - 1
    xi = gauss_lobatto_interior(order)
    r = [rv] + [rv[:-1] + x * np.diff(rv) for x in xi]
    nodes = np.empty((n_f, order + 1), int)
    nodes[:, 0], nodes[:, -1] = np.arange(n_f), np.arange(1, n_f + 1)
    for j in range(xi.size):
        nodes[:, j + 1] = rv.size + j * n_f + np.arange(n_f)
    r_flat = np.concatenate(r)
    idx = np.argsort(r_flat)
    rank = np.empty_like(idx)
    rank[idx] = np.arange(idx.size)
    nodes = rank[nodes]
    w, a = facet_weights(r_flat[idx][nodes[:, 0]], r_flat[idx][nodes[:, -1]], order)
    return FaceNodes(r_nm=r_flat[idx], facet_nodes=nodes, facet_weights=w, facet_area_nm2=a)


def _random_spd(n, seed=0):
    rng = np.random.default_rng(seed)
    Q = rng.standard_normal((n, n))
    return Q @ Q.T / n + np.eye(n)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_active_set_solves_the_complementarity_problem(seed):
    C = _random_spd(40, seed)
    d = np.random.default_rng(seed + 10).standard_normal(40)
    sol = solve_contact(C, d)
    g = C @ sol.force_pn - d
    assert np.min(sol.force_pn) >= 0  # no tension
    assert np.min(g) > -1e-10  # no penetration
    assert np.max(np.abs(sol.force_pn * g)) < 1e-10  # complementarity
    assert sol.iterations < 15


def test_diagonal_compliance_gives_independent_springs():
    k = np.array([1.0, 2.0, 4.0])
    d = np.array([1.0, -1.0, 0.5])
    sol = solve_contact(np.diag(1 / k), d)
    np.testing.assert_allclose(sol.force_pn, k * np.maximum(d, 0), rtol=1e-14)


def test_warm_start_from_the_answer_takes_one_step():
    C = _random_spd(30, 5)
    d = np.linspace(-1, 1, 30)
    first = solve_contact(C, d)
    again = solve_contact(C, d, active0=first.active)
    assert again.iterations == 1
    np.testing.assert_allclose(again.force_pn, first.force_pn)


def test_bad_compliance_shape_is_rejected():
    with pytest.raises(ValueError, match="does not match"):
        solve_contact(np.eye(3), np.ones(4))


@pytest.mark.parametrize("order", [2, 3, 4])
def test_uniform_pressure_is_recovered_exactly_per_facet(order):
    """Consistent nodal forces of a uniform pressure (which zig-zag between corner and mid-side
    nodes) give back the uniform pressure on every facet, to round-off."""
    rv = np.concatenate([[0.0], np.cumsum(np.linspace(0.5, 3.0, 30))])
    face = _face(rv, order)
    F = np.zeros(face.r_nm.size)
    np.add.at(F, face.facet_nodes, 0.37 * face.facet_weights)
    if order == 2:
        corner, mid = F[face.facet_nodes[5, 0]], F[face.facet_nodes[5, 1]]
        assert abs(mid / corner - 1) > 0.3  # the raw nodal forces do zig-zag
    p = facet_pressure(face, F)
    np.testing.assert_allclose(p, 0.37, rtol=1e-12)


def test_linear_pressure_is_recovered_to_second_order():
    """p(r) = 1 + r/10: facet values equal the area-weighted facet mean to O(h^2)."""
    rv = np.linspace(0, 50, 101)
    face = _face(rv, 2)
    xq, wq = np.polynomial.legendre.leggauss(6)
    F = np.zeros(face.r_nm.size)
    ra, rb = rv[:-1], rv[1:]
    xs = np.array([0.0, 0.5, 1.0])
    for j in range(3):
        t = 0.5 * (xq + 1)
        phi = np.prod([(t - xs[m]) / (xs[j] - xs[m]) for m in range(3) if m != j], axis=0)
        r_q = ra[:, None] + (rb - ra)[:, None] * t
        vals = (1 + r_q / 10) * phi * 2 * np.pi * r_q * 0.5 * wq * (rb - ra)[:, None]
        np.add.at(F, face.facet_nodes[:, j], vals.sum(1))
    p = facet_pressure(face, F)
    centre = face.facet_centre_nm
    assert np.max(np.abs(p - (1 + centre / 10))) < 0.02  # facet mean vs centre value, O(h)
    on_grid = pressure_on_grid(face, p, np.array([10.0, 20.0]))
    np.testing.assert_allclose(on_grid, 1 + np.array([10.0, 20.0]) / 10, atol=0.02)
