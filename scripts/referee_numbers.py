"""Regenerate the numbers of docs/referee.md from the referee's checks (never typed by hand).

A sibling of ``scripts/appendix_numbers.py``: runs ``benchmarks/referee_checks.py`` (inversion
resolution and the L-curve, the face condition, the elastic strain and strain stiffening, mesh
convergence at the fit) and rewrites the blocks between ``<!-- numbers:NAME ... -->`` and
``<!-- /numbers:NAME -->`` in docs/referee.md.

Usage::

    .venv/bin/python scripts/referee_numbers.py             # rewrite the blocks
    .venv/bin/python scripts/referee_numbers.py --check     # exit 1 if the doc is stale
    .venv/bin/python scripts/referee_numbers.py --cache benchmarks/out/referee   # reuse results

No timings in the doc (they would make ``--check`` fail on every machine): the checks' JSON
keeps them (``elapsed_s``). About 25 Gauss-Newton fits and a dozen growth solves: a few
minutes on one core; ``--cache`` keeps each check's JSON, so a second run only renders.
"""

from __future__ import annotations

import argparse
import importlib.util
import tempfile
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "referee.md"
CHECKS = REPO / "benchmarks" / "referee_checks.py"


def load_checks() -> Any:
    spec = importlib.util.spec_from_file_location("referee_checks", CHECKS)
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def _f(v: Any, fmt: str) -> str:
    return "—" if v is None or (isinstance(v, float) and v != v) else format(v, fmt)


def _yes(v: Any) -> str:
    return "yes" if v else "no"


