"""Regenerate the numbers and the figure of docs/deepnetwork.md (the network around a membrane
of any depth, docs/model.md §12.9), from the code, never typed by hand.

``scaffold`` and ``sites``
    one yeast site continued to DEPTHS_NM under turgor (``endoforce shape --base contact
    --coat area``, P0 = 0.5 MPa, a normal pull over FORCE_AREA_NM2 of membrane) whose tube is
    held open by a rigid scaffold: the coat along area over the whole invagination
    (s0 = SCAFFOLD_S0_NM), without a preferred curvature (H0 = 0), its modulus the one whose
    long tube under turgor has radius TUBE_RADIUS_NM (the closed form of docs/model.md §12.8,
    ``shapes.problem.tube_rigidity_pn_nm``); its neck, contact radius, membrane area, F_A and
    peak pull at each depth.
``profiles``
    the growth profile along s fitted to the required normal force (the forces stage with the
    site's coat, wall-free: the shape ends at the contact line) of each depth, bonded face, and
    on the shipped Tomo14 tracing (the wall-free mammalian preset, the forces stage's spline
    meridian): E_A, growth amount, mass, strain, J_e, admissibility, the fit's seconds.
``slip``
    the same fits with a slipping face (the exact slip condition, docs/model.md §12.9): E_A,
    status, strain, mass, how far the face slides and leaves the membrane.
``starts``
    the 10 nm site's fit from the linear start (the default) and from the tanh start alone.

The site's fits take half a minute each, minutes together, so they are stored in STORE, one
JSON file each keyed by its inputs (the parameters, the face condition and the site's rounded
numbers), like ``scripts/turgor_network_numbers.py``'s variants: ``--check`` solves the
shapes and the forces again and reads the fits (failing when an input changed); without
``--check`` a fit whose inputs changed is fitted again (``--refit``: every fit). Tomo14's fit
(seconds) runs every time, ``--check`` too.

Usage::

    .venv/bin/python scripts/deep_network_numbers.py            # rewrite blocks and figure
    .venv/bin/python scripts/deep_network_numbers.py --check    # exit 1 if the page is stale
"""

from __future__ import annotations

import argparse
import hashlib
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "deepnetwork.md"
FIGURE = REPO / "docs" / "figures" / "deep_growth_profiles.png"
TOMO14 = REPO / "tests" / "data" / "actincme" / "Membrane_2018June_Tomo14_Early_Invagination.txt"
STORE = REPO / "benchmarks" / "deep_network"
#: Bumped when what a stored fit holds, or how it is made, changes.
CACHE_VERSION = 2
#: Depths of the site (nm) and the membrane area of its normal pull (nm^2).
DEPTHS_NM = (10.0, 40.0, 100.0)
FORCE_AREA_NM2 = 2000.0
#: Continuation targets up to the deepest shape, nm (the closed loop's, ``app.turgor_loop``).
TARGETS_NM = (5.0, 10.0, 20.0, 30.0, 40.0, 60.0, 80.0, 100.0)
#: The scaffold: the radius of its long tube under turgor (nm; docs/deepnetwork.md, "The
#: site") and the coat's extent along area, s0 (nm), wide enough that the coat is at
#: COAT_COVER of its full modulus at every shape's contact line (checked in
#: :func:`forward_sites`).
TUBE_RADIUS_NM = 15.0
SCAFFOLD_S0_NM = 100.0
COAT_COVER = 0.9
#: The wall holds the membrane flat beyond the contact line: the face continues flat that far.
FLAT_EXTENSION_NM = 200.0


def site_params() -> Any:
    """The baseline with the scaffold's coat: H0 = 0, s0 = SCAFFOLD_S0_NM and kappa_CGP such
    that kappa_B + kappa_CGP is the modulus of a tube of TUBE_RADIUS_NM under the baseline's
    P0 and sigma (docs/model.md §12.8)."""
    from endoforce.params import Params
    from endoforce.shapes.problem import tube_rigidity_pn_nm

    p = Params()
    kappa = tube_rigidity_pn_nm(TUBE_RADIUS_NM, p.sigma, p.P0)
    return replace(p, kappa_CGP=kappa - p.kappa_B, H0=0.0, s0=SCAFFOLD_S0_NM)


