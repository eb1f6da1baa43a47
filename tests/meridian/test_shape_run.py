"""`endoforce shape` as a stage: options, result, files (docs/model.md §12)."""

import json

import numpy as np
import pytest

from endoforce.app.shape_run import SHAPE_COLUMNS, ShapeOptions, run_shape
from endoforce.params import Params
from endoforce.results import Status


def test_shape_run_reaches_the_depths_and_writes_its_files(tmp_path):
    params = Params()
    run = run_shape(params, ShapeOptions(depths_nm=(50.0, 200.0), step_nm=20.0))
    assert run.status is Status.CONVERGED, run.message
    assert [s.depth_nm for s in run.shapes] == pytest.approx([50.0, 200.0], abs=1e-6)
    summary = run.summary()
    assert summary["depth_nm"] == pytest.approx(200.0)
    plateau = 2 * np.pi * np.sqrt(params.kappa_B * params.sigma)
    assert summary["F_pN"] == pytest.approx(-plateau, rel=0.02)  # a tether near its plateau
    paths = {p.name for p in run.write(tmp_path)}
    assert paths == {"shape.csv", "shapes.csv", "force_depth.csv", "summary.json", "shape.png"}
    shape = np.genfromtxt(tmp_path / "shape.csv", delimiter=",", names=True)
    assert shape.dtype.names == SHAPE_COLUMNS
    assert shape["s_nm"][0] == 0 and shape["z_nm"][0] == pytest.approx(-200.0, abs=1e-3)
    curve = np.genfromtxt(tmp_path / "force_depth.csv", delimiter=",", names=True)
    assert curve["depth_nm"][-1] >= 200.0 - 1e-6
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "converged"


def test_shape_run_by_force_with_the_coat_along_area(tmp_path):
    params = Params(sigma=0.02, kappa_CGP=2.5 * Params().kappa_B, s0=80.0, gamma=0.2)
    run = run_shape(params, ShapeOptions(F_pN=-5.0, coat="area", force_area_nm2=2e3,
                                         n_force_steps=4))
    assert run.status is Status.CONVERGED, run.message
    assert run.shape.F_pN == pytest.approx(-5.0)
    assert run.shape.kappa_pn_nm[0] == pytest.approx(3.5 * params.kappa_B, rel=1e-3)
    assert "shape.png" in {p.name for p in run.write(tmp_path)}


def test_shape_options_refuse_both_a_depth_and_a_load():
    with pytest.raises(ValueError, match="not both"):
        ShapeOptions(depths_nm=(10.0,), F_pN=-5.0)
    with pytest.raises(ValueError, match="increasing"):
        ShapeOptions(depths_nm=(20.0, 10.0))
    assert ShapeOptions().depths_nm == (100.0,)
