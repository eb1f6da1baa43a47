"""The pull's edge (docs/model.md §12.7, "The pull's edge"): the fit's linear response to a change
of the truth against refits, the push lobe judged against it, and the band it widens."""

from __future__ import annotations

import numpy as np
import pytest

from endoforce.app.files import write_synthetic_tracings
from endoforce.forces.bands import Bands, with_edge
from endoforce.forces.meridian.edge import (
    PullEdge,
    edge_response_lobe_nm,
    pull_edge,
    smoothing_response,
)
from endoforce.forces.meridian.geometry import Meridian
from endoforce.forces.meridian.ingest import load_meridians

#: The truth: psi(s) = a s exp(-(s/L)^2), a dimple 40 nm wide; and the change of it, a small
#: odd bump of psi at s = 30 nm (rad).
A_PER_NM, L_NM = 0.04, 40.0
BUMP_RAD, BUMP_AT_NM, BUMP_NM = 2e-3, 30.0, 6.0
#: The fixed smoothing weight of the fits compared (nm^2): about the cross-validated weight of
#: 12 contours with 0.5 nm noise on the closed loop's pits.
LAM_NM2 = 300.0


def _meridian(bump: float) -> Meridian:
    s = np.linspace(0.0, 160.0, 3201)
    psi = A_PER_NM * s * np.exp(-(s / L_NM) ** 2)
    psi += bump * (np.exp(-((s - BUMP_AT_NM) / BUMP_NM) ** 2)
                   - np.exp(-((s + BUMP_AT_NM) / BUMP_NM) ** 2))
    d = [np.gradient(psi, s)]
    for _ in range(2):
        d.append(np.gradient(d[-1], s))
    m = Meridian.from_psi(s, psi, *d)
    return Meridian.from_psi(s, psi, *d, z_pole_nm=-m.z_nm[-1])


def _fit(tmp_path, bump: float, name: str):
    path = write_synthetic_tracings(_meridian(bump), tmp_path / f"{name}.csv", n_contours=4,
                                    noise_nm=0.0, spacing_nm=1.0)
    return load_meridians(path).mean(smoothing=LAM_NM2).psi_fit


@pytest.fixture(scope="module")
def fits(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("edge")
    return _fit(tmp, 0.0, "base"), _fit(tmp, BUMP_RAD, "bump")


def test_the_linear_response_is_what_a_refit_at_the_same_weight_does(fits):
    """A bump of 2 mrad in the true psi, traced clean and refitted at the same weight, moves the
    fitted psi''' as the linearised response says. Measured: within 0.03 % of the response's
    largest value; asked 1 % (the refit is nonlinear, to second order in the bump)."""
    base, bumped = fits
    s = np.linspace(0.0, 80.0, 801)
    moved = bumped.spline.derivative(3)(s) - base.spline.derivative(3)(s)
    delta = BUMP_RAD * (np.exp(-((s - BUMP_AT_NM) / BUMP_NM) ** 2)
                        - np.exp(-((s + BUMP_AT_NM) / BUMP_NM) ** 2))
    predicted = smoothing_response(base, s, delta)
    scale = np.abs(predicted).max()
    assert scale > 0
    assert np.max(np.abs(moved - predicted)) < 0.01 * scale


def test_a_sharp_edge_rings_wider_as_the_smoothers_length_lam_to_the_eighth(tmp_path):
    """The push lobe after a sharp pull edge widens with the weight as the smoother's length:
    the penalty on psi''' (a position's fourth derivative) against the data's squared distances
    is an eighth-order smoother, of length ~ lam^(1/8). Measured 7.35, 9.75 and 12.85 nm at 30,
    300 and 3000 nm^2: a ratio of 1.75 over the range, against 100^(1/8) = 1.78. Asked: it grows,
    and the ratio within 10 % of the scaling."""
    path = write_synthetic_tracings(_meridian(0.0), tmp_path / "m.csv", n_contours=4,
                                    noise_nm=0.0, spacing_nm=1.0)
    loaded = load_meridians(path)
    widths = [edge_response_lobe_nm(loaded.mean(smoothing=lam).psi_fit, 15.0)
              for lam in (30.0, 300.0, 3000.0)]
    assert widths[0] < widths[1] < widths[2]
    assert widths[2] / widths[0] == pytest.approx(100.0 ** 0.125, rel=0.10)


def _profile(lobe_nm: float, back: bool = True):
    """A force along s: pulls (-1 MPa) to 10 nm, pushes (+0.2) over ``lobe_nm``, then pulls
    weakly again (or pushes on, ``back`` False)."""
    s = np.linspace(0.0, 100.0, 10001)
    f = np.where(s < 10.0, -1.0, np.where(s < 10.0 + lobe_nm, 0.2, -0.05 if back else 0.2))
    return s, s, s.copy(), f  # along s, on a flat membrane: r = s


def test_a_narrow_push_lobe_is_unresolved_and_gives_the_pull_net_of_it(fits):
    """Measured on this fit: the response's lobe after an edge at 10 nm is 9.6 nm. A 2 nm lobe
    is within it: the pull net of the lobe, int_0^12 f 2 pi r ds = -(2 pi)(50) + 0.2 (2 pi)
    (144 - 100)/2, is the lower end (to the grid's 0.1 %); a 40 nm lobe is resolved; a force
    that never turns back has no lobe."""
    fit = fits[0]
    x, s, r, f = _profile(2.0)
    edge = pull_edge(x, s, r, f, fit)
    assert edge.x1_nm == pytest.approx(10.0, abs=0.02)
    assert edge.lobe_nm == pytest.approx(2.0, abs=0.03)
    assert edge.unresolved and edge.response_lobe_nm > 2.0
    net = 2 * np.pi * 50.0 - 0.2 * 2 * np.pi * (144.0 - 100.0) / 2
    assert edge.F_net_pN == pytest.approx(net, rel=1e-3)
    assert edge.summary()["F_A_edge_pN"] == edge.F_net_pN
    wide = pull_edge(*_profile(40.0), fit)
    assert not wide.unresolved and wide.summary()["F_A_edge_pN"] is None
    never = pull_edge(*_profile(2.0, back=False), fit)
    assert np.isnan(never.x2_nm) and not never.unresolved
    assert pull_edge(x, s, r, np.abs(f), fit) is None  # never pulls


def test_only_an_unresolved_edge_lowers_the_pull_band_and_only_its_low_end():
    bands = Bands({"F_A_band_pN": (700.0, 780.0), "F_axial_band_pN": (1.0, 2.0)}, {}, 20, 0)
    unresolved = PullEdge(16.6, 24.8, 8.2, 9.8, 595.0)
    resolved = PullEdge(16.6, 24.8, 8.2, 5.0, 595.0)
    assert with_edge(bands, unresolved).bands == {"F_A_band_pN": (595.0, 780.0),
                                                  "F_axial_band_pN": (1.0, 2.0)}
    assert with_edge(bands, resolved) is bands
    assert with_edge(bands, None) is bands and with_edge(None, unresolved) is None
    above = PullEdge(16.6, 24.8, 8.2, 9.8, 720.0)  # the draws already reach lower
    assert with_edge(bands, above).bands["F_A_band_pN"] == (700.0, 780.0)
