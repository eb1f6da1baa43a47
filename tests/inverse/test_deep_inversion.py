"""The growth profile along a membrane of any depth (docs/model.md §12.9): the deep model's
Jacobian against finite differences of its solves, and a fit that recovers a known profile."""

import numpy as np
import pytest
from tests.actin.deep_faces import gaussian_pit

from endoforce.inverse.deep import DeepForwardModel, invert_deep
from endoforce.params import Params

P = Params()


def _model(n_basis: int = 12) -> DeepForwardModel:
    face = gaussian_pit(40.0)
    rho = np.linspace(0.0, float(face.area_radius_nm(face.length_nm)), 161)
    return DeepForwardModel(face, P, rho, n_basis)


def test_jacobian_matches_finite_differences_of_the_solves():
    """d f_sim / d c_j (tangent solve, then the spatial map with the sliding) against central
    differences of two warm-started solves at c +- 1e-3 e_j, on a 40 nm pit: within 1e-2 of
    the column's peak (measured 2e-8 and 1.1e-3: the second where the edge's samples move)."""
    model = _model()
    c = np.full(model.basis.n, 0.5)
    c[:6] = 2.0
    state = model.solve_coeffs(c)
    J = model.jacobian(state)
    for j in (1, 7):
        e = np.zeros_like(c)
        e[j] = 1e-3
        fd = (model.solve_coeffs(c + e, state).f_sim_mpa
              - model.solve_coeffs(c - e, state).f_sim_mpa) / 2e-3
        assert np.max(np.abs(J[:, j] - fd)) < 1e-2 * np.max(np.abs(fd))


@pytest.mark.slow
def test_fit_recovers_a_known_growth_profile_on_a_pit_within_a_minute():
    """The force of q(rho) = 3 / (1 + exp((rho - 35)/6)) on the 40 nm pit is the target:
    the Gauss-Newton fit (from the linear start) reaches E_A < 0.02 and q within 0.05 of the
    known profile (measured E_A 0.0004, max |dq| 0.003; from the tanh start it was 0.0043 and
    0.023), in under 60 s (measured 9.5 s on 2 shared cores; 27 s from the tanh start)."""
    model = _model()
    face = model.model.face

    def q_true(rho):
        return 3.0 / (1.0 + np.exp((rho - 35.0) / 6.0))
    target = model.model.solve_fixed(q_true)
    s = face.arc_length_at_area_radius(model.r_nm)
    fit = invert_deep(face, s, target.f_sim_mpa, P, n_grid=len(model.r_nm))
    assert fit.E_A < 0.02
    assert np.max(np.abs(fit.q - q_true(fit.r_nm))) < 0.05
    assert fit.elapsed_s < 60.0
    assert fit.budget is not None and fit.budget.added_volume_nm3 > 0


def test_a_deep_fit_that_does_not_describe_the_force_is_stopped_not_converged():
    """A fit whose steps converged but whose E_A exceeds DEEP_MAX_E_A (the forward 100 nm
    shape of docs/deepnetwork.md: E_A 1.000, the fit never left its start) is stopped, with
    the reason; a good one keeps its status."""
    from dataclasses import dataclass

    from endoforce.inverse.deep import DEEP_MAX_E_A, judged
    from endoforce.results import Status

    @dataclass(frozen=True)
    class Fit:
        E_A: float
        status: Status
        message: str

    bad = judged(Fit(1.0, Status.CONVERGED, "converged in 1 step"))
    assert bad.status == Status.STOPPED and "does not describe the required force" in bad.message
    good = Fit(0.5 * DEEP_MAX_E_A, Status.CONVERGED, "ok")
    assert judged(good) is good


def test_linear_start_is_the_small_growth_that_makes_a_small_force():
    """In the linear range (q_true = 0.05 / (1 + exp((rho - 30)/6)): strains ~1e-2) the linear
    start's profile, solved, makes the target force to E_A < 0.05 (measured 0.015) and lies
    within 0.01 of q_true (measured 0.0013): the start is the linear response inverted, no
    guess."""
    from endoforce.inverse.deep import linear_start
    from endoforce.inverse.metrics import fit_error

    model = _model()

    def q_true(rho):
        return 0.05 / (1.0 + np.exp((rho - 30.0) / 6.0))
    target = model.model.solve_fixed(q_true).f_sim_mpa
    c = linear_start(model, target)
    state = model.solve_coeffs(c)
    assert fit_error(model.r_nm, state.f_sim_mpa, target, False) < 0.05
    assert np.max(np.abs(model.basis.evaluate(c, model.r_nm) - q_true(model.r_nm))) < 0.01


def test_deep_fit_falls_back_to_the_tanh_start_and_keeps_the_better(monkeypatch):
    """invert_deep fits from the linear start and, only when that fit is not converged, again
    from the tanh start, keeping the converged (or lower-E_A) fit and saying so."""
    from dataclasses import dataclass, field

    import endoforce.inverse.deep as deep
    from endoforce.results import Status

    @dataclass(frozen=True)
    class Fit:
        E_A: float
        status: Status
        message: str
        elapsed_s: float = 1.0
        start: str = field(default="")

    starts, failed_rules = [], set()

    def fake(outcomes):
        def invert(r, f, params, *, forward, options, progress):
            starts.append(options.start)
            failed_rules.add(options.gauss_newton.max_failed_iterations)
            return outcomes[options.start]
        return invert
    monkeypatch.setattr(deep, "linear_start", lambda model, f: np.ones(model.basis.n))
    pit = _model().model.face
    s = np.linspace(0.0, pit.length_nm, 50)
    ok = Fit(0.03, Status.CONVERGED, "rtol")
    monkeypatch.setattr(deep, "invert", fake({"linear": ok}))
    assert deep.invert_deep(pit, s, -np.ones_like(s), P, n_grid=21) is ok and starts == ["linear"]
    starts.clear()
    monkeypatch.setattr(deep, "invert", fake({"linear": Fit(0.3, Status.STOPPED, "budget"),
                                               "tanh": Fit(0.6, Status.CONVERGED, "rtol")}))
    best = deep.invert_deep(pit, s, -np.ones_like(s), P, n_grid=21)
    assert starts == ["linear", "tanh"]
    # tanh's E_A 0.6 > DEEP_MAX_E_A: judged stopped, so the linear start's lower E_A is kept
    assert best.E_A == 0.3 and "the better of the linear and the tanh start" in best.message
    # both starts stop at the first iteration whose solves failed warm and cold
    assert failed_rules == {deep.DEEP_MAX_FAILED_ITERATIONS}


def test_the_deep_fits_solves_hand_their_warm_cut_cap_to_the_forward_model(monkeypatch):
    """Every solve and growth of the fit's forward model passes DEEP_WARM_MAX_CUTS (which
    the forward model applies to warm-started paths only, tests/actin/test_deep_network.py)."""
    from endoforce.actin.options import Stop
    from endoforce.inverse.deep import DEEP_WARM_MAX_CUTS

    model = _model()
    seen = []
    for name in ("solve_fixed", "grow"):
        real = getattr(model.model, name)
        monkeypatch.setattr(model.model, name, lambda *a, _real=real, **kw: (
            seen.append(kw.get("warm_max_cuts")), _real(*a, **kw))[1])
    state = model.solve_coeffs(np.zeros(model.basis.n))
    model.solve_coeffs(np.zeros(model.basis.n), state)
    model.grow(lambda rho: 0.05 + 0.0 * rho, Stop(t=1.0))
    # the growth's own steps (solve_fixed inside grow) included
    assert len(seen) >= 4 and set(seen) == {DEEP_WARM_MAX_CUTS}
