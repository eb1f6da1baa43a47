"""Many traced endocytic sites at once: ``endoforce sites`` (docs/model.md §12 and §10).

One site is one traced file, or one object of an IMOD model that holds several. Every site goes
through the forces stage of ``endoforce forces`` (:func:`endoforce.forces.stage.required_force`,
so a site and ``endoforce forces`` on its file give the same numbers) as one point on the study
runner (:func:`endoforce.study.runner.run_points`: Dask, resumable, one JSON record per site in
``points/``), and the records are assembled into ``sites.csv`` (one row a site) and
``sites.png`` (total force against depth, with bootstrap bands). A site that fails is a row
with status ``failed`` and its error; the others are unaffected.
"""

from __future__ import annotations

import csv
import hashlib
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from endoforce.jsonio import write_json_atomic
from endoforce.params import Params
from endoforce.study.store import is_finished, read_record

#: Columns of sites.csv, in order (docs/model.md §10).
SITE_COLUMNS = ("site", "file", "object", "status", "depth_nm", "neck_radius_nm", "F_A_pN",
                "F_axial_pN", "F_axial_res_pN", "R_W_nm", "peak_pull_mpa", "n_halves",
                "F_A_band_lo_pN", "F_A_band_hi_pN", "F_axial_band_lo_pN", "F_axial_band_hi_pN",
                "F_axial_res_band_lo_pN", "F_axial_res_band_hi_pN", "elapsed_s", "error")
#: Version of a site record's identity; bump when a change alters results.
#: 2: sites run ``endoforce.forces.stage.required_force`` (a graph site gets the paper's balance).
SITE_SCHEMA_VERSION = 2
#: Site options (``endoforce sites``) -> keywords of :func:`endoforce.forces.stage.required_force`.
_FORCES_KEYWORDS = {"direction": "force_direction"}


