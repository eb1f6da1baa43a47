"""Regenerate the closed loop under turgor that docs/anydepth.md quotes (block
``closed_loop_turgor``), from the code, never typed by hand.

Forward shapes at yeast turgor on the wall (endoforce.app.turgor_loop) -> tracings with the flat
membrane on the wall -> the forces stage with the rigid wall (docs/model.md §12.6) -> the pull
F_A against the imposed one: 4 clean contours; 12 contours with 0.5 nm noise (seed 1, with a
bootstrap band); and the spread over NOISE_SEEDS noise seeds (about 2 minutes on 2 cores).
Block ``closed_loop_weight``: the noisy tracing's weight, and the clean contours fitted at it
(what the smoothing alone does to F_A, ~30 s).

The bands of every noise seed (the column "over 10 seeds: band holds it") take half an hour, so
``--bands-run`` stores them in BANDS (one row a shape and seed: F_A, its band, the pull's edge);
the page counts them, and seed 1's stored row must match the band computed live for the table
(to CHECK_ABS_PN), or the script fails: a change in the code shows as a stale store.

Usage::

    .venv/bin/python scripts/turgor_loop_numbers.py            # rewrite the block
    .venv/bin/python scripts/turgor_loop_numbers.py --check    # exit 1 if the page is stale
    nice .venv/bin/python scripts/turgor_loop_numbers.py --bands-run   # every seed's bands
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "anydepth.md"
BANDS = REPO / "benchmarks" / "turgor_loop_bands.json"
#: Seed 1's stored band matches the live one to this, pN (the fits are deterministic).
CHECK_ABS_PN = 1e-3
#: Noise seeds of the spread, and bootstrap draws of seed 1's band.
NOISE_SEEDS = range(10)
N_BANDS = 20


def rows() -> list[dict[str, Any]]:
    from endoforce.app.turgor_loop import CLEAN, NOISY, forward_shapes, imposed_pull_pN, recover

    out = []
    for (membrane, _), sol in forward_shapes().items():
        true = imposed_pull_pN(sol)
        clean = recover(sol, membrane, *CLEAN).balance
        noisy = recover(sol, membrane, *NOISY, seed=1, bands=N_BANDS)
        seeds = [recover(sol, membrane, *NOISY, seed=s) for s in NOISE_SEEDS]
        errs = np.array([run.balance.F_A_pN / true - 1 for run in seeds])
        # the pull's edge of each seed: [F_A_edge, F_A] where the push lobe is unresolved
        brackets = [(run.edge.F_net_pN, run.balance.F_A_pN) for run in seeds
                    if run.edge is not None and run.edge.unresolved]
        out.append({"membrane": membrane, "depth": sol.depth_nm, "r_c": sol.contact_radius_nm,
                    "neck": sol.neck_radius_nm, "F": true, "clean": clean.F_A_pN,
                    "clean_r_c": clean.wall.contact_radius_nm, "noisy": noisy.balance.F_A_pN,
                    "band": noisy.bands.bands["F_A_band_pN"], "edge": noisy.edge, "errs": errs,
                    "brackets": brackets})
    return out


def _key(membrane: str, depth_nm: float) -> str:
    return f"{membrane}:{depth_nm:.1f}"


def band_rows() -> list[dict[str, Any]]:
    """Every shape and noise seed read back with N_BANDS draws of each band method: F_A, its
    band (the stage's: with the pull's edge) and the edge's F_A_edge_pN (None: resolved)."""
    from endoforce.app.turgor_loop import NOISY, forward_shapes, recover

    out = []
    for (membrane, _), sol in forward_shapes().items():
        for seed in NOISE_SEEDS:
            run = recover(sol, membrane, *NOISY, seed=seed, bands=N_BANDS)
            edge = run.edge
            out.append({"shape": _key(membrane, sol.depth_nm), "seed": seed,
                        "F_A_pN": run.balance.F_A_pN,
                        "band": list(run.bands.bands["F_A_band_pN"]),
                        "F_A_edge_pN": edge.F_net_pN if edge and edge.unresolved else None,
                        "n_failed": run.bands.n_failed})
            print(json.dumps(out[-1]), flush=True)
    return out


