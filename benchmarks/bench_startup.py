"""Start-up cost of the command line (issue 11): fresh processes, old sources against new.

Each case is one fresh ``python -m endoforce.entry ...`` process (the ``endoforce`` console
command; ``endoforce.app.cli`` in trees before it): ``--help``, ``forces`` and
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

The libraries' floor (``--cases floor``): a fresh process that only imports the third-party
modules that ``growth --no-figures`` imports itself (found once per tree from its
``-X importtime`` list: each third-party module imported by endoforce's or the standard
library's code, not by another library), with nothing of endoforce. It is what the command
would cost if endoforce's own code took no time, so ``growth`` minus ``floor`` is endoforce's
part: its solve, its figure (drawn by the background process after the solve) and its own
modules. A ``--pythonpath`` may hold several folders joined by ``:`` (e.g. an older scipy
installed with ``pip install --target /tmp/scipy116 scipy==1.16.3 --no-deps`` in front of
``src``), to time the same tree against another version of a library.

Run: .venv/bin/python benchmarks/bench_startup.py --pythonpath /tmp/base11/src \
         --pythonpath src [--repeats 5] [--cases help,forces,forces-nofig,growth,growth-nofig]
         [--cache warm|off]
(``--cases run,invert,invert-nofig`` time the whole ``endoforce run`` and ``invert``; the median
is printed beside the minimum.)
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: name -> command-line arguments after ``python -m endoforce.app.cli`` (OUT is the output folder).
CASES = {
    "help": ["--help"],
    "info-help": ["info", "--help"],
    "forces": ["forces", "--out", "OUT"],
    "forces-nofig": ["forces", "--no-figures", "--out", "OUT"],
    "growth": ["growth", "--out", "OUT"],
    "growth-nofig": ["growth", "--no-figures", "--out", "OUT"],
    "invert": ["invert", "--out", "OUT"],
    "invert-nofig": ["invert", "--no-figures", "--out", "OUT"],
    "run": ["run", "--out", "OUT"],
    "run-nofig": ["run", "--no-figures", "--out", "OUT"],
    "floor": ["FLOOR"],  # the libraries' floor of growth --no-figures (module docstring)
}
#: the command whose own third-party imports make the ``floor`` case
FLOOR_OF = "growth-nofig"
DEFAULT_CASES = "help,forces,forces-nofig,growth,growth-nofig"


def _folders(pythonpath: str) -> list[Path]:
    return [Path(f).resolve() for f in pythonpath.split(os.pathsep)]


def _argv(pythonpath: str, args: list[str], out: str) -> list[str]:
    """``python -m <the tree's console module> args`` with OUT replaced by ``out``."""
    # the console command's module where the tree has one (endoforce.entry), else the CLI
    module = ("endoforce.entry" if any((f / "endoforce" / "entry.py").exists()
                                       for f in _folders(pythonpath)) else "endoforce.app.cli")
    return [sys.executable, "-m", module, *(out if a == "OUT" else a for a in args)]


