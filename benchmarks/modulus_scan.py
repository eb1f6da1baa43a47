"""Modulus scan of the full-magnitude fit (docs/model.md §8–9): which mu_A can carry f_A?

For mu_A in {20, 40, 60, 80, 120, 160} kPa (K_A = 10 mu_A) fit the baseline required force at
full magnitude by gauss-newton and report: Newton converged, reachable (regrown along tau q_fit
with min J_e > 0; else why not), min J_e, max elastic strain, E_A, t, wall and CPU seconds.
Unreachable moduli are decided early (``GaussNewtonOptions.max_failed_iterations``,
``min_Je_floor``; docs/inversion.md). The paper: about 80 kPa is needed.
Usage: .venv/bin/python benchmarks/modulus_scan.py [--wall spring] [--method paper] [--taskmanager]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from endoforce.actin.options import GrowthOptions
from endoforce.forces.balance import compute_forces
from endoforce.inverse import ForwardFailure, GaussNewtonOptions, InversionOptions, invert
from endoforce.params import Params

MU_A_KPA = (20, 40, 60, 80, 120, 160)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wall", default="continuum", choices=("continuum", "spring"))
    ap.add_argument("--method", default="gauss-newton", choices=("gauss-newton", "paper"))
    ap.add_argument("--h-face", type=float, default=None)
    ap.add_argument("--mu", type=float, nargs="*", default=None,
                    help="mu_A values in kPa (default: 20 40 60 80 120 160)")
    ap.add_argument("--max-wall", type=float, default=240.0,
                    help="wall-time cap of one fit, s (the fit stops and reports where it is)")
    ap.add_argument("--taskmanager", action="store_true",
                    help="NGSolve TaskManager (default: serial, GrowthOptions(threads=1): on a "
                         "shared 2-core machine the threaded runs spent 2-4x the wall time)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "out" / "modulus_scan.json"))
    args = ap.parse_args()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    base = Params()
    fb = compute_forces(base, wall=args.wall)
    rows = []
    log = open(Path(args.out).with_suffix(".log"), "w")  # noqa: SIM115 - closed at the end
    print(f"{'mu_A kPa':>8} {'E_A':>7} {'reach':>6} {'min Je':>7} {'max eps':>8} {'t':>6} "
          f"{'hole nm':>8} {'solves':>6} {'s':>6} {'cpu s':>6}  why not reachable")
    for mu_kpa in (args.mu or MU_A_KPA):
        p = base.replace(mu_A=mu_kpa * 1e-3)
        try:
            growth = GrowthOptions(threads=None if args.taskmanager else 1,
                                   **({} if args.h_face is None else {"h_face_nm": args.h_face}))
            opts = InversionOptions(growth=growth, gauss_newton=GaussNewtonOptions(
                max_elapsed_s=args.max_wall))
            c0 = time.process_time()
            res = invert(fb.r_nm, fb.f_A_mpa, p, args.method, options=opts,
                         progress=lambda s, mu=mu_kpa: print(f"[{mu}] {s}", file=log, flush=True))
            cpu = time.process_time() - c0
            why = res.regrowth_failure if not res.reachable else ""
            row = dict(mu_A_kPa=mu_kpa, ok=True, cpu_s=cpu, **res.summary(),
                       regrowth_failure=res.regrowth_failure)
            print(f"{mu_kpa:8g} {res.E_A:7.4f} {str(res.reachable):>6} {res.min_Je:7.3f} "
                  f"{res.max_strain:8.3f} {res.t:6.2f} {res.hole_radius_spatial_nm:8.1f} "
                  f"{res.forward_solves:6d} {res.elapsed_s:6.1f} {cpu:6.1f}  {why or ''}",
                  flush=True)
        except (ForwardFailure, RuntimeError) as exc:
            row = dict(mu_A_kPa=mu_kpa, ok=False, error=str(exc))
            print(f"{mu_kpa:8g}  failed: {exc}")
        rows.append(row)
    works = [r["mu_A_kPa"] for r in rows if r.get("ok") and r.get("reachable")
             and r.get("E_A", 1.0) <= 0.05]
    print(f"smallest mu_A with a reachable fit and E_A <= 0.05: "
          f"{min(works) if works else 'none'} kPa (paper: about 80 kPa)")
    Path(args.out).write_text(json.dumps(rows, indent=2))
    log.close()


if __name__ == "__main__":
    main()
