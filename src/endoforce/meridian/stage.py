"""The forces stage on membranes of any depth (docs/model.md §12): traced halves -> mean
meridian -> required actin force, with bootstrap bands over the halves.

:func:`meridian_forces` is what ``endoforce forces`` runs on profiles that fold back (or with the
any-depth options), and what ``endoforce sites`` runs per site.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from endoforce.balance import ForceBalance, solve_balance
from endoforce.bootstrap import BAND_PERCENTILES, bootstrap_draws, percentile_band
from endoforce.params import Params
from endoforce.results import Progress, Status, quiet, worst_status
from endoforce.tracings import ProfileError, TracedProfile

if TYPE_CHECKING:
    from endoforce.meridian.ingest import MeanMeridian, MeridianSet

#: The scalars that get bands, and their summary.json names.
BAND_KEYS = {"F_A_pN": "F_A_band_pN", "F_axial_pN": "F_axial_band_pN",
             "F_axial_res_pN": "F_axial_res_band_pN"}


@dataclass(frozen=True)
class Bands:
    """Bootstrap bands of the headline forces over resampled halves.

    Attributes
    ----------
    bands : summary name (``F_A_band_pN``, ...) -> (5th, 95th percentile), pN.
    samples : scalar name -> the values of the draws that succeeded.
    n_draws, n_failed : draws made, and draws whose forces could not be computed (their
        errors are in ``errors``, first few).
    """

    bands: dict[str, tuple[float, float]]
    samples: dict[str, np.ndarray]
    n_draws: int
    n_failed: int
    errors: tuple[str, ...] = ()

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {k: list(v) for k, v in self.bands.items()}
        out.update(bands_n_draws=self.n_draws, bands_n_failed=self.n_failed)
        return out


def bootstrap_bands(n_halves: int, draw: Callable[[np.ndarray], dict[str, float]],
                    n_draws: int, seed: int = 0) -> Bands:
    """Resample ``n_halves`` halves with replacement ``n_draws`` times
    (:func:`endoforce.bootstrap.bootstrap_draws`, the draws of a bootstrap study too);
    ``draw(indices)`` gives the scalars of one resample. A draw that fails (a resample with no
    pulling region, ...) is counted and left out, never silently replaced."""
    values: dict[str, list[float]] = {k: [] for k in BAND_KEYS}
    errors: list[str] = []
    for one in bootstrap_draws(n_halves, n_draws, seed):
        try:
            got = draw(np.asarray(one.halves, dtype=int))
        except (ValueError, ArithmeticError) as exc:
            errors.append(f"{type(exc).__name__}: {exc}")
            continue
        for k in values:
            values[k].append(float(got[k]))
    samples = {k: np.asarray(v, float) for k, v in values.items()}
    bands = {}
    for k, name in BAND_KEYS.items():
        if np.isfinite(samples[k]).any():
            lo, hi = percentile_band(samples[k], BAND_PERCENTILES)
            bands[name] = (float(lo), float(hi))
    return Bands(bands, samples, n_draws, len(errors), tuple(errors[:5]))


@dataclass(frozen=True)
class MeridianRun:
    """The any-depth forces of one site: the balance, its mean meridian, the bands."""

    balance: ForceBalance
    mean: MeanMeridian | None = None
    bands: Bands | None = None
    sources: tuple[str, ...] = ()
    elapsed_s: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def status(self) -> Status:
        """Worst of the wall solve, the meridian fit and (stopped) any failed band draws."""
        parts = [self.balance.status]
        if self.mean is not None:
            parts.append(self.mean.status)
        if self.bands is not None and self.bands.n_failed:
            parts.append(Status.STOPPED)
        return worst_status(*parts)

    def summary(self) -> dict[str, Any]:
        """The forces summary.json of a membrane of any depth (docs/model.md §10, §12.7)."""
        out = self.balance.summary()
        out.update(forces_status=str(self.status), forces_elapsed_s=self.elapsed_s,
                   profile_fit="spline" if self.mean is not None else "gaussian")
        if self.mean is not None:
            fit = self.mean.summary()
            out.update(profiles=list(self.sources), halves_used=fit["n_halves"],
                       skipped_contours=[str(s) for s in self.mean.skipped],
                       profile_fit_status=fit["status"],
                       profile_fit_rms_nm=fit["rms_residual_nm"],
                       profile_fit_smoothing_nm2=fit["smoothing_nm2"],
                       profile_s_end_nm=fit["s_end_nm"])
        if self.bands is not None:
            out.update(self.bands.summary())
        out["params"] = self.balance.params.to_dict()
        return out


def site_profiles(path: str | Path, object_id: str | None,
                  voxel_nm: float | None) -> list[TracedProfile] | list[str]:
    """The traced profiles of one site: the whole file, or the profiles of one IMOD object."""
    if object_id is None:
        return [str(path)]
    from endoforce.tracings import read_tracing

    tracing = read_tracing(path, voxel_nm=voxel_nm)
    chosen = [p for p in tracing.profiles if p.profile_id.split(":")[1:2] == [object_id]]
    if not chosen:
        raise ProfileError(f"{path}: no profiles of object {object_id}")
    return chosen


def meridian_forces(params: Params | None,
                    profiles: Sequence[str | Path | TracedProfile] | MeridianSet, *,
                    selection: str | None = None, voxel_nm: float | None = None,
                    wall: str = "continuum", coat: str = "flat", direction: str = "normal",
                    coat_along: str = "arc", membrane_form: str = "full", bands: int = 0,
                    seed: int = 0, smoothing: float | None = None,
                    halves: Sequence[int] | None = None,
                    wall_options: dict[str, Any] | None = None,
                    include_membrane: bool = True, include_coat: bool = True,
                    progress: Progress = quiet) -> MeridianRun:
    """Required actin force on traced membranes of any depth (docs/model.md §12).

    Parameters
    ----------
    params : model parameters (default the baseline).
    profiles : tracing files / in-memory profiles, or a loaded :class:`MeridianSet`.
    selection, voxel_nm : named selection of halves; voxel size of IMOD coordinates, nm.
    wall, coat, direction, coat_along, membrane_form : the model options of
        :func:`endoforce.balance.solve_balance`.
    bands : bootstrap draws over the halves for the 5-95 % bands (0: none).
    seed : seed of the bootstrap draws.
    smoothing : fixed smoothing weight of the meridian fit, nm^2 (default chosen by GCV).
    halves : indices into the loaded halves (a bootstrap draw of a study point, repeats
        allowed; :meth:`MeridianSet.mean`, at the full set's smoothing weight); default all.
    """
    from endoforce.meridian.ingest import MeridianSet, load_meridians

    t0 = time.perf_counter()
    params = Params() if params is None else params
    loaded = profiles if isinstance(profiles, MeridianSet) else load_meridians(
        profiles, voxel_nm=voxel_nm, selection=selection)
    for skipped in loaded.skipped:
        progress(f"skipped {skipped}")
    mean = loaded.mean(halves, smoothing=smoothing)
    m = mean.meridian
    neck = "" if m.neck_radius_nm is None else f", neck radius {m.neck_radius_nm:.1f} nm"
    progress(f"mean meridian: {len(mean.halves)} halves, depth {m.depth_nm:.1f} nm{neck}, "
             f"arc length {m.s_nm[-1]:.1f} nm, fit rms {mean.rms_residual_nm:.3f} nm "
             f"({mean.smoothing_criterion} smoothing {mean.smoothing:.3g} nm^2, {mean.status})")
    options = dict(wall=wall, coat=coat if include_coat else "none", direction=direction,
                   coat_along=coat_along, membrane_form=membrane_form,
                   include_membrane=include_membrane, wall_options=wall_options)
    balance = solve_balance(m, params, **options)
    progress(f"F_A = {balance.F_A_pN:.1f} pN, R_W = {balance.R_W_nm:.2f} nm, F_axial = "
             f"{balance.F_axial_pN:.1f} pN (resultant {balance.F_axial_res_pN:.1f} pN)")
    band = None
    if bands:
        progress(f"bands: {bands} bootstrap draws over {len(loaded.halves)} halves")

        def draw(idx: np.ndarray) -> dict[str, float]:
            b = solve_balance(loaded.mean(idx, smoothing=mean.smoothing).meridian, params,
                              **options)
            return {"F_A_pN": b.F_A_pN, "F_axial_pN": b.F_axial_pN,
                    "F_axial_res_pN": b.F_axial_res_pN}

        band = bootstrap_bands(len(loaded.halves), draw, bands, seed)
        if band.n_failed:
            progress(f"bands: {band.n_failed} of {bands} draws failed ({band.errors[0]})")
    return MeridianRun(balance=balance, mean=mean, bands=band,
                       sources=tuple(str(s) for s in loaded.sources),
                       elapsed_s=time.perf_counter() - t0)
