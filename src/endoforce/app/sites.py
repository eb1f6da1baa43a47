"""Many traced endocytic sites at once: ``endoforce sites`` (docs/model.md §12 and §10).

The inputs are site files, or folders of them
(:func:`endoforce.app.site_inputs.site_files`): tracings (.csv, model2point
.txt/.pts/.dat, IMOD .mod), masks (.mrc .map .rec) and meshes (.vtp .vtk .stl .ply .obj); any
other file of a folder is listed as skipped with its reason. One site is one file, or one
object of an IMOD model that holds several. Every site goes through the forces stage of
``endoforce forces`` (:func:`endoforce.forces.stage.required_force`, so a site and ``endoforce
forces`` on its file give the same numbers) as one point on the study runner
(:func:`endoforce.study.runner.run_points`: Dask, resumable, one JSON record per site in
``points/``, written the moment the site finishes), and the records are assembled into
``sites.csv`` (one row a site, with its quality flags) and ``sites_force_depth.png``. A site
that fails is a row with status ``failed`` and its error; the others are unaffected.
"""

from __future__ import annotations

import csv
import hashlib
import json
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from endoforce.app.site_inputs import TABLE_NAME, TRACING_SUFFIXES, SkippedFile, site_files
from endoforce.choices import BAND_METHODS
from endoforce.forces.tracings import ProfileError
from endoforce.jsonio import write_json_atomic
from endoforce.params import Params
from endoforce.results import Status
from endoforce.study.store import is_finished, read_record

if TYPE_CHECKING:
    from endoforce.forces.stage import ForcesResult

#: Columns of sites.csv, in order (docs/model.md §10).
SITE_COLUMNS = ("site", "file", "object", "status", "flag", "depth_nm", "neck_radius_nm",
                "F_A_pN", "F_axial_pN", "F_axial_res_pN", "R_W_nm", "peak_pull_mpa", "n_halves",
                "profile_fit", "profile_fit_rms_nm", "asymmetry_nm", "asymmetry_limit_nm",
                "scatter_nm", "tip_dip_nm", "bands_method", "F_A_band_lo_pN", "F_A_band_hi_pN",
                "F_A_edge_pN", "F_axial_band_lo_pN", "F_axial_band_hi_pN",
                "F_axial_res_band_lo_pN", "F_axial_res_band_hi_pN",
                "F_A_sides_lo_pN", "F_A_sides_hi_pN", "F_axial_sides_lo_pN",
                "F_axial_sides_hi_pN", "F_axial_res_sides_lo_pN", "F_axial_res_sides_hi_pN",
                "profile_fit_message", "elapsed_s", "error")
#: The forces with a 5-95 % band (``*_band_pN``) and a range over the sides (``*_sides_pN``).
RANGED = ("F_A", "F_axial", "F_axial_res")
#: Version of a site record's identity; bump when a change alters results.
#: 2: sites run ``endoforce.forces.stage.required_force`` (a graph site gets the paper's balance).
#: 3: the records hold the quality of the fit (flag, asymmetry, scatter, tip dip, the sides).
#: 4: and the asymmetry's limit and the bands' method.
#: 5: and the pull net of an unresolved push lobe past the pull's edge (F_A's band reaches it).
SITE_SCHEMA_VERSION = 5
#: Site options (``endoforce sites``) -> keywords of :func:`endoforce.forces.stage.required_force`.
_FORCES_KEYWORDS = {"direction": "force_direction"}
#: Resolution of sites_force_depth.png (a figure for a paper: 300 dpi at 5 x 3.6 inches).
FIGURE_DPI = 300
#: Longest error text in a failed site's ``flag`` (its full text is in ``error``).
FLAG_ERROR_CHARS = 60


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


# ------------------------------------------------------------------------------ the sites


def _read(path: Path) -> bytes | None:
    """The file's bytes, or None when it cannot be read (its site then fails in the worker,
    with the reader's error in its row)."""
    try:
        return path.read_bytes()
    except OSError:
        return None


