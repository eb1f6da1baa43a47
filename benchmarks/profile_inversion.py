"""cProfile of the full-magnitude Gauss-Newton inversion at baseline (issue 11).

Runs ``invert`` (gauss-newton, nonlinear, mu_A = 80 kPa, continuum wall) serially
(``GrowthOptions(threads=1)``) under cProfile and prints the CPU seconds per part: the start
growth, the Gauss-Newton fixed-q solves, the Jacobians (sensitivity assembly and solves), the
reachability regrowth, and inside them the Newton pieces (tangent factorisation, residual and
energy assembly, traction recovery); then the top entries by cumulative time.
Usage: PYTHONPATH=src .venv/bin/python benchmarks/profile_inversion.py [--top 25] [--adjoint]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

from endoforce.actin.options import GrowthOptions
from endoforce.forces.balance import compute_forces
from endoforce.inverse import InversionOptions, invert
from endoforce.params import Params

#: (label, module file suffix, function name): cumulative time of these functions
PARTS = (
    ("Gauss-Newton fit (all)", "inverse/gauss_newton.py", "gauss_newton_fit"),
    ("  fixed-q solves (solve_coeffs)", "inverse/fe.py", "solve_coeffs"),
    ("  Jacobians (jacobian_and_edge)", "inverse/fe.py", "jacobian_and_edge"),
    ("  lsq_linear (the bounded steps)", "_lsq/lsq_linear.py", "lsq_linear"),
    ("start growth + regrowth (grow)", "inverse/fe.py", "grow"),
    ("  reachability regrowth (_regrow)", "inverse/inversion.py", "_regrow"),
    ("Newton (all forward solves)", "actin/newton.py", "newton"),
    ("  tangent assemble + factorise", "actin/body.py", "factorise"),
    ("  residual assembly", "actin/body.py", "assemble_residual"),
    ("  energy (line search)", "actin/body.py", "energy"),
    ("tangent predictor (tangent_rate)", "actin/body.py", "tangent_rate"),
    ("traction recovery (recover)", "actin/traction.py", "recover"),
    ("diagnostics (min J_e, strain)", "actin/body.py", "diagnostics"),
    ("sensitivity (traction_sensitivity)", "actin/sensitivity.py", "traction_sensitivity"),
)


def part_table(stats: pstats.Stats) -> list[tuple[str, float, int]]:
    """(label, cumulative s, calls) of each of :data:`PARTS` found in ``stats``."""
    rows = []
    for label, suffix, name in PARTS:
        tot, calls = 0.0, 0
        for (fname, _line, func), (_cc, nc, _tt, ct, _callers) in stats.stats.items():
            if func == name and fname.replace("\\", "/").endswith(suffix):
                tot += ct
                calls += nc
        rows.append((label, tot, calls))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--wall", default="continuum", choices=("continuum", "spring"))
    ap.add_argument("--adjoint", action="store_true",
                    help="also time n_basis against n_outputs back-solves at the fit")
    args = ap.parse_args()
    params = Params()
    fb = compute_forces(params, wall=args.wall)
    opts = InversionOptions(growth=GrowthOptions(threads=1))
    prof = cProfile.Profile(time.process_time)
    c0 = time.process_time()
    prof.enable()
    res = invert(fb.r_nm, fb.f_A_mpa, params, "gauss-newton", options=opts)
    prof.disable()
    cpu = time.process_time() - c0
    print(f"E_A {res.E_A:.5f} hole {res.hole_radius_spatial_nm:.2f} / {res.hole_radius_nm:.2f} nm"
          f" reachable {res.reachable} min J_e {res.min_Je:.4f} iterations {res.iterations} "
          f"solves {res.forward_solves} jacobians {res.jacobians}")
    print(f"inversion CPU {cpu:.2f} s (serial, profiled)\n")
    stats = pstats.Stats(prof)
    print("| part | CPU s | calls |\n|---|---|---|")
    for label, tot, calls in part_table(stats):
        print(f"| {label} | {tot:.2f} | {calls} |")
    print()
    stats.sort_stats("cumulative").print_stats(args.top)
    if args.adjoint:
        adjoint_vs_direct(fb, params, res)


def adjoint_vs_direct(fb, params: Params, res) -> None:
    """Back-solve cost of the Jacobian at the fit: n_basis right-hand sides (direct, as used)
    against one per output point (what an adjoint needs), with one factorisation."""
    import numpy as np

    from endoforce.actin.forward import GrowthModel

    model = GrowthModel(params, GrowthOptions(threads=1))
    fit = res.fit
    body = model.body
    body.load(fit.state.u, fit.state.q)
    body.factorise()
    n_out, n_basis = len(fb.r_nm), len(res.coeffs)
    # the block back-solve (this tree: solve_tangent; session-4 trees: solve_tangent_many)
    solve_many = getattr(body, "solve_tangent_many", None)
    if solve_many is None and not hasattr(body, "u"):
        solve_many = body.solve_tangent
    rng = np.random.default_rng(0)
    for label, k in (("direct (n_basis)", n_basis), ("adjoint (n_outputs)", n_out)):
        rhs = rng.standard_normal((body.ndof, k))
        c0 = time.process_time()
        if solve_many is not None:
            solve_many(rhs)
        else:  # NGSolve inverse, one vector at a time
            vec, out = body.u.vec.CreateVector(), body.u.vec.CreateVector()
            for j in range(k):
                vec.FV().NumPy()[:] = rhs[:, j]
                body.solve_tangent(vec, out)
        print(f"{label}: {k} back-solves {time.process_time() - c0:.3f} s CPU")


if __name__ == "__main__":
    main()