def _env(pythonpath: str, cache: str) -> dict[str, str]:
    """The environment of every child process: the tree's path and the cache folder."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(map(str, _folders(pythonpath))),
           "ENDOFORCE_CACHE_DIR": cache}
    # as a user's installation: the modules' bytecode is written once and read after
    # (``PYTHONDONTWRITEBYTECODE``, set on some build machines, would compile every
    # module of the tree again in every process; module docstring)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


#: A line of ``-X importtime``: the module's name follows one space and two more per level.
_IMPORT_LINE = re.compile(r"import time:\s+\d+ \|\s+\d+ \|( *)(\S+)")


def library_imports(pythonpath: str, args: list[str], cache: str) -> list[str] | None:
    """The third-party modules that the command ``args`` imports itself, in their order of
    import: from its ``-X importtime`` list, each module whose package is neither endoforce's
    nor the standard library's and which endoforce's or the standard library's code imported
    (not another library: that import is part of its parent's time). None if the command
    fails in that tree (an option it does not know)."""
    with tempfile.TemporaryDirectory() as tmp:
        argv = [sys.executable, "-X", "importtime", *_argv(pythonpath, args, tmp)[1:]]
        res = subprocess.run(argv, env=_env(pythonpath, cache), cwd=tmp, capture_output=True,
                             text=True)
    if res.returncode != 0:
        return None
    entries = [(len(m.group(1)) // 2, m.group(2)) for line in res.stderr.splitlines()
               if (m := _IMPORT_LINE.match(line))]

    def third_party(name: str) -> bool:
        top = name.split(".")[0]
        return top != "endoforce" and top not in sys.stdlib_module_names \
            and not top.startswith("_")

    # importtime prints a module after the modules it imported, one level deeper: read
    # backwards, the enclosing module of an entry at depth d is the last one seen at d - 1
    parents: list[str] = []
    found: list[str] = []
    for depth, name in reversed(entries):
        del parents[depth:]
        if third_party(name) and not (parents and third_party(parents[-1])):
            found.append(name)
        parents.append(name)
    # importtime lists the failed tries too (sitecustomize): keep what imports in that path
    names = list(dict.fromkeys(reversed(found)))
    check = ("import importlib, sys\nfor n in sys.argv[1:]:\n    try:\n"
             "        importlib.import_module(n)\n        print(n)\n    except ImportError:\n"
             "        pass")
    res = subprocess.run([sys.executable, "-c", check, *names], env=_env(pythonpath, cache),
                         capture_output=True, text=True)
    return res.stdout.split()


def run_once(pythonpath: str, args: list[str], cache: str,
             floor: list[str] | None = None) -> tuple[float, float] | None:
    """(wall s, CPU s) of one fresh process, or None when it fails (e.g. an unknown option);
    ``cache`` is its ENDOFORCE_CACHE_DIR. The ``floor`` case imports the modules ``floor``."""
    with tempfile.TemporaryDirectory() as tmp:
        argv = ([sys.executable, "-c", "import " + ", ".join(floor or ["sys"])]
                if args == ["FLOOR"] else _argv(pythonpath, args, tmp))
        env = _env(pythonpath, cache)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        res = subprocess.run(argv, env=env, cwd=tmp, capture_output=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        return None
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def host_probe_ms() -> float:
    """The host's speed now: the best of 5 runs of a fixed pure-Python loop, ms (printed before
    and after the timings; on a shared machine it drifts, and the trees' columns compare only
    within one run). It does not always follow the commands' drift (benchmarks/RESULTS.md,
    "The libraries' floor"): a hint, not a correction."""
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        sum(i * i for i in range(1_000_000))
        best = min(best, time.perf_counter() - t0)
    return 1e3 * best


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
    floors = {tree: library_imports(tree, CASES[FLOOR_OF], cache) for tree in opts.pythonpath
              if "floor" in cases}
    probe_before = host_probe_ms()
    times: dict[tuple[str, str], list[tuple[float, float]]] = {}
    failed: set[tuple[str, str]] = set()
    for _ in range(opts.repeats):
        for case in cases:
            for tree in opts.pythonpath:  # alternate the trees, case by case
                if (case, tree) in failed or (case == "floor" and floors[tree] is None):
                    continue
                got = run_once(tree, CASES[case], cache, floors.get(tree))
                if got is None:
                    failed.add((case, tree))
                else:
                    times.setdefault((case, tree), []).append(got)
    load = os.getloadavg()
    print(f"# {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"after the runs; cache {opts.cache}; min of {opts.repeats} repeats, "
          "seconds (wall / CPU; median wall)")
    print(f"# host probe (a fixed Python loop, best of 5): {probe_before:.0f} ms before, "
          f"{host_probe_ms():.0f} ms after")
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
        name = (f"floor: import of the libraries of `{' '.join(CASES[FLOOR_OF][:-2])}`"
                if case == "floor" else f"`{' '.join(CASES[case]).replace(' --out OUT', '')}`")
        print(f"| {name} | " + " | ".join(cells) + " |")
    for tree, modules in floors.items():
        if modules is not None:
            print(f"# floor of {tree}: import {', '.join(modules)}")
    cache_dir.cleanup()


if __name__ == "__main__":
    main()
