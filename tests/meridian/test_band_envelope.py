"""The bands of ``--band-method both`` (docs/model.md §12.7 "Bands"): the envelope of the
resampled and the parametric bands, each method's draws the ones it makes alone; the method
taken by ``endoforce forces`` and ``endoforce sites`` and refused by name when unknown."""

from __future__ import annotations

import csv
import json
from types import SimpleNamespace

import numpy as np
import pytest
from tests.conftest import EXAMPLE_PROFILES
from typer.testing import CliRunner

from endoforce.app.cli import app
from endoforce.forces.bands import (
    BAND_KEYS,
    bootstrap_bands,
    envelope_bands,
    parametric_bands,
    parametric_seed,
)
from endoforce.forces.bootstrap import BAND_PERCENTILES
from endoforce.forces.stage import required_force

runner = CliRunner()
#: The shipped example tracing on the spline path without a wall: 14 halves, ~1 s a run.
SPLINE = dict(profiles=[EXAMPLE_PROFILES], wall="none", profile_fit="spline")


def _resampled(idx):  # a stand-in balance of a resample: numbers of the drawn indices
    return SimpleNamespace(F_A_pN=float(idx.mean()), F_axial_pN=-float(idx.mean()),
                           F_axial_res_pN=float(idx.std()))


def _parametric(rng):  # a stand-in balance of a parametric draw: wider, F_axial shifted up
    v = rng.standard_normal(3)
    return SimpleNamespace(F_A_pN=4.5 + 3.0 * v[0], F_axial_pN=-3.0 + 0.2 * v[1],
                           F_axial_res_pN=2.0 + 0.1 * v[2])


def test_the_envelope_is_the_lower_low_and_the_higher_high_of_the_two_bands():
    resampled = bootstrap_bands(10, _resampled, 16, seed=3)
    parametric = parametric_bands(_parametric, 16, seed=3, noise_nm=0.4)
    both = envelope_bands(resampled, parametric)
    for key, name in BAND_KEYS.items():
        r = np.percentile(resampled.samples[key], BAND_PERCENTILES)
        p = np.percentile(parametric.samples[key], BAND_PERCENTILES)
        assert both.bands[name] == pytest.approx((min(r[0], p[0]), max(r[1], p[1])), abs=1e-12)
    # the stand-ins make each method set an end somewhere: the envelope is neither band alone
    lo, hi = both.bands["F_axial_band_pN"]
    assert lo == resampled.bands["F_axial_band_pN"][0] < parametric.bands["F_axial_band_pN"][0]
    assert hi == parametric.bands["F_axial_band_pN"][1] > resampled.bands["F_axial_band_pN"][1]
    s = both.summary()
    assert (s["bands_method"], s["bands_n_draws"], s["bands_noise_nm"]) == ("both", 32, 0.4)
    for name in BAND_KEYS.values():
        assert s[name.replace("_pN", "_resample_pN")] == list(resampled.bands[name])
        assert s[name.replace("_pN", "_parametric_pN")] == list(parametric.bands[name])
    assert s["bands_n_failed_resample"] == s["bands_n_failed_parametric"] == 0


def test_parametric_draw_i_is_the_same_for_any_number_of_draws():
    """The i-th child of SeedSequence(seed): a parametric study's sample i is --bands' draw i."""
    few = parametric_bands(_parametric, 3, seed=7).samples["F_A_pN"]
    many = parametric_bands(_parametric, 9, seed=7).samples["F_A_pN"]
    np.testing.assert_array_equal(few, many[:3])
    first = _parametric(np.random.default_rng(parametric_seed(7, 2))).F_A_pN
    assert first == many[2]
    with pytest.raises(ValueError, match="index=-1"):
        parametric_seed(7, -1)


def test_both_on_a_tracing_draws_what_each_method_draws_alone():
    both = required_force(bands=2, band_method="both", seed=4, **SPLINE).bands
    alone = {m: required_force(bands=2, band_method=m, seed=4, **SPLINE).bands
             for m in ("resample", "parametric")}
    assert [p.method for p in both.parts] == ["resample", "parametric"]
    for part in both.parts:  # the same draws (F_A's band alone may reach the pull's edge)
        one = alone[part.method]
        assert all(np.array_equal(part.samples[k], one.samples[k], equal_nan=True)
                   for k in part.samples)
        assert {k: v for k, v in part.bands.items() if k != "F_A_band_pN"} == {
            k: v for k, v in one.bands.items() if k != "F_A_band_pN"}
    assert both.noise_nm == alone["parametric"].noise_nm > 0


@pytest.mark.parametrize("command", ["forces", "sites"])
def test_an_unknown_band_method_is_refused_by_name(command, tmp_path):
    args = (["forces", "--profiles", str(EXAMPLE_PROFILES)] if command == "forces"
            else ["sites", str(EXAMPLE_PROFILES)])
    res = runner.invoke(app, [*args, "--bands", "2", "--band-method", "halves", "--out",
                              str(tmp_path / "out")])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and "'halves' is not one of" in text, res.output
    assert all(m in text for m in ("both", "resample", "parametric"))


def test_sites_take_the_band_method_and_give_the_forces_bands(tmp_path):
    """A small end-to-end ``sites --bands 4 --band-method parametric`` on the shipped tracing:
    sites.csv's band columns are ``endoforce forces``' parametric bands of the same file."""
    out = tmp_path / "out"
    res = runner.invoke(app, ["sites", str(EXAMPLE_PROFILES), "--out", str(out), "--wall",
                              "none", "--profile-fit", "spline", "--bands", "4",
                              "--band-method", "parametric", "--scheduler", "synchronous",
                              "--no-figures"])
    assert res.exit_code == 0, res.output
    with (out / "sites.csv").open() as fh:
        (row,) = csv.DictReader(fh)
    assert json.loads((out / "summary.json").read_text())["options"]["band_method"] == \
        "parametric" == row["bands_method"]
    run = required_force(bands=4, band_method="parametric", **SPLINE)
    assert run.bands.method == "parametric" and run.bands.n_failed == 0
    for name, (lo, hi) in run.bands.bands.items():
        col = name.removesuffix("_band_pN")
        assert float(row[f"{col}_band_lo_pN"]) == pytest.approx(lo, rel=1e-9)
        assert float(row[f"{col}_band_hi_pN"]) == pytest.approx(hi, rel=1e-9)
    # without bands the method is no part of a site's record (older records keep their keys)
    again = runner.invoke(app, ["sites", str(EXAMPLE_PROFILES), "--out", str(tmp_path / "nb"),
                                "--wall", "none", "--profile-fit", "spline",
                                "--scheduler", "synchronous", "--no-figures"])
    assert again.exit_code == 0, again.output
    options = json.loads((tmp_path / "nb" / "summary.json").read_text())["options"]
    assert "band_method" not in options and options["bands"] == 0