def _objects(path: Path, data: bytes | None, voxel_nm: float | None) -> list[str | None]:
    """The IMOD objects of a tracing (``objN`` ids), or [None] for a file that is one site (a
    mask, a mesh, a tracing of one object, or a file that cannot be read: its site fails with
    the reader's error, in its row). A CSV names objects only in ``file:objN:cM`` profile ids,
    so one without ``:obj`` in it is not parsed here (the worker reads it)."""
    from endoforce.forces.tracings import read_tracing

    suffix = path.suffix.lower()
    if data is None or suffix not in TRACING_SUFFIXES or (suffix == ".csv"
                                                          and b":obj" not in data):
        return [None]
    try:
        tracing = read_tracing(path, voxel_nm=voxel_nm)
    except (ValueError, OSError):
        return [None]
    ids = sorted({p.profile_id.split(":")[1] for p in tracing.profiles
                  if p.profile_id.count(":") >= 2 and p.profile_id.split(":")[1].startswith("obj")})
    return [None] if len(ids) <= 1 else list(ids)


def _site_names(files: Sequence[Path]) -> list[str]:
    """Each file's stem, or its path where two files share a stem (site1.csv, site1.vtp)."""
    stems = Counter(p.stem for p in files)
    return [p.stem if stems[p.stem] == 1 else str(p) for p in files]


def site_points(files: Sequence[str | Path], params: Params, *, voxel_nm: float | None = None,
                **options: Any) -> list[SitePoint]:
    """One :class:`SitePoint` per file, or per object of a file with several IMOD objects."""
    points: list[SitePoint] = []
    opts = tuple(sorted({**options, "voxel_nm": voxel_nm}.items()))
    paths = [Path(f) for f in files]
    for path, name in zip(paths, _site_names(paths), strict=True):
        if not path.exists():
            raise ProfileError(f"{path}: no such tracing file")
        data = _read(path)
        digest = f"unreadable {path}" if data is None else hashlib.sha256(data).hexdigest()
        for obj in _objects(path, data, voxel_nm):
            site = name if obj is None else f"{name}:{obj}"
            points.append(SitePoint(len(points), site, str(path), obj, digest, params, opts))
    return points


# ------------------------------------------------------------------------------ one site


def analyse_site(point: SitePoint) -> dict[str, Any]:
    """The forces of one site (runs in a worker): :func:`endoforce.forces.stage.required_force`,
    the function of ``endoforce forces``, with the site's options; its outputs (the forces, the
    quality of the fit, :func:`site_flag`) and curves along s."""
    from endoforce.forces.stage import required_force, site_profiles

    opts = {_FORCES_KEYWORDS.get(k, k): v for k, v in point.options}
    voxel_nm = opts.pop("voxel_nm", None)
    sources = site_profiles(point.profiles, point.object_id, voxel_nm)
    run = required_force(point.params, profiles=sources, voxel_nm=voxel_nm, **opts)
    summary = run.summary()
    outputs = {k: v for k, v in summary.items() if k in SITE_COLUMNS or k == "forces_status"
               or k.endswith(("_band_pN", "_sides_pN")) or k == "bands_n_failed"}
    outputs.update(n_halves=summary.get("halves_used"), flag=site_flag(run))
    cols = run.columns()
    curves = {k: cols[k] for k in ("s_nm", "r_nm", "z_nm", "f_A_z_mpa", "f_A_n_mpa")}
    return {"outputs": outputs, "curves": curves}


