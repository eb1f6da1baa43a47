"""The full-magnitude inversion, old sources against new, in fresh processes (issue 11).

For each ``--pythonpath`` (a source tree, e.g. ``git archive 2ac535f src`` unpacked in
/tmp/base), alternately and ``--repeats`` times: a fresh Python process computes the baseline
forces, then times ``invert`` (gauss-newton, nonlinear, mu_A = 80 kPa, serial FE:
``GrowthOptions(threads=1)``) and prints its CPU and wall seconds and its results (E_A, hole
radius, min J_e and t of the regrowth, forward solves), so that speed and sameness are read off
together. Run: .venv/bin/python benchmarks/bench_inversion_trees.py --pythonpath /tmp/base/src \
--pythonpath src [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

CHILD = """
import time
from endoforce.actin.options import GrowthOptions
from endoforce.forces.balance import compute_forces
from endoforce.inverse import InversionOptions, invert
from endoforce.params import Params
p = Params()
b = compute_forces(p)
cpu, wall = time.process_time(), time.perf_counter()
r = invert(b.r_nm, b.f_A_mpa, p, method="gauss-newton", linear=False,
           options=InversionOptions(growth=GrowthOptions(threads=1)))
cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
print(f"cpu {cpu:.2f} s, wall {wall:.2f} s; E_A {r.E_A:.8f}, hole "
      f"{r.hole_radius_spatial_nm:.6f} / {r.hole_radius_nm:.6f} nm, min J_e "
      f"{r.regrown.min_Je:.6f}, t {r.regrown.t:.6f}, {r.forward_solves} solves")
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pythonpath", action="append", required=True)
    ap.add_argument("--repeats", type=int, default=3)
    opts = ap.parse_args()
    for k in range(opts.repeats):
        for tree in opts.pythonpath:
            env = {**os.environ, "PYTHONPATH": str(Path(tree).resolve())}
            res = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True,
                                 text=True, check=True)
            print(f"{k + 1} {tree}: {res.stdout.strip()}")
    load = os.getloadavg()
    print(f"# {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    main()
