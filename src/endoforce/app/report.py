"""One self-contained HTML report (figures embedded) of a run (docs/model.md §10)."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: Headline rows: (summary key, label, unit, paper value or None).
HEADLINE = (
    ("F_A_pN", "Total pulling force F_A", "pN", "2800"),
    ("R_W_nm", "Endocytic width R_W", "nm", "48"),
    ("peak_pull_mpa", "Peak pulling force density", "MPa", "~0.5 (= P0)"),
    ("net_force_residual", "Net-force residual (relative)", "-", "~0"),
    ("delta_nm", "Wall push delta (eq. 13)", "nm", None),
    ("depth_nm", "Invagination depth", "nm", "8.8 (Table A1 mean)"),
    ("F_axial_pN", "Net axial actin force (the wall carries P0)", "pN", None),
    ("beta_per_nm2", "Profile beta", "1/nm^2", "not printed"),
    ("E_A", "Growth fit error E_A (spatial frame)", "-", "0.11 (full magnitude)"),
    ("E_A_reference", "E_A in the reference frame", "-", None),
    ("hole_radius_nm", "Hole radius (g = 0.5), reference R", "nm", None),
    ("hole_radius_spatial_nm", "Hole radius on the membrane (spatial)", "nm", "45-50"),
    ("width_20_80_relative", "20%->80% width / hole radius", "-", "~0.3"),
    ("mu_A_mpa", "Actin shear modulus", "MPa", "0.08"),
    ("iterations", "Inversion iterations", "-", "3 (paper)"),
    ("wall_time_s", "Wall time", "s", None),
)


#: HEADLINE rows of the flat fit's descriptors of g(R), left out after the deep fit.
FLAT_ONLY = ("E_A_reference", "hole_radius_nm", "hole_radius_spatial_nm", "width_20_80_relative")


#: Captions of the figures a run writes, keyed by file stem, with the paper figure they mirror
#: (docs/model.md §10, Files): the full-magnitude fit is the paper's Fig. 9, (a) g and (b) the
#: forces; the linear-strain normalised fit its Fig. 7.
CAPTIONS = {
    "profile": "Fig. 2c analogue: mean membrane profile, Gaussian fit and odd psi(s) polynomial.",
    "coat_force": "Fig. 3 analogue: coat force density f_CGP of each coat variant.",
    "forces": "Fig. 6 analogue: required actin force f_A and its parts; dotted: spring bed.",
    "membrane_force": "Beyond the paper: the membrane with the required actin force along it "
                      "(colour: axial component; arrows: the force vector), docs/model.md §12.",
    "meridian_profile": "Beyond the paper: traced halves by arc length and the fitted mean "
                        "meridian (any depth).",
    "forces_along_s": "Beyond the paper: actin force components, the parts of the balance and "
                      "the tension along the arc length s.",
    "linear_growth_profile": "Fig. 7 analogue: linear-strain growth profile (normalised fit).",
    "linear_growth_force_fit": "Fig. 7 analogue: linear-strain simulated vs required force "
                               "(normalised).",
    "growth_profile": "Fig. 9a analogue: full-magnitude growth profile g(R), nonlinear model.",
    "growth_force_fit": "Fig. 9b analogue: simulated vs required force at full magnitude.",
    "deep_growth_profile": "Beyond the paper: the growth profile g along the arc length s of a "
                           "membrane that is not a graph (the deep fit, bonded face, "
                           "docs/model.md §12.9) and its required and fitted normal force.",
    "growth_fig5": "Fig. 5 analogue: growth G_zz and Cauchy sigma_zz on the deformed network.",
    "growth_added_volume": "Beyond the paper: where the growth makes new network, det G - 1 on "
                           "the reference and deformed body, and the added subunits against "
                           "the paper's count for a whole site.",
    "f_A_mpa_band": "Beyond the paper: f_A(r), median and 5-95% band (bootstrap of the traced "
                    "halves, P0 sampled).",
    "g_lgt_band": "Beyond the paper: growth profile from linear growth theory, 5-95% band.",
    "g_band": "Beyond the paper: fitted growth profile g(R), 5-95% band.",
}


def significant(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures: plain from 0.01 to a million (thousands
    separated), else as 3.18e-4."""
    if x == 0 or not math.isfinite(x):
        return str(x)
    e = math.floor(math.log10(abs(x)))
    if -2 <= e < 6:
        return f"{round(x, digits - 1 - e):,.{max(digits - 1 - e, 0)}f}"
    mantissa = x / 10.0**e
    if round(abs(mantissa), digits - 1) >= 10:  # 9.996e-4 -> 1.00e-3
        mantissa, e = mantissa / 10, e + 1
    return f"{mantissa:.{digits - 1}f}e{e}"


