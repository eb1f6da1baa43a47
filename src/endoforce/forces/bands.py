"""The bands of the headline forces (docs/model.md §12.7 "Bands"): the draws of a traced site
and the 5-95 % percentiles of the forces over them.

Two ways to draw, ``band_method``:

- ``"resample"``: the traced halves resampled with replacement
  (:func:`endoforce.forces.bootstrap.bootstrap_draws`, the draws of a bootstrap study too), each
  draw refitted with its own smoothing weight.
- ``"parametric"``: the fitted meridian re-traced at the traced points with fresh Gaussian
  noise of the tracing's own size (:mod:`endoforce.forces.meridian.resample`), each draw
  refitted with its own smoothing weight.
- ``"both"`` (the default): the same number of draws with each, and as the band the envelope of
  the two, [the lower of the two lows, the higher of the two highs] (:func:`envelope_bands`):
  on synthetic tracings the parametric bands held the truth where resampling 24 halves saw too
  little of the noise, and on real tracings the resampled halves see differences between halves
  (a section off the axis, a pit not quite axisymmetric) that the parametric draws cannot
  (docs/anydepth.md "How far the bands can be trusted").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from endoforce.choices import BAND_METHODS
from endoforce.forces.balance import ForceBalance
from endoforce.forces.bootstrap import BAND_PERCENTILES, bootstrap_draws, percentile_band
from endoforce.results import Progress, quiet

if TYPE_CHECKING:
    from endoforce.forces.meridian.edge import PullEdge
    from endoforce.forces.meridian.geometry import Meridian
    from endoforce.forces.meridian.ingest import MeanMeridian, MeridianSet

#: The scalars that get bands, and their summary.json names.
BAND_KEYS = {"F_A_pN": "F_A_band_pN", "F_axial_pN": "F_axial_band_pN",
             "F_axial_res_pN": "F_axial_res_band_pN"}


@dataclass(frozen=True)
class Bands:
    """Bootstrap bands of the headline forces.

    Attributes
    ----------
    bands : summary name (``F_A_band_pN``, ...) -> (5th, 95th percentile), pN.
    samples : scalar name -> the values of the draws that succeeded (of ``"both"``: the
        resampled draws', then the parametric draws'; their percentiles are not its band).
    n_draws, n_failed : draws made, and draws whose forces could not be computed (their
        errors are in ``errors``, first few); of ``"both"``, of the two methods together.
    method : how the draws were made (:data:`BAND_METHODS`).
    noise_nm : the parametric draws' point noise (NaN for resampled halves only), nm.
    parts : of ``"both"``, each method's own bands (resample, parametric); else empty.
    """

    bands: dict[str, tuple[float, float]]
    samples: dict[str, np.ndarray]
    n_draws: int
    n_failed: int
    errors: tuple[str, ...] = ()
    method: str = "resample"
    noise_nm: float = float("nan")
    parts: tuple[Bands, ...] = ()

    def summary(self) -> dict[str, Any]:
        """summary.json's entries: the bands (``F_A_band_pN``, ...), the draws, the method, and
        of ``"both"`` each method's own band (``F_A_band_resample_pN``, ...) and failures."""
        out: dict[str, Any] = {k: list(v) for k, v in self.bands.items()}
        out.update(bands_n_draws=self.n_draws, bands_n_failed=self.n_failed,
                   bands_method=self.method)
        for part in self.parts:
            out.update({method_band_name(k, part.method): list(v) for k, v in part.bands.items()})
            out[f"bands_n_failed_{part.method}"] = part.n_failed
        if np.isfinite(self.noise_nm):
            out["bands_noise_nm"] = self.noise_nm
        return out


def method_band_name(name: str, method: str) -> str:
    """summary.json's name of one method's band of ``"both"``: ``F_A_band_pN`` ->
    ``F_A_band_resample_pN``."""
    return name.removesuffix("_pN") + f"_{method}_pN"


def check_band_method(band_method: str) -> str:
    """``band_method`` if it is one of :data:`BAND_METHODS`, else a ValueError naming them."""
    if band_method not in BAND_METHODS:
        raise ValueError(f"unknown band_method {band_method!r}: one of "
                         f"{', '.join(repr(m) for m in BAND_METHODS)}")
    return band_method


def _collect(draws: Iterable[Callable[[], ForceBalance]], n_draws: int, method: str,
             noise_nm: float = float("nan")) -> Bands:
    """Balance every draw; one that fails (a draw with no pulling region, ...) is counted and
    left out, never silently replaced."""
    values: dict[str, list[float]] = {k: [] for k in BAND_KEYS}
    errors: list[str] = []
    for draw in draws:
        try:
            balance = draw()
        except (ValueError, ArithmeticError) as exc:
            errors.append(f"{type(exc).__name__}: {exc}")
            continue
        for k in values:
            values[k].append(float(getattr(balance, k)))
    samples = {k: np.asarray(v, float) for k, v in values.items()}
    bands = {}
    for k, name in BAND_KEYS.items():
        if np.isfinite(samples[k]).any():
            lo, hi = percentile_band(samples[k], BAND_PERCENTILES)
            bands[name] = (float(lo), float(hi))
    return Bands(bands, samples, n_draws, len(errors), tuple(errors[:5]), method, noise_nm)


