"""Benchmark of the continuum wall (docs/model.md §5): one contact solve, the eq. 13 balance and the
whole baseline forces stage (mesh, assembly, condensation, balance, f_A).

Run: ``.venv/bin/python benchmarks/bench_wall.py [--repeat N] [--refined]``. Prints a markdown
table for benchmarks/RESULTS.md ("## Continuum wall").
"""

from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from endoforce.forces.balance import compute_forces
from endoforce.forces.shape import GaussianShape
from endoforce.forces.wall.contact import solve_contact
from endoforce.forces.wall.continuum import build_continuum_model, model_for
from endoforce.params import Params


def _cpu() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        name = next(line.split(":", 1)[1].strip() for line in out.splitlines()
                    if line.startswith("Model name"))
    except (OSError, subprocess.CalledProcessError, StopIteration):
        name = platform.processor() or "unknown"
    import os

    return f"{name}, {os.cpu_count()} cores"


def bench_mesh(h_contact_nm: float, repeat: int) -> dict:
    params = Params()
    shape = GaussianShape.from_params(params)
    cold, warm, contact, contact_it = [], [], [], []
    fb = None
    for _ in range(repeat):
        build_continuum_model.cache_clear()
        t0 = time.perf_counter()
        fb = compute_forces(params, wall="continuum", wall_options={"h_contact_nm": h_contact_nm})
        cold.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        compute_forces(params, wall="continuum", wall_options={"h_contact_nm": h_contact_nm})
        warm.append(time.perf_counter() - t0)
        # One contact solve at the balanced delta from a cold start (active set {d > 0}).
        model = model_for(params, h_contact_nm=h_contact_nm)
        d = model.free_closure_nm(shape) + fb.delta_nm
        with threadpool_limits(limits=1, user_api="blas"):
            t0 = time.perf_counter()
            sol = solve_contact(model.compliance_nm_per_pn, d)
            contact.append(time.perf_counter() - t0)
        contact_it.append(sol.iterations)
    info = fb.wall.info
    return {
        "h_contact_nm": h_contact_nm,
        "n_dofs": info["n_dofs"],
        "n_interface_dofs": info["n_interface_dofs"],
        "n_contact_nodes": info["n_contact_nodes"],
        "t_mesh_s": info["t_mesh_s"],
        "t_assemble_s": info["t_assemble_s"],
        "t_condense_s": info["t_condense_s"],
        "t_contact_solve_s": statistics.median(contact),
        "contact_iterations": contact_it[-1],
        "t_balance_s": info["t_balance_s"],
        "balance_evaluations": info["balance_evaluations"],
        "balance_iterations": fb.wall.iterations,
        "t_forces_cold_s": statistics.median(cold),
        "t_forces_warm_s": statistics.median(warm),
        "R_W_nm": fb.R_W_nm,
        "F_A_pN": fb.F_A_pN,
    }


def bench_cli() -> float:
    """Wall time of ``endoforce forces`` in a fresh process (imports, figures, files)."""
    exe = Path(sys.executable).with_name("endoforce")
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([str(exe), "forces", "--out", out], check=True, capture_output=True)
        return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--refined", action="store_true", help="also h = 0.5 and 0.25 nm")
    args = parser.parse_args()
    sizes = [1.0] + ([0.5, 0.25] if args.refined else [])
    rows = [bench_mesh(h, args.repeat if h == 1.0 else 1) for h in sizes]
    cli = bench_cli()
    print(f"machine: {_cpu()}; python {platform.python_version()}; numpy {np.__version__}")
    print()
    print("| h_contact nm | dofs | interface dofs | mesh s | assemble s | condense s | "
          "contact solve (iters) | eq. 13 balance (evals, iters) | forces cold s | "
          "forces warm s | R_W nm | F_A pN |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['h_contact_nm']:g} | {r['n_dofs']} | {r['n_interface_dofs']} | "
              f"{r['t_mesh_s']:.3f} | {r['t_assemble_s']:.3f} | {r['t_condense_s']:.3f} | "
              f"{r['t_contact_solve_s'] * 1e3:.1f} ms ({r['contact_iterations']}) | "
              f"{r['t_balance_s'] * 1e3:.1f} ms ({r['balance_evaluations']}, "
              f"{r['balance_iterations']}) | {r['t_forces_cold_s']:.2f} | "
              f"{r['t_forces_warm_s']:.3f} | {r['R_W_nm']:.3f} | {r['F_A_pN']:.1f} |")
    print()
    print(f"`endoforce forces --out DIR` in a fresh process (imports, figures, files): {cli:.2f} s")


if __name__ == "__main__":
    main()
