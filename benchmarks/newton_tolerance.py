"""Convergence table of Newton's tolerance on the baseline inversion (issue 11).

Runs the full-magnitude Gauss-Newton inversion of the baseline (mu_A = 80 kPa, continuum wall)
serially with ``GrowthOptions(newton_rtol=...)`` for each tolerance and prints, against the
tightest one, E_A, the hole radius, the L1 difference of f_sim and the largest difference of g,
with the Newton iterations (each one tangent assembly and factorisation) and the CPU seconds.
Usage: PYTHONPATH=src .venv/bin/python benchmarks/newton_tolerance.py [--rtol 1e-12 1e-10 ...]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from endoforce.actin import continuation
from endoforce.actin.options import GrowthOptions
from endoforce.forces.balance import compute_forces
from endoforce.inverse import InversionOptions, invert
from endoforce.params import Params


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, nargs="+", default=[1e-12, 1e-10, 1e-9, 1e-8, 1e-7,
                                                             1e-6])
    args = ap.parse_args()
    params = Params()
    b = compute_forces(params)
    counts: list[int] = []
    newton = continuation.newton

    def counted(body, options):  # every Newton solve of the run, with its iterations
        res = newton(body, options)
        counts.append(res.iterations)
        return res
    continuation.newton = counted
    rows = []
    for rtol in sorted(args.rtol):
        counts.clear()
        cpu = time.process_time()
        fit = invert(b.r_nm, b.f_A_mpa, params, method="gauss-newton", linear=False,
                     options=InversionOptions(growth=GrowthOptions(threads=1,
                                                                   newton_rtol=rtol)))
        rows.append((rtol, fit, len(counts), sum(counts), time.process_time() - cpu))
    ref = rows[0][1]
    print(f"reference: newton_rtol {rows[0][0]:g}")
    print("| newton_rtol | E_A | hole x / R nm | f_sim L1 diff | max g diff | Newton solves "
          "| iterations | CPU s |")
    print("|---|---|---|---|---|---|---|---|")
    for rtol, fit, solves, iterations, cpu in rows:
        l1 = np.sum(np.abs(fit.f_sim_mpa - ref.f_sim_mpa)) / np.sum(np.abs(ref.f_sim_mpa))
        print(f"| {rtol:g} | {fit.E_A:.10f} | {fit.hole_radius_spatial_nm:.6f} / "
              f"{fit.hole_radius_nm:.6f} | {l1:.1e} | {np.max(np.abs(fit.g - ref.g)):.1e} | "
              f"{solves} | {iterations} | {cpu:.2f} |")


if __name__ == "__main__":
    main()
