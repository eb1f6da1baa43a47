"""The referee's checks of the full-magnitude fit (docs/referee.md; issue 12, item 6).

Four checks, each a function returning plain JSON-ready data; ``scripts/referee_numbers.py``
renders them into docs/referee.md. All at the baseline (docs/model.md §1, continuum wall),
Gauss-Newton, nonlinear network at full magnitude (docs/model.md §8), serial FE
(``GrowthOptions(threads=1)``: the machine is shared).

``resolution``
    E_A, hole radius and 20-80 % width against the number of B-spline functions (8-64, at the
    default smoothness weight) and against the smoothness weight rho (at 40 functions), with
    the two norms of the L-curve: the data misfit |W^1/2 (f_sim - f_A)| / |W^1/2 f_A| and the
    roughness |D2 c| / max c.
``face``
    free slip (the paper's) against a bonded face (``GrowthOptions.face``): both fitted, and the
    slip fit's q regrown with a bonded face.
``strain``
    the max principal elastic strain (Green-Lagrange) of the fit and where it sits; the fitted
    q regrown, and the profile refitted, at Fung alpha = 0.1, 0.5, 1.
``mesh``
    the fitted q regrown from t = 0 on refined meshes (h_face, order): L1 change of the
    traction against the finest mesh, E_A, the spatial hole radius, the crossing of f_sim.

Usage::

    .venv/bin/python benchmarks/referee_checks.py [--only resolution face ...] [--out DIR]

Each check is stored as DIR/NAME.json (default benchmarks/out/referee) and skipped when there.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from endoforce.actin.options import GrowthOptions, Stop
from endoforce.forces.balance import compute_forces, first_pull_to_push_crossing
from endoforce.inverse import GaussNewtonOptions, InversionOptions, invert
from endoforce.inverse.fe import FEForwardModel
from endoforce.inverse.forward import ForwardFailure, GrowthBasis
from endoforce.inverse.metrics import fit_error, hole_radius
from endoforce.params import Params

N_BASIS = (8, 16, 24, 32, 40, 48, 64)
SMOOTHNESS = (1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 1.0)
ALPHAS = (0.1, 0.5, 1.0)
#: (h_face nm, order) of the mesh study; the last is the reference
MESHES = ((4.0, 2), (2.0, 2), (2.0, 3), (1.0, 3), (2.0, 4), (1.0, 4))
#: wall-clock cap of one fit, s (a fit stops there and reports where it is)
MAX_FIT_S = 400.0
SERIAL = GrowthOptions(threads=1)
CHECKS = ("resolution", "face", "strain", "mesh")


@lru_cache(maxsize=1)
def _forces() -> Any:
    return compute_forces(Params())


def _crossing(r: np.ndarray, f: np.ndarray) -> float:
    try:
        return float(first_pull_to_push_crossing(r, f))
    except ValueError:
        return float("nan")


def fit(params: Params | None = None, *, n_basis: int = 40, smoothness: float | None = None,
        growth: GrowthOptions = SERIAL) -> tuple[Any, FEForwardModel]:
    """One full-magnitude Gauss-Newton fit of the baseline f_A; (InversionResult, its model)."""
    b = _forces()
    p = params or b.params
    gn = GaussNewtonOptions(max_elapsed_s=MAX_FIT_S,
                            **({} if smoothness is None else {"smoothness": smoothness}))
    opts = InversionOptions(n_basis=n_basis, gauss_newton=gn, growth=growth)
    model = FEForwardModel(b.r_nm, p, GrowthBasis.uniform(p.R_A, n_basis), growth)
    return invert(b.r_nm, b.f_A_mpa, p, options=opts, forward=model), model


def _norms(res: Any, smoothness: float) -> dict[str, float]:
    """The two axes of the L-curve: data misfit (the L2 term of the cost) and roughness."""
    r, f_t = res.r_nm, res.f_target_mpa
    w = 2 * np.pi * r * np.gradient(r)
    misfit = float(np.sqrt(np.sum(w * (res.f_sim_mpa - f_t) ** 2) / np.sum(w * f_t ** 2)))
    c = np.asarray(res.coeffs, dtype=float)
    rough = float(np.linalg.norm(np.diff(c, 2)) / max(float(c.max()), 1e-12))
    return {"misfit_l2": misfit, "roughness": rough, "smoothness": smoothness}


def _describe(res: Any, model: FEForwardModel | None = None) -> dict[str, Any]:
    out = {k: res.summary()[k] for k in (
        "E_A", "E_A_reference", "hole_radius_nm", "hole_radius_spatial_nm", "width_20_80_nm",
        "width_20_80_spatial_nm", "t", "reachable", "min_Je", "max_strain", "iterations",
        "forward_solves", "elapsed_s", "status")}
    out["crossing_nm"] = _crossing(res.r_nm, res.f_sim_mpa)
    if model is not None and res.fit is not None:
        model.model.load_state(res.fit)
        s, R, Z = model.model.body.peak_strain_location()
        out.update(peak_strain=s, peak_strain_R_nm=R, peak_strain_Z_nm=Z,
                   peak_strain_x_nm=float(res.fit.spatial_position(np.array([R]))[0]))
    return out


def check_resolution() -> dict[str, Any]:
    rows = []
    default = GaussNewtonOptions().smoothness
    done: dict[tuple[int, float], dict[str, Any]] = {}
    sweep = [(n, default) for n in N_BASIS] + [(40, s) for s in SMOOTHNESS if s != default]
    for n, s in sweep:
        res, _ = fit(n_basis=n, smoothness=s)
        row = {"n_basis": n, "knot_spacing_nm": Params().R_A / (n - 3), **_describe(res),
               **_norms(res, s), "g": [float(v) for v in res.g[::10]]}
        done[(n, s)] = row
        rows.append(row)
        print(f"resolution n={n} rho={s:g}: E_A {row['E_A']:.4f} hole {row['hole_radius_nm']:.1f}"
              f" width {row['width_20_80_nm']:.1f} {row['elapsed_s']:.0f} s", flush=True)
    lcurve = [done[(40, s)] for s in SMOOTHNESS]
    return {"rows": rows, "r_g_nm": [float(v) for v in _forces().r_nm[::10]],
            "corner_smoothness": _lcurve_corner(lcurve), "default_smoothness": default}


def _lcurve_corner(rows: list[dict[str, Any]]) -> float:
    """The weight at the L-curve's corner: in (log misfit, log roughness), ordered by weight,
    the point farthest below the chord from the least to the most regularised fit (the
    "knee"; a curvature estimate is unstable where neighbouring fits nearly coincide, as
    they do at small weights here)."""
    pts = np.array([[np.log10(r["misfit_l2"]), np.log10(max(r["roughness"], 1e-12))]
                    for r in rows])
    chord = pts[-1] - pts[0]
    normal = np.array([chord[1], -chord[0]]) / np.linalg.norm(chord)
    return float(rows[int(np.argmax((pts - pts[0]) @ normal))]["smoothness"])


def check_face() -> dict[str, Any]:
    b = _forces()
    out: dict[str, Any] = {}
    slip, slip_model = fit()
    out["slip"] = _describe(slip, slip_model)
    bonded, bonded_model = fit(growth=dataclasses.replace(SERIAL, face="bonded"))
    out["bonded"] = _describe(bonded, bonded_model)
    # the slip fit's growth regrown from t = 0 with the face bonded
    coeffs = slip.coeffs
    basis = GrowthBasis.uniform(b.params.R_A, len(coeffs))
    try:
        rg = bonded_model.model.solve(lambda R: basis.evaluate(coeffs, R) / slip.t,
                                      Stop(t=slip.t), b.r_nm, network=False)
        out["slip_q_bonded"] = {
            "E_A": fit_error(b.r_nm, rg.f_sim_mpa, b.f_A_mpa, False), "t": float(rg.t),
            "converged": bool(rg.converged), "max_strain": float(rg.max_strain),
            "min_Je": float(rg.min_Je), "peak_pull_mpa": float(rg.peak_pull_mpa),
            "crossing_nm": _crossing(b.r_nm, rg.f_sim_mpa),
            "hole_radius_spatial_nm": float(slip.hole_radius_nm)}
    except Exception as exc:  # a failed regrowth is a result of the check
        out["slip_q_bonded"] = {"error": str(exc)}
    out["required_crossing_nm"] = float(b.R_W_nm)
    return out


def check_strain() -> dict[str, Any]:
    b = _forces()
    base, base_model = fit()
    out: dict[str, Any] = {"baseline": {"alpha": b.params.alpha, **_describe(base, base_model)},
                           "regrown": [], "refit": []}
    coeffs = base.coeffs
    basis = GrowthBasis.uniform(b.params.R_A, len(coeffs))
    for alpha in ALPHAS:
        p = b.params.replace(alpha=alpha)
        model = FEForwardModel(b.r_nm, p, basis, SERIAL)
        row: dict[str, Any] = {"alpha": alpha}
        t0 = time.perf_counter()
        try:
            rg = model.model.solve(lambda R: basis.evaluate(coeffs, R) / base.t,
                                   Stop(t=base.t), b.r_nm)
        except Exception as exc:
            last = getattr(exc, "last_result", None)
            row["error"] = str(exc)
            rg = last
        if rg is not None:
            model.model.load_state(rg)
            s, R, Z = model.model.body.peak_strain_location()
            row.update(E_A=fit_error(b.r_nm, rg.f_sim_mpa, b.f_A_mpa, False), t=float(rg.t),
                       converged=bool(rg.converged), peak_strain=s, peak_strain_R_nm=R,
                       peak_strain_Z_nm=Z, min_Je=float(rg.min_Je),
                       peak_pull_mpa=float(rg.peak_pull_mpa),
                       crossing_nm=_crossing(b.r_nm, rg.f_sim_mpa))
        row["elapsed_s"] = time.perf_counter() - t0
        out["regrown"].append(row)
        print(f"strain regrown alpha={alpha}: {row}", flush=True)
    for alpha in ALPHAS:
        try:
            res, model = fit(b.params.replace(alpha=alpha))
            row = {"alpha": alpha, **_describe(res, model)}
        except (ForwardFailure, RuntimeError) as exc:
            row = {"alpha": alpha, "error": str(exc)}
        out["refit"].append(row)
        print(f"strain refit alpha={alpha}: {row}", flush=True)
    return out


def check_mesh() -> dict[str, Any]:
    b = _forces()
    base, _ = fit()
    coeffs, t_fit = base.coeffs, base.t
    basis = GrowthBasis.uniform(b.params.R_A, len(coeffs))
    rows = []
    for h, order in MESHES:
        growth = dataclasses.replace(SERIAL, h_face_nm=h, order=order)
        model = FEForwardModel(b.r_nm, b.params, basis, growth)
        t0 = time.perf_counter()
        rg = model.model.solve(lambda R: basis.evaluate(coeffs, R) / t_fit, Stop(t=t_fit),
                               b.r_nm, network=False)
        R_half = hole_radius(b.r_nm, base.g)
        rows.append({"h_face_nm": h, "order": order, "ndof": int(model.model.ndof),
                     "converged": bool(rg.converged), "f_sim_mpa": rg.f_sim_mpa.tolist(),
                     "E_A": fit_error(b.r_nm, rg.f_sim_mpa, b.f_A_mpa, False),
                     "hole_radius_spatial_nm": float(rg.spatial_position(np.array([R_half]))[0]),
                     "crossing_nm": _crossing(b.r_nm, rg.f_sim_mpa),
                     "max_strain": float(rg.max_strain), "min_Je": float(rg.min_Je),
                     "edge_x_nm": float(rg.face_x_nm[-1]),
                     "elapsed_s": time.perf_counter() - t0})
        print(f"mesh h={h} p={order}: E_A {rows[-1]['E_A']:.4f} "
              f"{rows[-1]['elapsed_s']:.0f} s", flush=True)
    ref = np.asarray(rows[-1]["f_sim_mpa"])
    for row in rows:
        f = np.asarray(row.pop("f_sim_mpa"))
        row["l1_change"] = fit_error(b.r_nm, f, ref, False)
    return {"rows": rows, "E_A_fit": float(base.E_A), "hole_radius_nm": float(base.hole_radius_nm)}


RUNNERS = {"resolution": check_resolution, "face": check_face, "strain": check_strain,
           "mesh": check_mesh}


def run_checks(out: Path, only: tuple[str, ...] = CHECKS) -> dict[str, Any]:
    """Run (or read back) the checks named in ``only``; each stored as out/NAME.json."""
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for name in only:
        path = out / f"{name}.json"
        if not path.exists():
            t0 = time.perf_counter()
            data = RUNNERS[name]()
            data["check_elapsed_s"] = time.perf_counter() - t0
            path.write_text(json.dumps(data, indent=1))
        results[name] = json.loads(path.read_text())
    return results


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", choices=CHECKS, default=list(CHECKS))
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "out" / "referee")
    args = ap.parse_args()
    run_checks(args.out, tuple(args.only))


if __name__ == "__main__":
    main()
