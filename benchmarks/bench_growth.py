"""Benchmark of the growth forward model (issue 4; docs/model.md §7).

Baseline: tanh profile (r0 = 52.5 nm, eta = 0.16 1/nm), mu_A = 0.08 MPa, grown until the peak
pulling traction is 0.5 MPa. For each discretisation: dofs, steps, Newton iterations, wall time
(best of --repeat solves on a reused GrowthModel), the peak, and the ratio

    wall / (Newton iterations x one factorisation + solve of the tangent)

both for the factorisation + back-solve alone ("strict") and with the tangent and residual
assembly of one iteration included ("per-iteration"). With --serial the same is also measured
in CPU time of the process (robust when other jobs share the cores). Also the L1 change of
f_sim against the finest discretisation listed (P4, 1 nm), relative to int |f| 2 pi r dr.

Run: .venv/bin/python benchmarks/bench_growth.py [--repeat 3] [--quick]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import subprocess
import time

import ngsolve as ngs
import numpy as np

from endoforce.actin.forward import GrowthModel, GrowthOptions, Stop, tanh_profile
from endoforce.params import Params

#: (label, options) of the discretisations compared; the last one is the reference.
LEVELS = [
    ("P2 h_face=2", GrowthOptions(order=2, h_face_nm=2.0, h_far_nm=20.0)),
    ("P3 h_face=4", GrowthOptions(order=3, h_face_nm=4.0, h_far_nm=20.0)),
    ("P3 h_face=2 (default)", GrowthOptions()),
    ("P4 h_face=1 (reference)", GrowthOptions(order=4, h_face_nm=1.0, h_far_nm=10.0)),
]


def _best(fn, n: int, clock=time.perf_counter) -> float:
    best = float("inf")
    for _ in range(n):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best


def _unit_costs(model: GrowthModel, result, clock=time.perf_counter) -> tuple[float, float]:
    """(factorise + solve, assemble tangent + residual) at the converged state, seconds."""
    body = model.body
    body.load(result.state.u, result.state.q)
    with body.threads():
        r = body.assemble_residual()
        body.factorise()
        values = body.tangent_values()
        factor = body._inv

        def factor_solve() -> None:
            # the numeric refactorisation alone (factorise() also assembles the tangent)
            factor.factorise(values)
            body.solve_tangent(r)

        def assemble() -> None:
            body.assembler.tangent_values(body.u_np, body.q_np)
            body.assemble_residual()
        return _best(factor_solve, 20, clock), _best(assemble, 20, clock)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="skip the P4 reference")
    ap.add_argument("--serial", action="store_true", help="GrowthOptions(threads=1)")
    args = ap.parse_args()
    params = Params(mu_A=0.08)
    stop = Stop(peak_pull_mpa=0.5)
    g = tanh_profile(52.5, 0.16)
    r = np.linspace(0.0, params.R_A, 1001)
    cpu = subprocess.run("lscpu | grep 'Model name'", shell=True, capture_output=True,
                         text=True).stdout.strip()
    print(f"machine: {cpu}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; "
          f"{'serial' if args.serial else 'TaskManager'}; NGSolve {ngs.__version__}")
    levels = LEVELS[:-1] if args.quick else LEVELS
    if args.serial:
        levels = [(label, dataclasses.replace(opt, threads=1)) for label, opt in levels]
    rows = []
    for label, opt in levels:
        t0 = time.perf_counter()
        model = GrowthModel(params, opt)
        setup = time.perf_counter() - t0
        result = model.solve(g, stop, r)
        wall = _best(lambda m=model: m.solve(g, stop, r), args.repeat)
        fs, asm = _unit_costs(model, result)
        if args.serial:  # CPU time of this process: robust against other jobs on the machine
            cpu_solve = _best(lambda m=model: m.solve(g, stop, r), args.repeat, time.process_time)
            cpu_fs, cpu_asm = _unit_costs(model, result, time.process_time)
            n = result.newton_iterations
            print(f"{label:26s} CPU time: solve {cpu_solve:.3f}s, factor+solve "
                  f"{1e3 * cpu_fs:.2f} ms, assembly {1e3 * cpu_asm:.2f} ms, ratio strict "
                  f"{cpu_solve / (n * cpu_fs):.1f}, per-iteration "
                  f"{cpu_solve / (n * (cpu_fs + cpu_asm)):.2f}")
        n = result.newton_iterations
        rows.append((label, model.ndof, result, wall, setup, fs, asm))
        print(f"{label:26s} dofs {model.ndof:6d} setup {setup:5.2f}s steps {result.steps:3d} "
              f"newton {n:3d} wall {wall:6.3f}s t {result.t:.4f} peak {result.peak_pull_mpa:.4f}"
              f" ratio strict {wall / (n * fs):5.1f} per-iteration {wall / (n * (fs + asm)):4.2f}"
              f" (factor+solve {1e3 * fs:.2f} ms, assembly {1e3 * asm:.2f} ms)")
    if args.quick:
        return
    ref = rows[-1][2].f_sim_mpa
    norm = np.trapezoid(np.abs(ref) * r, r)
    for label, _, result, *_ in rows:
        l1 = np.trapezoid(np.abs(result.f_sim_mpa - ref) * r, r) / norm
        dmax = np.max(np.abs(result.f_sim_mpa - ref)) / np.max(np.abs(ref))
        print(f"{label:26s} L1 change vs {rows[-1][0]}: {l1:.2e}   max |df| / peak {dmax:.2e}")


if __name__ == "__main__":
    main()