def forward_sites() -> list[dict[str, Any]]:
    """The site at DEPTHS_NM, each with its required force along s (the forces stage with the
    site's coat along area, wall-free) and its face continued flat on the wall."""
    from endoforce.app.shape_run import ShapeOptions
    from endoforce.forces.balance import solve_balance
    from endoforce.forces.coat import coat_fields
    from endoforce.shapes.continuation import continuation

    p = site_params()
    problem = ShapeOptions(base="contact", force_area_nm2=FORCE_AREA_NM2, direction="normal",
                           coat="area").problem(p)
    curve = continuation(problem, list(TARGETS_NM), control="arclength")
    if str(curve.status) != "converged":
        raise SystemExit(f"the site's forward curve did not converge: {curve.message}")
    sites = []
    for d in DEPTHS_NM:
        sol = curve.nearest(d)
        m = sol.meridian
        cover = coat_fields(m, p, "area").kappa_i_pn_nm[-1] / p.kappa_CGP
        if not cover >= COAT_COVER:
            raise SystemExit(f"the scaffold (s0 = {p.s0:g} nm) does not cover the "
                             f"{m.depth_nm:.0f} nm shape: {cover:.2f} of its modulus at the "
                             "contact line")
        b = solve_balance(m, p, wall="none", coat="full", coat_along="area")
        f = b.state.f_A_n_mpa
        ext = np.linspace(0.0, FLAT_EXTENSION_NM, 401)[1:]
        # beyond the contact line the membrane lies flat on the wall, which takes any push:
        # the face continues there, the fit compares up to the contact line only
        sites.append({"label": f"scaffold, {m.depth_nm:.0f} nm", "name": f"site_{d:g}nm",
                      "params": p, "cover": float(cover), "depth": m.depth_nm,
                      "neck": m.neck_radius_nm,
                      "contact": sol.contact_radius_nm, "area": float(m.area_nm2[-1]),
                      "F_A": b.F_A_pN, "pull": float(-f.min()),
                      "s": np.r_[m.s_nm, m.s_nm[-1] + ext],
                      "r": np.r_[m.r_nm, m.r_nm[-1] + ext],
                      "z": np.r_[m.z_nm, np.full(ext.size, m.z_nm[-1])],
                      "psi": np.r_[m.psi, np.zeros(ext.size)], "f": np.r_[f, np.zeros(ext.size)],
                      "s_max": float(m.s_nm[-1])})
        print(f"{sites[-1]['label']}: neck {m.neck_radius_nm}, contact "
              f"{sol.contact_radius_nm:.1f} nm, F_A {b.F_A_pN:.0f} pN, coat {cover:.2f}")
    return sites


def tomo14_site() -> dict[str, Any]:
    from endoforce.forces.stage import required_force
    from endoforce.params import Params

    p = Params.from_toml(REPO / "presets" / "mammalian.toml")
    run = required_force(p, profiles=[TOMO14], voxel_nm=1.0, wall="none", profile_fit="spline")
    m = run.balance.meridian
    f = run.balance.state.f_A_n_mpa
    return {"label": "Tomo14 (mammalian preset)", "name": "tomo14", "params": p, "live": True,
            "depth": m.depth_nm, "neck": m.neck_radius_nm, "F_A": run.balance.F_A_pN,
            "pull": float(-f.min()), "s": m.s_nm, "r": m.r_nm, "z": m.z_nm, "psi": m.psi,
            "f": f, "s_max": None, "source": hashlib.sha256(TOMO14.read_bytes()).hexdigest()}


