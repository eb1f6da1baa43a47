"""Assemble a study's point files into a tidy CSV table and an xarray Dataset (NetCDF).

Parameters become coordinates with their units as attributes (docs/model.md §1); outputs carry
their units too. A bootstrap study also gets percentile bands of its outputs and of the curves
f_A(r) and g(r) (``bands.json``, ``bands_curves.csv`` and the ``*_band`` variables). Points on
the any-depth balance (docs/model.md §12) store their curves along the arc length s; they go on
a coordinate ``s_nm`` (:data:`ARC_CURVES`) beside the radial ones.
"""

from __future__ import annotations

import csv
import json
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from endoforce.forces.bootstrap import percentile_band
from endoforce.params import describe
from endoforce.study.parse import load_study
from endoforce.study.schema import StudyPoint
from endoforce.study.spec import StudySpec
from endoforce.study.stages import OUTPUTS
from endoforce.study.store import is_finished, read_record, write_json_atomic

RESULTS_CSV = "results.csv"
RESULTS_NC = "results.nc"
BANDS_JSON = "bands.json"
BANDS_CSV = "bands_curves.csv"
#: The curve bands of any-depth samples, along the arc length s.
BANDS_ARC_CSV = "bands_curves_s.csv"
#: Curves a bootstrap point may carry, with units.
CURVES = {"f_A_mpa": "MPa", "g_lgt": "1", "g": "1"}
#: Curves of grid and zip points (``endoforce.study.evaluate``), with units: in results.nc on
#: the coordinate r_nm, next to the point's dimensions (f_A(r) and f_W + P0 on the membrane
#: radius r, the fitted g on the reference radius R = r_nm, docs/model.md §8).
POINT_CURVES = {"f_A_mpa": "MPa", "fW_plus_P0_mpa": "MPa", "g": "1"}
CURVE_DESCRIPTIONS = {"f_A_mpa": "required actin force f_A(r), > 0 pushing",
                      "fW_plus_P0_mpa": "wall reaction plus turgor, f_W(r) + P0",
                      "g": "fitted growth profile g(R), normalised (min 0, max 1)"}
#: Curves of points on the any-depth balance, along the arc length s (results.nc coordinate
#: ``s_nm``): dataset name -> (name in the point record, unit, description).
ARC_CURVES = {
    "meridian_r_nm": ("r_nm", "nm", "meridian radius r(s)"),
    "meridian_z_nm": ("z_nm", "nm", "meridian height z(s)"),
    "f_A_z_mpa": ("f_A_z_mpa", "MPa", "axial component of the actin force f_A . e_z(s)"),
    "f_A_n_mpa": ("f_A_n_mpa", "MPa", "normal component of the actin force f_A . n(s)"),
}


def is_arc_record(record: dict[str, Any] | None) -> bool:
    """Whether a finished point stored its curves along the arc length s (any depth)."""
    return is_finished(record) and "s_nm" in record.get("curves", {})


def unit_of(name: str) -> str:
    """Unit string of a parameter, setting or output ("1" for dimensionless)."""
    if name in OUTPUTS:
        return OUTPUTS[name][0]
    units = {n: u for n, u, _, _ in describe()}
    unit = units.get(name, "1")
    return "1" if unit in ("-", "") else unit


def assemble_results(study: StudySpec | str | Path, out_dir: str | Path) -> tuple[Path, Path]:
    """Write results.csv and results.nc (and the bands for a bootstrap study) from the point
    files of ``study`` in ``out_dir``; points not yet finished appear as missing/NaN."""
    spec = load_study(study)
    out = Path(out_dir)
    points = spec.points()
    records = [read_record(out, p.key) for p in points]
    csv_path = _write_csv(spec, points, records, out / RESULTS_CSV)
    ds = to_dataset(spec, points, records)
    nc_path = out / RESULTS_NC
    tmp = out / f".{RESULTS_NC}.tmp"
    ds.to_netcdf(tmp, engine="h5netcdf")
    tmp.replace(nc_path)
    if spec.mode == "bootstrap":
        _write_bands(spec, ds, out)
    return csv_path, nc_path


