"""Start-up cost of the command line (issue 11): fresh processes, old sources against new.

Each case is one fresh ``python -m endoforce.entry ...`` process (the ``endoforce`` console
command; ``endoforce.cli`` in trees before it): ``--help``, ``forces`` and
``growth`` on the baseline, with and without ``--no-figures`` (into a temporary --out). Each
``--pythonpath`` is a source tree (e.g. ``/tmp/base11/src`` from ``git archive 2ac535f src``,
and ``src``); the trees are run alternately, case by case, ``--repeats`` times, so that the load
of a shared machine falls on all of them alike. Reported: the minimum wall time and the
minimum CPU time (user + system of the child) over the repeats, seconds. A tree whose command
does not know an option (the old sources have no ``--no-figures``) shows "n/a".

The disk cache (endoforce.cache, trees that have it: the condensed wall model, and the growth
body's discretisation where the tree caches it): ``--cache warm`` (default) times the
processes of a user who has run a growth command once: a fresh cache folder of this run is
filled by one untimed ``growth --no-figures`` per tree first; ``--cache off`` times a first
run ever (``ENDOFORCE_CACHE_DIR=off``, every process builds everything). Older trees build it
either way. (``--wall-cache`` is the option's older name.)

Bytecode: as in a user's installation (pip compiles the package; Python writes
``__pycache__`` on a module's first import), each tree's ``.pyc`` files are written by the
untimed first runs and read by the timed ones; the child's ``PYTHONDONTWRITEBYTECODE`` is
removed. This project's build machine sets it, so the measurements before 2026-12-17 (session
6) compiled endoforce's modules in every process; the difference is within the host's noise
(benchmarks/RESULTS.md, "After the growth discretisation cache").

Run: .venv/bin/python benchmarks/bench_startup.py --pythonpath /tmp/base11/src \
         --pythonpath src [--repeats 5] [--cases help,forces,forces-nofig,growth,growth-nofig]
         [--cache warm|off]
(``--cases run,invert`` time the whole ``endoforce run`` and ``invert``; the median is printed
beside the minimum.)
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: name -> command-line arguments after ``python -m endoforce.cli`` (OUT is the output folder).
CASES = {
    "help": ["--help"],
    "info-help": ["info", "--help"],
    "forces": ["forces", "--out", "OUT"],
    "forces-nofig": ["forces", "--no-figures", "--out", "OUT"],
    "growth": ["growth", "--out", "OUT"],
    "growth-nofig": ["growth", "--no-figures", "--out", "OUT"],
    "invert": ["invert", "--out", "OUT"],
    "run": ["run", "--out", "OUT"],
    "run-nofig": ["run", "--no-figures", "--out", "OUT"],
}
DEFAULT_CASES = "help,forces,forces-nofig,growth,growth-nofig"


def run_once(pythonpath: str, args: list[str], cache: str) -> tuple[float, float] | None:
    """(wall s, CPU s) of one fresh process, or None when it fails (e.g. an unknown option);
    ``cache`` is its ENDOFORCE_CACHE_DIR."""
    with tempfile.TemporaryDirectory() as tmp:
        # the console command's module where the tree has one (endoforce.entry), else the CLI
        module = ("endoforce.entry" if (Path(pythonpath) / "endoforce" / "entry.py").exists()
                  else "endoforce.cli")
        argv = [sys.executable, "-m", module, *(tmp if a == "OUT" else a for a in args)]
        env = {**os.environ, "PYTHONPATH": str(Path(pythonpath).resolve()),
               "ENDOFORCE_CACHE_DIR": cache}
        # as a user's installation: the modules' bytecode is written once and read after
        # (``PYTHONDONTWRITEBYTECODE``, set on some build machines, would compile every
        # module of the tree again in every process; module docstring)
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        res = subprocess.run(argv, env=env, cwd=tmp, capture_output=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        return None
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pythonpath", action="append", required=True,
                    help="source tree to import endoforce from (repeatable)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default=DEFAULT_CASES,
                    help=f"comma-separated, of {', '.join(CASES)}")
    ap.add_argument("--cache", "--wall-cache", dest="cache", choices=("warm", "off"),
                    default="warm", help="the disk cache: filled before timing, or off")
    opts = ap.parse_args()
    cases = opts.cases.split(",")
    cache_dir = tempfile.TemporaryDirectory(prefix="bench-startup-cache-")
    cache = cache_dir.name if opts.cache == "warm" else "off"
    for tree in opts.pythonpath:  # fills the cache (warm) and writes each tree's bytecode
        run_once(tree, CASES["growth-nofig"], cache)
        run_once(tree, CASES["forces"], cache)
    times: dict[tuple[str, str], list[tuple[float, float]]] = {}
    failed: set[tuple[str, str]] = set()
    for _ in range(opts.repeats):
        for case in cases:
            for tree in opts.pythonpath:  # alternate the trees, case by case
                if (case, tree) in failed:
                    continue
                got = run_once(tree, CASES[case], cache)
                if got is None:
                    failed.add((case, tree))
                else:
                    times.setdefault((case, tree), []).append(got)
    load = os.getloadavg()
    print(f"# {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"after the runs; cache {opts.cache}; min of {opts.repeats} repeats, "
          "seconds (wall / CPU; median wall)")
    print("| case | " + " | ".join(opts.pythonpath) + " |")
    print("|---|" + "---|" * len(opts.pythonpath))
    for case in cases:
        cells = []
        for tree in opts.pythonpath:
            got = times.get((case, tree))
            walls = sorted(w for w, _ in got or [])
            cells.append("n/a" if not got else
                         f"{walls[0]:.2f} / {min(c for _, c in got):.2f}; "
                         f"{walls[len(walls) // 2]:.2f}")
        print(f"| `{' '.join(CASES[case]).replace(' --out OUT', '')}` | " + " | ".join(cells)
              + " |")
    cache_dir.cleanup()


if __name__ == "__main__":
    main()