def _value(v: Any, digits: int = 3) -> str:
    if isinstance(v, (list, tuple)):
        return "-".join(significant(float(x), digits) for x in v)
    return significant(float(v), digits)


def discussion_rows(disc: dict[str, Any]) -> list[tuple[str, str, str, str, str, str]]:
    """(step, printed, recomputed from the paper's inputs, the step on the printed numbers,
    follows, unit) of each step of ``estimates.discussion``'s output, for the report and the
    docs (docs/model.md §9)."""
    from endoforce.forces.estimates import DISCUSSION_LABELS, DISCUSSION_PRINTED

    rows = []
    for name, label in DISCUSSION_LABELS.items():
        step = disc.get(name)
        if step is None:
            continue
        digits = DISCUSSION_PRINTED[name][1]
        follows = "yes" if step["follows"] else "no"
        if step.get("follows_in_MPa"):
            follows += " (yes, read in MPa)"
        if "subunits_of_printed" in step:
            follows += f" (the printed length is {step['subunits_of_printed']:.0f} subunits)"
        rows.append((label, _value(step["printed"], digits), _value(step["recomputed"]),
                     _value(step["from_printed"]), follows, step["unit"]))
    return rows


def mass_budget_rows(summary: dict[str, Any]) -> list[tuple[str, str]]:
    """(quantity, value) of the growth fit's mass budget (summary.json's ``growth_added_*``
    keys, docs/model.md §7) and its admissibility as actin (§8), for the report."""
    if "growth_added_volume_nm3" not in summary:
        return []
    lo, hi = summary.get("growth_site_subunits_paper", (5000, 10000))
    ref = summary["growth_reference_subunits"]
    return [
        ("Added network, int (det G - 1) dV", f"{significant(summary['growth_added_volume_nm3'])}"
                                              " nm^3"),
        ("... per body volume", significant(summary["growth_added_volume_ratio"])),
        ("... per hemisphere (2 pi / 3) R_A^3",
         significant(summary["growth_added_volume_ratio_hemisphere"])),
        ("Deformed volume added, int (det F - 1) dV",
         f"{significant(summary['growth_deformed_added_volume_nm3'])} nm^3"),
        (f"Added subunits, at {ref:.0f} in the body",
         f"{summary['growth_added_subunits']:,.0f} (paper: {lo}-{hi} at a whole site)"),
        ("Subunits in the grown network", f"{summary['growth_total_subunits']:,.0f}"),
        *([("Admissible as an actin network (docs/model.md §8)",
            summary["admissibility_reason"])] if summary.get("admissibility_reason") else []),
    ]