def _status(record: dict[str, Any] | None) -> str:
    if record is None:
        return "missing"
    return "ok" if is_finished(record) else "error"


def _output_value(record: dict[str, Any] | None, name: str) -> float:
    if not is_finished(record):
        return float("nan")
    value = record.get("outputs", {}).get(name)
    return float("nan") if value is None else float(value)


def _write_csv(spec: StudySpec, points: list[StudyPoint],
               records: list[dict[str, Any] | None], path: Path) -> Path:
    dims = [n for n, _ in points[0].coords] if points else []
    header = (["index", "key", *dims, "status", *spec.outputs, "elapsed_s", "error"])
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for p, rec in zip(points, records, strict=True):
            coords = dict(p.coords)
            error = "" if rec is None or is_finished(rec) else str(rec.get("error", ""))
            writer.writerow([p.index, p.key, *(coords[d] for d in dims), _status(rec),
                             *(_fmt(_output_value(rec, o)) for o in spec.outputs),
                             _fmt(_elapsed(rec)), error.splitlines()[0] if error else ""])
    tmp.replace(path)
    return path


def _elapsed(record: dict[str, Any] | None) -> float:
    """Seconds a point took; records written before the rename call it "wall_time_s"."""
    if not record:
        return float("nan")
    return float(record.get("elapsed_s", record.get("wall_time_s", float("nan"))))


def _fmt(x: float) -> str:
    return "" if not np.isfinite(x) else repr(float(x))


def to_dataset(spec: StudySpec, points: list[StudyPoint],
               records: list[dict[str, Any] | None]) -> Any:
    """xarray Dataset of a study: grid -> one dimension per varied name; zip -> "point";
    bootstrap -> "sample" (plus the nominal values and the bands)."""
    import xarray as xr

    attrs = {
        "study": spec.name, "description": spec.description, "reproduces": spec.reproduces,
        "mode": spec.mode, "run": ",".join(spec.run), "wall": spec.wall,
        "selection": spec.selection or "", "profiles": spec.profiles or "",
        "base_params": json.dumps(spec.base_params().to_dict(), sort_keys=True),
        "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "source": "endoforce study",
    }
    status = np.array([_status(r) for r in records], dtype=object)
    elapsed = np.array([_elapsed(r) for r in records])
    values = {o: np.array([_output_value(r, o) for r in records]) for o in spec.outputs}
    if spec.mode == "grid":
        dims = list(spec.varied_names)
        shape = tuple(len(v) for _, v in spec.vary)
        coords = {n: _coord_array(v) for n, v in spec.vary}
        data = {o: (dims, v.reshape(shape)) for o, v in values.items()}
        data["status"] = (dims, status.reshape(shape).astype(str))
        data["elapsed_s"] = (dims, elapsed.reshape(shape))
        ds = _with_point_curves(xr.Dataset(data, coords=coords, attrs=attrs), records,
                                dims, shape)
    elif spec.mode == "zip":
        coords = {n: ("point", _coord_array(v)) for n, v in spec.vary}
        coords["point"] = np.arange(len(points))
        data = {o: ("point", v) for o, v in values.items()}
        data["status"] = ("point", status.astype(str))
        data["elapsed_s"] = ("point", elapsed)
        ds = _with_point_curves(xr.Dataset(data, coords=coords, attrs=attrs), records,
                                ["point"], (len(points),))
    else:
        ds = _bootstrap_dataset(spec, points, records, values, status, elapsed, attrs)
    for name in list(ds.data_vars) + list(ds.coords):
        base = name.removesuffix("_nominal").removesuffix("_band")
        if base in OUTPUTS or base in CURVES or base in {n for n, *_ in describe()}:
            ds[name].attrs["units"] = CURVES.get(base) or unit_of(base)
        elif base in POINT_CURVES:
            ds[name].attrs["units"] = POINT_CURVES[base]
        elif base in ARC_CURVES:
            ds[name].attrs["units"] = ARC_CURVES[base][1]
    if "elapsed_s" in ds:
        ds["elapsed_s"].attrs["units"] = "s"
    for coord in ("r_nm", "s_nm"):
        if coord in ds.coords:
            ds[coord].attrs["units"] = "nm"
    return ds


