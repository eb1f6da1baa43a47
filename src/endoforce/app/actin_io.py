"""Growth-model files: growth_profile.csv (docs/model.md §10), the Fig. 5-like PNG and the
added-network PNG."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np

from endoforce.actin.profiles import GROWTH_PROFILE_COLUMNS
from endoforce.actin.result import GrowthResult

__all__ = ["GROWTH_PROFILE_COLUMNS", "read_growth_profile", "write_growth_outputs",
           "write_growth_profile_csv"]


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
    """Write growth_profile.csv (``profiles.write_growth_profile_csv``), growth_fig5.png and
    growth_added_volume.png.

    ``g`` is evaluated at result.r_nm (reference radius); f_target_mpa (on the same grid,
    spatial) is written as NaN when None. The figures need ``result.network``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    r = result.r_nm
    csv_path = write_growth_profile_csv(out / "growth_profile.csv", result,
                                        np.asarray(g(r), dtype=float), f_target_mpa)
    paths = {"growth_profile.csv": csv_path}
    if figure:  # drawn by the enclosing background worker, if any (endoforce.app.background)
        from endoforce.app.background import draw_now, job

        figures = "endoforce.app.actin_figures"
        paths["growth_fig5.png"], paths["growth_added_volume.png"] = draw_now(
            [job(f"{figures}:growth_figure", result, path=out / "growth_fig5.png"),
             job(f"{figures}:added_volume_figure", result,
                 path=out / "growth_added_volume.png")])
    return paths


def write_growth_profile_csv(path: str | Path, result: GrowthResult, g: np.ndarray,
                             f_target_mpa: np.ndarray | None = None) -> Path:
    """Write growth_profile.csv: one row per output grid point r_nm = result.r_nm.

    Columns (docs/model.md §10, docs/growth.md "growth_profile.csv"):

    ``r_nm``
        the grid; the reference radius R for ``g``, the spatial position x for ``f_target_mpa``
        and ``f_sim_mpa`` (both on the membrane; f_sim_mpa is 0 where the network edge has
        pulled in). The contract's four columns, unchanged.
    ``g``, ``f_target_mpa``, ``f_sim_mpa``
        growth profile g(R = r_nm); required force f_A(x = r_nm) (NaN when none); simulated
        traction f_A^sim(x = r_nm), MPa.
    ``R_nm``, ``x_nm``, ``f_sim_face_mpa``
        the material face point R = r_nm, the spatial position x(R) = R + u_r where it sits on
        the membrane, and the traction f_A^sim(x(R)) there. These rows cover the whole
        deformed face (x_nm ends at the network edge x(R_A), which may lie beyond R_A), so
        integral 2 pi x f dx over (x_nm, f_sim_face_mpa) is the net force of the network: zero.

    Parameters
    ----------
    path : file to write.
    result : the growth state (its r_nm, f_sim_mpa and face samples).
    g : growth profile on result.r_nm (reference radius; the membrane position x in the
        membrane growth frame, ``result.growth_frame``).
    f_target_mpa : required force on result.r_nm (spatial), or None.
    """
    path = Path(path)
    r = np.asarray(result.r_nm, dtype=float)
    g = np.asarray(g, dtype=float)
    target = np.full_like(r, np.nan) if f_target_mpa is None else np.asarray(
        f_target_mpa, dtype=float)
    for name, arr in (("g", g), ("f_target_mpa", target)):
        if arr.shape != r.shape:
            raise ValueError(f"{name} has shape {arr.shape}, r_nm has {r.shape}")
    x = result.spatial_position(r)
    face_f = result.face_f_mpa if result.face_f_mpa is not None else np.interp(
        result.face_x_nm, r, result.f_sim_mpa)
    f_face = np.interp(r, result.face_R_nm, face_f)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(GROWTH_PROFILE_COLUMNS)
        for row in zip(r, g, target, result.f_sim_mpa, r, x, f_face, strict=True):
            w.writerow([f"{float(v):.10g}" for v in row])
    return path
