"""Regenerate the growth-frame numbers of docs/referee.md (never typed by hand; issue 24 item 3).

The baseline full-magnitude Gauss-Newton fit (the referee's checks' settings,
``benchmarks/referee_checks.fit``: serial FE, slip face) in the two growth frames of
docs/model.md §7 "Frames": ``material`` (the paper's, g of the reference radius R) and
``membrane`` (g of the membrane position x = R + u_r(R, 0): growth where the nucleators are);
then each fit's profile regrown from t = 0 in the other frame (the same g, read on the other
coordinate). Rewrites the blocks ``growth_frame`` and ``growth_frame_finding``.

Usage::

    .venv/bin/python scripts/frame_numbers.py             # rewrite the blocks
    .venv/bin/python scripts/frame_numbers.py --check     # exit 1 if the doc is stale
    .venv/bin/python scripts/frame_numbers.py --cache benchmarks/out/frame   # reuse results

No timings in the doc (``--check`` would fail on every machine): the JSON keeps them
(``elapsed_s``), and the script prints them (benchmarks/RESULTS.md, "Growth frame").
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "referee.md"
CHECKS = REPO / "benchmarks" / "referee_checks.py"
FRAMES = ("material", "membrane")
#: the two fits count as one state when their growth differs by less than this (relative L2)
SAME_STATE = 0.05


def load_checks() -> Any:
    spec = importlib.util.spec_from_file_location("referee_checks", CHECKS)
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def _holes(ev: Any, frame: str) -> dict[str, float]:
    """Hole radius (g = 0.5) on the membrane and in the material of a state whose q_on_r is
    read in ``frame``, g normalised over the membrane the network covers (docs/model.md §8)."""
    from endoforce.inverse.metrics import hole_radius

    r, q = ev.r_nm, ev.q_on_r
    covered = r <= ev.face_x_nm[-1] if frame == "membrane" else np.ones_like(r, dtype=bool)
    lo, hi = float(q[covered].min()), float(q[covered].max())
    h = hole_radius(r, (q - lo) / (hi - lo))
    if frame == "membrane":
        return {"hole_x_nm": h, "hole_R_nm": float(ev.material_position(np.array([h]))[0])}
    return {"hole_R_nm": h, "hole_x_nm": float(ev.spatial_position(np.array([h]))[0])}


def _state(ev: Any, r: np.ndarray, f_A: np.ndarray, frame: str, R_A: float) -> dict[str, Any]:
    from endoforce.actin.budget import mass_budget
    from endoforce.inverse.metrics import fit_error

    b = mass_budget(ev, R_A)
    return {"E_A": fit_error(r, ev.f_sim_mpa, f_A, False),
            "E_A_reference": fit_error(r, ev.f_sim_ref_mpa, f_A, False),
            **_holes(ev, frame), "max_strain": float(ev.max_strain),
            "min_Je": float(ev.min_Je), "edge_x_nm": float(ev.face_x_nm[-1]),
            "added_volume_ratio": float(b.added_volume_ratio),
            "added_subunits": float(b.added_subunits),
            "exceeds_site": bool(b.exceeds_site_count), "converged": bool(ev.converged)}


def check_frames() -> dict[str, Any]:
    """Both fits, and each fit's g regrown in the other frame (plain JSON data)."""
    from endoforce.actin.options import Stop
    from endoforce.inverse.forward import GrowthBasis

    checks = load_checks()
    b = checks._forces()
    R_A = b.params.R_A
    out: dict[str, Any] = {}
    fits = {}
    for frame in FRAMES:
        res, model = checks.fit(growth=dataclasses.replace(checks.SERIAL, growth_frame=frame))
        fits[frame] = (res, model)
        s = res.summary()
        out[frame] = {**_state(res.fit, b.r_nm, b.f_A_mpa, frame, R_A),
                      "t": float(res.t), "width_20_80_spatial_nm": s["width_20_80_spatial_nm"],
                      "reachable": s["reachable"], "status": s["status"],
                      "iterations": s["iterations"], "forward_solves": s["forward_solves"],
                      "elapsed_s": s["elapsed_s"], "summary_E_A": s["E_A"],
                      "summary_hole_radius_nm": s["hole_radius_nm"],
                      "summary_hole_radius_spatial_nm": s["hole_radius_spatial_nm"]}
    out["state_difference"] = _state_difference(fits["material"], fits["membrane"], b)
    for frame, other in zip(FRAMES, FRAMES[::-1], strict=True):
        res = fits[frame][0]
        basis = GrowthBasis.uniform(R_A, len(res.coeffs))
        try:
            def g(R: np.ndarray, c: Any = res.coeffs, t: float = res.t,
                  basis: Any = basis) -> np.ndarray:
                return basis.evaluate(c, R) / t
            ev = fits[other][1].model.solve(g, Stop(t=res.t), b.r_nm, network=False)
            out[f"{frame}_in_{other}"] = {**_state(ev, b.r_nm, b.f_A_mpa, other, R_A),
                                          "t": float(res.t)}
        except Exception as exc:  # a failed regrowth is a result of the check
            last = getattr(exc, "last_result", None)
            out[f"{frame}_in_{other}"] = {"error": str(exc), **({} if last is None else {
                "last_t": float(last.t), "last_min_Je": float(last.min_Je)})}
    return out


