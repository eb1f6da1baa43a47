"""Seconds spent inside the growth body's Newton during the baseline inversion (issue 22).

One process: the full-magnitude Gauss-Newton inversion of the baseline (mu_A = 80 kPa, continuum
wall, serial FE), with ``actin.continuation.newton`` wrapped by a clock; prints the whole
inversion's seconds, the seconds inside Newton, its calls and iterations, and E_A (which must
not move). To compare two trees, run it alternately with each on PYTHONPATH (e.g. a
``git archive`` of the commit before, and ``src``); benchmarks/RESULTS.md, "One Newton".
Usage: PYTHONPATH=src .venv/bin/python benchmarks/bench_newton.py [label]
"""

from __future__ import annotations

import sys
import time

from endoforce.actin import continuation
from endoforce.actin.options import GrowthOptions
from endoforce.forces.balance import compute_forces
from endoforce.inverse import InversionOptions, invert
from endoforce.params import Params


def main() -> None:
    label = sys.argv[1] if len(sys.argv) > 1 else "src"
    params = Params()
    forces = compute_forces(params)
    inner = continuation.newton
    spent, calls, iterations = 0.0, 0, 0

    def timed(body, options):
        nonlocal spent, calls, iterations
        t0 = time.perf_counter()
        res = inner(body, options)
        spent += time.perf_counter() - t0
        calls += 1
        iterations += res.iterations
        return res

    continuation.newton = timed
    t0 = time.perf_counter()
    fit = invert(forces.r_nm, forces.f_A_mpa, params, method="gauss-newton", linear=False,
                 options=InversionOptions(growth=GrowthOptions(threads=1)))
    total = time.perf_counter() - t0
    print(f"{label}: inversion {total:.3f} s, Newton {spent:.3f} s in {calls} calls, "
          f"{iterations} iterations, E_A {fit.E_A!r}")


if __name__ == "__main__":
    main()
