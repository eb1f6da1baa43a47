"""Files of physics results that have no stage of their own (docs/model.md §10): the wall
sensitivity of ``endoforce wall-sensitivity`` (Fig. A6) and synthetic tracings of a known
meridian (the closed loop's test inputs, docs/anydepth.md)."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from endoforce.forces.meridian.geometry import Meridian
from endoforce.forces.meridian.synthetic import synthetic_contours
from endoforce.jsonio import write_json_atomic

if TYPE_CHECKING:
    from endoforce.forces.wall_sensitivity import WallSensitivity


def write_wall_sensitivity(result: WallSensitivity, out_dir: str | Path, *,
                           figures: bool = True) -> list[Path]:
    """alpha_T.csv (r_nm, fW_plus_P0_mpa, alpha_T_mpa), fW_plus_Pn.csv (one column per
    pressure), summary.json and, with ``figures``, wall_sensitivity_a.png and
    wall_sensitivity_b.png (Fig. A6 a and b)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [_write_csv(out / "alpha_T.csv", ["r_nm", "fW_plus_P0_mpa", "alpha_T_mpa"],
                        [result.r_nm, result.fW_plus_P0_mpa, result.alpha_T_mpa]),
             _write_csv(out / "fW_plus_Pn.csv",
                        ["r_nm", *(f"fW_plus_P_{p:g}_mpa" for p in result.pressures_mpa)],
                        [result.r_nm, *result.fW_plus_P_mpa])]
    if figures:
        from endoforce.app import plots

        fig_a, fig_b = plots.wall_sensitivity_figures(result)
        paths += [plots.save(fig_a, out / "wall_sensitivity_a.png"),
                  plots.save(fig_b, out / "wall_sensitivity_b.png")]
    paths.append(write_json_atomic(out / "summary.json", result.summary()))
    return paths


def _write_csv(path: Path, header: list[str], columns: Sequence[np.ndarray]) -> Path:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for row in zip(*columns, strict=True):
            writer.writerow([f"{v:.6g}" for v in row])
    return path


def write_synthetic_tracings(meridian: Meridian, path: str | Path, n_contours: int = 12,
                             noise_nm: float = 0.5, spacing_nm: float = 1.0, seed: int = 0,
                             offset_nm: float = 0.0) -> Path:
    """Write :func:`~endoforce.forces.meridian.synthetic.synthetic_contours` as the CSV that
    :func:`endoforce.forces.tracings.read_tracing` reads (``profile_id,x_nm,z_nm``; ids
    ``synthetic-01``, ...). Returns the path."""
    path = Path(path)
    rows = ["profile_id,x_nm,z_nm"]
    for i, (x, z) in enumerate(synthetic_contours(meridian, n_contours, noise_nm, spacing_nm,
                                                  seed, offset_nm), start=1):
        rows.extend(f"synthetic-{i:02d},{xi:.6f},{zi:.6f}" for xi, zi in zip(x, z, strict=True))
    path.write_text("\n".join(rows) + "\n")
    return path
