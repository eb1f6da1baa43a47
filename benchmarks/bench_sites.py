"""Benchmark: the per-site analysis of ``endoforce sites`` (docs/model.md §12).

Sites are synthetic tracings (12 contours, 0.5 nm noise, points every 1 nm) of a family of
known meridians: Omega-shaped pits with a neck, 60-120 nm deep (psi(s) = a s exp(-(s/sig)^4)
with the peak angle and width varied per site). Each site is loaded, fitted (the arc-length
spline of §12.1) and balanced (§12.6-12.7) without bands.

Reports: the per-site time of :func:`endoforce.app.sites.analyse_site` in this process (one BLAS
thread, as in a worker; the first site, which pays the imports and the wall model, separately),
for ``--wall none`` and the continuum wall; and the whole ``endoforce sites`` command as a fresh
process on N sites with 1 and 2 local Dask workers (what the user waits for).

Run: .venv/bin/python benchmarks/bench_sites.py [--sites 20] [--cli-sites 20] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from endoforce.app.files import write_synthetic_tracings
from endoforce.app.sites import analyse_site, site_points
from endoforce.forces.meridian import Meridian
from endoforce.params import Params


def omega(psi_max_deg: float, sig_nm: float, s_end_nm: float = 300.0) -> Meridian:
    """psi(s) = a s exp(-(s/sig)^4), peaking at psi_max: a pit with a neck past 90 degrees."""
    s = np.linspace(0.0, s_end_nm, 3001)
    a = np.radians(psi_max_deg) / (sig_nm * 0.25**0.25 * np.exp(-0.25))
    u = s / sig_nm
    e = np.exp(-u**4)
    psi = a * s * e
    d1 = a * e * (1 - 4 * u**4)
    d2 = a * e * s**3 / sig_nm**4 * (16 * u**4 - 20)
    d3 = a * e * s**2 / sig_nm**4 * (-64 * u**8 + 144 * u**4 - 60)
    return Meridian.from_psi(s, psi, d1, d2, d3)


def make_sites(folder: Path, n: int) -> list[Path]:
    rng = np.random.default_rng(0)
    paths = []
    for i in range(n):
        m = omega(rng.uniform(100.0, 125.0), rng.uniform(80.0, 110.0))
        paths.append(write_synthetic_tracings(m, folder / f"site{i:03d}.csv", seed=i))
    return paths


def per_site(paths: list[Path], wall: str, params: Params) -> tuple[float, list[float]]:
    points = site_points(paths, params, wall=wall, coat="flat", direction="normal",
                         coat_along="arc", bands=0, seed=0)
    times = []
    with threadpool_limits(limits=1):
        for p in points:
            t0 = time.perf_counter()
            analyse_site(p)
            times.append(time.perf_counter() - t0)
    return times[0], times[1:]


def cli(paths: list[Path], out: Path, workers: int, wall: str) -> float:
    cmd = [str(Path(sys.executable).with_name("endoforce")), "sites", *map(str, paths), "--out",
           str(out), "--wall", wall, "--set", "P0=0" if wall == "none" else "P0=0.5",
           "--workers", str(workers), "--no-figures"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sites", type=int, default=20)
    ap.add_argument("--cli-sites", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.1f}, python {platform.python_version()}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths = make_sites(folder, max(args.sites, args.cli_sites))
        for wall, params in (("none", Params(P0=0.0)), ("continuum", Params())):
            first, rest = per_site(paths[: args.sites], wall, params)
            print(f"per site, wall {wall}: first {first:.2f} s, then median "
                  f"{np.median(rest):.3f} s, max {np.max(rest):.3f} s ({len(rest)} sites)")
        for workers in sorted({1, args.workers}):
            elapsed = cli(paths[: args.cli_sites], folder / f"out{workers}", workers, "none")
            print(f"endoforce sites, {args.cli_sites} sites, wall none, {workers} worker(s), "
                  f"fresh process: {elapsed:.1f} s ({elapsed / args.cli_sites:.2f} s a site)")


if __name__ == "__main__":
    main()
