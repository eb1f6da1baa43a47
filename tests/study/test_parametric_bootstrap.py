"""A bootstrap study's ``[bootstrap] method`` (docs/studies.md): "resample" the traced halves
(the default) or "parametric", the full set's spline fit re-traced with the tracing's own noise,
sample i being draw i of ``endoforce forces --bands --band-method parametric``; bad values and
combinations refused with their reason."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from endoforce.forces.stage import required_force
from endoforce.params import Params
from endoforce.study import StudyError, load_study, run_study
from endoforce.study.evaluate import evaluate_point

PROFILES = Path(__file__).resolve().parents[2] / "examples" / "synthetic_profiles.csv"


def _study(**bootstrap):
    return {"study": {"name": "p", "mode": "bootstrap", "wall": "none",
                      "profiles": str(PROFILES), "outputs": ["F_A_pN", "F_axial_pN"]},
            "base": {"P0": 0.0}, "forces": {"profile_fit": "spline"},
            "bootstrap": {"samples": 2, "seed": 3, **bootstrap}}


def test_the_method_is_parsed_and_a_parametric_sample_keeps_its_draw_not_halves():
    resampled = load_study(_study()).points()
    assert load_study(_study()).bootstrap.method == "resample"
    assert all(p.parametric_draw is None and p.halves is not None for p in resampled)
    spec = load_study(_study(method="parametric"))
    assert spec.bootstrap.method == "parametric"
    assert spec.to_dict()["bootstrap"]["method"] == "parametric"
    nominal, *samples = spec.points()
    assert nominal.parametric_draw is None and nominal.halves == resampled[0].halves
    assert [p.parametric_draw for p in samples] == [(3, 0), (3, 1)]
    assert all(p.halves is None for p in samples)
    # the draw is part of a sample's key, and the resampled study's keys stay as they were
    assert nominal.key == resampled[0].key
    assert len({p.key for p in samples} | {p.key for p in resampled}) == 5
    assert "parametric_draw" not in resampled[1].identity()


@pytest.mark.parametrize(("bootstrap", "forces", "message"), [
    ({"method": "halves"}, None, r"method='halves' is not one of resample, parametric"),
    ({"method": 1}, None, r"method=1 is not one of"),
    ({"method": "both"}, None, r"method = 'both' is not a study's: its bands are percentiles"),
    ({"method": "parametric", "resample": "none"}, None, r"resample = 'none' keeps it as"),
    ({"method": "parametric"}, {"profile_fit": "gaussian"},
     r"re-traces the spline meridian .* take the Gaussian fit"),
])
def test_a_bad_method_is_refused_with_its_reason(bootstrap, forces, message):
    data = _study(**bootstrap)
    if forces is not None:
        data["forces"] = forces
    with pytest.raises(StudyError, match=message):
        load_study(data).points()


def test_a_parametric_study_without_profiles_is_refused():
    data = _study(method="parametric")
    del data["study"]["profiles"], data["forces"]
    with pytest.raises(StudyError, match="parametric draws of the tracing need"):
        load_study(data)


def test_a_parametric_study_draws_what_the_parametric_bands_draw(tmp_path):
    res = run_study(_study(method="parametric"), tmp_path / "out", scheduler="synchronous",
                    progress=False, point_fn=evaluate_point)
    assert res.n_ok == 3, res.failures
    run = required_force(Params(P0=0.0), profiles=[PROFILES], wall="none", profile_fit="spline",
                         bands=2,
                         band_method="parametric", seed=3)
    with xr.open_dataset(res.results_nc, engine="h5netcdf") as ds:
        assert ds.attrs["method"] == "parametric"
        for key in ("F_A_pN", "F_axial_pN"):
            np.testing.assert_allclose(ds[key].values, run.bands.samples[key], rtol=1e-9)
            assert float(ds[f"{key}_nominal"]) == pytest.approx(getattr(run.balance, key),
                                                                rel=1e-9)


def test_one_parametric_draw_needs_profiles_and_neither_halves_nor_bands():
    with pytest.raises(ValueError, match="parametric_index need traced profiles"):
        required_force(parametric_index=0)
    for extra in ({"halves": [0, 1, 2]}, {"bands": 2}):
        with pytest.raises(ValueError, match="give no halves and no bands"):
            required_force(profiles=[PROFILES], parametric_index=0, **extra)