def _state_difference(material: Any, membrane: Any, b: Any) -> dict[str, float]:
    """How far apart the two fitted states are: the growth their material points end with,
    q exp(-Z^2/Z_p^2) at the integration points (L2 with the added volume's weights, relative),
    and their tractions on the membrane (L1 with 2 pi x dx, relative to f_A's)."""
    from endoforce.actin.budget import growth_depth_factor
    from endoforce.inverse.metrics import fit_error

    body, other = material[1].model.body, membrane[1].model.body
    if not (np.array_equal(body.R_ip, other.R_ip) and np.array_equal(body.Z_ip, other.Z_ip)):
        raise RuntimeError("the two fits' integration points differ")
    w = body.disc.weight * growth_depth_factor(body.Z_ip, b.params.Z_p)
    q_mat, q_mem = material[0].fit.state.q, membrane[0].fit.state.q
    dq = float(np.sqrt(w @ (q_mem - q_mat) ** 2 / (w @ q_mat ** 2)))
    df = fit_error(b.r_nm, membrane[0].f_sim_mpa - material[0].f_sim_mpa + b.f_A_mpa,
                   b.f_A_mpa, False)
    return {"growth_rel_l2": dq, "traction_rel_l1": df}


def run_check(cache: Path) -> dict[str, Any]:
    path = cache / "growth_frame.json"
    if path.exists():
        return json.loads(path.read_text())
    cache.mkdir(parents=True, exist_ok=True)
    res = check_frames()
    path.write_text(json.dumps(res, indent=1))
    return res


def _row(name: str, r: dict[str, Any], fitted: bool) -> str:
    if "error" in r:
        return f"| {name} | {_failed(r)} |" + " |" * 12
    status = (f"{r['status']}, {r['iterations']} iterations, reachable: "
              f"{'yes' if r['reachable'] else 'no'}" if fitted
              else f"regrown, {'converged' if r['converged'] else 'not converged'}")
    above = "yes" if r["exceeds_site"] else "no"
    return (f"| {name} | {r['E_A']:.4f} | {r['E_A_reference']:.3f} | {r['hole_x_nm']:.1f} nm | "
            f"{r['hole_R_nm']:.1f} nm | {r['hole_R_nm'] - r['hole_x_nm']:.1f} nm | "
            f"{r['t']:.2f} | {r['max_strain']:.2f} | {r['min_Je']:.2f} | "
            f"{r['edge_x_nm']:.1f} nm | {r['added_volume_ratio']:.3f} | "
            f"{r['added_subunits']:,.0f} | {above} | {status} |")


def render_table(res: dict[str, Any]) -> str:
    lines = ["| growth frame | E_A | E_A (reference) | hole x (membrane) | hole R (material) | "
             "slide R - x | t | max strain | min J_e | edge x(R_A) | added volume / body | "
             "added subunits (6000 in the body) | above 10000? | fit |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
             _row("material (the paper's; fitted)", res["material"], True),
             _row("membrane (fitted)", res["membrane"], True),
             _row("the material fit's g read on the membrane", res["material_in_membrane"],
                  False),
             _row("the membrane fit's g read on the material", res["membrane_in_material"],
                  False)]
    return "\n".join(lines)


def _failed(r: dict[str, Any]) -> str:
    where = (f"; the last converged state: t = {r['last_t']:.2f}, min J_e = "
             f"{r['last_min_Je']:.2f}" if "last_t" in r else "")
    return f"regrowth failed ({r['error']}{where})"


def _cross(r: dict[str, Any]) -> str:
    if "error" in r:
        return f"cannot be grown to the fit's t: its {_failed(r)}"
    return f"gives E_A = {r['E_A']:.3f}"


def render_finding(res: dict[str, Any]) -> str:
    m, n, d = res["material"], res["membrane"], res["state_difference"]
    same = "the same state" if d["growth_rel_l2"] < SAME_STATE else "another state"
    return (f"- **Growth frame.** Written on the membrane (where the nucleators are) instead of "
            f"on the material point, the fit reaches {same}: the growth its material points "
            f"end with differs from the material-frame fit's by {d['growth_rel_l2']:.1%} (L2, "
            f"weighted as the added volume) and its traction by {d['traction_rel_l1']:.1%} of "
            f"f_A (L1). The hole radius is {n['hole_x_nm']:.1f} nm on the membrane (material "
            f"frame: {m['hole_x_nm']:.1f} nm) and {n['hole_R_nm']:.1f} nm in the material "
            f"({m['hole_R_nm']:.1f} nm); E_A {n['E_A']:.4f} ({m['E_A']:.4f}), max strain "
            f"{n['max_strain']:.2f} ({m['max_strain']:.2f}), added subunits "
            f"{n['added_subunits']:,.0f} ({m['added_subunits']:,.0f}). The elastic state is "
            f"set by the growth the material points end with, not by the path to it, so the "
            f"frame decides which function g describes the growth the force requires, not the "
            f"growth itself. Read in the other frame, the same g is another growth: the "
            f"material fit's g on the membrane {_cross(res['material_in_membrane'])}, the "
            f"membrane fit's g on the material points {_cross(res['membrane_in_material'])}.")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the doc is stale")
    ap.add_argument("--cache", type=Path, default=None,
                    help="folder of the check's JSON (default: a temporary one)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        res = run_check(args.cache or Path(tmp))
    for frame in FRAMES:
        r = res[frame]
        print(f"{frame}: fit {r['elapsed_s']:.1f} s, {r['forward_solves']} forward solves, "
              f"{r['iterations']} iterations, E_A {r['E_A']:.4f}")
    from endoforce.app.docnumbers import update_page

    return update_page(DOC, {"growth_frame": render_table(res),
                             "growth_frame_finding": render_finding(res)},
                       check=args.check, label="docs/referee.md")


if __name__ == "__main__":
    raise SystemExit(main())
