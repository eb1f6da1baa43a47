"""The shared Newton (endoforce.newton): known roots, failures reported, never raised."""

import numpy as np
import pytest

from endoforce.newton import newton


def _scalar(f, df):
    """fun and jac_solve of a scalar equation f(x) = 0 written on arrays of one entry."""
    return (lambda x: np.array([f(x[0])]),
            lambda x, r: np.array([-r[0] / df(x[0])]) if df(x[0]) != 0 else None)


def test_scalar_root_of_x_squared_minus_two_is_sqrt_two():
    fun, step = _scalar(lambda x: x * x - 2.0, lambda x: 2.0 * x)
    res = newton(fun, step, np.array([1.0]), tol=1e-14)
    assert res.success, res.message
    assert res.x[0] == pytest.approx(np.sqrt(2.0), abs=1e-15)
    assert 3 <= res.iterations <= 6
    assert len(res.residual_norms) == res.iterations + 1
    assert res.residual_norms[-1] <= 1e-14
    assert np.array_equal(res.fun, fun(res.x))


def test_converges_quadratically_near_the_root():
    fun, step = _scalar(lambda x: x * x - 2.0, lambda x: 2.0 * x)
    norms = newton(fun, step, np.array([1.5]), tol=1e-15).residual_norms
    # e_{k+1} ~ e_k^2 / (2 sqrt 2) for r = x^2 - 2: each residual at most ~ its predecessor^2
    for a, b in zip(norms[:-2], norms[1:-1], strict=True):
        assert b <= a * a


def test_two_dimensional_root_of_circle_and_line():
    """x^2 + y^2 = 4 and y = x: root (sqrt 2, sqrt 2) from (1, 0.5)."""
    def fun(x):
        return np.array([x[0] ** 2 + x[1] ** 2 - 4.0, x[1] - x[0]])

    def jac_solve(x, r):
        J = np.array([[2 * x[0], 2 * x[1]], [-1.0, 1.0]])
        return np.linalg.solve(J, -r)

    x0 = np.array([1.0, 0.5])
    res = newton(fun, jac_solve, x0, tol=1e-12)
    assert res.success, res.message
    np.testing.assert_allclose(res.x, [np.sqrt(2.0)] * 2, atol=1e-12)
    assert np.array_equal(x0, [1.0, 0.5])  # the start is not modified


def test_undamped_newton_diverges_on_arctan_and_says_so():
    """arctan from |x0| > 1.39: each full Newton step overshoots further."""
    fun, step = _scalar(np.arctan, lambda x: 1.0 / (1.0 + x * x))
    res = newton(fun, step, np.array([2.0]), tol=1e-12, max_iter=8)
    assert not res.success
    assert "max_iter=8" in res.message or "not finite" in res.message
    assert abs(res.x[0]) > 1e3


def test_merit_line_search_rescues_arctan():
    """The same start converges when the steps must decrease the merit arctan(x)^2 / 2."""
    fun, step = _scalar(np.arctan, lambda x: 1.0 / (1.0 + x * x))
    res = newton(fun, step, np.array([2.0]), tol=1e-12,
                 merit=lambda x: 0.5 * float(np.arctan(x[0])) ** 2, line_search_halvings=10)
    assert res.success, res.message
    assert abs(res.x[0]) < 1e-12


def test_line_search_that_finds_no_decrease_fails():
    fun, step = _scalar(np.arctan, lambda x: 1.0 / (1.0 + x * x))
    res = newton(fun, step, np.array([2.0]), tol=1e-12,
                 merit=lambda x: 0.5 * float(np.arctan(x[0])) ** 2, line_search_halvings=0)
    assert not res.success
    assert "line search" in res.message
    assert res.x[0] == 2.0  # the last accepted iterate: the start


def test_singular_jacobian_is_a_failed_solve_not_an_exception():
    """x^2 + 1 = 0 from x = 0: J = 2x is singular at the start."""
    fun, step = _scalar(lambda x: x * x + 1.0, lambda x: 2.0 * x)
    res = newton(fun, step, np.array([0.0]), tol=1e-12)
    assert not res.success
    assert "singular" in res.message
    assert res.iterations == 0


def test_singular_matrix_raised_by_the_solve_is_a_failed_solve():
    def jac_solve(x, r):
        return np.linalg.solve(np.zeros((2, 2)), -r)

    res = newton(lambda x: x - 1.0, jac_solve, np.zeros(2), tol=1e-12)
    assert not res.success
    assert "singular" in res.message


def test_non_finite_residual_and_merit_fail_with_a_message():
    res = newton(lambda x: np.full_like(x, np.nan), lambda x, r: -r, np.zeros(1), tol=1e-12)
    assert not res.success and "residual is not finite" in res.message
    res = newton(lambda x: x, lambda x, r: -r, np.ones(1), tol=1e-12,
                 merit=lambda x: float("nan"))
    assert not res.success and "merit" in res.message and res.iterations == 0


def test_stagnated_update_counts_as_converged():
    """A residual with a floor above tol (rounding, in a real problem) whose updates vanish:
    r = x - 1 + 1e-6, stepped as if its root were 1."""
    res = newton(lambda x: x - 1.0 + 1e-6, lambda x, r: 1.0 - x, np.array([3.0]), tol=1e-12,
                 step_tol=1e-9)
    assert res.success, res.message
    assert "step_tol" in res.message
    assert res.x[0] == 1.0 and res.iterations == 2
    assert len(res.residual_norms) == res.iterations + 1


def test_norm_and_callback_are_used():
    seen = []
    res = newton(lambda x: x - np.array([1.0, 1e9]), lambda x, r: -r * np.array([1.0, 0.0]),
                 np.zeros(2), tol=1e-12, norm=lambda r: float(abs(r[0])),
                 callback=lambda k, x, r: seen.append((k, float(x[0]))))
    assert res.success, res.message  # the second entry is "fixed": left out of the norm
    assert seen == [(0, 0.0), (1, 1.0)]


@pytest.mark.parametrize("kwargs", [dict(tol=-1.0), dict(tol=1.0, max_iter=-1),
                                    dict(tol=1.0, line_search_halvings=-2)])
def test_bad_controls_are_refused(kwargs):
    with pytest.raises(ValueError, match="newton"):
        newton(lambda x: x, lambda x, r: -r, np.ones(1), **kwargs)
