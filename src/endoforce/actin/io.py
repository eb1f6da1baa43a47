"""Growth-model files: growth_profile.csv (docs/model.md §10) and the Fig. 5-like PNG."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np

from endoforce.actin.profiles import GROWTH_PROFILE_COLUMNS, write_growth_profile_csv
from endoforce.actin.result import GrowthResult

__all__ = ["GROWTH_PROFILE_COLUMNS", "read_growth_profile", "write_growth_outputs"]


def read_growth_profile(path: str | Path) -> Callable[[np.ndarray], np.ndarray]:
    """g(R) from a CSV with columns r_nm, g (header required), linearly interpolated.

    Outside the tabulated range g is held at its end values. A growth_profile.csv written here
    reads back as its profile (its r_nm, g columns are R, g).
    """
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or "r_nm" not in rows[0] or "g" not in rows[0]:
        raise ValueError(f"{path}: need a header with columns r_nm and g")
    r = np.array([float(row["r_nm"]) for row in rows])
    g = np.array([float(row["g"]) for row in rows])
    order = np.argsort(r)
    r, g = r[order], g[order]
    if np.any(np.diff(r) <= 0):
        raise ValueError(f"{path}: r_nm values must be distinct")

    def profile(R_nm: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(R_nm, dtype=float), r, g)
    return profile


def write_growth_outputs(result: GrowthResult, g: Callable[[np.ndarray], np.ndarray],
                         f_target_mpa: np.ndarray | None, out_dir: str | Path,
                         figure: bool = True) -> dict[str, Path]:
    """Write growth_profile.csv (``profiles.write_growth_profile_csv``) and growth_fig5.png.

    ``g`` is evaluated at result.r_nm (reference radius); f_target_mpa (on the same grid,
    spatial) is written as NaN when None. The figure needs ``result.network``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    r = result.r_nm
    csv_path = write_growth_profile_csv(out / "growth_profile.csv", result,
                                        np.asarray(g(r), dtype=float), f_target_mpa)
    paths = {"growth_profile.csv": csv_path}
    if figure:  # drawn by the enclosing background worker, if any (endoforce.background)
        from endoforce.background import draw_now, job

        paths["growth_fig5.png"], = draw_now([job("endoforce.actin.figures:growth_figure",
                                                  result, path=out / "growth_fig5.png")])
    return paths
