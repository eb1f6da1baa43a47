"""Studies on a real 2-worker Dask LocalCluster: end to end with a failing point and a killed
worker, and a run killed part-way that a re-run completes without recomputing finished points."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import dask
import distributed  # noqa: F401  (its config defaults must load before dask.config.set)
import pytest
from tests.study._study_fakes import CountingPoint, calls_by_key

from endoforce.study import load_study, run_study

# Every test here starts a Dask cluster of worker processes (seconds each).
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]

P0_VALUES = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]


def study() -> dict:
    return {"study": {"name": "dist", "wall": "spring"}, "vary": {"P0": list(P0_VALUES)}}


def test_two_worker_cluster_runs_a_study_with_a_failure_and_a_killed_worker(tmp_path):
    fn = CountingPoint(str(tmp_path / "calls"), fail_P0=(0.5,), kill_worker_P0=(0.3,),
                       sleep_s=0.2)
    # one death marks the point failed (default: retried on 3 more workers, killing each)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        res = run_study(study(), tmp_path / "out", n_workers=2, point_fn=fn, progress=False)
    assert (res.n_points, res.n_ok, res.n_failed) == (8, 6, 2)
    errors = {i: e for i, _, e in res.failures}
    assert errors[3] == "RuntimeError: injected failure at P0=0.5"
    assert "KilledWorker" in errors[1]
    rows = list(csv.DictReader(open(res.results_csv)))
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "error", "ok", "ok", "ok", "ok"]
    workers = [json.loads(f.read_text())["worker"] for f in (tmp_path / "out/points").iterdir()
               if json.loads(f.read_text())["status"] == "ok"]
    # points ran in worker processes (how many of the two workers took points depends on the
    # scheduler's placement under load; the speed-up is measured in benchmarks/bench_study.py)
    assert workers and os.getpid() not in {w["pid"] for w in workers}
    assert {w["omp_threads"] for w in workers} == {"1"}  # BLAS pinned to one thread per worker
    assert res.results_nc.is_file()


RUNNER = """
import json, sys
from endoforce.study import run_study
from tests.study._study_fakes import CountingPoint
spec, out, calls = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3]
run_study(spec, out, n_workers=2, point_fn=CountingPoint(calls, sleep_s=0.4), progress=False)
"""


def test_killed_run_resumes_without_recomputing_finished_points(tmp_path):
    out, calls = tmp_path / "out", tmp_path / "calls"
    proc = subprocess.Popen([sys.executable, "-c", RUNNER, json.dumps(study()), str(out),
                             str(calls)], cwd=REPO, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    points = out / "points"
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            if points.is_dir() and len(list(points.glob("*.json"))) >= 3:
                break
            if proc.poll() is not None:
                pytest.fail(f"runner exited early: {proc.stdout.read().decode()}")
            time.sleep(0.05)
        else:
            pytest.fail("no 3 points finished within 60 s")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the client, the scheduler and both workers
        proc.wait(10)
    finished = {f.stem for f in points.glob("*.json")}
    assert 3 <= len(finished) < len(P0_VALUES)
    for key in finished:  # every record on disk is whole (written to a temporary, then renamed)
        assert json.loads((points / f"{key}.json").read_text())["status"] == "ok"
    res = run_study(study(), out, scheduler="synchronous", progress=False,
                    point_fn=CountingPoint(str(calls)))
    assert res.n_ok == len(P0_VALUES) and res.n_skipped == len(finished)
    counts = calls_by_key(calls)
    keys = [p.key for p in load_study(study()).points()]
    assert all(counts[k] == 1 for k in finished)  # finished before the kill: never recomputed
    assert all(counts[k] >= 1 for k in keys)
    assert res.n_computed == len(P0_VALUES) - len(finished)


def test_continuum_wall_points_in_workers_match_the_in_process_solve(tmp_path):
    """The NGSolve contact model runs in worker processes and gives the in-process numbers."""
    from endoforce.forces.balance import compute_forces
    from endoforce.params import Params

    spec = {"study": {"name": "fe", "wall": "continuum"}, "vary": {"E_W": [55.0, 220.0]}}
    res = run_study(spec, tmp_path / "out", n_workers=2, progress=False)
    assert res.n_ok == 2, res.failures
    rows = list(csv.DictReader(open(res.results_csv)))
    for row in rows:
        direct = compute_forces(Params(E_W=float(row["E_W"])), wall="continuum")
        # same code, same mesh, one BLAS thread vs several: agreement to rounding
        assert float(row["F_A_pN"]) == pytest.approx(direct.F_A_pN, rel=1e-9)
        assert float(row["R_W_nm"]) == pytest.approx(direct.R_W_nm, rel=1e-9)