def site_flag(run: ForcesResult) -> str:
    """A site's flag in a few words: "ok", or what is wrong with it: the quality flags of its
    mean meridian (:func:`endoforce.forces.meridian.quality.quality_flags`: "asymmetric",
    "poor fit", "tip dip", "crosses the axis", "no smoothing"), forces that depend on the smoothing
    ("smoothing-dependent", docs/surfaces.md), a fit that stopped, failed
    bootstrap draws, a balance that did not converge; comma-separated."""
    from endoforce.forces.meridian.force_smoothing import SPREAD_REASON
    from endoforce.forces.meridian.quality import quality_flags

    flags: list[str] = []
    fit = run.meridian_fit
    if fit is not None:
        flags += quality_flags(fit.asymmetry_nm, fit.scatter_nm, fit.rms_residual_nm,
                               fit.tip_dip_nm, fit.meridian.min_radius_beyond_pole_nm,
                               fit.psi_fit is not None and fit.psi_fit.unsmoothed)
    if fit is not None and fit.message.startswith(SPREAD_REASON):
        flags.append("smoothing-dependent")  # a 3-D input's forces move with the weight
    fitted = fit if fit is not None else run.mean_profile
    if fitted is not None and fitted.status != Status.CONVERGED and not flags:
        flags.append("fit stopped")  # no quality problem: the fit's iterations ran out
    if run.bands is not None and run.bands.n_failed:
        flags.append(f"{run.bands.n_failed} of {run.bands.n_draws} band draws failed")
    if run.balance.status != Status.CONVERGED:
        flags.append(f"balance {run.balance.status}")
    if not flags and run.status != Status.CONVERGED:
        flags.append(str(run.status))
    return ", ".join(flags) or "ok"


# ------------------------------------------------------------------------------ all sites


@dataclass(frozen=True)
class SitesResult:
    """Outcome of :func:`run_sites`: the rows, the table, the figure, the skipped files and
    the counts (``n_ok``: sites with forces, ``n_flagged`` of them with a flag)."""

    out_dir: Path
    rows: tuple[dict[str, Any], ...]
    table: Path
    figure: Path | None
    n_ok: int
    n_failed: int
    n_reused: int
    elapsed_s: float
    skipped: tuple[SkippedFile, ...] = ()
    n_flagged: int = 0

    def describe(self) -> str:
        skipped = f", {len(self.skipped)} files skipped" if self.skipped else ""
        return (f"sites: {self.n_ok}/{len(self.rows)} ok ({self.n_flagged} flagged), "
                f"{self.n_failed} failed{skipped} ({self.n_reused} reused) in "
                f"{self.elapsed_s:.1f} s -> {self.table}")


def run_sites(inputs: Sequence[str | Path], out_dir: str | Path, params: Params | None = None,
              *, recursive: bool = False, voxel_nm: float | None = None, scheduler: Any = None,
              n_workers: int | None = None, progress: bool = True, figures: bool = True,
              **options: Any) -> SitesResult:
    """Analyse every site of ``inputs`` into ``out_dir`` (sites.csv, sites_force_depth.png,
    summary.json, points/).

    Parameters
    ----------
    inputs : site files (one site each, or one per IMOD object) and folders of them
        (:func:`site_files`; their other files are skipped, with the reason, in summary.json).
    out_dir : output folder; ``points/`` keeps one record a site, so a re-run skips them.
    params : model parameters (default the baseline).
    recursive : also take the site files of the folders' subfolders.
    voxel_nm : voxel size of IMOD coordinates (and of masks without one), nm.
    scheduler, n_workers : as :func:`endoforce.study.run_study` ("synchronous" runs here).
    figures : draw sites_force_depth.png (:func:`~endoforce.app.meridian_figures.
        sites_force_depth_figure`).
    options : the forces options of :func:`endoforce.forces.stage.required_force` (wall, coat,
        direction (its ``force_direction``), coat_along, profile_fit, bands, band_method,
        seed, selection). ``band_method`` (default "both") is part of a site's record only
        with bands, so that the records of runs without bands keep their keys.

    Raises
    ------
    ProfileError
        An input that does not exist, or no site file among the inputs.
    """
    from endoforce.forces.bands import check_band_method
    from endoforce.study.runner import run_points

    t0 = time.perf_counter()
    options = dict(options)
    method = options.pop("band_method", BAND_METHODS[0])
    if options.get("bands"):
        options["band_method"] = check_band_method(method)
    out = Path(out_dir)
    files, skipped = site_files(inputs, recursive=recursive, out_dir=out)
    if not files:
        reasons = "; ".join(str(s) for s in skipped[:5]) or "the folders are empty"
        raise ProfileError(f"{', '.join(map(str, inputs))}: no site files ({reasons})")
    out.mkdir(parents=True, exist_ok=True)
    points = site_points(files, params or Params(), voxel_nm=voxel_nm, **options)
    n_reused, _, interrupted = run_points(points, out, analyse_site, name="sites",
                                          scheduler=scheduler, n_workers=n_workers,
                                          progress=progress)
    rows = tuple(site_row(p, read_record(out, p.key)) for p in points)
    table = write_table(rows, out / TABLE_NAME)
    figure = None
    if figures:
        from endoforce.app import plots
        from endoforce.app.meridian_figures import sites_force_depth_figure

        figure = plots.save(sites_force_depth_figure(rows, figure_force(options)),
                            out / "sites_force_depth.png", dpi=FIGURE_DPI)
    n_ok = sum(r["status"] != Status.FAILED for r in rows)
    n_flagged = sum(r["status"] != Status.FAILED and r.get("flag") != "ok" for r in rows)
    result = SitesResult(out, rows, table, figure, n_ok, len(rows) - n_ok, n_reused,
                         time.perf_counter() - t0, tuple(skipped), n_flagged)
    write_json_atomic(out / "summary.json", {
        "n_sites": len(rows), "n_ok": n_ok, "n_flagged": n_flagged,
        "n_failed": len(rows) - n_ok, "n_reused": n_reused, "wall_time_s": result.elapsed_s,
        "flags": dict(Counter(str(r.get("flag")) for r in rows if r["status"] != "failed")),
        "skipped_files": [{"file": s.path, "reason": s.reason} for s in skipped],
        "figure_force": figure_force(options),
        "params": (params or Params()).to_dict(),
        "options": {**options, "voxel_nm": voxel_nm, "recursive": recursive},
        "status": "failed" if n_ok == 0 else ("stopped" if n_ok < len(rows) else "converged")})
    if interrupted:
        raise KeyboardInterrupt(f"sites interrupted: {n_ok} of {len(rows)} sites kept in {out}; "
                                "re-run the same command to complete it")
    return result