@dataclass(frozen=True)
class SitePoint:
    """One site: its file (and IMOD object), the parameters and the forces options."""

    index: int
    site: str
    profiles: str
    object_id: str | None
    file_sha256: str
    params: Params
    options: tuple[tuple[str, Any], ...]

    @property
    def coords(self) -> tuple[tuple[str, Any], ...]:
        return (("site", self.site),)

    def identity(self) -> dict[str, Any]:
        """Everything that determines the site's result (its file by content, not path)."""
        return {"schema": SITE_SCHEMA_VERSION, "file_sha256": self.file_sha256,
                "object": self.object_id, "params": self.params.to_dict(),
                "options": dict(self.options)}

    @property
    def key(self) -> str:
        text = json.dumps(self.identity(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:20]


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _objects(path: Path, voxel_nm: float | None) -> list[str | None]:
    """The IMOD objects of a tracing (``objN`` ids), or [None] for a file that is one site."""
    from endoforce.forces.tracings import read_tracing

    tracing = read_tracing(path, voxel_nm=voxel_nm)
    ids = sorted({p.profile_id.split(":")[1] for p in tracing.profiles
                  if p.profile_id.count(":") >= 2 and p.profile_id.split(":")[1].startswith("obj")})
    return [None] if len(ids) <= 1 else list(ids)


def site_points(files: Sequence[str | Path], params: Params, *, voxel_nm: float | None = None,
                **options: Any) -> list[SitePoint]:
    """One :class:`SitePoint` per file, or per object of a file with several IMOD objects."""
    from endoforce.forces.tracings import ProfileError

    points: list[SitePoint] = []
    opts = tuple(sorted({**options, "voxel_nm": voxel_nm}.items()))
    for f in files:
        path = Path(f)
        if not path.is_file():
            raise ProfileError(f"{path}: no such tracing file")
        digest = _sha256(path)
        for obj in _objects(path, voxel_nm):
            site = path.stem if obj is None else f"{path.stem}:{obj}"
            points.append(SitePoint(len(points), site, str(path), obj, digest, params, opts))
    return points


def analyse_site(point: SitePoint) -> dict[str, Any]:
    """The forces of one site (runs in a worker): :func:`endoforce.forces.stage.required_force`,
    the function of ``endoforce forces``, with the site's options; outputs and curves along s."""
    from endoforce.forces.stage import required_force, site_profiles

    opts = {_FORCES_KEYWORDS.get(k, k): v for k, v in point.options}
    voxel_nm = opts.pop("voxel_nm", None)
    sources = site_profiles(point.profiles, point.object_id, voxel_nm)
    run = required_force(point.params, profiles=sources, voxel_nm=voxel_nm, **opts)
    summary = run.summary()
    outputs = {k: v for k, v in summary.items() if k in SITE_COLUMNS or
               k.endswith("_band_pN") or k == "forces_status"}
    outputs["n_halves"] = summary.get("halves_used")
    cols = run.columns()
    curves = {k: cols[k] for k in ("s_nm", "r_nm", "z_nm", "f_A_z_mpa", "f_A_n_mpa")}
    return {"outputs": outputs, "curves": curves}


@dataclass(frozen=True)
class SitesResult:
    """Outcome of :func:`run_sites`: the table, the figure and the counts."""

    out_dir: Path
    rows: tuple[dict[str, Any], ...]
    table: Path
    figure: Path | None
    n_ok: int
    n_failed: int
    n_reused: int
    elapsed_s: float

    def describe(self) -> str:
        return (f"sites: {self.n_ok}/{len(self.rows)} ok, {self.n_failed} failed "
                f"({self.n_reused} reused) in {self.elapsed_s:.1f} s -> {self.table}")


def run_sites(files: Sequence[str | Path], out_dir: str | Path, params: Params | None = None,
              *, voxel_nm: float | None = None, scheduler: Any = None,
              n_workers: int | None = None, progress: bool = True, figures: bool = True,
              **options: Any) -> SitesResult:
    """Analyse every site of ``files`` into ``out_dir`` (sites.csv, sites.png, points/).

    Parameters
    ----------
    files : tracing files (one site each, or one per IMOD object).
    params : model parameters (default the baseline).
    voxel_nm : voxel size of IMOD coordinates, nm.
    scheduler, n_workers : as :func:`endoforce.study.run_study` ("synchronous" runs here).
    options : the forces options of :func:`endoforce.forces.stage.required_force` (wall, coat,
        direction (its ``force_direction``), coat_along, profile_fit, bands, seed, selection).
    """
    from endoforce.study.runner import run_points

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    points = site_points(files, params or Params(), voxel_nm=voxel_nm, **options)
    n_reused, _, interrupted = run_points(points, out, analyse_site, name="sites",
                                          scheduler=scheduler, n_workers=n_workers,
                                          progress=progress)
    rows = tuple(_row(p, read_record(out, p.key)) for p in points)
    table = _write_table(rows, out / "sites.csv")
    figure = None
    if figures:
        from endoforce.app import plots
        from endoforce.app.meridian_figures import sites_figure

        figure = plots.save(sites_figure(rows), out / "sites.png")
    n_ok = sum(r["status"] != "failed" for r in rows)
    result = SitesResult(out, rows, table, figure, n_ok, len(rows) - n_ok, n_reused,
                         time.perf_counter() - t0)
    write_json_atomic(out / "summary.json", {
        "n_sites": len(rows), "n_ok": n_ok, "n_failed": len(rows) - n_ok,
        "n_reused": n_reused, "wall_time_s": result.elapsed_s,
        "params": (params or Params()).to_dict(), "options": {**options, "voxel_nm": voxel_nm},
        "status": "failed" if n_ok == 0 else ("stopped" if n_ok < len(rows) else "converged")})
    if interrupted:
        raise KeyboardInterrupt(f"sites interrupted: {n_ok} of {len(rows)} sites kept in {out}; "
                                "re-run the same command to complete it")
    return result


def _row(point: SitePoint, record: dict[str, Any] | None) -> dict[str, Any]:
    row: dict[str, Any] = {"site": point.site, "file": point.profiles,
                           "object": point.object_id or ""}
    if not is_finished(record):
        row.update(status="failed", error=(record or {}).get("error", "not run"))
        return row
    outputs = dict(record.get("outputs", {}))
    row.update(outputs)
    row["status"] = outputs.get("forces_status", "converged")
    for name in ("F_A", "F_axial", "F_axial_res"):
        band = outputs.get(f"{name}_band_pN")
        if band:
            row[f"{name}_band_lo_pN"], row[f"{name}_band_hi_pN"] = band
    row["elapsed_s"] = record.get("elapsed_s")
    return row


def _write_table(rows: Sequence[dict[str, Any]], path: Path) -> Path:
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=SITE_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: ("" if r.get(k) is None else r.get(k, "")) for k in SITE_COLUMNS})
    return path
