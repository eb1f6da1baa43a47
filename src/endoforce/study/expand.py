"""Expansion of a study into its points: grid (Cartesian product), zip (lists side by side) and
bootstrap (a nominal point, then resampled halves and uniformly sampled parameters)
(docs/studies.md).
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
from pathlib import Path
from typing import Any

from endoforce.forces.bootstrap import bootstrap_draws
from endoforce.params import ParameterError, Params
from endoforce.study.schema import SETTING_NAMES, BootstrapSpec, StudyError, StudyPoint


def sweep_points(template: StudyPoint, vary: tuple[tuple[str, tuple[Any, ...]], ...],
                 mode: str, where: str = "study") -> list[StudyPoint]:
    """The points of a grid or zip sweep of ``vary`` over ``template``.

    ``template`` carries the base parameters and the fixed settings; a varied name is either a
    parameter or one of the settings "wall" and "selection". Raises StudyError naming the
    point whose parameter set is invalid.
    """
    names = tuple(name for name, _ in vary)
    values = (v for _, v in vary)
    combos = list(itertools.product(*values) if mode == "grid" else zip(*values, strict=True))
    points = []
    for index, combo in enumerate(combos):
        coords = tuple(zip(names, combo, strict=True))
        settings = {"wall": template.wall, "selection": template.selection}
        changes = {}
        for name, value in coords:
            if name in SETTING_NAMES:
                settings[name] = value
            else:
                changes[name] = value
        try:
            params = template.params.replace(**changes)
        except ParameterError as exc:
            desc = ", ".join(f"{k}={v!r}" for k, v in coords)
            raise StudyError(f"{where}: point {index} ({desc}): {exc}") from None
        points.append(dataclasses.replace(template, index=index, coords=coords, params=params,
                                          **settings))
    return points


def bootstrap_points(template: StudyPoint, bootstrap: BootstrapSpec,
                     n_halves: int) -> list[StudyPoint]:
    """Nominal point (sample -1) then the resampled ones; deterministic in the seed.

    ``n_halves`` is the number of selected halves (:func:`count_halves`; 0 without traced
    profiles); each sample draws that many of them with replacement when
    ``bootstrap.resample_halves``, and its sampled parameters uniformly in their ranges, by
    :func:`endoforce.forces.bootstrap.bootstrap_draws` (the draws of ``endoforce forces --bands``).
    A point stores its drawn halves sorted (the mean does not depend on their order). With
    ``bootstrap.method == "parametric"`` a sample keeps no halves but the parametric draw
    (seed, i) of the full set's fit (the i-th draw of ``--bands --band-method parametric``).
    """
    all_halves = tuple(range(n_halves)) if n_halves else None
    points = [dataclasses.replace(template, index=0, coords=(("sample", -1),),
                                  halves=all_halves, sample=-1)]
    base: Params = template.params
    parametric = bootstrap.method == "parametric"
    resampled = bootstrap.resample_halves and not parametric
    draws = bootstrap_draws(n_halves if resampled else 0, bootstrap.samples,
                            bootstrap.seed, bootstrap.sample_ranges)
    for i, draw in enumerate(draws):
        halves = all_halves if draw.halves is None else tuple(sorted(draw.halves))
        points.append(dataclasses.replace(
            template, index=i + 1, coords=(("sample", i),), params=base.replace(**draw.params),
            halves=None if parametric else halves, sample=i,
            parametric_draw=(bootstrap.seed, i) if parametric else None))
    return points


def count_halves(profiles: str, selection: str | None, voxel_nm: float | None,
                 profile_fit: str = "auto") -> int:
    """Number of halves the forces stage (``endoforce.forces.stage.required_force``) loads from
    ``profiles``: the graph loader's (docs/model.md §2) or the meridian loader's (§12.1), as
    ``profile_fit`` and the tracing decide; a point's ``halves`` index that set."""
    # the stage's own choice of loader, so that the two cannot disagree
    from endoforce.forces.meridian.ingest import load_meridians
    from endoforce.forces.meridian.stacked import resolve_slices
    from endoforce.forces.stage import graph_profiles

    # IMOD slices read as the stage reads them (stacked or through the axis, docs/model.md §12.1)
    sources = resolve_slices([profiles], voxel_nm,
                             "through-axis" if profile_fit == "gaussian" else "auto")
    graph = graph_profiles(sources, voxel_nm, selection, profile_fit)
    if graph is not None:
        return len(graph[0].halves)
    return len(load_meridians(sources, voxel_nm=voxel_nm, selection=selection).halves)


def takes_graph(profiles: str, selection: str | None, voxel_nm: float | None,
                profile_fit: str = "auto") -> bool:
    """Whether the forces stage fits ``profiles`` by the Gaussian of a graph (docs/model.md §2)
    rather than the arc-length spline (§12.1), as :func:`count_halves` decides it."""
    from endoforce.forces.meridian.stacked import resolve_slices
    from endoforce.forces.stage import graph_profiles

    sources = resolve_slices([profiles], voxel_nm,
                             "through-axis" if profile_fit == "gaussian" else "auto")
    return graph_profiles(sources, voxel_nm, selection, profile_fit) is not None


def file_sha256(path: str | Path) -> str:
    """Content hash of a file (points are keyed by their profiles' content, not path)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
