"""Figures of a study: each output against each varied parameter; bands for bootstrap studies.

Reads results.nc only (plotting imports results, never the reverse). Uses matplotlib's
object API (no pyplot state), so it is safe in workers and in tests.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from endoforce.study.results import ARC_CURVES, CURVES, RESULTS_NC

#: At most this many lines (combinations of the other grid dimensions) per figure.
MAX_LINES = 12


def plot_study(out_dir: str | Path) -> list[Path]:
    """Draw every output against every varied parameter into out_dir/plots/; returns the PNGs."""
    import xarray as xr

    out = Path(out_dir)
    plots = out / "plots"
    plots.mkdir(exist_ok=True)
    with xr.open_dataset(out / RESULTS_NC, engine="h5netcdf") as ds:
        ds = ds.load()
    if ds.attrs.get("mode") == "bootstrap":
        return _plot_bootstrap(ds, plots)
    # curves (on r_nm, or s_nm at any depth) are drawn per point by plot_curves, not against
    # the parameters
    grids = ("r_nm", "s_nm")
    outputs = [v for v in ds.data_vars if v not in ("status", "elapsed_s")
               and not set(grids) & set(ds[v].dims)]
    if ds.attrs.get("mode") == "zip":
        varied = [c for c in ds.coords if c not in ("point", *grids)]
    else:
        varied = [d for d in ds.dims if d not in grids]
    paths = []
    for output in outputs:
        for dim in varied:
            paths.append(_plot_one(ds, output, dim, varied, plots))
    return paths + plot_curves(out, ds.attrs.get("study", ""))


#: Curves stored per point (endoforce.study.evaluate) and their axis labels; overlaid per point
#: they are the paper's curve figures (f_A: Figs. A1c, A3-A5; g: Figs. A7-A9).
CURVE_LABELS = {"f_A_mpa": "$f_A$ (MPa)", "fW_plus_P0_mpa": "$f_W + P_0$ (MPa)",
                "g": "growth profile g"}
#: Curves of any-depth points (docs/model.md §12): (x, y) stored names and axis labels, and the
#: figure's name; the membrane is drawn as z(r), the force along the arc length s.
ARC_FIGURES = {"meridian": ("r_nm", "z_nm", "r [nm]", "z [nm]"),
               "f_A_z_mpa": ("s_nm", "f_A_z_mpa", "s [nm]", r"$f_A \cdot e_z$ (MPa)"),
               "f_A_n_mpa": ("s_nm", "f_A_n_mpa", "s [nm]", r"$f_A \cdot n$ (MPa)")}


def plot_curves(out_dir: str | Path, title: str = "") -> list[Path]:
    """Overlay each stored curve of every finished point (one line per point, labelled by its
    varied values) into out_dir/plots/curve_<name>.png; returns the PNGs.

    Points on the any-depth balance (a membrane that folds back) have no radial curves: they
    are drawn along s in their own figures (curve_meridian.png, curve_f_A_z_mpa.png, ...), and
    a radial figure says how many points it leaves out."""
    import json

    out = Path(out_dir)
    records = []
    for path in sorted((out / "points").glob("*.json")):
        rec = json.loads(path.read_text())
        if rec.get("status") == "ok" and rec.get("curves", {}).get("r_nm"):
            records.append(rec)
    records.sort(key=lambda rec: rec.get("index", 0))
    arc = [rec for rec in records if "s_nm" in rec["curves"]]
    radial = [rec for rec in records if "s_nm" not in rec["curves"]]
    note = (f"{len(arc)} point(s) on the any-depth balance left out: their curves are along s"
            if arc and radial else "")
    paths = []
    for name, label in CURVE_LABELS.items():
        lines = [rec for rec in radial if name in rec["curves"]][:MAX_LINES]
        if lines:
            paths.append(_overlay(out, name, lines, ("r_nm", name, "r [nm]", label), title,
                                  note))
    for name, axes in ARC_FIGURES.items():
        lines = [rec for rec in arc if axes[1] in rec["curves"]][:MAX_LINES]
        if lines:
            paths.append(_overlay(out, name, lines, axes, title, ""))
    return paths


def _overlay(out: Path, name: str, lines: list[dict[str, Any]], axes: tuple[str, ...],
             title: str, note: str) -> Path:
    """One figure of the curve ``axes[1]`` against ``axes[0]``, a line per point record."""
    x, y, xlabel, ylabel = axes
    fig = Figure(figsize=(5.5, 3.8), layout="constrained")
    ax = fig.add_subplot()
    for rec in lines:
        text = ", ".join(f"{k}={_short(v)}" for k, v in rec.get("coords", {}).items())
        ax.plot(rec["curves"][x], rec["curves"][y], lw=1.2, label=text or None)
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set(xlabel=xlabel, ylabel=ylabel)
    ax.set_title(f"{title}: {name} per point" + (f"\n({note})" if note else ""), fontsize=9)
    if name == "meridian":
        ax.set_aspect("equal", adjustable="datalim")
    if len(lines) > 1:
        ax.legend(fontsize=6)
    path = out / "plots" / f"curve_{name}.png"
    path.parent.mkdir(exist_ok=True)
    fig.savefig(path, dpi=120)
    return path


def _label(ds: Any, name: str) -> str:
    unit = ds[name].attrs.get("units", "")
    return f"{name} [{unit}]" if unit and unit != "1" else name


def _plot_one(ds: Any, output: str, dim: str, varied: list[str], plots: Path) -> Path:
    fig = Figure(figsize=(5.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    x = ds[dim].values
    categorical = x.dtype.kind in "US"
    if ds.attrs.get("mode") == "zip":
        lines = [({}, ds[output].values, x)]
    else:
        others = [d for d in varied if d != dim]
        combos = list(itertools.product(*(range(ds.sizes[d]) for d in others)))[:MAX_LINES]
        lines = []
        for combo in combos:
            sel = dict(zip(others, combo, strict=True))
            label = {d: ds[d].values[i] for d, i in sel.items()}
            lines.append((label, ds[output].isel(sel).values, x))
    for label, y, xs in lines:
        text = ", ".join(f"{k}={_short(v)}" for k, v in label.items()) or None
        xs_plot = np.arange(len(xs)) if categorical else xs
        order = np.arange(len(xs)) if categorical else np.argsort(xs)
        ax.plot(xs_plot[order], np.asarray(y)[order], "o-", label=text)
    if categorical:
        ax.set_xticks(np.arange(len(x)), [str(v) for v in x])
    ax.set_xlabel(_label(ds, dim))
    ax.set_ylabel(_label(ds, output))
    ax.set_title(f"{ds.attrs.get('study', '')}: {output} vs {dim}", fontsize=9)
    if len(lines) > 1:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    path = plots / f"{output}_vs_{dim}.png"
    fig.savefig(path, dpi=120)
    return path


def _short(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, (float, np.floating)) else str(v)


def _plot_bootstrap(ds: Any, plots: Path) -> list[Path]:
    paths = []
    pct = ds["percentile"].values
    scalars = [v[: -len("_band")] for v in ds.data_vars if v.endswith("_band")
               and v[: -len("_band")] not in CURVES and v[: -len("_band")] not in ARC_CURVES]
    for name in scalars:
        fig = Figure(figsize=(5.0, 3.6), layout="constrained")
        ax = fig.add_subplot()
        values = ds[name].values
        values = values[np.isfinite(values)]
        if values.size:
            ax.hist(values, bins=min(30, max(5, values.size // 5)), color="0.7")
        band = ds[f"{name}_band"].values
        for q, v, style in zip(pct, band, (":", "-", ":"), strict=True):
            ax.axvline(v, color="k", ls=style, label=f"{q:g}%: {v:.4g}")
        ax.axvline(float(ds[f"{name}_nominal"]), color="C3", label="nominal")
        ax.set_xlabel(_label(ds, name))
        ax.set_ylabel("samples")
        ax.legend(fontsize=7)
        path = plots / f"{name}_bootstrap.png"
        fig.savefig(path, dpi=120)
        paths.append(path)
    for name in (*CURVES, *ARC_CURVES):
        if name not in ds:
            continue
        x = "r_nm" if name in CURVES else "s_nm"
        fig = Figure(figsize=(5.0, 3.6), layout="constrained")
        ax = fig.add_subplot()
        r = ds[x].values
        band = ds[f"{name}_band"].values
        ax.fill_between(r, band[0], band[2], color="C0", alpha=0.3,
                        label=f"{pct[0]:g}-{pct[2]:g}%")
        ax.plot(r, band[1], color="C0", label="median")
        ax.plot(r, ds[f"{name}_nominal"].values, color="C3", ls="--", label="nominal")
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_xlabel(f"{x[0]} [nm]")
        ax.set_ylabel(_label(ds, name))
        ax.legend(fontsize=7)
        path = plots / f"{name}_band.png"
        fig.savefig(path, dpi=120)
        paths.append(path)
    return paths
