"""Regenerate the appendix numbers the docs quote, from the code (never typed by hand).

A sibling of ``scripts/readme_numbers.py`` for the docs: blocks between
``<!-- numbers:NAME ... -->`` and ``<!-- /numbers:NAME -->`` in

``docs/studies.md``
    ``spring_bed`` (Tables A3/A4 spring-bed rows: continuum with f_M and f_CGP, continuum and
    spring bed without, k = E_W/h_W and calibrated) and ``table_a2`` (the fixed baseline profile
    regrown, both columns: the shipped ``studies/table_a2_*.toml`` run here) and ``fig_a5``
    (the start-profile family of Fig. A5 grown at full magnitude and compared with f_A);
``docs/wall.md``
    ``wall_sensitivity`` (eq. A5: R'_W and its range);
``docs/calibration.md``
    ``spring_calibration`` (the spring-bed factor);
``docs/inversion.md``
    ``linear_gn`` (the linear-strain Gauss-Newton fit at baseline).

Usage::

    .venv/bin/python scripts/appendix_numbers.py            # rewrite the blocks
    .venv/bin/python scripts/appendix_numbers.py --check    # exit 1 if a doc is stale
    .venv/bin/python scripts/appendix_numbers.py --cache out/a2   # keep the Table A2 points

The Table A2 studies take a few minutes on one core (18 growth solves and two baseline fits);
``--cache`` keeps their finished points, so a second run only reassembles them.
"""

from __future__ import annotations

import argparse
import csv
import tempfile
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
#: One-at-a-time rows of the spring-bed columns of Tables A3/A4 (paper appendix).
SPRING_ROWS = (("P0", (0.25, 0.5, 1.0, 2.0)), ("E_W", (27.5, 55.0, 110.0, 165.0, 220.0)),
               ("R_A", (100.0, 150.0, 200.0)))
A2_STUDIES = ("table_a2_actin_radius", "table_a2_fung_alpha", "table_a2_growth_depth")


def _cell(b: Any) -> str:
    return f"{b.F_A_pN:.0f} / {b.R_W_nm:.1f}"


def render_spring_bed() -> str:
    from endoforce.forces.balance import compute_forces
    from endoforce.params import Params

    lines = ["| row | continuum, with f_M, f_CGP | continuum, bare | spring k = E_W/h_W, bare "
             "| spring calibrated, bare |", "|---|---|---|---|---|"]
    bare = {"include_membrane": False, "include_coat": False}
    for name, values in SPRING_ROWS:
        for value in values:
            p = Params().replace(**{name: value})
            cells = [compute_forces(p), compute_forces(p, **bare),
                     compute_forces(p, wall="spring", **bare),
                     compute_forces(p, wall="spring", wall_options={"k_factor": "calibrated"},
                                    **bare)]
            lines.append(f"| {name} = {value:g} | " + " | ".join(_cell(b) for b in cells) + " |")
    return "\n".join(lines)


def table_a2_rows(cache: Path) -> list[dict[str, str]]:
    """Run (or resume) the shipped Table A2 studies, one process, and read their tables."""
    from endoforce.study import run_study

    rows = []
    for name in A2_STUDIES:
        out = cache / name
        run_study(REPO / "studies" / f"{name}.toml", out, scheduler="synchronous",
                  progress=False)
        with (out / "results.csv").open() as fh:
            for row in csv.DictReader(fh):
                row["_study"] = name
                rows.append(row)
    return rows


def render_table_a2(rows: list[dict[str, str]]) -> str:
    var = {"table_a2_actin_radius": "R_A", "table_a2_fung_alpha": "alpha",
           "table_a2_growth_depth": "Z_p"}
    lines = ["| row | E_A linear, normalised | E_A nonlinear, full magnitude (peak pull = "
             "required) | E_A nonlinear, fitted q regrown | t at the stop | converged |",
             "|---|---|---|---|---|---|"]

    def f(row: dict[str, str], key: str, fmt: str = ".3f") -> str:
        return format(float(row[key]), fmt) if row.get(key) else "failed"

    for row in rows:
        name = var[row["_study"]]
        ok = "yes" if row.get("regrow_converged") and float(row["regrow_converged"]) == 1 else "no"
        lines.append(f"| {name} = {float(row[name]):g} | {f(row, 'regrow_E_A_linear')} | "
                     f"{f(row, 'regrow_E_A')} | {f(row, 'regrow_E_A_fixed_q')} | "
                     f"{f(row, 'regrow_t', '.2f')} | {ok} |")
    return "\n".join(lines)


