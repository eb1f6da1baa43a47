"""Per-call cost of the growth body's forms and factorisation (issue 11): numpy point sums
(``actin/assembly.py``, the default) against NGSolve's symbolic forms, at the baseline state.

Both bodies are loaded with the same state (tanh profile grown to the baseline peak pull,
default P3 mesh), serial. For each operation the two are timed alternately, ``--rounds`` rounds
of ``--calls`` calls each; the minimum per-call time over the rounds is reported in ms, with
the largest relative difference of the results (they must agree to round-off). The SuperLU
factorisation is timed in the fixed order (``TangentFactor``, ordered once) and with SuperLU
ordering each call (its minimum degree on A^T + A, as before). ``dresidual_matrix`` includes
its product with 40 basis columns, as in a Jacobian.

Run: PYTHONPATH=src .venv/bin/python benchmarks/bench_assembly.py [--rounds 5] [--calls 20]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from endoforce.actin.forward import GrowthModel, GrowthOptions, tanh_profile
from endoforce.actin.options import default_stop
from endoforce.params import Params


def per_call_ms(fn, calls: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - t0) / calls * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--calls", type=int, default=20)
    args = ap.parse_args()
    params = Params()
    fast = GrowthModel(params, GrowthOptions())
    state = fast.solve(tanh_profile(), default_stop(params)).state
    ref = GrowthModel(params, dataclasses.replace(fast.options, assembly="ngsolve"))
    bodies = {"numpy": fast.body, "ngsolve": ref.body}
    for body in bodies.values():
        body.load(state.u, state.q)
        body.factorise()

    def values(name: str, op: str) -> np.ndarray:
        body = bodies[name]
        if op == "tangent":
            return body.assembler.tangent_values(body.u_np, body.q_np)
        if op == "residual":
            return body.assemble_residual().copy()
        if op == "energy":
            return np.array([body.energy()])
        return np.asarray(body.dresidual_matrix() @ phi)  # as the Jacobian uses it

    phi = np.random.default_rng(0).standard_normal((fast.body.R_ip.size, 40))
    ops = ("tangent", "residual", "energy", "dresidual_matrix")
    best = {(n, op): np.inf for n in bodies for op in ops}
    for _ in range(args.rounds):
        for op in ops:
            for name in bodies:
                best[name, op] = min(best[name, op],
                                     per_call_ms(lambda n=name, o=op: values(n, o), args.calls))
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.2f}; ndof {fast.body.ndof}, integration points "
          f"{fast.body.R_ip.size}\n")
    print("| operation | numpy, ms | NGSolve, ms | ratio | max rel. difference |")
    print("|---|---|---|---|---|")
    for op in ops:
        a, b = values("numpy", op), values("ngsolve", op)
        diff = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
        print(f"| {op} | {best['numpy', op]:.2f} | {best['ngsolve', op]:.2f} | "
              f"{best['ngsolve', op] / best['numpy', op]:.2f} | {diff:.1e} |")

    factor = fast.body._inv
    values = fast.body.assembler.tangent_values(fast.body.u_np, fast.body.q_np)
    vals = values[factor._gather]
    A = sp.csc_matrix((vals, factor._indices, factor._indptr), shape=factor._shape)
    fixed, ordering = np.inf, np.inf
    for _ in range(args.rounds):
        fixed = min(fixed, per_call_ms(lambda: factor.factorise(values), args.calls))
        ordering = min(ordering, per_call_ms(lambda: spl.splu(
            A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
            options=dict(SymmetricMode=True)), args.calls))
    lu = spl.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                  options=dict(SymmetricMode=True))
    print(f"\nSuperLU on {A.shape[0]} free dofs: fixed order {fixed:.2f} ms (fill "
          f"{factor._lu.L.nnz + factor._lu.U.nnz}), ordering each call {ordering:.2f} ms "
          f"(fill {lu.L.nnz + lu.U.nnz})")


if __name__ == "__main__":
    main()