def _key(site: dict[str, Any], face: str, start: str) -> str:
    """A fit's inputs as a stable key: the parameters, the face and the start, and the site's
    numbers rounded as the tables print them (a stored fit survives a rounding-level change of
    the forward solve, not a change of the site)."""
    numbers = [round(float(site[k]), 2) for k in ("depth", "F_A", "pull")]
    numbers += [None if site["neck"] is None else round(float(site["neck"]), 2),
                None if site["s_max"] is None else round(site["s_max"], 2),
                round(float(site["s"][-1]), 2), site.get("source")]
    text = json.dumps([CACHE_VERSION, site["params"].to_dict(), face, start, numbers],
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _fit(site: dict[str, Any], face_condition: str, start: str) -> dict[str, Any]:
    """The deep fit of ``site`` (plain numbers): the default starts, or the tanh start alone;
    a fit whose every start fails to solve is "no solution" with the reason."""
    from endoforce.actin.deep_body import DeepOptions
    from endoforce.actin.deep_face import DeepFace
    from endoforce.inverse.deep import (
        DEEP_MAX_FAILED_ITERATIONS,
        DEEP_MAX_ITERATIONS,
        invert_deep,
    )
    from endoforce.inverse.forward import ForwardFailure
    from endoforce.inverse.gauss_newton import GaussNewtonOptions
    from endoforce.inverse.inversion import InversionOptions

    p = site["params"]
    face = DeepFace.from_meridian(site["s"], site["r"], site["z"], site["psi"], p.R_A)
    inversion = None if start == "default" else InversionOptions(
        start="tanh", n_basis=20, check_reachability=False,
        gauss_newton=GaussNewtonOptions(max_iterations=DEEP_MAX_ITERATIONS, irls_rounds=0,
                                        max_failed_iterations=DEEP_MAX_FAILED_ITERATIONS))
    try:
        res = invert_deep(face, site["s"], site["f"], p, s_max_nm=site["s_max"],
                          options=DeepOptions(face=face_condition), inversion=inversion)
    except ForwardFailure as exc:
        return {"status": "no solution", "message": str(exc).split(" (")[0],
                "face": face.length_nm}
    s_grid = face.arc_length_at_area_radius(res.r_nm)
    adm = res.admissibility
    rec = {"status": str(res.status), "E_A": res.E_A, "start": res.start,
           "live": site.get("live", False),
           "iterations": res.iterations, "forward_solves": res.forward_solves, "t": res.t,
           "subunits": res.budget.added_subunits, "volume": res.budget.added_volume_nm3,
           "strain": res.max_strain, "Je": res.min_Je, "seconds": res.elapsed_s,
           "face": face.length_nm, "compared": float(s_grid[-1]), "message": res.message,
           "admissible": None if adm is None else bool(adm.admissible),
           "failed": [] if adm is None else list(adm.failed),
           "s_grid": s_grid.tolist(), "q": np.asarray(res.q).tolist(),
           "f_target": np.asarray(res.f_target_mpa).tolist(),
           "f_sim": np.asarray(res.f_sim_mpa).tolist()}
    if face_condition == "slip":
        rec.update(_slide(face, p, res))
    return rec


def _slide(face: Any, p: Any, res: Any) -> dict[str, Any]:
    """How far the fitted slipping face slides along the membrane and leaves it (the weak
    condition's quadrature error), from the fitted growth solved again."""
    from endoforce.actin.deep_body import DeepOptions
    from endoforce.actin.deep_forward import DeepGrowthModel
    from endoforce.actin.result import GrowthConvergenceError
    from endoforce.inverse.forward import GrowthBasis

    model = DeepGrowthModel(face, p, DeepOptions(face="slip"), r_nm=res.r_nm)
    basis = GrowthBasis.uniform(model.rho_max_nm, len(res.coeffs))
    try:
        state = model.solve_fixed(lambda rho: basis.evaluate(res.coeffs, rho))
    except GrowthConvergenceError:
        return {"gap": None, "slide": None}
    fs = model.spatial(state.state.u)
    return {"gap": float(np.abs(fs["gap_nm"]).max()),
            "slide": float(np.abs(fs["s_x_nm"] - fs["s_nm"]).max())}


def stored_fit(site: dict[str, Any], face: str = "bonded", start: str = "default", *,
               refit: bool) -> dict[str, Any]:
    """The fit of ``site`` from STORE when it holds these inputs; else fitted and stored, or,
    without ``refit``, an error naming the file."""
    from endoforce.app.docnumbers import stored_result

    path = STORE / f"{site['name']}_{face}{'' if start == 'default' else '_' + start}.json"
    return stored_result(path, _key(site, face, start), lambda: _fit_logged(site, face, start),
                         refit=refit, script="scripts/deep_network_numbers.py")


def _fit_logged(site: dict[str, Any], face: str, start: str) -> dict[str, Any]:
    fit = _fit(site, face, start)
    print(f"{site['name']} {face}: {fit['status']}, E_A {fit.get('E_A')}, "
          f"{fit.get('seconds', 0):.0f} s")
    return fit


def render_scaffold(sites: list[dict[str, Any]]) -> str:
    """The closed-form tube radii under the site's turgor and the scaffold's numbers."""
    from endoforce.params import KBT_PN_NM, Params
    from endoforce.shapes.problem import tube_radius_nm

    p, base = sites[0]["params"], Params()
    kappa, kappa_coat = p.kappa_B + p.kappa_CGP, base.kappa_B + base.kappa_CGP
    return "\n".join([
        f"- a long tube under P0 = {p.P0:g} MPa and σ = {p.sigma:g} pN/nm: of the bare bilayer "
        f"(κ_B = {p.kappa_B:.1f} pN·nm) radius {tube_radius_nm(p.kappa_B, p.sigma, p.P0):.1f} "
        f"nm, of the baseline coat (κ = {kappa_coat:.0f} pN·nm) "
        f"{tube_radius_nm(kappa_coat, p.sigma, p.P0):.1f} nm;",
        f"- the scaffold: κ = {kappa:.0f} pN·nm ({kappa / KBT_PN_NM:.0f} k_BT, "
        f"{kappa / kappa_coat:.1f} times the baseline coat's; κ_CGP = {p.kappa_CGP:.0f}), whose "
        f"tube has radius {tube_radius_nm(kappa, p.sigma, p.P0):.1f} nm; H0 = {p.H0:g}; along "
        f"area with s0 = {p.s0:g} nm (γ = {p.gamma:g}/nm), at least {COAT_COVER:g} of its "
        "modulus at every shape's contact line (the sites' table);",
        f"- the pull: along n, Gaussian in membrane area over {FORCE_AREA_NM2:.0f} nm² (its "
        f"1/e radius on a flat face {np.sqrt(FORCE_AREA_NM2 / np.pi):.1f} nm)."])


def render_sites(sites: list[dict[str, Any]]) -> str:
    lines = ["| site | depth nm | neck nm | contact radius nm | membrane area to the contact "
             "line nm² | coat's modulus there / κ_CGP | F_A pN | peak pull MPa | peak pull / μ_A |",
             "|---" * 9 + "|"]
    for s in sites:
        neck = "— (no neck)" if s["neck"] is None else f"{s['neck']:.1f}"
        lines.append(f"| {s['label']} | {s['depth']:.1f} | {neck} | {s['contact']:.1f} | "
                     f"{s['area']:.0f} | {s['cover']:.2f} | {s['F_A']:.0f} | {s['pull']:.2f} | "
                     f"{s['pull'] / s['params'].mu_A:.1f} |")
    return "\n".join(lines)


def _admissible(fit: dict[str, Any]) -> str:
    if fit.get("admissible") is None:
        return "—"
    return "yes" if fit["admissible"] else f"no ({', '.join(fit['failed'])})"


def _seconds(fit: dict[str, Any]) -> str:
    """A stored fit's seconds; a fit run on every call (Tomo14's) has none on the page."""
    return "—" if fit.get("live") else f"{fit['seconds']:.0f}"


def render_profiles(sites: list[dict[str, Any]], fits: list[dict[str, Any]]) -> str:
    lines = ["| site | depth nm | neck nm | face / compared s nm | start | iterations | E_A | "
             "status | max q on it | added subunits (volume nm³) | max strain | min J_e | "
             "admissible (fails) | fit s |", "|---" * 14 + "|"]
    for s, r in zip(sites, fits, strict=True):
        neck = "—" if s["neck"] is None else f"{s['neck']:.1f}"
        if r["status"] == "no solution":
            lines.append(f"| {s['label']} | {s['depth']:.1f} | {neck} | {r['face']:.0f} / — | "
                         f"— | — | — | no solution: {r['message']} | — | — | — | — | — | — |")
            continue
        lines.append(f"| {s['label']} | {s['depth']:.1f} | {neck} | {r['face']:.0f} / "
                     f"{r['compared']:.0f} | {r['start']} | {r['iterations']} | "
                     f"{r['E_A']:.3f} | {r['status']} | {r['t']:.2f} | "
                     f"{r['subunits']:.0f} ({r['volume']:.3g}) | {r['strain']:.2f} | "
                     f"{r['Je']:.2f} | {_admissible(r)} | {_seconds(r)} |")
    return "\n".join(lines)


def render_slip(sites: list[dict[str, Any]], fits: list[dict[str, Any]]) -> str:
    lines = ["| site | status | E_A | iterations | max strain | added subunits | admissible "
             "(fails) | largest slide nm | largest gap nm | fit s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for s, r in zip(sites, fits, strict=True):
        if r["status"] == "no solution":
            lines.append(f"| {s['label']} | no solution: {r['message']} | — | — | — | — | — | "
                         "— | — | — |")
            continue
        slide = "—" if r.get("slide") is None else f"{r['slide']:.1f}"
        gap = "—" if r.get("gap") is None else f"{r['gap']:.0e}"
        lines.append(f"| {s['label']} | {r['status']} | {r['E_A']:.3f} | {r['iterations']} | "
                     f"{r['strain']:.2f} | {r['subunits']:.0f} | {_admissible(r)} | {slide} | "
                     f"{gap} | {r['seconds']:.0f} |")
    return "\n".join(lines)


def render_starts(site: dict[str, Any], default: dict[str, Any], tanh: dict[str, Any]) -> str:
    """The fit of one site from its default start and from the tanh start alone (same
    iterations): E_A, status, iterations, forward solves."""
    lines = [f"| start ({site['label']}) | E_A | status | iterations | forward solves |",
             "|---|---|---|---|---|"]
    kept = default.get("start", "—")
    for name, r in ((f"the default (linear, then tanh; kept: {kept})", default), ("tanh", tanh)):
        if r["status"] == "no solution":
            lines.append(f"| {name} | — | no solution: {r['message']} | — | — |")
        else:
            lines.append(f"| {name} | {r['E_A']:.3f} | {r['status']} | {r['iterations']} | "
                         f"{r['forward_solves']} |")
    return "\n".join(lines)


def _range(values: list[float], fmt: str) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:{fmt}}" if f"{lo:{fmt}}" == f"{hi:{fmt}}" else f"{lo:{fmt}}-{hi:{fmt}}"


def render_verdict(sites: list[dict[str, Any]], bonded: list[dict[str, Any]],
                   slip: list[dict[str, Any]]) -> str:
    """What the site's fits say, from the tables' numbers (docs/model.md §8's limits)."""
    from endoforce.actin.admissibility import AdmissibilityLimits

    lim = AdmissibilityLimits()
    necks = [s["neck"] for s in sites if s["neck"] is not None]
    fits = [r for r in [*bonded[:len(sites)], *slip] if r["status"] != "no solution"]
    converged = [r for r in fits if r["status"] == "converged"]
    admissible = [r for r in fits if r.get("admissible")]
    ratios = [s["pull"] / s["params"].mu_A for s in sites]
    lines = [f"- The tube stays open: of the {len(sites)} depths, {len(necks)} "
             f"{'has' if len(necks) == 1 else 'have'} a neck, the narrowest {min(necks):.1f} nm "
             "(the others none: their radius never narrows behind its widest point)."
             if necks else "- No shape of the site has a neck.",
             f"- The pull peaks at {_range([s['pull'] for s in sites], '.2f')} MPa, "
             f"{_range(ratios, '.0f')} times μ_A = {sites[0]['params'].mu_A * 1e3:.0f} kPa; F_A "
             f"is {_range([s['F_A'] for s in sites], '.0f')} pN.",
             f"- Of the site's {len(bonded[:len(sites)]) + len(slip)} fits (bonded and "
             f"slipping), {len(fits)} have a solution, {len(converged)} converged and "
             f"{len(admissible)} {'is' if len(admissible) == 1 else 'are'} admissible."]
    if fits:
        lines.append(f"- Their strains are {_range([r['strain'] for r in fits], '.1f')} against "
                     f"the strain limit {lim.max_strain:.2f} (rupture shear "
                     f"{lim.rupture_shear_strain:g}), their added subunits "
                     f"{_range([r['subunits'] for r in fits], ',.0f')} against the "
                     f"{lim.max_site_subunits:,.0f} of a whole site.")
    return "\n".join(lines)


def draw(sites: list[dict[str, Any]], fits: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_g, ax_f) = plt.subplots(2, 1, figsize=(7.0, 6.5), sharex=True)
    for s, r in zip(sites, fits, strict=True):
        if r["status"] == "no solution":
            continue
        q = np.asarray(r["q"])
        g = (q - q.min()) / (q.max() - q.min()) if q.max() > q.min() else q
        line, = ax_g.plot(r["s_grid"], g, label=f"{s['label']} (E_A {r['E_A']:.2f}, "
                                                f"{r['status']})")
        ax_f.plot(r["s_grid"], r["f_target"], color=line.get_color(), lw=1.0)
        ax_f.plot(r["s_grid"], r["f_sim"], color=line.get_color(), ls="--", lw=1.0)
    ax_g.set_ylabel("growth profile g (normalised q)")
    ax_g.legend(fontsize=8)
    ax_f.set_xlabel("arc length s from the pole (nm)")
    ax_f.set_ylabel("normal force (MPa): required —, fit --")
    fig.suptitle("Growth along the membrane against depth (bonded face, docs/model.md §12.9)",
                 fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


def main(argv: list[str] | None = None) -> int:
    from endoforce.app.docnumbers import update_page

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    ap.add_argument("--refit", action="store_true", help="fit every stored fit again")
    args = ap.parse_args(argv)
    if args.refit:
        for old in STORE.glob("*.json"):
            old.unlink()
    sites = forward_sites()
    every = [*sites, tomo14_site()]
    refit = not args.check
    # Tomo14's fit (the quick one) runs every time, --check too: the check exercises the fit
    bonded = [*(stored_fit(s, refit=refit) for s in sites), _fit(every[-1], "bonded", "default")]
    slip = [stored_fit(s, "slip", refit=refit) for s in sites]
    tanh = stored_fit(sites[0], start="tanh", refit=refit)
    if not args.check:
        draw(every, bonded, FIGURE)
    return update_page(PAGE, {"scaffold": render_scaffold(sites), "sites": render_sites(sites),
                              "profiles": render_profiles(every, bonded),
                              "slip": render_slip(sites, slip),
                              "verdict": render_verdict(sites, bonded, slip),
                              "starts": render_starts(sites[0], bonded[0], tanh)},
                       check=args.check, label="docs/deepnetwork.md")


if __name__ == "__main__":
    raise SystemExit(main())
