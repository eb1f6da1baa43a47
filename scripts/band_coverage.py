"""Coverage of the bootstrap bands (docs/model.md §12.7 "Bands"): how often the 5-95 % band of
``endoforce forces --bands N`` holds the true force, over noise seeds of synthetic tracings.

The truth is the imposed pull of the forward solver (the closed loop of docs/anydepth.md, "The
forward solver and the closed loop"): forward shapes without turgor (:data:`SHAPES`, the closed
loop's noisy cases) are traced as :data:`N_CONTOURS` contours with :data:`NOISE_NM` of Gaussian
noise (``endoforce.forces.meridian.synthetic.synthetic_contours``, one noise seed per row) and
read back by :func:`endoforce.forces.stage.required_force` with :data:`N_DRAWS` bootstrap draws,
each draw choosing its own smoothing weight. Beside them, from the same draws, the bands as they
were before (every draw at the full fit's weight), for comparison; and the parametric bands
(``band_method="parametric"``: the fit re-traced with the tracing's own noise, docs/model.md
§12.7 "Bands"), from ``--run A:B --method parametric``, whose rows keep their draws' samples.
The envelope of the two (``band_method="both"``, the default: [the lower low, the higher high])
is computed from the stored rows: both methods' draws were made with the stage's seed 0, so a
row's envelope is the band ``both`` gives that seed.

F_A (the pulling region) is counted only where the clean tracing's F_A recovers the imposed force
to :data:`F_A_CLEAN_REL` (the closed loop's 2 %): elsewhere the pulling region of the traced
meridian is not the forward's, and no band about it can hold the truth.

docs/anydepth.md holds the table between ``<!-- numbers:band_coverage -->`` and
``<!-- /numbers:band_coverage -->``, rendered from benchmarks/band_coverage.json.

Usage::

    nice .venv/bin/python scripts/band_coverage.py --run 1:11 --out /tmp/a.json  # seeds 1-10
    nice .venv/bin/python scripts/band_coverage.py --run 1:21 --method parametric \
        --shape coated:20 --out /tmp/p.json                     # parametric bands, one shape
    nice .venv/bin/python scripts/band_coverage.py --run 1:21 --method edge --out /tmp/e.json
                                                  # the pull's edge of each seed, no draws
    .venv/bin/python scripts/band_coverage.py --merge /tmp/a.json /tmp/b.json    # -> the JSON
    .venv/bin/python scripts/band_coverage.py            # rewrite the docs block from the JSON
    .venv/bin/python scripts/band_coverage.py --check    # recompute CHECK_ROWS (and the first
                                                         # draws of PARAMETRIC_CHECK_ROW)
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "anydepth.md"
RESULTS = REPO / "benchmarks" / "band_coverage.json"
#: (shape, depth nm) of the closed loop's forward shapes (the deepest coated one has a neck).
SHAPES = (("bare", 120), ("coated", 20), ("coated", 250))
N_CONTOURS = 12
NOISE_NM = 0.5
N_DRAWS = 20
#: The band (the stage's BAND_PERCENTILES, 5-95 %) holds the truth in at least this fraction of
#: the seeds (the issue's criterion).
MIN_COVERAGE = 0.8
#: F_A counts where the clean tracing (4 contours, no noise) recovers |F| to this (the closed
#: loop's tolerance, tests/validation/test_closed_loop.py).
F_A_CLEAN_REL = 0.02
#: The rows ``--check`` recomputes: (shape, depth, seed); the shallow coated pit's seed 3 is the
#: one whose band of the resultant missed before (docs/anydepth.md).
CHECK_ROWS = (("coated", 20, 3), ("bare", 120, 1))
#: The parametric row ``--check`` recomputes, and how many of its first draws: draw i of a seed
#: is the same for any number of draws (its generator is spawned i-th from the seed), so the first
#: few recomputed match the JSON's first samples.
PARAMETRIC_CHECK_ROW = ("coated", 20, 3)
PARAMETRIC_CHECK_DRAWS = 3
#: ``--check``: a recomputed number matches the JSON's to this, pN (the fits are deterministic;
#: the tolerance allows for other BLAS builds).
CHECK_ABS_PN = 1e-3
#: The stage's 5-95 % (endoforce.forces.bootstrap.BAND_PERCENTILES).
BAND_PERCENTILES = (5.0, 95.0)
KEYS = ("F_axial_res_pN", "F_axial_pN", "F_A_pN")
INVERSE = dict(wall="none", coat="full", coat_along="area", force_direction="normal",
               profile_fit="spline")


def forward_shapes() -> dict[tuple[str, int], Any]:
    """(shape, depth) -> the forward solution nearest that depth (the closed loop's)."""
    from endoforce.forces.coat import Coat
    from endoforce.shapes.continuation import continuation
    from endoforce.shapes.forward import ForwardProblem
    from endoforce.shapes.loads import ActinLoad

    out = {}
    for shape, p in loop_params().items():
        coat = Coat.from_params(p, along="area") if p.kappa_CGP > 0 else None
        problem = ForwardProblem(kappa_B=p.kappa_B, lambda_far=p.sigma, coat=coat,
                                 load=ActinLoad(area_nm2=2e3))
        curve = continuation(problem, [20, 40, 60, 80, 100, 120, 140, 160, 180, 200, 220, 250,
                                       270], control="arclength")
        for s, d in SHAPES:
            if s == shape:
                out[s, d] = curve.nearest(d)
    return out


def loop_params() -> dict[str, Any]:
    """The closed loop's membranes (scripts/anydepth_numbers.py ``loop_params``)."""
    sys.path.insert(0, str(REPO / "scripts"))
    try:
        from anydepth_numbers import loop_params as params
    finally:
        sys.path.remove(str(REPO / "scripts"))
    return params()


def _profiles(meridian: Any, n: int, noise_nm: float, seed: int) -> list[Any]:
    from endoforce.forces.meridian.synthetic import synthetic_contours
    from endoforce.forces.tracings import TracedProfile

    return [TracedProfile(f"synthetic-{i:02d}", x, z) for i, (x, z) in
            enumerate(synthetic_contours(meridian, n, noise_nm, seed=seed), start=1)]


def clean_row(shape: str, depth: int, sol: Any) -> dict[str, Any]:
    """The clean tracing's forces (4 contours, no noise): does F_A recover the truth here?"""
    from endoforce.forces.stage import required_force

    run = required_force(loop_params()[shape], profiles=_profiles(sol.meridian, 4, 0.0, 1),
                         **INVERSE)
    return {"shape": shape, "depth": depth, "depth_nm": sol.depth_nm,
            "neck_nm": sol.neck_radius_nm, "F_pN": sol.F_axial_pN,
            "clean": {k: getattr(run.balance, k) for k in KEYS}}


def seed_row(shape: str, depth: int, sol: Any, seed: int,
             method: str = "resample") -> dict[str, Any]:
    """One noise seed: the forces and their bands, ``required_force(..., bands=N_DRAWS,
    band_method=method)``; the parametric bands' keys are prefixed ``parametric_``, with the
    draws' samples (for other intervals from the same draws) and the noise they drew."""
    from endoforce.forces.stage import BAND_KEYS, required_force

    t0 = time.perf_counter()
    if method == "parametric":
        run = _parametric_run(shape, depth, sol, seed, N_DRAWS)
        return {"shape": shape, "depth": depth, "seed": seed,
                "parametric_elapsed_s": time.perf_counter() - t0,
                "parametric_n_failed": run.bands.n_failed,
                "parametric_noise_nm": run.bands.noise_nm,
                **{k: getattr(run.balance, k) for k in KEYS},
                "parametric_band": {k: list(run.bands.bands.get(BAND_KEYS[k], (np.nan, np.nan)))
                                    for k in KEYS},
                "parametric_samples": {k: run.bands.samples[k].tolist() for k in KEYS}}
    run = required_force(loop_params()[shape], bands=N_DRAWS, band_method=method, **INVERSE,
                         profiles=_profiles(sol.meridian, N_CONTOURS, NOISE_NM, seed))
    return {"shape": shape, "depth": depth, "seed": seed, "elapsed_s": time.perf_counter() - t0,
            "smoothing_nm2": run.meridian_fit.smoothing, "n_failed": run.bands.n_failed,
            **edge_of(run),
            **{k: getattr(run.balance, k) for k in KEYS},
            "band": {k: list(run.bands.bands.get(BAND_KEYS[k], (np.nan, np.nan)))
                     for k in KEYS}}


def edge_of(run: Any) -> dict[str, Any]:
    """The pull's edge of a forces run (docs/model.md §12.7 "The pull's edge"): F_A_edge_pN
    (None where no push lobe past the edge is unresolved) and the lobes compared."""
    s = run.edge.summary() if run.edge is not None else {}
    return {k: s.get(k) for k in ("F_A_edge_pN", "F_A_edge_lobe_nm",
                                  "F_A_edge_response_lobe_nm")}


def edge_row(shape: str, depth: int, sol: Any, seed: int) -> dict[str, Any]:
    """One noise seed's pull's edge alone (no draws): the fit and balance of :func:`seed_row`,
    for rows stored before the edge was judged (``--edge``)."""
    from endoforce.forces.stage import required_force

    run = required_force(loop_params()[shape], **INVERSE,
                         profiles=_profiles(sol.meridian, N_CONTOURS, NOISE_NM, seed))
    return {"shape": shape, "depth": depth, "seed": seed, **edge_of(run)}


def _parametric_run(shape: str, depth: int, sol: Any, seed: int, n_draws: int) -> Any:
    """``required_force`` of one noise seed with ``n_draws`` parametric draws."""
    from endoforce.forces.stage import required_force

    return required_force(loop_params()[shape], bands=n_draws, band_method="parametric",
                          **INVERSE, profiles=_profiles(sol.meridian, N_CONTOURS, NOISE_NM, seed))


def before_row(shape: str, depth: int, sol: Any, seed: int) -> dict[str, Any]:
    """The bands as they were before: the same draws, each at the full fit's weight."""
    from endoforce.forces.balance import solve_balance
    from endoforce.forces.meridian.ingest import load_meridians
    from endoforce.forces.stage import BAND_KEYS, bootstrap_bands

    p = loop_params()[shape]
    t0 = time.perf_counter()
    loaded = load_meridians(_profiles(sol.meridian, N_CONTOURS, NOISE_NM, seed))
    lam = loaded.mean().smoothing
    model = dict(wall="none", coat="full", coat_along="area", direction="normal")
    old = bootstrap_bands(len(loaded.halves), lambda idx: solve_balance(
        loaded.mean(idx, smoothing=lam).meridian, p, **model), N_DRAWS)
    return {"shape": shape, "depth": depth, "seed": seed,
            "before_elapsed_s": time.perf_counter() - t0,
            "before_band": {k: list(old.bands.get(BAND_KEYS[k], (np.nan, np.nan)))
                            for k in KEYS}}


def run_rows(seeds: range, before: bool = False, only: str | None = None,
             method: str = "resample") -> dict[str, Any]:
    """The rows of ``seeds`` for every shape (``only``: "shape:depth"): the bands of ``method``,
    or with ``before`` only the bands of the same draws at the full fit's weight (a second
    pass)."""
    sols = forward_shapes()
    out: dict[str, Any] = {"clean": [], "seeds": []}
    for (shape, depth), sol in sols.items():
        if only not in (None, f"{shape}:{depth}"):
            continue
        out["clean"].append(clean_row(shape, depth, sol))
        for seed in seeds:
            row = (before_row(shape, depth, sol, seed) if before
                   else edge_row(shape, depth, sol, seed) if method == "edge"
                   else seed_row(shape, depth, sol, seed, method))
            out["seeds"].append(row)
            print(f"{shape} {depth} seed {seed}: {json.dumps(row)}", flush=True)
    return out


# ------------------------------------------------------------------------------ the table


def _holds(band: list[float], truth: float) -> bool:
    return bool(band[0] <= truth <= band[1])


def _band(row: dict[str, Any], key: str, which: str = "band") -> list[float]:
    """A row's band of ``key`` as the stage gives it: F_A's reaching down to the pull net of an
    unresolved push lobe past the pull's edge (:func:`endoforce.forces.bands.with_edge`)."""
    lo, hi = row[which][key]
    edge = row.get("F_A_edge_pN") if key == "F_A_pN" else None
    return [lo if edge is None else min(lo, edge), hi]


def _envelope(row: dict[str, Any], key: str) -> list[float]:
    """The band of ``band_method="both"`` from a row's two bands: the lower low, the higher
    high (:func:`endoforce.forces.bands.envelope_bands`), F_A's with the edge (:func:`_band`)."""
    (rlo, rhi), (plo, phi) = _band(row, key), _band(row, key, "parametric_band")
    return [min(rlo, plo), max(rhi, phi)]


def _basic(row: dict[str, Any], key: str) -> list[float]:
    """The "basic" bootstrap interval of a parametric row's draws: their 5-95 % band reflected
    about the estimate, [2 F - q95, 2 F - q5] (the bias of the draws about the estimate taken
    for the estimate's about the truth). Compared, not offered."""
    lo, hi = np.percentile(row["parametric_samples"][key], BAND_PERCENTILES)
    return [2 * row[key] - hi, 2 * row[key] - lo]


def coverage(results: dict[str, Any]) -> list[dict[str, Any]]:
    """Per shape and force: the fraction of seeds whose band holds the truth, now and before,
    the median band width, and the seeds' own scatter of the estimate."""
    rows = []
    for c in results["clean"]:
        seeds = [r for r in results["seeds"] if "band" in r
                 and (r["shape"], r["depth"]) == (c["shape"], c["depth"])]
        if not seeds:
            continue
        before = [r for r in seeds if "before_band" in r]
        para = [r for r in seeds if "parametric_band" in r]
        F = c["F_pN"]
        truth = {"F_axial_res_pN": F, "F_axial_pN": F, "F_A_pN": abs(F)}
        for k in KEYS:
            counted = k != "F_A_pN" or abs(c["clean"][k] / abs(F) - 1) <= F_A_CLEAN_REL
            est = np.array([r[k] for r in seeds])
            rows.append({
                "shape": c["shape"], "depth_nm": c["depth_nm"], "neck_nm": c["neck_nm"],
                "key": k, "truth": truth[k], "clean": c["clean"][k], "counted": counted,
                "n": len(seeds),
                "now": float(np.mean([_holds(_band(r, k), truth[k]) for r in seeds])),
                "before": float(np.mean([_holds(r["before_band"][k], truth[k])
                                         for r in before])) if before else np.nan,
                "n_before": len(before),
                "width": float(np.median([np.diff(_band(r, k))[0] for r in seeds])),
                "width_before": float(np.median([np.diff(r["before_band"][k])[0]
                                                 for r in before])) if before else np.nan,
                "parametric": float(np.mean([_holds(_band(r, k, "parametric_band"), truth[k])
                                             for r in para])) if para else np.nan,
                "n_parametric": len(para),
                "basic": float(np.mean([_holds(_basic(r, k), truth[k]) for r in para]))
                if para else np.nan,
                "width_parametric": float(np.median([np.diff(_band(r, k, "parametric_band"))[0]
                                                     for r in para])) if para else np.nan,
                "envelope": float(np.mean([_holds(_envelope(r, k), truth[k]) for r in para]))
                if para else np.nan,
                "width_envelope": float(np.median([np.diff(_envelope(r, k))[0] for r in para]))
                if para else np.nan,
                "bias": float(np.median(est) - truth[k]),
                "spread": float(np.percentile(est, 95) - np.percentile(est, 5)),
                "failed": int(sum(r["n_failed"] for r in seeds))})
    return rows


def render(results: dict[str, Any]) -> str:
    names = {"F_axial_res_pN": "F_axial_res", "F_axial_pN": "F_axial", "F_A_pN": "F_A"}
    lines = ["| shape | depth nm | neck nm | force | truth pN | clean | seeds | band holds "
             "the truth: halves resampled, own smoothing per draw | before: the full fit's | "
             "median band width pN (before) | parametric: the fit re-traced | its median band "
             "width pN | its draws' basic interval (compared) | both: the envelope of the two "
             "(the default) | its median band width pN | the seeds' 5-95 % spread of the "
             "estimate pN | median estimate − truth pN |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in coverage(results):
        neck = "—" if r["neck_nm"] is None else f"{r['neck_nm']:.1f}"
        now = f"{100 * r['now']:.0f} %"
        if not r["counted"]:
            now += " (not counted: clean F_A off)"
        before = (f"{100 * r['before']:.0f} % of {r['n_before']}" if r["n_before"] else "—")
        para, para_w, basic, env, env_w = (
            f"{100 * r['parametric']:.0f} % of {r['n_parametric']}",
            f"{r['width_parametric']:.2f}", f"{100 * r['basic']:.0f} %",
            f"{100 * r['envelope']:.0f} % of {r['n_parametric']}", f"{r['width_envelope']:.2f}"
        ) if r["n_parametric"] else ("—",) * 5
        lines.append(f"| {r['shape']} | {r['depth_nm']:.0f} | {neck} | {names[r['key']]} | "
                     f"{r['truth']:.3f} | {r['clean']:.3f} | {r['n']} | {now} | {before} | "
                     f"{r['width']:.2f} ({r['width_before']:.2f}) | {para} | {para_w} | {basic} | "
                     f"{env} | {env_w} | {r['spread']:.2f} | {r['bias']:+.2f} |")
    cov = [r for r in coverage(results) if r["counted"]]
    ok = [r for r in cov if r["now"] >= MIN_COVERAGE]
    short = "; ".join(f"{r['shape']} {r['depth_nm']:.0f} nm {names[r['key']]} "
                      f"{100 * r['now']:.0f} % (median estimate − truth {r['bias']:+.2f} pN, "
                      f"median band width {r['width']:.2f} pN)"
                      for r in cov if r["now"] < MIN_COVERAGE)
    seeds = [r for r in results["seeds"] if "band" in r]
    t = [r["elapsed_s"] for r in seeds]
    lines += ["", f"Halves resampled (`--band-method resample`): {len(ok)} of the "
                  f"{len(cov)} counted bands hold the truth in at least "
                  f"{100 * MIN_COVERAGE:.0f} % of the seeds ({N_CONTOURS} contours, "
                  f"{NOISE_NM:g} nm noise, {N_DRAWS} draws, 5–95 %; a coverage of 90 % from "
                  f"{len(seeds) // len(results['clean'])} seeds has a standard error of "
                  f"{100 * np.sqrt(0.9 * 0.1 / (len(seeds) // len(results['clean']))):.0f} "
                  f"points); failed draws "
                  f"{sum(r['n_failed'] for r in seeds)} of {N_DRAWS * len(seeds)}. One seed's "
                  f"forces with its bands took {np.median(t):.0f} s (median; "
                  f"{sum(t) / 60:.0f} min for all {len(seeds)}, benchmarks/RESULTS.md)."
                  + (f" Below {100 * MIN_COVERAGE:.0f} %: {short}." if short else "")]
    judged = [r for r in seeds if "F_A_edge_lobe_nm" in r]
    if judged:
        def edges(c: dict[str, Any]) -> str:
            mine = [r for r in judged if (r["shape"], r["depth"]) == (c["shape"], c["depth"])]
            with_lobe = sum(r.get("F_A_edge_pN") is not None for r in mine)
            return f"{c['shape']} {c['depth_nm']:.0f} nm {with_lobe} of {len(mine)}"

        lines += ["", "F_A's bands are the stage's: they reach down to the pull net of the push "
                      "lobe past the pull's edge where the fit cannot resolve that lobe "
                      "(`F_A_edge_pN`, docs/model.md §12.7 \"The pull's edge\"; the seeds with "
                      f"one: {', '.join(edges(c) for c in results['clean'])}); the column "
                      "before is the draws' alone."]
    para = [r for r in cov if r["n_parametric"]]
    if para:
        ok = [r for r in para if r["parametric"] >= MIN_COVERAGE]
        short = "; ".join(f"{r['shape']} {r['depth_nm']:.0f} nm {names[r['key']]} "
                          f"{100 * r['parametric']:.0f} % of {r['n_parametric']}"
                          for r in para if r["parametric"] < MIN_COVERAGE)
        ran = [r for r in seeds if "parametric_band" in r]
        t = [r["parametric_elapsed_s"] for r in ran]
        noise = np.median([r["parametric_noise_nm"] for r in ran])
        n = min(r["n_parametric"] for r in para)
        lines += ["", f"Parametric (`--band-method parametric`): {len(ok)} of the {len(para)} "
                      f"counted bands it was run on hold the truth in at least "
                      f"{100 * MIN_COVERAGE:.0f} % of the seeds (a coverage of 90 % from {n} "
                      f"seeds has a standard error of {100 * np.sqrt(0.09 / n):.0f} points); "
                      f"failed draws {sum(r.get('parametric_n_failed', 0) for r in seeds)} of "
                      f"{N_DRAWS * len(t)}; the noise it drew (sigma^2 = RSS / (n - edf)) "
                      f"{noise:.3f} nm (median; the tracing's {NOISE_NM:g} nm). One seed took "
                      f"{np.median(t):.0f} s (median)."
                      + (f" Below {100 * MIN_COVERAGE:.0f} %: {short}." if short else "")]
        ok = [r for r in para if r["envelope"] >= MIN_COVERAGE]
        short = "; ".join(f"{r['shape']} {r['depth_nm']:.0f} nm {names[r['key']]} "
                          f"{100 * r['envelope']:.0f} %"
                          for r in para if r["envelope"] < MIN_COVERAGE)
        wider = [r["width_envelope"] / max(r["width"], r["width_parametric"]) for r in para]
        lines += ["", f"Both (`--band-method both`, the default: the envelope of the two bands "
                      f"above, from the same rows, {N_DRAWS} draws of each): {len(ok)} of the "
                      f"{len(para)} counted bands hold the truth in at least "
                      f"{100 * MIN_COVERAGE:.0f} % of the seeds; its median band is "
                      f"{min(wider):.2f}-{max(wider):.2f} times the wider of the two methods' "
                      f"median bands. It costs both methods' draws."
                      + (f" Below {100 * MIN_COVERAGE:.0f} %: {short}." if short else "")]
    return "\n".join(lines)


def check(results: dict[str, Any]) -> int:
    """Recompute :data:`CHECK_ROWS` (the current bands only) and compare with the JSON."""
    sols = forward_shapes()
    bad = []
    for shape, depth, seed in CHECK_ROWS:
        new = seed_row(shape, depth, sols[shape, depth], seed)
        old = next(r for r in results["seeds"]
                   if (r["shape"], r["depth"], r["seed"]) == (shape, depth, seed))
        if new["F_A_edge_pN"] != old.get("F_A_edge_pN") and not np.isclose(
                new["F_A_edge_pN"] or np.nan, old.get("F_A_edge_pN") or np.nan,
                rtol=0.0, atol=CHECK_ABS_PN):
            bad.append(f"{shape} {depth} seed {seed} F_A_edge_pN: now {new['F_A_edge_pN']}, "
                       f"the JSON {old.get('F_A_edge_pN')}")
        for k in KEYS:
            pairs = [(new[k], old[k]), *zip(new["band"][k], _band(old, k), strict=True)]
            if any(not np.isclose(a, b, rtol=0.0, atol=CHECK_ABS_PN) for a, b in pairs):
                bad.append(f"{shape} {depth} seed {seed} {k}: now {new[k]:.4f} "
                           f"{new['band'][k]}, the JSON {old[k]:.4f} {old['band'][k]}")
    shape, depth, seed = PARAMETRIC_CHECK_ROW
    new_run = _parametric_run(shape, depth, sols[shape, depth], seed, PARAMETRIC_CHECK_DRAWS)
    old = next(r for r in results["seeds"]
               if (r["shape"], r["depth"], r["seed"]) == (shape, depth, seed))
    for k in KEYS:
        now = [getattr(new_run.balance, k), *new_run.bands.samples[k]]
        was = [old[k], *old["parametric_samples"][k][:PARAMETRIC_CHECK_DRAWS]]
        if len(now) != len(was) or not np.allclose(now, was, rtol=0.0, atol=CHECK_ABS_PN):
            bad.append(f"{shape} {depth} seed {seed} parametric {k}: now {now}, the JSON {was}")
    for line in bad:
        print(line)
    return 1 if bad else 0


def _read(path: Path) -> dict[str, Any]:
    """A --run or --before output, or the rows its log printed (a run stopped early)."""
    if path.suffix == ".json":
        return json.loads(path.read_text())
    return {"clean": [], "seeds": [json.loads(line.split(": ", 1)[1])
                                   for line in path.read_text().splitlines() if " seed " in line]}


def main(argv: list[str] | None = None) -> int:
    from endoforce.app.docnumbers import update_page

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="recompute a few seeds against the JSON; exit 1 if the page is stale")
    ap.add_argument("--run", metavar="A:B", help="compute seeds A to B-1 (with --out)")
    ap.add_argument("--before", metavar="A:B",
                    help="compute the bands before (the full fit's weight) of seeds A to B-1")
    ap.add_argument("--shape", help="with --run or --before: only this shape:depth")
    ap.add_argument("--method", default="resample", choices=("resample", "parametric", "edge"),
                    help="with --run: how the bands' draws are made (docs/model.md §12.7); "
                    "edge: no draws, the pull's edge of each seed alone")
    ap.add_argument("--out", type=Path, help="the JSON that --run or --before writes")
    ap.add_argument("--merge", nargs="+", type=Path, help="merge --run outputs into the JSON")
    args = ap.parse_args(argv)
    if args.run or args.before:
        a, b = (int(v) for v in (args.run or args.before).split(":"))
        rows = run_rows(range(a, b), bool(args.before), args.shape, args.method)
        args.out.write_text(json.dumps(rows, indent=1))
        return 0
    if args.merge:
        parts = [_read(p) for p in args.merge]
        rows: dict[tuple, dict[str, Any]] = {}
        for r in (r for p in parts for r in p["seeds"]):
            rows.setdefault((r["shape"], r["depth"], r["seed"]), {}).update(r)
        clean = next((p["clean"] for p in parts if p["clean"]), None) or [
            clean_row(s, d, sol) for (s, d), sol in forward_shapes().items()]
        merged = {"clean": clean,
                  "seeds": [rows[k] for k in sorted(rows)],
                  "setup": {"shapes": SHAPES, "n_contours": N_CONTOURS, "noise_nm": NOISE_NM,
                            "n_draws": N_DRAWS}}
        RESULTS.write_text(json.dumps(merged, indent=1) + "\n")
    results = json.loads(RESULTS.read_text())
    stale = update_page(PAGE, {"band_coverage": render(results)}, check=args.check,
                        label="docs/anydepth.md")
    if args.check:
        return max(stale, check(results))
    return stale


if __name__ == "__main__":
    raise SystemExit(main())