def figure_order(paths: Sequence[Path]) -> list[Path]:
    """The run's figures in the paper's order (CAPTIONS), unknown ones last by name."""
    rank = {stem: i for i, stem in enumerate(CAPTIONS)}
    return sorted(paths, key=lambda p: (rank.get(Path(p).stem, len(rank)), Path(p).name))


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return html.escape(str(value))


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    caption = CAPTIONS.get(path.stem, path.stem)
    return (f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(path.stem)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def write_report(summary: dict[str, Any], figures: Sequence[Path], path: str | Path,
                 title: str = "endoforce report") -> Path:
    """Write ``report.html``: headline numbers vs the paper, force per filament against stall
    and buckling forces, the growth fit's mass budget, the paper's Discussion recomputed, the
    figures (embedded as base64 PNG) and every parameter used."""
    path = Path(path)
    # the deep fit's (docs/model.md §12.9) hole radius and widths mean nothing along a pit
    skip = set(FLAT_ONLY) if summary.get("growth_model") == "deep" else set()
    rows = "".join(
        f"<tr><td>{html.escape(label)}</td><td>{_fmt(summary[key])}</td><td>{unit}</td>"
        f"<td>{paper or ''}</td></tr>"
        for key, label, unit, paper in HEADLINE if key in summary and key not in skip)
    est = summary.get("estimates", {})
    est_rows = ""
    if est:
        per = est.get("force_per_filament_pN", {})
        est_rows = "".join(
            f"<tr><td>Force per filament, N = {n}</td><td>{_fmt(v)}</td><td>pN</td></tr>"
            for n, v in per.items())
        est_rows += (
            f"<tr><td>Brownian-ratchet stall force</td>"
            f"<td>{_fmt(est.get('ratchet_stall_force_pN'))}</td><td>pN</td></tr>"
            f"<tr><td>Euler buckling force (63 nm filament)</td>"
            f"<td>{_fmt(est.get('euler_buckling_pN'))}</td><td>pN</td></tr>"
            f"<tr><td>Stokes drag on the invagination</td>"
            f"<td>{_fmt(est.get('stokes_drag_pN'))}</td><td>pN</td></tr>")
        for n, c in est.get("actin_concentration_uM", {}).items():
            pf = est.get("packing_fraction", {}).get(n)
            est_rows += (f"<tr><td>F-actin concentration / packing fraction, N = {n}</td>"
                         f"<td>{_fmt(c)} / {_fmt(pf)}</td><td>uM / -</td></tr>")
        for n, c in est.get("actin_copies_concentration_mM", {}).items():
            pf = est.get("actin_copies_packing_fraction", {}).get(n)
            est_rows += (f"<tr><td>Actin concentration / packing fraction, {n} copies "
                         f"(the paper's count)</td><td>{_fmt(c)} / {_fmt(pf)}</td>"
                         f"<td>mM / -</td></tr>")
    disc = est.get("discussion") if est else None
    disc_html = ""
    if disc:
        cells = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
                        for row in discussion_rows(disc))
        statement = html.escape(disc.get("comparison", {}).get("statement", ""))
        disc_html = (
            "<h2>The paper's Discussion, recomputed</h2><p>Each printed number beside its "
            "recomputation from the paper's inputs, and the step's own arithmetic on the "
            "printed numbers before it (docs/model.md §9).</p><table><tr><th>step</th>"
            "<th>printed</th><th>recomputed</th><th>on the printed inputs</th>"
            f"<th>follows</th><th>unit</th></tr>{cells}</table><p>{statement}</p>")
    budget = mass_budget_rows(summary)
    budget_html = ""
    if budget:
        budget_html = ("<h2>Mass budget of the growth fit</h2><table>" + "".join(
            f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td></tr>" for a, b in budget)
            + "</table>")
    params = summary.get("params", {})
    param_rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>"
                         for k, v in sorted(params.items()))
    figs = "".join(_img(Path(f)) for f in figure_order(figures) if Path(f).exists())
    if not figs:
        figs = "<p>No figures: this run was made without them (<code>--no-figures</code>).</p>"
    bands = summary.get("uncertainty_bands")
    band_html = ""
    if bands:
        source = html.escape(str(summary.get("uncertainty_bands_source", "")))
        band_html = (f"<h2>Uncertainty bands (5-95%)</h2><p>From the bootstrap study in "
                     f"<code>{source}</code> (median [5%, 95%]).</p><table>") + "".join(
            f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>" for k, v in bands.items()
        ) + "</table>"
    doc = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}}
table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px}}
figure{{display:inline-block;margin:0.5em;width:46%}}img{{width:100%}}
figcaption{{font-size:80%;color:#555}}</style></head><body>
<h1>{html.escape(title)}</h1>
<p>Model: Tweten, Bayly &amp; Carlsson, Phys. Rev. E 95, 052414 (2017), computed by endoforce.
Units: nm, MPa (= pN/nm<sup>2</sup>), pN. Sign: f &gt; 0 pushes the membrane toward the wall,
f_A &lt; 0 is actin pulling it into the cell.</p>
<h2>Headline numbers</h2>
<table><tr><th>quantity</th><th>endoforce</th><th>unit</th><th>paper</th></tr>{rows}</table>
<h2>Per-filament force against single-filament limits</h2><table>{est_rows}</table>
{budget_html}
{disc_html}
{band_html}
<h2>Figures</h2>{figs}
<h2>Parameters used</h2><table>{param_rows}</table>
</body></html>
"""
    path.write_text(doc)
    return path
