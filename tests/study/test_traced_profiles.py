"""Traced profiles in studies go through the one profile loader (docs/model.md §2): a real IMOD
tracing with [study] voxel_nm, the same halves for the bootstrap, clear errors."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from endoforce.forces.balance import compute_forces
from endoforce.forces.meridian.ingest import load_profiles
from endoforce.params import Params
from endoforce.study import OUTPUTS, STAGES, StudyError, load_study, run_study

DATA = Path(__file__).resolve().parents[1] / "data" / "actincme"
TOMO14 = DATA / "Membrane_2018June_Tomo14_Early_Invagination.txt"
AUGUST27 = DATA / "Membrane_TomoAugust_27_earlyCME.txt"


def tomo14_study(**study):
    return {"study": {"name": "tomo14", "wall": "spring", "profiles": str(TOMO14),
                      "voxel_nm": 1.0, **study}}


def test_sweep_with_the_gaussian_fit_gives_the_papers_graph_forces(tmp_path):
    """[forces] profile_fit = "gaussian" forces the paper's Gaussian graph (docs/model.md §2) on
    the ~100 nm deep pit: the study is then compute_forces on the traced profiles."""
    spec = dict(tomo14_study(outputs=["F_A_pN", "R_W_nm", "A_nm", "beta_per_nm2"]),
                forces={"profile_fit": "gaussian"}, vary={"P0": [0.5, 1.0]})
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 2, res.failures
    rows = list(csv.DictReader(open(res.results_csv)))
    direct = compute_forces(Params(P0=1.0), profiles=TOMO14, voxel_nm=1.0, wall="spring")
    assert float(rows[1]["F_A_pN"]) == pytest.approx(direct.F_A_pN, rel=1e-12)
    assert float(rows[1]["A_nm"]) == pytest.approx(direct.A_nm, rel=1e-12)
    assert all(math.isfinite(float(r["F_A_pN"])) and float(r["F_A_pN"]) > 0 for r in rows)


def test_bootstrap_over_a_real_imod_tracing_resamples_the_loaders_halves(tmp_path):
    """A bootstrap draws from the halves of the loader the forces stage uses: the graph
    loader's with the Gaussian fit, the meridian loader's on the any-depth path."""
    from endoforce.forces.meridian.ingest import load_meridians

    auto = dict(tomo14_study(mode="bootstrap"), bootstrap={"samples": 3, "seed": 1})
    n_meridian = len(load_meridians([TOMO14], voxel_nm=1.0).halves)
    assert n_meridian == 34 and load_study(auto).points()[0].halves == tuple(range(34))
    spec = dict(tomo14_study(mode="bootstrap", outputs=["F_A_pN", "beta_per_nm2"]),
                forces={"profile_fit": "gaussian"}, bootstrap={"samples": 3, "seed": 1})
    points = load_study(spec).points()
    n = len(load_profiles(TOMO14, voxel_nm=1.0).halves)
    assert n == 58 and points[0].halves == tuple(range(n))
    res = run_study(spec, tmp_path / "out", scheduler="synchronous", progress=False)
    assert res.n_ok == 4, res.failures
    rows = list(csv.DictReader(open(res.results_csv)))
    assert all(math.isfinite(float(r["F_A_pN"])) for r in rows)


def test_voxel_size_is_part_of_the_point_key():
    keys = {load_study(dict(tomo14_study(voxel_nm=v), vary={"P0": [0.5]})).points()[0].key
            for v in (1.0, 1.2)}
    assert len(keys) == 2


@pytest.mark.parametrize(("study", "message"), [
    ({"voxel_nm": None}, r"\[study\] profiles: .*voxel size"),
    ({"voxel_nm": -1.0}, r"\[study\] voxel_nm=-1.0 must be a positive number"),
    ({"voxel_nm": True}, r"\[study\] voxel_nm=True must be a positive number"),
    ({"profiles": str(AUGUST27)}, r"none of the 1 profiles .* is usable: .*obj45:rings: "),
    ({"selection": "outlier_rejection"}, r"names profiles not in the input"),
])
def test_unusable_traced_profiles_are_study_errors(study, message):
    spec = dict(tomo14_study(), vary={"P0": [0.5]})
    spec["study"] = {k: v for k, v in {**spec["study"], **study}.items() if v is not None}
    with pytest.raises(StudyError, match=message):
        load_study(spec)


def test_voxel_size_needs_a_profiles_file():
    with pytest.raises(StudyError, match=r"voxel_nm needs \[study\] profiles"):
        load_study({"study": {"name": "x", "voxel_nm": 1.0}, "vary": {"P0": [0.5]}})


def test_outputs_table_is_derived_from_the_stage_declarations():
    declared = {name: (unit, s.name) for s in STAGES for name, unit in s.outputs}
    assert declared == OUTPUTS
    from endoforce.app import stages
    graph = stages.forces(Params(), wall="spring", figures=False).summary()
    deep = stages.forces(Params(), profiles=[TOMO14], voxel_nm=1.0, wall="spring",
                         figures=False).summary()
    forces = next(s for s in STAGES if s.name == "forces")
    # every declared output is a number of one of the two summaries (neck_radius_nm: of a
    # membrane with a neck), and every number of them but the timings is declared
    numbers = {k for d in (graph, deep) for k, v in d.items()
               if isinstance(v, (int, float)) and not isinstance(v, bool)}
    declared = {name for name, _ in forces.outputs}
    # (the rigid wall's keys: of a membrane on the rigid wall, tests/study/test_rigid_wall_study;
    # forces_converged: the study's number of the summary's text forces_status)
    assert declared - numbers == {"neck_radius_nm", "wall_contact_radius_nm", "wall_force_pN",
                                  "wall_max_pull_mpa", "forces_converged"}
    assert {k for k in numbers - declared if not k.endswith("_elapsed_s")} == set()


def test_study_messages_keep_table_names_as_literal_text():
    with pytest.raises(StudyError) as info:
        load_study({"study": {"name": "x"}})
    assert "add a [vary] table" in str(info.value)
