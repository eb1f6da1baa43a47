"""A study takes the rigid wall (docs/model.md §12.6) and tabulates its outputs as
`endoforce forces` reports them: a coated pit at yeast turgor traced with its flat part on the
wall (the closed loop under turgor, docs/anydepth.md)."""

from __future__ import annotations

import json

import pytest

from endoforce.app import stages
from endoforce.app.files import write_synthetic_tracings
from endoforce.app.turgor_loop import imposed_pull_pN
from endoforce.forces.coat import Coat
from endoforce.params import Params
from endoforce.shapes.forward import solve_depth
from endoforce.shapes.loads import ActinLoad
from endoforce.shapes.problem import ForwardProblem
from endoforce.shapes.solution import with_flat_part
from endoforce.study import run_study
from endoforce.study.stages import OUTPUTS

WALL_KEYS = ("wall_contact_radius_nm", "wall_force_pN", "wall_max_pull_mpa")


def test_a_study_with_the_rigid_wall_tabulates_its_outputs(tmp_path):
    p = Params()
    pb = ForwardProblem(kappa_B=p.kappa_B, lambda_far=p.sigma, P0=p.P0,
                        coat=Coat.from_params(p, along="area"),
                        load=ActinLoad(area_nm2=300.0, profile="tanh", width_nm2=100.0,
                                       direction="normal"), base="contact", R_far_nm=150.0)
    sol = solve_depth(pb, 20.0)
    tracing = write_synthetic_tracings(with_flat_part(sol), tmp_path / "pit.csv",
                                       n_contours=4, noise_nm=0.0)
    outputs = [n for n, (_, stage) in OUTPUTS.items() if stage == "forces"]
    assert set(WALL_KEYS) <= set(outputs)
    spec = {"study": {"name": "rigid", "wall": "rigid", "profiles": str(tracing),
                      "outputs": outputs},
            "forces": {"coat_along": "area", "profile_fit": "spline"}, "base": {},
            "vary": {"P0": [0.5]}}
    res = run_study(spec, tmp_path / "study", scheduler="synchronous", progress=False)
    assert res.n_ok == 1, res.failures
    record = json.loads(next((tmp_path / "study" / "points").glob("*.json")).read_text())
    direct = stages.forces(p, profiles=[tracing], wall="rigid", coat_along="area",
                           profile_fit="spline", figures=False).summary()
    for key in (*WALL_KEYS, "F_A_pN", "R_W_nm"):
        assert record["outputs"][key] == pytest.approx(direct[key], rel=1e-12), key
    # the pull is the imposed one (clean tracings: within 1 %, docs/anydepth.md), with the
    # full coat that "auto" takes here (the flat coat's pull is 2x the full coat's)
    assert record["outputs"]["F_A_pN"] == pytest.approx(imposed_pull_pN(sol), rel=0.01)
    assert direct["coat_model"] == "full"
