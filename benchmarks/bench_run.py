"""Benchmark `endoforce run` on the baseline: total wall time and its split.

Run: .venv/bin/python benchmarks/bench_run.py [--repeat N]
Prints the split (forces, inversion, report) read from summary.json["timing_s"] and the total
process wall time (including Python and NGSolve start-up).
"""

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    exe = Path(sys.executable).with_name("endoforce")
    for i in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            subprocess.run([str(exe), "run", "--out", tmp], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            total = time.perf_counter() - t0
            summary = json.loads((Path(tmp) / "summary.json").read_text())
        split = summary["timing_s"]
        print(f"run {i + 1}: process {total:.2f} s; forces {split['forces']:.2f} s, "
              f"linear fit {split.get('linear_fit', 0):.2f} s, "
              f"inversion {split['inversion']:.2f} s, "
              f"report {split['report']:.3f} s; "
              f"F_A {summary['F_A_pN']:.0f} pN, R_W {summary['R_W_nm']:.2f} nm, "
              f"E_A {summary['E_A']:.4f}, forward solves {summary['forward_solves']}")
    machine = platform.processor() or platform.machine()
    print(f"machine: {machine}, python {platform.python_version()}")


if __name__ == "__main__":
    main()
