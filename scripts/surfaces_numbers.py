"""Regenerate the numbers docs/surfaces.md quotes on the scatter of 3-D inputs (docs/model.md
§12.1 "3-D inputs"), from the code, never typed by hand.

docs/surfaces.md holds a generated block between ``<!-- numbers:NAME -->`` and
``<!-- /numbers:NAME -->``:

``scatter``
    the default U-shaped pit (depth 100 nm, radius 20 nm, far field to 150 nm), tilted by 25°,
    meshed (64 azimuths) round, squashed across its axis (20 x 26 and 20 x 40 nm), with
    Gaussian vertex noise, and voxelised (2 nm voxels, a 4 nm sheet) as its mid-surface and as
    its voxel centres; for each: the spread of each 45° sector's points about that sector's
    curve (the scatter first taken, which grows with the ellipticity), the points' own scatter
    about the surface (``surface_fit.surface_scatter_nm``, the yardstick next taken), the
    points per bin of the sectors' curves (``surface_fit.points_per_bin``) and the curves'
    scatter, the points' over its square root (the yardstick now), the asymmetry
    (``surface_fit.invagination_asymmetry_nm``: every sector's curve against every other, over
    the invagination), the status and the quality flags of the fit, the flags with the points'
    scatter as the yardstick; and the axis fit's own rms over the whole surface (the asymmetry
    first taken, which missed the mild ellipse). The 20 x 26 nm mesh is also given 0.5 and 1 nm
    of vertex noise.
``crop``
    the round and the 20 x 26 nm meshes cropped at 100, 150 and 300 nm from the axis: the
    asymmetry and the axis fit's whole-surface rms (which the far field dilutes).
``forces``
    the wall-free bare membrane (sigma 0.02 pN/nm, no turgor) on the round pit (clean, with
    0.5 and 1 nm vertex noise, the mask's mid-surface and voxel centres) and on the forward
    tube pulled by an actin load on 2000 nm^2 (clean, 0.5 and 1 nm noise): the weight the
    sectors' cross-validation chose (log10 over the data/penalty scale) and its F_A, F_axial;
    the weight chosen for the forces (``meridian.force_smoothing``) and its F_A, F_axial,
    F_axial_res; the forces' status (with ``force_smoothing.smoothing_spread``).

Usage::

    .venv/bin/python scripts/surfaces_numbers.py            # rewrite the block
    .venv/bin/python scripts/surfaces_numbers.py --check    # exit 1 if the page is stale
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "surfaces.md"
#: Crops of the meshes of the ``crop`` block: the far field out to this radius, nm.
CROPS_NM = (100.0, 150.0, 300.0)


def _bare():
    from endoforce.params import Params

    return Params(sigma=0.02, P0=0.0, kappa_CGP=0.0)


#: The ``forces`` block's membrane (docs/anydepth.md's closed loop: no turgor) and model.
BARE = _bare()
MODEL = {"wall": "none", "coat": "full", "coat_along": "area", "direction": "normal"}


def _meshes(far_nm: float = 150.0, r_z: tuple[np.ndarray, np.ndarray] | None = None):
    """The pit (its far field to ``far_nm``; or the meridian ``r_z``), its pose and a mesher
    of it squashed across its axis by ``squash`` and with Gaussian vertex noise."""
    from endoforce.forces.surface_synthetic import SitePose, revolved_mesh, u_pit_meridian
    from endoforce.forces.surfaces import mesh_points

    pose = SitePose.tilted((12.5, -7.0, 31.0), 25.0, 40.0)
    r, z = r_z or u_pit_meridian(depth_nm=100.0, radius_nm=20.0, shoulder_nm=20.0,
                                 far_nm=far_nm)
    mesh = revolved_mesh(r, z, n_phi=64, pose=None)

    def meshed(squash: float = 1.0, noise_nm: float = 0.0):
        pts = mesh.points_nm * np.array([squash, 1.0, 1.0])
        pts = pts + np.random.default_rng(1).normal(0.0, noise_nm, pts.shape)
        return mesh_points(pose.to_world(pts), [mesh.triangles])

    return r, z, pose, meshed


def _inputs() -> list[tuple[str, Any]]:
    from endoforce.forces.surface_synthetic import revolved_mask
    from endoforce.forces.surfaces import mask_points

    r, z, pose, meshed = _meshes()
    mask = revolved_mask(r, z, voxel_nm=2.0, thickness_nm=4.0, pose=pose)
    return [("mesh, round", meshed()), ("mesh, 20 x 26 nm", meshed(1.3)),
            ("mesh, 20 x 40 nm", meshed(2.0)),
            ("mesh, round, 0.5 nm vertex noise", meshed(noise_nm=0.5)),
            ("mesh, round, 1 nm vertex noise", meshed(noise_nm=1.0)),
            ("mesh, 20 x 26 nm, 0.5 nm vertex noise", meshed(1.3, 0.5)),
            ("mesh, 20 x 26 nm, 1 nm vertex noise", meshed(1.3, 1.0)),
            ("mask, mid-surface", mask_points(mask.volume_zyx, 2.0, mask.origin_nm)),
            ("mask, voxel centres", mask_points(mask.volume_zyx, 2.0, mask.origin_nm,
                                                points="voxels"))]


def _sector_numbers(points: Any) -> tuple[float, float, float, float, float]:
    """(the median over sectors of their points' rms distance to their sector's curve, the
    asymmetry over the invagination, the axis fit's rms over the whole surface, the points'
    scatter about the surface, nm; the points per bin of the sectors' curves)."""
    from endoforce.forces.meridian.axis import _side_distances
    from endoforce.forces.meridian.surface_fit import invagination_asymmetry_nm, sector_halves

    halves, axis, scatter, per_bin = sector_halves(points.xyz_nm, "site",
                                                   area_nm2=points.area_nm2)
    rho, zeta, phi = axis.coordinates(points.xyz_nm)
    sector = axis.sectors(phi)
    rz = np.column_stack([rho, zeta])
    spread = []
    for h in halves:
        k = int(h.profile_id.rsplit("sector", 1)[1])
        d = _side_distances(rz[sector == k], np.column_stack([h.r_nm, h.z_nm]), polyline=True)
        spread.append(float(np.sqrt(np.mean(d * d))))
    return (float(np.median(spread)), invagination_asymmetry_nm(halves), axis.asymmetry_nm,
            scatter, per_bin)


def scatter_rows() -> list[dict[str, Any]]:
    from endoforce.forces.meridian.ingest import load_meridians
    from endoforce.forces.meridian.quality import quality_flags

    rows = []
    for label, points in _inputs():
        mean = load_meridians([points]).mean()
        spread, asym, whole, scatter, per_bin = _sector_numbers(points)
        fit = (mean.rms_residual_nm, mean.tip_dip_nm, mean.meridian.min_radius_beyond_pole_nm)
        flags = quality_flags(mean.asymmetry_nm, mean.scatter_nm, *fit)
        before = quality_flags(mean.asymmetry_nm, scatter, *fit)
        rows.append({"input": label, "spread": spread, "scatter": scatter, "per_bin": per_bin,
                     "curves": mean.scatter_nm, "asym": mean.asymmetry_nm, "same": asym,
                     "whole": whole, "status": str(mean.status),
                     "flags": ", ".join(flags) or "ok", "before": ", ".join(before) or "ok"})
    return rows


def render_scatter(rows: list[dict[str, Any]]) -> str:
    lines = ["| input | sectors' spread about their curves nm | scatter about the surface nm | "
             "points per bin | curves' scatter nm | asymmetry nm | fit status | quality flags | "
             "flags, the points' scatter as yardstick | axis fit's rms, whole surface nm |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if not np.isclose(r["asym"], r["same"], rtol=1e-9, atol=0.0):
            raise RuntimeError(f"{r['input']}: the fit's asymmetry {r['asym']} is not the "
                               f"sectors' over the invagination {r['same']}")
        if not np.isclose(r["curves"], r["scatter"] / np.sqrt(r["per_bin"]), rtol=1e-9):
            raise RuntimeError(f"{r['input']}: the fit's scatter {r['curves']} is not the "
                               "points' over the square root of the points per bin")
        lines.append(f"| {r['input']} | {r['spread']:.2f} | {r['scatter']:.3f} | "
                     f"{r['per_bin']:.0f} | {r['curves']:.3f} | {r['asym']:.2f} | "
                     f"{r['status']} | {r['flags']} | {r['before']} | {r['whole']:.2f} |")
    return "\n".join(lines)


def crop_rows() -> list[dict[str, Any]]:
    from endoforce.forces.meridian.surface_fit import invagination_asymmetry_nm, sector_halves

    rows = []
    for far_nm in CROPS_NM:
        _, _, _, meshed = _meshes(far_nm)
        for label, squash in (("round", 1.0), ("20 x 26 nm", 1.3)):
            pts = meshed(squash)
            halves, axis, _, _ = sector_halves(pts.xyz_nm, "site", area_nm2=pts.area_nm2)
            rows.append({"input": f"mesh, {label}", "far": far_nm,
                         "asym": invagination_asymmetry_nm(halves), "whole": axis.asymmetry_nm})
    return rows


def render_crop(rows: list[dict[str, Any]]) -> str:
    lines = ["| input | cropped at nm | asymmetry nm | axis fit's rms, whole surface nm |",
             "|---|---|---|---|"]
    lines += [f"| {r['input']} | {r['far']:.0f} | {r['asym']:.2f} | {r['whole']:.2f} |"
              for r in sorted(rows, key=lambda r: (r["input"], r["far"]))]
    return "\n".join(lines)


def _tube(noise_nm: float):
    """The forward tube (tests/meridian/test_surface_fit.py's tube_mesh) meshed with noise."""
    from endoforce.shapes.known import pulled_tube

    r, z, imposed = pulled_tube(BARE.kappa_B, BARE.sigma)
    _, _, _, meshed = _meshes(r_z=(r, z))
    return meshed(noise_nm=noise_nm), imposed


def _tube_mask(voxel_nm: float):
    """The forward tube voxelised in a 4 nm sheet, tilted as the pit (tests/meridian/
    test_surface_fit.py), its mid-surface; and the imposed force."""
    from endoforce.forces.surface_synthetic import SitePose, revolved_mask
    from endoforce.forces.surfaces import mask_points
    from endoforce.shapes.known import pulled_tube

    r, z, imposed = pulled_tube(BARE.kappa_B, BARE.sigma)
    mask = revolved_mask(r, z, voxel_nm=voxel_nm, thickness_nm=4.0,
                         pose=SitePose.tilted((12.5, -7.0, 31.0), 25.0, 40.0))
    return mask_points(mask.volume_zyx, voxel_nm, mask.origin_nm), imposed


def forces_rows() -> list[dict[str, Any]]:
    from endoforce.forces.balance import solve_balance
    from endoforce.forces.meridian.force_smoothing import SPREAD_REASON, smoothing_spread
    from endoforce.forces.meridian.ingest import fit_mean_meridian, load_meridians

    inputs = dict(_inputs())
    cases = [(f"pit, {k.removeprefix('mesh, ')}", inputs[k], None) for k in
             ("mesh, round", "mesh, round, 0.5 nm vertex noise",
              "mesh, round, 1 nm vertex noise", "mask, mid-surface", "mask, voxel centres")]
    for noise in (0.0, 0.5, 1.0):
        pts, imposed = _tube(noise)
        cases.append((f"tube, {noise:g} nm vertex noise", pts, imposed))
    for voxel_nm in (1.0, 2.0):
        cases.append((f"tube, mask, {voxel_nm:g} nm voxels, mid-surface",
                      *_tube_mask(voxel_nm)))
    rows = []
    for label, points, imposed in cases:
        ms = load_meridians([points])
        mean = ms.mean()
        cv = fit_mean_meridian(ms.halves, asymmetry_nm=ms.asymmetry_nm,
                               scatter_nm=ms.scatter_nm)
        b_cv = solve_balance(cv.meridian, BARE, **MODEL)
        b = solve_balance(mean.meridian, BARE, **MODEL)
        why = mean.message or smoothing_spread(b, mean.smoothing, lambda lam, ms=ms: solve_balance(
            ms.mean(smoothing=lam).meridian, BARE, **MODEL))
        scale = mean.psi_fit.lam_scale
        rows.append({"input": label, "truth": imposed, "cv_dex": np.log10(cv.smoothing / scale),
                     "cv_FA": b_cv.F_A_pN, "cv_Fax": b_cv.F_axial_pN,
                     "dex": np.log10(mean.smoothing / scale), "FA": b.F_A_pN,
                     "Fax": b.F_axial_pN, "Fres": b.F_axial_res_pN,
                     "status": "stopped" if why else "converged",
                     "why": "forces depend on the smoothing" if SPREAD_REASON in why
                     else why.split(":")[0] if why else ""})
    return rows


def render_forces(rows: list[dict[str, Any]]) -> str:
    lines = ["| input | imposed F_axial pN | cross-validation: log10 weight | F_A pN | F_axial pN "
             "| for the forces: log10 weight | F_A pN | F_axial pN | F_axial_res pN | status |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        truth = "" if r["truth"] is None else f"{r['truth']:.2f}"
        status = r["status"] + (f" ({r['why']})" if r["why"] else "")
        lines.append(f"| {r['input']} | {truth} | {r['cv_dex']:.1f} | {r['cv_FA']:.2f} | "
                     f"{r['cv_Fax']:.1f} | {r['dex']:.1f} | {r['FA']:.2f} | {r['Fax']:.2f} | "
                     f"{r['Fres']:.2f} | {status} |")
    return "\n".join(lines)


def blocks() -> dict[str, str]:
    """Every generated block of the page."""
    return {"scatter": render_scatter(scatter_rows()), "crop": render_crop(crop_rows()),
            "forces": render_forces(forces_rows())}


def main(argv: list[str] | None = None) -> int:
    from endoforce.app.docnumbers import update_page

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    args = ap.parse_args(argv)
    return update_page(PAGE, blocks(), check=args.check, label="docs/surfaces.md")


if __name__ == "__main__":
    raise SystemExit(main())