def _with_point_curves(ds: Any, records: list[dict[str, Any] | None], dims: list[str],
                       shape: tuple[int, ...]) -> Any:
    """Add the stored curves of grid/zip points on a coordinate r_nm (the longest stored grid:
    a point with a smaller R_A is NaN beyond its own), and those of any-depth points on s_nm;
    curves no point stored are left out."""
    r_ref = _longest_grid(records, "r_nm")
    if r_ref is not None:
        ds = ds.assign_coords(r_nm=r_ref)
        for name, unit in POINT_CURVES.items():
            mat = _curve_rows(records, range(len(records)), name, r_ref, "r_nm")
            if mat is not None:
                ds[name] = ([*dims, "r_nm"], mat.reshape(*shape, r_ref.size))
                ds[name].attrs.update(units=unit, long_name=CURVE_DESCRIPTIONS[name])
    s_ref = _longest_grid(records, "s_nm")
    if s_ref is not None:
        ds = ds.assign_coords(s_nm=s_ref)
        for name, (stored, unit, text) in ARC_CURVES.items():
            mat = _curve_rows(records, range(len(records)), stored, s_ref, "s_nm")
            if mat is not None:
                ds[name] = ([*dims, "s_nm"], mat.reshape(*shape, s_ref.size))
                ds[name].attrs.update(units=unit, long_name=text)
    return ds


def _longest_grid(records: list[dict[str, Any] | None], x: str,
                  rows: list[int] | None = None) -> np.ndarray | None:
    """The longest stored curve grid ``x`` ("r_nm" of graph points, "s_nm" of any-depth
    points) among the finished records (of ``rows``), or None."""
    chosen = [records[i] for i in (range(len(records)) if rows is None else rows)]
    grids = [np.asarray(r["curves"][x], dtype=float) for r in chosen
             if is_finished(r) and r.get("curves", {}).get(x) and
             (x == "s_nm" or not is_arc_record(r))]
    return max(grids, key=lambda g: (g[-1], g.size)) if grids else None


def _curve_rows(records: list[dict[str, Any] | None], rows: Any, name: str, ref: np.ndarray,
                x: str) -> np.ndarray | None:
    """One row per record of ``rows``: its curve ``name`` on ``ref`` (NaN where it has none);
    None when no record has the curve."""
    rows = list(rows)
    mat = np.full((len(rows), ref.size), np.nan)
    have = False
    for k, i in enumerate(rows):
        curve = _curve(records[i], name, ref, x)
        if curve is not None:
            mat[k], have = curve, True
    return mat if have else None


def _coord_array(values: tuple[Any, ...]) -> np.ndarray:
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=str)
    return np.array(values, dtype=float)