def figure_force(options: Mapping[str, Any]) -> str:
    """The force sites_force_depth.png draws: F_A, the pull of the pulling region, with a wall
    (the paper's required force, which turgor sets, docs/model.md §6; the axial resultant is
    then the force inside the wall's circles only, §12.5), and F_axial_res without one (the
    total pull from the stress resultant beyond the forced region, the robust estimate on
    traced data, §12.5; F_A then counts only the region before f_A · e_z first turns, which
    noise moves)."""
    return "F_A" if options.get("wall", "continuum") != "none" else "F_axial_res"


def site_row(point: SitePoint, record: Mapping[str, Any] | None) -> dict[str, Any]:
    """One row of sites.csv from a site's record (None: not run, a failed row)."""
    row: dict[str, Any] = {"site": point.site, "file": point.profiles,
                           "object": point.object_id or ""}
    if not is_finished(record):
        error = str((record or {}).get("error", "not run"))
        row.update(status=str(Status.FAILED), error=error, flag=_failed_flag(error, point))
        return row
    outputs = dict(record.get("outputs", {}))
    row.update(outputs)
    row["status"] = outputs.get("forces_status", str(Status.CONVERGED))
    for name in RANGED:
        for kind in ("band", "sides"):
            limits = outputs.get(f"{name}_{kind}_pN")
            if limits:
                row[f"{name}_{kind}_lo_pN"], row[f"{name}_{kind}_hi_pN"] = limits
    row["elapsed_s"] = record.get("elapsed_s")
    return row


def _failed_flag(error: str, point: SitePoint) -> str:
    """``failed: `` and the error's first words, without its type and the site's file name."""
    text = error.splitlines()[0] if error else "unknown error"
    kind, sep, rest = text.partition(": ")
    text = rest if sep and kind.isidentifier() else text
    text = text.removeprefix(f"{point.profiles}: ")
    if len(text) > FLAG_ERROR_CHARS:
        text = text[:FLAG_ERROR_CHARS - 3].rstrip() + "..."
    return f"failed: {text}"


def write_table(rows: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """sites.csv: :data:`SITE_COLUMNS`, one row a site (written whole, then renamed into
    place, so a reader never sees half a table)."""
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=SITE_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: ("" if r.get(k) is None else r.get(k, "")) for k in SITE_COLUMNS})
    tmp.replace(path)
    return path