def render_fig_a5() -> str:
    """The start-profile family of Fig. A5, each grown (nonlinear, full magnitude) until its
    peak pull equals the required one, and compared with f_A."""
    from endoforce.app.appendix import start_profile_family
    from endoforce.forces.balance import first_pull_to_push_crossing
    from endoforce.inverse.metrics import fit_error

    b, runs = start_profile_family()
    lines = ["| start profile | E_A (spatial) | E_A (reference) | t | pull-to-push crossing of "
             "f_sim (spatial) |", "|---|---|---|---|---|"]
    for label, _, res in runs:
        try:
            cross = f"{first_pull_to_push_crossing(b.r_nm, res.f_sim_mpa):.1f} nm"
        except ValueError:
            cross = "none"
        lines.append(f"| {label} | {fit_error(b.r_nm, res.f_sim_mpa, b.f_A_mpa, False):.3f} | "
                     f"{fit_error(b.r_nm, res.f_sim_ref_mpa, b.f_A_mpa, False):.3f} | "
                     f"{res.t:.2f} | {cross} |")
    lines.append(f"| required f_A (R_W) | — | — | — | {b.R_W_nm:.1f} nm |")
    return "\n".join(lines)


def render_wall_sensitivity() -> str:
    from endoforce.forces.wall_sensitivity import wall_sensitivity

    lines = ["| wall | R'_W (P0 = 0.5) | R'_W at 0.25 / 0.75 MPa | R'_W range over "
             "(f_W + P0) -+ alpha_T | range, contact nonlinearity only |", "|---|---|---|---|---|"]
    for wall in ("continuum", "spring"):
        s = wall_sensitivity(wall=wall)
        per = s.R_W_prime_per_pressure_nm
        lo, hi = s.R_W_prime_range_nm
        llo, lhi = s.R_W_prime_linear_range_nm
        lines.append(f"| {wall} | {s.R_W_prime_nm:.1f} nm | {per[0]:.1f} / {per[-1]:.1f} nm | "
                     f"{lo:.1f}-{hi:.1f} nm | {llo:.1f}-{lhi:.1f} nm |")
    return "\n".join(lines)


def render_spring_calibration() -> str:
    from endoforce.forces.calibrate import F_A_PAPER_PN, calibrate_spring

    c = calibrate_spring()
    return "\n".join([
        "| quantity | value |", "|---|---|",
        f"| factor c (k = c E_W/h_W) | **{c.k_factor:.6f}** (k = {c.k_mpa_per_nm:.3f} MPa/nm) |",
        f"| bare spring bed, R_W | {c.R_W_nm:.2f} nm (target 48) |",
        f"| bare spring bed, F_A | {c.F_A_pN:.0f} pN (paper 2800 pN: "
        f"{100 * (c.F_A_pN / F_A_PAPER_PN - 1):+.1f} %, not tuned) |",
        f"| k = E_W/h_W instead | F_A = {c.F_A_uncalibrated_pN:.0f} pN, R_W = "
        f"{c.R_W_uncalibrated_nm:.1f} nm |"])


def render_linear_gn() -> str:
    from endoforce.forces.balance import compute_forces
    from endoforce.inverse import invert
    from endoforce.params import Params

    b = compute_forces(Params())
    fit = invert(b.r_nm, b.f_A_mpa, b.params, linear=True)
    hist = fit.history
    return (f"| linear, normalised, gauss-newton | {fit.E_A:.4f} | {fit.E_A_reference:.4f} | "
            f"{hist[0]:.3f} -> {hist[-1]:.4f} ({fit.iterations} it.) | {fit.forward_solves} | "
            f"{fit.hole_radius_nm:.1f} / {fit.hole_radius_spatial_nm:.1f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if a doc is stale")
    ap.add_argument("--cache", type=Path, default=None,
                    help="folder for the Table A2 study points (default: a temporary one)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache or Path(tmp)
        blocks = {
            "studies.md": [("spring_bed", render_spring_bed()),
                           ("table_a2", render_table_a2(table_a2_rows(cache))),
                           ("fig_a5", render_fig_a5())],
            "wall.md": [("wall_sensitivity", render_wall_sensitivity())],
            "calibration.md": [("spring_calibration", render_spring_calibration())],
            "inversion.md": [("linear_gn", render_linear_gn())],
        }
    from endoforce.app.docnumbers import update_page

    return max(update_page(DOCS / doc, dict(items), check=args.check, label=f"docs/{doc}")
               for doc, items in blocks.items())


if __name__ == "__main__":
    raise SystemExit(main())
