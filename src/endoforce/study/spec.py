"""A validated study (docs/studies.md): what to sweep, what to run, what to tabulate.

Built by :func:`endoforce.study.parse.load_study` from a TOML file or a dict; expands into its
points through :mod:`endoforce.study.expand`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from endoforce.params import Params
from endoforce.study.expand import (
    bootstrap_points,
    count_halves,
    file_sha256,
    sweep_points,
    takes_graph,
)
from endoforce.study.schema import BootstrapSpec, StudyError, StudyPoint

__all__ = ["BootstrapSpec", "StudyError", "StudyPoint", "StudySpec"]


@dataclass(frozen=True)
class StudySpec:
    """A validated study: what to sweep, what to run, what to tabulate.

    Attributes
    ----------
    name, description, reproduces : labels (``reproduces`` names the paper table or figure).
    mode : "grid" (Cartesian product), "zip" (lists side by side) or "bootstrap".
    run : stages per point: "forces", then optionally "growth" (one forward simulation from
        the paper's tanh profile) and/or "invert" (the growth-profile inversion).
    outputs : scalar outputs to tabulate (keys of :data:`endoforce.study.stages.OUTPUTS`).
    base : parameter overrides applied to the baseline of docs/model.md §1, canonical units.
    vary : (name, values) of the varied dimensions, in file order; names are parameters or
        the settings "wall" and "selection".
    wall, selection, profiles : fixed run settings (when not varied).
    voxel_nm : voxel size of an IMOD tracing in ``profiles``, nm.
    forces_options : keyword arguments passed to compute_forces ([forces] table).
    growth_options : options of the forward growth run ([growth] table).
    invert_options : keyword arguments passed to the inversion.
    regrow_options : options of the Table A2 regrowth ([regrow] table).
    bootstrap : the uncertainty-mode settings (mode "bootstrap" only).
    cluster : options for a dask-jobqueue cluster (``scheduler="slurm"`` or ``"pbs"``).
    source : the study file, if read from one.
    """

    name: str
    mode: str
    run: tuple[str, ...]
    outputs: tuple[str, ...]
    base: tuple[tuple[str, Any], ...]
    vary: tuple[tuple[str, tuple[Any, ...]], ...]
    wall: str = "continuum"
    selection: str | None = None
    profiles: str | None = None
    voxel_nm: float | None = None
    description: str = ""
    reproduces: str = ""
    forces_options: tuple[tuple[str, Any], ...] = ()
    growth_options: tuple[tuple[str, Any], ...] = ()
    invert_options: tuple[tuple[str, Any], ...] = ()
    regrow_options: tuple[tuple[str, Any], ...] = ()
    bootstrap: BootstrapSpec | None = None
    cluster: tuple[tuple[str, Any], ...] = ()
    source: str | None = None
    _where: str = field(default="study", repr=False, compare=False)

    @property
    def varied_names(self) -> tuple[str, ...]:
        """Names of the varied dimensions, in file order."""
        return tuple(name for name, _ in self.vary)

    def base_params(self) -> Params:
        """The baseline with the [base] overrides applied."""
        return Params().replace(**dict(self.base))

    def points(self) -> list[StudyPoint]:
        """Expand the study into its points (validates every parameter set)."""
        template = StudyPoint(
            index=0, coords=(), params=self.base_params(), wall=self.wall,
            selection=self.selection, profiles=self.profiles,
            profiles_sha256=file_sha256(self.profiles) if self.profiles else None,
            run=self.run, forces_options=self.forces_options,
            growth_options=self.growth_options, invert_options=self.invert_options,
            regrow_options=self.regrow_options, voxel_nm=self.voxel_nm)
        if self.mode == "bootstrap":
            if self.bootstrap is None:
                raise StudyError(f"{self._where}: mode 'bootstrap' needs a [bootstrap] table")
            fit = dict(self.forces_options).get("profile_fit", "auto")
            if (self.bootstrap.method == "parametric" and self.profiles
                    and takes_graph(self.profiles, self.selection, self.voxel_nm, fit)):
                raise StudyError(f"{self._where}: [bootstrap] method = 'parametric' re-traces "
                                 "the spline meridian (docs/model.md §12.7), but these profiles "
                                 "take the Gaussian fit of a graph; set [forces] profile_fit = "
                                 "'spline' or method = 'resample'")
            n_halves = (count_halves(self.profiles, self.selection, self.voxel_nm, fit)
                        if self.profiles else 0)
            return bootstrap_points(template, self.bootstrap, n_halves)
        return sweep_points(template, self.vary, self.mode, self._where)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able description (written to study.json beside the results)."""
        return {
            "name": self.name, "description": self.description, "reproduces": self.reproduces,
            "mode": self.mode, "run": list(self.run), "outputs": list(self.outputs),
            "base": dict(self.base), "vary": {k: list(v) for k, v in self.vary},
            "wall": self.wall, "selection": self.selection, "profiles": self.profiles,
            "voxel_nm": self.voxel_nm,
            "forces": dict(self.forces_options), "growth": dict(self.growth_options),
            "invert": dict(self.invert_options), "regrow": dict(self.regrow_options),
            "bootstrap": None if self.bootstrap is None else {
                "samples": self.bootstrap.samples, "seed": self.bootstrap.seed,
                "resample_halves": self.bootstrap.resample_halves,
                "method": self.bootstrap.method,
                "bands": list(self.bootstrap.bands),
                "sample": {n: [lo, hi] for n, lo, hi in self.bootstrap.sample_ranges}},
            "source": self.source,
        }
