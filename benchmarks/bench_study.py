"""Benchmark: a 16-point forces study on 1 and 2 local Dask workers vs a plain loop.

Each point varies the wall modulus E_W, so every point meshes, assembles and condenses its own
continuum-wall FE model (the model cache of endoforce.forces.wall.continuum never hits: per-point
work is the full ~1 s FE solve, not a cached re-solve).

Reports: wall time of the plain in-process loop over evaluate_point (with one BLAS thread, as
in a worker, and with the default BLAS threads), of the synchronous runner
(records + tables, no Dask), and of run_study on a warm LocalCluster of 1 and 2 worker processes
(one thread each; each worker first solves one untimed point, as the loop does); the 2-worker
speed-up; the Dask per-point overhead (1-worker time minus loop time, per point); the cluster
start-up and first-point (imports, first mesh) costs, which a real study pays once per worker.
Run: .venv/bin/python benchmarks/bench_study.py
[--wall spring] [--points 16] [--repeat 2] [--h-contact 0.5] [--overhead-points 100]; each
number is the best of the repeats. --points 0 runs only the overhead measurement.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from endoforce.study import evaluate_point, load_study, run_study
from endoforce.study.runner import SINGLE_THREAD_ENV


def study(n_points: int, wall: str, h_contact_nm: float | None = None) -> dict:
    # E_W from 55 to 220 MPa (the E_W study's range); distinct values defeat the model cache.
    spec = {"study": {"name": "bench", "wall": wall, "outputs": ["F_A_pN", "R_W_nm"]},
            "vary": {"E_W": {"start": 55.0, "stop": 220.0, "num": n_points}}}
    if h_contact_nm is not None:
        spec["forces"] = {"h_contact_nm": h_contact_nm}
    return spec


def warm_up(wall: str = "continuum", h_contact_nm: float | None = None) -> None:
    """Import everything and solve one point (E_W = 300 MPa, outside the timed set, so the
    timed points still build their own FE models): first-call costs stay out of the timings."""
    import h5netcdf  # noqa: F401  (the results writer's first-use imports, ~1 s, once)
    import xarray  # noqa: F401

    spec = study(1, wall, h_contact_nm) | {"vary": {"E_W": [300.0]}}
    evaluate_point(load_study(spec).points()[0])


def clear_model_cache() -> None:
    """Forget the in-process FE models, so every timed point builds its own."""
    from endoforce.forces.wall.continuum import build_continuum_model

    build_continuum_model.cache_clear()


def timed_loop(spec: dict, blas_threads: int | None) -> tuple[float, list[float]]:
    """Plain loop over evaluate_point; blas_threads=1 matches a worker (one thread each)."""
    from threadpoolctl import threadpool_limits

    points = load_study(spec).points()
    clear_model_cache()
    with threadpool_limits(limits=blas_threads):
        t0 = time.perf_counter()
        values = [evaluate_point(p)["outputs"]["F_A_pN"] for p in points]
        return time.perf_counter() - t0, values


def timed_dask(spec: dict, n_workers: int, out: Path,
               wall: tuple[str, float | None]) -> tuple[float, float, float, list[float]]:
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, env=dict(SINGLE_THREAD_ENV))
    client = Client(cluster)
    client.wait_for_workers(n_workers)
    startup = time.perf_counter() - t0
    t_warm = time.perf_counter()
    client.run(warm_up, *wall)
    warm = time.perf_counter() - t_warm
    try:
        t1 = time.perf_counter()
        res = run_study(spec, out, scheduler=client, progress=False)
        elapsed = time.perf_counter() - t1
    finally:
        client.close()
        cluster.close()
    assert res.n_ok == res.n_points, res.failures
    import csv

    values = [float(r["F_A_pN"]) for r in csv.DictReader(open(res.results_csv))]
    return elapsed, startup, warm, values


def noop_point(point) -> dict:
    """A point with no work: what remains of a study's time is the machinery's overhead."""
    return {"outputs": {"F_A_pN": point.params.P0, "R_W_nm": 0.0}}


def overhead(n_points: int) -> dict[str, float]:
    """Per-point cost, s, of the runner with no-op points: plain loop, synchronous runner
    (records written atomically, fsync), and Dask with 1 and 2 warm workers; robust to other
    jobs on the machine, as there is no point work to compete for."""
    from distributed import Client, LocalCluster

    spec = {"study": {"name": "overhead", "wall": "spring"},
            "vary": {"P0": {"start": 0.1, "stop": 1.0, "num": n_points}}}
    points = load_study(spec).points()
    t0 = time.perf_counter()
    for p in points:
        noop_point(p)
    out = {"loop": (time.perf_counter() - t0) / n_points}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_study(spec, Path(tmp) / "sync", scheduler="synchronous", progress=False,
                  point_fn=noop_point, assemble=False)
        out["synchronous"] = (time.perf_counter() - t0) / n_points
        for n in (1, 2):
            with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                              dashboard_address=None, env=dict(SINGLE_THREAD_ENV)) as cluster, \
                    Client(cluster) as client:
                client.wait_for_workers(n)
                client.run(warm_up, "spring", None)
                t0 = time.perf_counter()
                run_study(spec, Path(tmp) / f"w{n}", scheduler=client, progress=False,
                          point_fn=noop_point, assemble=False)
                out[f"dask{n}"] = (time.perf_counter() - t0) / n_points
    return out


def machine() -> str:
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        model = next(line.split(":", 1)[1].strip() for line in lscpu.splitlines()
                     if line.startswith("Model name"))
    except (OSError, StopIteration):
        model = platform.processor() or "unknown CPU"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{os.cpu_count()} cores, {model}, load average at start {load:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wall", default="continuum", choices=("continuum", "spring"))
    ap.add_argument("--points", type=int, default=16)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--overhead-points", type=int, default=100,
                    help="no-op points for the machinery-overhead measurement (0: skip)")
    ap.add_argument("--h-contact", type=float, default=None,
                    help="contact-face element size, nm (default: the wall's default, 1 nm); "
                         "0.5 makes each point ~4x more work")
    args = ap.parse_args()
    spec = study(args.points, args.wall, args.h_contact)
    wall = (args.wall, args.h_contact)
    print(f"machine: {machine()}")
    if args.overhead_points:
        o = overhead(args.overhead_points)
        print(f"overhead, {args.overhead_points} no-op points: loop {o['loop'] * 1e3:.3f} ms, "
              f"synchronous runner {o['synchronous'] * 1e3:.1f} ms, Dask 1 worker "
              f"{o['dask1'] * 1e3:.1f} ms, 2 workers {o['dask2'] * 1e3:.1f} ms per point",
              flush=True)
    if args.points == 0:
        return
    t0 = time.perf_counter()
    warm_up(*wall)
    first_point = time.perf_counter() - t0
    t_loop = t_loop_mt = t_sync = t1 = t2 = start1 = start2 = warm1 = float("inf")
    for rep in range(args.repeat):  # best of --repeat: the machine may be shared
        t, ref = timed_loop(spec, blas_threads=1)
        t_loop = min(t_loop, t)
        t, _ = timed_loop(spec, blas_threads=None)
        t_loop_mt = min(t_loop_mt, t)
        with tempfile.TemporaryDirectory() as tmp:
            clear_model_cache()
            t0 = time.perf_counter()
            run_study(spec, Path(tmp) / "sync", scheduler="synchronous", progress=False)
            t_sync = min(t_sync, time.perf_counter() - t0)
            t, s, w, v1 = timed_dask(spec, 1, Path(tmp) / "w1", wall)
            t1, start1, warm1 = min(t1, t), min(start1, s), min(warm1, w)
            t, s, _, v2 = timed_dask(spec, 2, Path(tmp) / "w2", wall)
            t2, start2 = min(t2, t), min(start2, s)
        for v in (v1, v2):
            np.testing.assert_allclose(v, ref, rtol=1e-9)
        print(f"repeat {rep + 1}: loop {t_loop:.2f} s, 1 worker {t1:.2f} s, "
              f"2 workers {t2:.2f} s (best so far)", flush=True)
    n = args.points
    print(f"{n}-point forces study, wall={args.wall}, h_contact={args.h_contact or 'default'}"
          f"; first point in a fresh process "
          f"{first_point:.2f} s (imports, first mesh), in a fresh worker {warm1:.2f} s")
    print(f"plain loop, 1 BLAS thread   {t_loop:7.2f} s  ({t_loop / n:.3f} s/point)")
    print(f"plain loop, default BLAS    {t_loop_mt:7.2f} s  ({t_loop_mt / n:.3f} s/point)")
    print(f"synchronous runner          {t_sync:7.2f} s  (runner overhead "
          f"{(t_sync - t_loop) / n * 1e3:+.1f} ms/point)")
    print(f"Dask, 1 worker              {t1:7.2f} s  (Dask overhead {(t1 - t_loop) / n * 1e3:+.1f} "
          f"ms/point; cluster start {start1:.2f} s)")
    print(f"Dask, 2 workers             {t2:7.2f} s  (cluster start {start2:.2f} s)")
    print(f"speed-up 2 vs 1 worker: {t1 / t2:.2f}x; 2 workers vs plain loop (1 BLAS thread): "
          f"{t_loop / t2:.2f}x; vs plain loop (default BLAS): {t_loop_mt / t2:.2f}x")


if __name__ == "__main__":
    main()
