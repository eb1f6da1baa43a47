"""Regenerate the numbers and the figure of docs/deepnetwork.md (the network around a membrane
of any depth, docs/model.md §12.9), from the code, never typed by hand.

``profiles``
    the growth profile along s fitted to the required normal force at three depths of one
    site (forward shapes under turgor, ``endoforce shape --base contact``, P0 = 0.5 MPa, a
    normal pull over 2000 nm^2) and on the shipped Tomo14 tracing (the wall-free mammalian
    preset, the forces stage's spline meridian): E_A, growth amount, mass, strain, J_e.
``slip``
    the fitted growth of each forward site solved again with a slipping face (the exact slip
    condition, docs/model.md §12.9): how far the face slides, how far it leaves the membrane
    (the weak condition's quadrature error), and the fit error of that state.

Usage::

    .venv/bin/python scripts/deep_network_numbers.py            # rewrite blocks and figure
    .venv/bin/python scripts/deep_network_numbers.py --check    # exit 1 if the page is stale
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "deepnetwork.md"
FIGURE = REPO / "docs" / "figures" / "deep_growth_profiles.png"
TOMO14 = REPO / "tests" / "data" / "actincme" / "Membrane_2018June_Tomo14_Early_Invagination.txt"
#: Depths of the forward shapes (nm) and the membrane area of their normal pull (nm^2).
DEPTHS_NM = (10.0, 40.0, 100.0)
FORCE_AREA_NM2 = 2000.0
#: The wall holds the membrane flat beyond the contact line: the face continues flat that far.
FLAT_EXTENSION_NM = 200.0


def forward_sites() -> list[dict[str, Any]]:
    """The forward shapes under turgor at DEPTHS_NM, each with its required force along s."""
    from endoforce.app.shape_run import ShapeOptions
    from endoforce.forces.balance import solve_balance
    from endoforce.params import Params
    from endoforce.shapes.continuation import continuation

    p = Params()
    problem = ShapeOptions(base="contact", force_area_nm2=FORCE_AREA_NM2,
                           direction="normal").problem(p)
    curve = continuation(problem, list(DEPTHS_NM), control="arclength")
    sites = []
    for d in DEPTHS_NM:
        m = curve.nearest(d).meridian
        f = solve_balance(m, p, wall="none", coat="none").state.f_A_n_mpa
        ext = np.linspace(0.0, FLAT_EXTENSION_NM, 401)[1:]
        # beyond the contact line the membrane lies flat on the wall, which takes any push:
        # the face continues there, the fit compares up to the contact line only
        sites.append({"label": f"forward, {m.depth_nm:.0f} nm", "params": p,
                      "depth": m.depth_nm, "neck": m.neck_radius_nm,
                      "s": np.r_[m.s_nm, m.s_nm[-1] + ext],
                      "r": np.r_[m.r_nm, m.r_nm[-1] + ext],
                      "z": np.r_[m.z_nm, np.full(ext.size, m.z_nm[-1])],
                      "psi": np.r_[m.psi, np.zeros(ext.size)], "f": np.r_[f, np.zeros(ext.size)],
                      "s_max": float(m.s_nm[-1])})
    return sites


def tomo14_site() -> dict[str, Any]:
    from endoforce.forces.stage import required_force
    from endoforce.params import Params

    p = Params.from_toml(REPO / "presets" / "mammalian.toml")
    run = required_force(p, profiles=[TOMO14], voxel_nm=1.0, wall="none", profile_fit="spline")
    m = run.balance.meridian
    return {"label": "Tomo14 (mammalian preset)", "params": p, "depth": m.depth_nm,
            "neck": m.neck_radius_nm,
            "s": m.s_nm, "r": m.r_nm, "z": m.z_nm, "psi": m.psi,
            "f": run.balance.state.f_A_n_mpa, "s_max": None}


def fit(site: dict[str, Any]) -> dict[str, Any]:
    from endoforce.actin.deep_body import DeepOptions
    from endoforce.actin.deep_face import DeepFace
    from endoforce.actin.deep_forward import DeepGrowthModel
    from endoforce.actin.result import GrowthConvergenceError
    from endoforce.inverse.deep import invert_deep
    from endoforce.inverse.forward import GrowthBasis
    from endoforce.inverse.metrics import fit_error

    p = site["params"]
    face = DeepFace.from_meridian(site["s"], site["r"], site["z"], site["psi"], p.R_A)
    res = invert_deep(face, site["s"], site["f"], p, s_max_nm=site["s_max"],
                      options=DeepOptions(face="bonded"))
    s_grid = face.arc_length_at_area_radius(res.r_nm)
    row = {"label": site["label"], "depth": site["depth"], "face": face.length_nm,
           "neck": site["neck"], "start": res.start,
           "iterations": res.iterations,
           "compared": float(s_grid[-1]), "E_A": res.E_A, "status": str(res.status),
           "t": res.t, "subunits": res.budget.added_subunits,
           "volume": res.budget.added_volume_nm3, "strain": res.max_strain,
           "Je": res.min_Je, "seconds": res.elapsed_s, "s_grid": s_grid, "q": res.q,
           "f_target": res.f_target_mpa, "f_sim": res.f_sim_mpa}
    if site["s_max"] is not None:  # the same growth with a slipping face
        slip = DeepGrowthModel(face, p, DeepOptions(face="slip"), r_nm=res.r_nm)
        basis = GrowthBasis.uniform(slip.rho_max_nm, len(res.coeffs))

        def q_fit(rho):
            return basis.evaluate(res.coeffs, rho)
        try:
            state = slip.solve_fixed(q_fit)
        except GrowthConvergenceError as exc:
            row.update(slip_gap=None, slip_failure=str(exc).split(" (")[0])
        else:
            fs = slip.spatial(state.state.u)
            row.update(slip_gap=float(np.abs(fs["gap_nm"]).max()),
                       slip_slide=float(np.abs(fs["s_x_nm"] - fs["s_nm"]).max()),
                       slip_strain=state.max_strain, slip_E_A=fit_error(
                res.r_nm, state.f_sim_mpa, res.f_target_mpa, False))
    print(f"{row['label']}: E_A {row['E_A']:.3f}, {row['seconds']:.0f} s, slip gap "
          f"{row.get('slip_gap')}")
    return row


def starts(site: dict[str, Any]) -> str:
    """The fit of one site from the linear start and from the tanh start alone (same
    iterations): E_A, status, iterations, forward solves (not seconds: a checked page holds
    no timings)."""
    from endoforce.actin.deep_body import DeepOptions
    from endoforce.actin.deep_face import DeepFace
    from endoforce.inverse.deep import DEEP_MAX_ITERATIONS, invert_deep
    from endoforce.inverse.gauss_newton import GaussNewtonOptions
    from endoforce.inverse.inversion import InversionOptions

    p = site["params"]
    face = DeepFace.from_meridian(site["s"], site["r"], site["z"], site["psi"], p.R_A)
    lines = [f"| start ({site['label']}) | E_A | status | iterations | forward solves |",
             "|---|---|---|---|---|"]
    tanh = InversionOptions(start="tanh", n_basis=20, check_reachability=False,
                            gauss_newton=GaussNewtonOptions(
                                max_iterations=DEEP_MAX_ITERATIONS, irls_rounds=0))
    for name, options in (("linear (the default)", None), ("tanh", tanh)):
        res = invert_deep(face, site["s"], site["f"], p, s_max_nm=site["s_max"],
                          options=DeepOptions(face="bonded"), inversion=options)
        lines.append(f"| {name} | {res.E_A:.3f} | {res.status} | {res.iterations} | "
                     f"{res.forward_solves} |")
    return "\n".join(lines)


def render_profiles(rows: list[dict[str, Any]]) -> str:
    lines = ["| site | depth nm | neck nm | face / compared s nm | start | iterations | E_A | "
             "status | max q on it | added subunits (volume nm³) | max strain | min J_e |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        neck = "—" if r["neck"] is None else f"{r['neck']:.1f}"
        lines.append(f"| {r['label']} | {r['depth']:.1f} | {neck} | {r['face']:.0f} / "
                     f"{r['compared']:.0f} | {r['start']} | {r['iterations']} | "
                     f"{r['E_A']:.3f} | {r['status']} | {r['t']:.2f} | "
                     f"{r['subunits']:.0f} ({r['volume']:.3g}) | {r['strain']:.2f} | "
                     f"{r['Je']:.2f} |")
    return "\n".join(lines)


def render_slip(rows: list[dict[str, Any]]) -> str:
    lines = ["| site | largest slide nm | largest gap nm | max strain | E_A with slip |",
             "|---|---|---|---|---|"]
    for r in rows:
        if r.get("slip_gap") is not None:
            lines.append(f"| {r['label']} | {r['slip_slide']:.1f} | {r['slip_gap']:.0e} | "
                         f"{r['slip_strain']:.2f} | {r['slip_E_A']:.3f} |")
        elif "slip_failure" in r:
            lines.append(f"| {r['label']} | no solution: {r['slip_failure']} | — | — | — |")
    return "\n".join(lines)


def draw(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_g, ax_f) = plt.subplots(2, 1, figsize=(7.0, 6.5), sharex=True)
    for r in rows:
        q = np.asarray(r["q"])
        g = (q - q.min()) / (q.max() - q.min()) if q.max() > q.min() else q
        line, = ax_g.plot(r["s_grid"], g, label=f"{r['label']} (E_A {r['E_A']:.2f})")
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
    args = ap.parse_args(argv)
    sites = forward_sites()
    rows = [fit(site) for site in [*sites, tomo14_site()]]
    if not args.check:
        draw(rows, FIGURE)
    return update_page(PAGE, {"profiles": render_profiles(rows), "slip": render_slip(rows),
                              "starts": starts(sites[0])},
                       check=args.check, label="docs/deepnetwork.md")


if __name__ == "__main__":
    raise SystemExit(main())