def stored_bands(rows: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """BANDS by shape, each shape's seed 1 checked against the live band of ``rows``."""
    stored = json.loads(BANDS.read_text())
    by_shape: dict[str, list[dict[str, Any]]] = {}
    for r in stored["rows"]:
        by_shape.setdefault(r["shape"], []).append(r)
    for r in rows:
        mine = by_shape.get(_key(r["membrane"], r["depth"]), [])
        one = next((b for b in mine if b["seed"] == 1), None)
        live = [r["noisy"], *r["band"]]
        if one is None or not np.allclose([one["F_A_pN"], *one["band"]], live, rtol=0.0,
                                          atol=CHECK_ABS_PN):
            raise SystemExit(f"{BANDS.name}: {r['membrane']} {r['depth']:.1f} nm seed 1 is "
                             f"stale (stored {one}, live {live}): run --bands-run")
    return by_shape


def _lobe(edge: Any) -> str:
    """The seed's push lobe past the pull's edge against the fit's response, and the verdict."""
    if edge is None or not np.isfinite(edge.lobe_nm):
        return "none"
    verdict = (f"unresolved, F_A_edge {edge.F_net_pN:.0f} pN" if edge.unresolved
               else "resolved")
    return f"{edge.lobe_nm:.1f} / {edge.response_lobe_nm:.1f}, {verdict}"


def _held(bands: list[dict[str, Any]], truth: float) -> str:
    return f"{sum(b['band'][0] <= truth <= b['band'][1] for b in bands)} of {len(bands)}"


def render(rows: list[dict[str, Any]]) -> str:
    def pc(v: float) -> str:
        return f"{100 * v:+.1f} %"

    lines = ["| membrane | depth nm | contact radius nm (traced) | neck nm | imposed pull pN | "
             "clean: F_A | noisy (seed 1): F_A, 5-95 % band | band holds it | "
             "its push lobe past the edge / the smoothing's, nm | "
             f"over {len(NOISE_SEEDS)} seeds: median error, range | within 10 % | "
             "unresolved edge: [F_A_edge, F_A] holds it | band holds it |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    bands = stored_bands(rows)
    for r in rows:
        lo, hi = r["band"]
        e = r["errs"]
        neck = "—" if r["neck"] is None else f"{r['neck']:.1f}"
        lines.append(
            f"| {r['membrane']} | {r['depth']:.1f} | {r['r_c']:.1f} ({r['clean_r_c']:.1f}) | "
            f"{neck} | {r['F']:.1f} | {r['clean']:.1f} ({pc(r['clean'] / r['F'] - 1)}) | "
            f"{r['noisy']:.1f} ({pc(r['noisy'] / r['F'] - 1)}), [{lo:.0f}, {hi:.0f}] | "
            f"{'yes' if lo <= r['F'] <= hi else 'no'} | {_lobe(r['edge'])} | "
            f"{pc(float(np.median(e)))}, {pc(float(e.min()))} to {pc(float(e.max()))} | "
            f"{int(np.sum(np.abs(e) <= 0.10))} of {e.size} | "
            f"{sum(a <= r['F'] <= b for a, b in r['brackets'])} of {len(r['brackets'])} | "
            f"{_held(bands[_key(r['membrane'], r['depth'])], r['F'])} |")
    held = [b["band"][0] <= r["F"] <= b["band"][1] for r in rows
            for b in bands[_key(r["membrane"], r["depth"])]]
    failed = sum(b["n_failed"] for v in bands.values() for b in v)
    n_in = sum(int(np.sum(np.abs(r["errs"]) <= 0.10)) for r in rows)
    n_all = sum(r["errs"].size for r in rows)
    lines += ["", f"Over all shapes and seeds the noisy F_A is within 10 % of the imposed pull "
              f"in {n_in} of {n_all} tracings. Its 5-95 % band (the stage's default, "
              f"{N_BANDS} resampled and {N_BANDS} parametric draws, with the pull's edge) "
              f"holds the pull in {sum(held)} of {len(held)} (failed draws: {failed} of "
              f"{2 * N_BANDS * len(held)}; benchmarks/{BANDS.name})."]
    return "\n".join(lines)


def weight_rows() -> list[dict[str, Any]]:
    from endoforce.app.turgor_loop import forward_shapes, imposed_pull_pN, weight_effect

    return [{"membrane": membrane, "depth": sol.depth_nm, "F": imposed_pull_pN(sol),
             **weight_effect(sol, membrane)} for (membrane, _), sol in forward_shapes().items()]


def render_weight(rows: list[dict[str, Any]]) -> str:
    from endoforce.forces.meridian.spline import KNOT_SPACING_NM

    lines = ["| membrane | depth nm | imposed pull pN | noisy (seed 1): weight nm², F_A | "
             "clean, its own weight: F_A | clean at the noisy weight: F_A | "
             f"clean, its own weight, on the default knots alone ({KNOT_SPACING_NM:g} nm "
             "apart, not refined): F_A |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        def pc(key: str, r: dict[str, Any] = r) -> str:
            return f"{r[key]:.1f} ({100 * (r[key] / r['F'] - 1):+.1f} %)"

        lines.append(f"| {r['membrane']} | {r['depth']:.1f} | {r['F']:.1f} | "
                     f"{r['lam_nm2']:.3g}, {pc('noisy_pN')} | {pc('clean_cv_pN')} | "
                     f"{pc('clean_at_lam_pN')} | {pc('clean_default_knots_pN')} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from endoforce.app.docnumbers import update_page

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    ap.add_argument("--bands-run", action="store_true",
                    help=f"compute every seed's bands into {BANDS.name} (half an hour)")
    args = ap.parse_args(argv)
    if args.bands_run:
        BANDS.write_text(json.dumps({"setup": {"noisy": "12 contours, 0.5 nm", "n_bands":
                                               N_BANDS, "seeds": list(NOISE_SEEDS)},
                                     "rows": band_rows()}, indent=1) + "\n")
    blocks = {"closed_loop_turgor": render(rows()),
              "closed_loop_weight": render_weight(weight_rows())}
    return update_page(PAGE, blocks, check=args.check, label="docs/anydepth.md")


if __name__ == "__main__":
    raise SystemExit(main())