def _bootstrap_dataset(spec: StudySpec, points: list[StudyPoint],
                       records: list[dict[str, Any] | None], values: dict[str, np.ndarray],
                       status: np.ndarray, elapsed: np.ndarray, attrs: dict[str, Any]) -> Any:
    import xarray as xr

    bs = spec.bootstrap
    assert bs is not None
    samples = [i for i, p in enumerate(points) if p.sample is not None and p.sample >= 0]
    nominal = next(i for i, p in enumerate(points) if p.sample == -1)
    coords: dict[str, Any] = {"sample": np.arange(len(samples))}
    for name, _, _ in bs.sample_ranges:
        coords[name] = ("sample", np.array([points[i].params.to_dict()[name] for i in samples]))
    coords["percentile"] = np.array([bs.bands[0], 50.0, bs.bands[1]])
    data: dict[str, Any] = {
        "status": ("sample", status[samples].astype(str)),
        "elapsed_s": ("sample", elapsed[samples]),
    }
    ok = np.array([is_finished(records[i]) for i in samples], dtype=bool)
    for o, v in values.items():
        data[o] = ("sample", v[samples])
        data[f"{o}_nominal"] = ((), v[nominal])
        data[f"{o}_band"] = ("percentile", percentile_band(v[samples][ok], coords["percentile"]))
    # the radial curves of graph samples on r_nm, those along s of any-depth samples on s_nm
    arc = {name: stored for name, (stored, _, _) in ARC_CURVES.items()}
    for x, curves in (("r_nm", {c: c for c in CURVES}), ("s_nm", arc)):
        ref = _longest_grid(records, x, [nominal, *samples])
        if ref is None:
            continue
        coords[x] = ref
        for c, stored in curves.items():
            mat = _curve_rows(records, samples, stored, ref, x)
            if mat is None:
                continue
            nom = _curve(records[nominal], stored, ref, x)
            data[c] = (("sample", x), mat)
            data[f"{c}_nominal"] = (x, nom if nom is not None else np.full(ref.size, np.nan))
            data[f"{c}_band"] = (("percentile", x),
                                 percentile_band(mat[ok], coords["percentile"], axis=0))
    attrs = dict(attrs, samples=bs.samples, seed=bs.seed,
                 resample=("halves" if bs.resample_halves else "none"), method=bs.method,
                 band_percentiles=f"{bs.bands[0]:g}-{bs.bands[1]:g}",
                 n_samples_ok=int(ok.sum()))
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _curve(record: dict[str, Any] | None, name: str, ref: np.ndarray,
           x: str = "r_nm") -> np.ndarray | None:
    """A record's curve ``name`` interpolated onto ``ref`` of its grid ``x`` ("r_nm" for the
    radial curves of a graph point, "s_nm" for those along s; an any-depth record's r_nm is a
    curve r(s), not a grid), NaN outside the record's own grid."""
    if not is_finished(record):
        return None
    curves = record.get("curves", {})
    if name not in curves or x not in curves or (x == "r_nm" and is_arc_record(record)):
        return None
    grid = np.asarray(curves[x], dtype=float)
    y = np.asarray([np.nan if v is None else v for v in curves[name]], dtype=float)
    return np.interp(ref, grid, y, left=np.nan, right=np.nan)


def _write_bands(spec: StudySpec, ds: Any, out: Path) -> None:
    lo, hi = spec.bootstrap.bands if spec.bootstrap else (5.0, 95.0)
    bands: dict[str, Any] = {"percentiles": [lo, 50.0, hi],
                             "n_samples_ok": int(ds.attrs["n_samples_ok"]),
                             "n_samples": int(ds.attrs["samples"]), "outputs": {}}
    for o in spec.outputs:
        band = ds[f"{o}_band"].values
        bands["outputs"][o] = {"unit": unit_of(o), "nominal": float(ds[f"{o}_nominal"]),
                               "low": float(band[0]), "median": float(band[1]),
                               "high": float(band[2])}
    write_json_atomic(out / BANDS_JSON, bands)
    for x, names, path in (("r_nm", CURVES, out / BANDS_CSV),
                           ("s_nm", ARC_CURVES, out / BANDS_ARC_CSV)):
        if x not in ds.coords:
            continue
        cols = {x: ds[x].values}
        for c in names:
            if c in ds:
                cols[f"{c}_nominal"] = ds[f"{c}_nominal"].values
                cols[f"{c}_low"] = ds[f"{c}_band"].values[0]
                cols[f"{c}_median"] = ds[f"{c}_band"].values[1]
                cols[f"{c}_high"] = ds[f"{c}_band"].values[2]
        table = np.column_stack(list(cols.values()))
        np.savetxt(path, table, delimiter=",", fmt="%.10g", comments="", header=",".join(cols))


def load_bands(out_dir: str | Path) -> dict[str, Any]:
    """The bootstrap bands of a finished uncertainty study (bands.json), for the report."""
    with open(Path(out_dir) / BANDS_JSON) as fh:
        return json.load(fh)