def bootstrap_bands(n_halves: int, draw: Callable[[np.ndarray], ForceBalance],
                    n_draws: int, seed: int = 0) -> Bands:
    """Resample ``n_halves`` halves with replacement ``n_draws`` times
    (:func:`endoforce.forces.bootstrap.bootstrap_draws`); ``draw(indices)`` balances one
    resample."""
    return _collect([lambda one=one: draw(np.asarray(one.halves, dtype=int))
                     for one in bootstrap_draws(n_halves, n_draws, seed)], n_draws, "resample")


def parametric_bands(draw: Callable[[np.random.Generator], ForceBalance], n_draws: int,
                     seed: int = 0, noise_nm: float = float("nan")) -> Bands:
    """``n_draws`` parametric draws: ``draw(rng)`` re-traces and balances one, each with its own
    generator spawned from ``seed`` (deterministic in ``seed``, independent of the others and
    of a failed one)."""
    if n_draws < 0:
        raise ValueError(f"parametric_bands: n_draws={n_draws} must be >= 0")
    return _collect([lambda i=i: draw(np.random.default_rng(parametric_seed(seed, i)))
                     for i in range(n_draws)], n_draws, "parametric", noise_nm)


def parametric_seed(seed: int, index: int) -> np.random.SeedSequence:
    """The generator's seed of parametric draw ``index`` of ``seed``: the ``index``-th child of
    ``SeedSequence(seed)``, the same for any number of draws (so sample i of a parametric
    bootstrap study is draw i of ``--bands``)."""
    if index < 0:
        raise ValueError(f"parametric_seed: index={index} must be >= 0")
    return np.random.SeedSequence(seed, spawn_key=(index,))


def envelope_bands(resampled: Bands, parametric: Bands) -> Bands:
    """The bands of ``"both"``: per force, [min of the lows, max of the highs] of the two
    methods' bands (a force only one of them has a band for takes that one's). Draws, failures
    and errors are the two's together, the noise the parametric draws'."""
    parts = (resampled, parametric)
    bands = {}
    for name in BAND_KEYS.values():
        have = [p.bands[name] for p in parts if name in p.bands]
        if have:
            bands[name] = (min(lo for lo, _ in have), max(hi for _, hi in have))
    samples = {k: np.concatenate([p.samples[k] for p in parts]) for k in BAND_KEYS}
    return Bands(bands, samples, resampled.n_draws + parametric.n_draws,
                 resampled.n_failed + parametric.n_failed,
                 (resampled.errors + parametric.errors)[:5], "both", parametric.noise_nm, parts)


def with_edge(bands: Bands | None, edge: PullEdge | None) -> Bands | None:
    """``bands`` with F_A's band reaching down to the pull net of an unresolved push lobe
    (:mod:`endoforce.forces.meridian.edge`, docs/model.md §12.7 "The pull's edge"): where the
    fit cannot tell that lobe from the pull's edge, the pull lies between the two."""
    name = BAND_KEYS["F_A_pN"]
    if bands is None or edge is None or not edge.unresolved or name not in bands.bands:
        return bands
    lo, hi = bands.bands[name]
    return dataclasses.replace(bands, bands={**bands.bands, name: (min(lo, edge.F_net_pN), hi)})


def parametric_draw(loaded: MeridianSet, index: int, seed: int = 0,
                    mean: MeanMeridian | None = None) -> MeanMeridian:
    """Parametric draw ``index`` of ``seed`` of a traced site (module docstring): the full
    set's fit ``mean`` (default ``loaded.mean()``) re-traced with the noise of its residuals
    (:func:`endoforce.forces.meridian.resample.noise_sigma_nm`) and refitted. The one draw of
    ``--bands`` and of a parametric bootstrap study."""
    from endoforce.forces.meridian.resample import noise_sigma_nm, parametric_mean

    mean = loaded.mean() if mean is None else mean
    rng = np.random.default_rng(parametric_seed(seed, index))
    return parametric_mean(mean, noise_sigma_nm(mean), rng, loaded.skipped)


def meridian_bands(loaded: MeridianSet, mean: MeanMeridian,
                   balance: Callable[[Meridian], ForceBalance], n_draws: int,
                   band_method: str = "both", seed: int = 0,
                   progress: Progress = quiet) -> Bands:
    """The bands of a traced site of any depth (docs/model.md §12.7 "Bands"): ``n_draws`` draws
    of ``band_method`` (of each method, for ``"both"``), each balanced by ``balance``.
    ``mean`` is the full set's fit, which the parametric draws re-trace."""
    from endoforce.forces.meridian.resample import noise_sigma_nm, parametric_mean

    method = check_band_method(band_method)
    resampled = parametric = None
    if method in ("resample", "both"):
        progress(f"bands: {n_draws} bootstrap draws over {len(loaded.halves)} halves")
        resampled = bootstrap_bands(len(loaded.halves),
                                    lambda idx: balance(loaded.mean(idx).meridian), n_draws, seed)
    if method in ("parametric", "both"):
        sigma = noise_sigma_nm(mean)
        progress(f"bands: {n_draws} parametric draws, the fit re-traced with {sigma:.3f} nm "
                 "noise")
        parametric = parametric_bands(lambda rng: balance(parametric_mean(
            mean, sigma, rng, loaded.skipped).meridian), n_draws, seed, sigma)
    if resampled is not None and parametric is not None:
        return envelope_bands(resampled, parametric)
    return resampled if resampled is not None else parametric

