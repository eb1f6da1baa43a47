"""Benchmark the deep growth fit (docs/model.md §12.9) as the user waits for it: `endoforce
invert --profiles TRACING` on the shipped Tomo14 tracing (a membrane that is not a graph, the
wall-free mammalian preset), a fresh process each time.

Run: .venv/bin/python benchmarks/bench_deep.py [--repeat N]
Prints the process wall time, the fit's own time and result from summary.json, and the
machine.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TOMO14 = REPO / "tests" / "data" / "actincme" / "Membrane_2018June_Tomo14_Early_Invagination.txt"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    exe = Path(sys.executable).with_name("endoforce")
    for i in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            proc = subprocess.run(
                [str(exe), "invert", "--profiles", str(TOMO14), "--voxel-nm", "1",
                 "--profile-fit", "spline", "--wall", "none", "--params-file",
                 str(REPO / "presets" / "mammalian.toml"), "--out", tmp],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            total = time.perf_counter() - t0
            s = json.loads((Path(tmp) / "summary.json").read_text())
        print(f"run {i + 1}: process {total:.1f} s (exit {proc.returncode}); forces "
              f"{s['forces_elapsed_s']:.1f} s ({s['forces_status']}), fit "
              f"{s['inversion_elapsed_s']:.1f} s, {s['growth_model']} fit "
              f"{s['inversion_status']}, start {s['start_profile']}, E_A {s['E_A']:.4f}, "
              f"{s['iterations']} iterations, {s['forward_solves']} forward solves")
    load = os.getloadavg()[0]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load {load:.1f}, python {platform.python_version()}")


if __name__ == "__main__":
    main()
