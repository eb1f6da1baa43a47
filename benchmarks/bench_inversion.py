"""Growth-profile inversion at baseline: the paper's method against Gauss-Newton (docs/model.md §8).

Runs, on the baseline required force (continuum wall; ``--wall spring`` for a quick look):
  1. linear-strain, normalised: paper (LGT start, 2 corrections) and gauss-newton,
  2. full magnitude, nonlinear, mu_A = 0.08 MPa: paper (tanh start, 3 corrections) and
     gauss-newton,
and prints E_A (spatial and reference frame), iterations, forward solves and wall time; writes
benchmarks/out/inversion.json. Usage: .venv/bin/python benchmarks/bench_inversion.py [--wall W]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from endoforce.actin.options import GrowthOptions
from endoforce.app.inverse_io import write_inversion_outputs
from endoforce.forces.balance import compute_forces
from endoforce.inverse import InversionOptions, invert
from endoforce.params import Params


def _options(h_face_nm: float | None) -> InversionOptions:
    """The default inversion, on a face mesh of h_face_nm if given."""
    return InversionOptions(growth=GrowthOptions() if h_face_nm is None
                            else GrowthOptions(h_face_nm=h_face_nm))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wall", default="continuum", choices=("continuum", "spring"))
    ap.add_argument("--only", default="all", choices=("all", "linear", "full"))
    ap.add_argument("--h-face", type=float, default=None, help="FE face mesh size, nm")
    ap.add_argument("--out", default=str(Path(__file__).parent / "out" / "inversion"))
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per case; the fastest wall time is reported (shared machines)")
    args = ap.parse_args()
    params = Params()
    t0 = time.perf_counter()
    fb = compute_forces(params, wall=args.wall)
    t_forces = time.perf_counter() - t0
    print(f"forces ({args.wall} wall): R_W = {fb.R_W_nm:.2f} nm, F_A = {fb.F_A_pN:.0f} pN, "
          f"{t_forces:.1f} s")
    rows = []
    cases = []
    if args.only in ("all", "linear"):
        cases += [("linear", "paper", True, params.replace(mu_A=0.02)),
                  ("linear", "gauss-newton", True, params.replace(mu_A=0.02))]
    if args.only in ("all", "full"):
        cases += [("full", "paper", False, params), ("full", "gauss-newton", False, params)]
    for label, method, linear, p in cases:
        best, cpu = None, float("inf")
        for _ in range(args.repeat):
            c0 = time.process_time()
            res = invert(fb.r_nm, fb.f_A_mpa, p, method, linear=linear,
                         options=_options(args.h_face))
            cpu = min(cpu, time.process_time() - c0)
            if best is None or res.elapsed_s < best.elapsed_s:
                best = res
        res = best
        write_inversion_outputs(res, Path(args.out) / f"{label}-{method}")
        row = dict(case=label, cpu_time_s=cpu, **res.summary())
        rows.append(row)
        print(f"== {label:6s} {method:13s} E_A = {res.E_A:.4f} (ref {res.E_A_reference:.4f}) "
              f"history {[round(e, 4) for e in res.history]} iterations {res.iterations} "
              f"forward solves {res.forward_solves} elapsed {res.elapsed_s:.1f} s cpu {cpu:.1f} s "
              f"hole {res.hole_radius_nm:.1f}/{res.hole_radius_spatial_nm:.1f} nm "
              f"width {res.width_20_80_nm:.1f} nm reachable {res.reachable} "
              f"min J_e {res.min_Je:.3f}")
    machine = dict(platform=platform.platform(), cpus=os.cpu_count(),
                   wall=args.wall, forces_s=t_forces)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "inversion.json").write_text(json.dumps(dict(machine=machine, rows=rows), indent=2,
                                                   default=lambda o: np.asarray(o).tolist()))


if __name__ == "__main__":
    main()