def render_resolution_basis(res: dict[str, Any]) -> str:
    rho = res["default_smoothness"]
    lines = ["| basis functions | knot spacing | E_A | hole R (reference) | hole x (membrane) | "
             "20-80 % width R / x | L2 misfit | roughness | reachable |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        if r["smoothness"] != rho:
            continue
        lines.append(
            f"| {r['n_basis']} | {r['knot_spacing_nm']:.1f} nm | {r['E_A']:.4f} | "
            f"{r['hole_radius_nm']:.1f} nm | {r['hole_radius_spatial_nm']:.1f} nm | "
            f"{r['width_20_80_nm']:.1f} / {_f(r['width_20_80_spatial_nm'], '.1f')} nm | "
            f"{r['misfit_l2']:.4f} | {r['roughness']:.3f} | {_yes(r['reachable'])} |")
    return "\n".join(lines)


def render_resolution_weight(res: dict[str, Any]) -> str:
    corner, default = res["corner_smoothness"], res["default_smoothness"]
    lines = ["| weight rho | L2 misfit | roughness | E_A | hole R / x | 20-80 % width R / x | "
             "t | note |", "|---|---|---|---|---|---|---|---|"]
    rows = sorted((r for r in res["rows"] if r["n_basis"] == 40), key=lambda r: r["smoothness"])
    for r in rows:
        note = ", ".join(n for n, on in (("default", r["smoothness"] == default),
                                         ("L-curve corner", r["smoothness"] == corner)) if on)
        lines.append(
            f"| {r['smoothness']:g} | {r['misfit_l2']:.4f} | {r['roughness']:.3f} | "
            f"{r['E_A']:.4f} | {r['hole_radius_nm']:.1f} / {r['hole_radius_spatial_nm']:.1f} nm"
            f" | {r['width_20_80_nm']:.1f} / {_f(r['width_20_80_spatial_nm'], '.1f')} nm | "
            f"{r['t']:.2f} | {note} |")
    return "\n".join(lines)


def render_resolution_spread(res: dict[str, Any]) -> str:
    """Spread of g(R) over the fits the data decide (>= 24 functions, rho up to the corner),
    by region of R: what of g is fixed by f_A and what is not."""
    import numpy as np

    r = np.asarray(res["r_g_nm"])
    corner = res["corner_smoothness"]
    keep = [np.asarray(x["g"]) for x in res["rows"]
            if x["n_basis"] >= 24 and x["smoothness"] <= corner]
    g = np.vstack(keep)
    spread = g.max(axis=0) - g.min(axis=0)
    lines = ["| R range | max spread of g | mean g |", "|---|---|---|"]
    for lo, hi in ((0, 40), (40, 55), (55, 70), (70, 90), (90, 100.1)):
        sel = (r >= lo) & (r < hi)
        lines.append(f"| {lo:g}-{min(hi, 100):g} nm | {spread[sel].max():.3f} | "
                     f"{g[:, sel].mean():.3f} |")
    lines.append(f"\n({len(keep)} fits, g sampled every {r[1] - r[0]:g} nm.)")
    return "\n".join(lines)


def render_face(res: dict[str, Any]) -> str:
    s, b, x = res["slip"], res["bonded"], res["slip_q_bonded"]
    lines = ["| face | E_A | hole R (reference) | hole x (membrane) | 20-80 % width R | t | "
             "max strain (at R, Z) | min J_e | crossing of f_sim | reachable |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in (("free slip (fitted)", s), ("bonded (fitted)", b)):
        lines.append(
            f"| {name} | {r['E_A']:.4f} | {r['hole_radius_nm']:.1f} nm | "
            f"{r['hole_radius_spatial_nm']:.1f} nm | {r['width_20_80_nm']:.1f} nm | "
            f"{r['t']:.2f} | {r['peak_strain']:.2f} ({r['peak_strain_R_nm']:.1f}, "
            f"{r['peak_strain_Z_nm']:.1f} nm) | {r['min_Je']:.2f} | {r['crossing_nm']:.1f} nm |"
            f" {_yes(r['reachable'])} |")
    if "error" in x:
        lines.append(f"| slip fit's q, bonded face | failed: {x['error']} |||||||||")
    else:
        lines.append(
            f"| slip fit's q regrown, bonded face | {x['E_A']:.3f} | {s['hole_radius_nm']:.1f} nm"
            f" | {x['hole_radius_spatial_nm']:.1f} nm | {s['width_20_80_nm']:.1f} nm | "
            f"{x['t']:.2f} | {x['max_strain']:.2f} | {x['min_Je']:.2f} | "
            f"{x['crossing_nm']:.1f} nm | {_yes(x['converged'])} (converged) |")
    lines.append(f"| required f_A | — | — | — | — | — | — | — | {res['required_crossing_nm']:.1f}"
                 " nm (R_W) | — |")
    return "\n".join(lines)


def render_strain(res: dict[str, Any]) -> str:
    b = res["baseline"]
    lines = ["| alpha | how | E_A | peak pull | max strain | where (R, Z) | min J_e | t | "
             "hole R / x |", "|---|---|---|---|---|---|---|---|---|"]
    lines.append(f"| {b['alpha']:g} | baseline fit | {b['E_A']:.4f} | — | "
                 f"{b['peak_strain']:.2f} | ({b['peak_strain_R_nm']:.1f}, "
                 f"{b['peak_strain_Z_nm']:.1f}) nm | {b['min_Je']:.2f} | {b['t']:.2f} | "
                 f"{b['hole_radius_nm']:.1f} / {b['hole_radius_spatial_nm']:.1f} nm |")
    for r in res["regrown"]:
        if "peak_strain" not in r:
            lines.append(f"| {r['alpha']:g} | baseline q regrown | failed: {r.get('error')} "
                         "||||||")
            continue
        lines.append(f"| {r['alpha']:g} | baseline q regrown | {r['E_A']:.3f} | "
                     f"{r['peak_pull_mpa']:.3f} MPa | {r['peak_strain']:.2f} | "
                     f"({r['peak_strain_R_nm']:.1f}, {r['peak_strain_Z_nm']:.1f}) nm | "
                     f"{r['min_Je']:.2f} | {r['t']:.2f} | — |")
    for r in res["refit"]:
        if "error" in r:
            lines.append(f"| {r['alpha']:g} | refitted | failed: {r['error']} ||||||")
            continue
        lines.append(f"| {r['alpha']:g} | refitted | {r['E_A']:.4f} | — | "
                     f"{r['peak_strain']:.2f} | ({r['peak_strain_R_nm']:.1f}, "
                     f"{r['peak_strain_Z_nm']:.1f}) nm | {r['min_Je']:.2f} | {r['t']:.2f} | "
                     f"{r['hole_radius_nm']:.1f} / {r['hole_radius_spatial_nm']:.1f} nm |")
    return "\n".join(lines)


def render_mesh(res: dict[str, Any]) -> str:
    lines = ["| h_face | order | dofs | L1 change of f_sim vs finest | E_A | hole x (membrane) | "
             "crossing of f_sim | max strain | min J_e | edge x(R_A) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['h_face_nm']:g} nm | P{r['order']} | {r['ndof']} | "
                     f"{r['l1_change']:.1e} | {r['E_A']:.4f} | "
                     f"{r['hole_radius_spatial_nm']:.2f} nm | {r['crossing_nm']:.2f} nm | "
                     f"{r['max_strain']:.3f} | {r['min_Je']:.3f} | {r['edge_x_nm']:.2f} nm |")
    return "\n".join(lines)


def render_findings(results: dict[str, Any]) -> str:
    """The sentences of docs/referee.md that quote numbers, computed from the checks."""
    res, face, strain, mesh = (results[k] for k in ("resolution", "face", "strain", "mesh"))
    corner, default = res["corner_smoothness"], res["default_smoothness"]
    data = [r for r in res["rows"] if r["n_basis"] >= 24 and r["smoothness"] <= corner]
    by_rho = {r["smoothness"]: r for r in res["rows"] if r["n_basis"] == 40}

    def span(rows: list[dict[str, Any]], key: str) -> str:
        vals = [r[key] for r in rows]
        return f"{min(vals):.1f}-{max(vals):.1f} nm"
    c, d = by_rho[corner], by_rho[default]
    strong = [r for r in res["rows"] if r["n_basis"] == 40 and r["smoothness"] > corner]
    s, b = face["slip"], face["bonded"]
    fine = [r for r in mesh["rows"] if (r["h_face_nm"], r["order"]) != (4.0, 2)]
    alphas = strain["refit"]
    lines = [
        f"- **Resolution.** Over the fits with 24-64 functions and weights up to the corner "
        f"({len(data)} fits) the hole radius is {span(data, 'hole_radius_spatial_nm')} on the "
        f"membrane ({span(data, 'hole_radius_nm')} in the reference frame) and the 20-80 % "
        f"width {span(data, 'width_20_80_nm')} (reference R). With 8 functions (knots "
        f"{res['rows'][0]['knot_spacing_nm']:.0f} nm apart) the width is "
        f"{res['rows'][0]['width_20_80_nm']:.1f} nm: there the basis sets it. Above the corner "
        f"the width grows with the weight to {max(r['width_20_80_nm'] for r in strong):.1f} nm"
        f" (rho = {max(r['smoothness'] for r in strong):g}): there the regularisation sets it.",
        f"- **L-curve.** The corner is at rho = {corner:g} (E_A {c['E_A']:.4f}, width "
        f"{c['width_20_80_nm']:.1f} nm); the default rho = {default:g} lies on the flat branch "
        f"(E_A {d['E_A']:.4f}, width {d['width_20_80_nm']:.1f} nm).",
        f"- **Face.** Bonding the face moves the hole radius on the membrane from "
        f"{s['hole_radius_spatial_nm']:.1f} to {b['hole_radius_spatial_nm']:.1f} nm "
        f"({b['hole_radius_spatial_nm'] - s['hole_radius_spatial_nm']:+.1f} nm), E_A from "
        f"{s['E_A']:.4f} to {b['E_A']:.4f}, the max strain from {s['peak_strain']:.1f} to "
        f"{b['peak_strain']:.1f} and min J_e from {s['min_Je']:.2f} to {b['min_Je']:.2f}.",
        f"- **Strain.** The baseline fit's max principal Green-Lagrange strain is "
        f"{strain['baseline']['peak_strain']:.2f}, at R = "
        f"{strain['baseline']['peak_strain_R_nm']:.1f} nm, Z = "
        f"{strain['baseline']['peak_strain_Z_nm']:.1f} nm. Refitted at alpha = "
        + ", ".join(f"{r['alpha']:g}" for r in alphas) + ": max strain "
        + ", ".join(_f(r.get("peak_strain"), ".2f") for r in alphas) + "; hole radius on the "
        "membrane " + ", ".join(_f(r.get("hole_radius_spatial_nm"), ".1f") for r in alphas)
        + " nm.",
        f"- **Mesh.** From P2 on 2 nm face elements to P4 on 1 nm, E_A stays within "
        f"{min(r['E_A'] for r in fine):.4f}-{max(r['E_A'] for r in fine):.4f}, the hole "
        f"radius on the membrane within {min(r['hole_radius_spatial_nm'] for r in fine):.2f}-"
        f"{max(r['hole_radius_spatial_nm'] for r in fine):.2f} nm, and the traction of the "
        f"default mesh (P3, 2 nm) differs from the finest by "
        f"{next(r['l1_change'] for r in fine if (r['h_face_nm'], r['order']) == (2.0, 3)):.1e}"
        " (L1, relative).",
    ]
    return "\n".join(lines)


RENDER = {"resolution_basis": ("resolution", render_resolution_basis),
          "resolution_weight": ("resolution", render_resolution_weight),
          "resolution_spread": ("resolution", render_resolution_spread),
          "face": ("face", render_face), "strain": ("strain", render_strain),
          "mesh": ("mesh", render_mesh)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the doc is stale")
    ap.add_argument("--cache", type=Path, default=None,
                    help="folder of the checks' JSON (default: a temporary one)")
    args = ap.parse_args(argv)
    checks = load_checks()
    with tempfile.TemporaryDirectory() as tmp:
        results = checks.run_checks(args.cache or Path(tmp))
    from endoforce.app.docnumbers import update_page

    blocks = {name: render(results[check]) for name, (check, render) in RENDER.items()}
    blocks["findings"] = render_findings(results)
    return update_page(DOC, blocks, check=args.check, label="docs/referee.md")

if __name__ == "__main__":
    raise SystemExit(main())
