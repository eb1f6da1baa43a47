"""The bands of the headline forces (docs/model.md §12.7 "Bands"): the draws of a traced site
and the 5-95 % percentiles of the forces over them.

Two ways to draw, ``band_method``:

- ``"resample"``: the traced halves resampled with replacement
  (:func:`endoforce.forces.bootstrap.bootstrap_draws`, the draws of a bootstrap study too), each
  draw refitted with its own smoothing weight.
- ``"parametric"``: the fitted meridian re-traced at the traced points with fresh Gaussian
  noise of the tracing's own size (:mod:`endoforce.forces.meridian.resample`), each draw
  refitted with its own smoothing weight.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from endoforce.choices import BAND_METHODS
from endoforce.forces.balance import ForceBalance
from endoforce.forces.bootstrap import BAND_PERCENTILES, bootstrap_draws, percentile_band

#: The scalars that get bands, and their summary.json names.
BAND_KEYS = {"F_A_pN": "F_A_band_pN", "F_axial_pN": "F_axial_band_pN",
             "F_axial_res_pN": "F_axial_res_band_pN"}


@dataclass(frozen=True)
class Bands:
    """Bootstrap bands of the headline forces.

    Attributes
    ----------
    bands : summary name (``F_A_band_pN``, ...) -> (5th, 95th percentile), pN.
    samples : scalar name -> the values of the draws that succeeded.
    n_draws, n_failed : draws made, and draws whose forces could not be computed (their
        errors are in ``errors``, first few).
    method : how the draws were made (:data:`BAND_METHODS`).
    noise_nm : the parametric draws' point noise (NaN for resampled halves), nm.
    """

    bands: dict[str, tuple[float, float]]
    samples: dict[str, np.ndarray]
    n_draws: int
    n_failed: int
    errors: tuple[str, ...] = ()
    method: str = "resample"
    noise_nm: float = float("nan")

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {k: list(v) for k, v in self.bands.items()}
        out.update(bands_n_draws=self.n_draws, bands_n_failed=self.n_failed,
                   bands_method=self.method)
        if np.isfinite(self.noise_nm):
            out["bands_noise_nm"] = self.noise_nm
        return out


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
    seqs = np.random.SeedSequence(seed).spawn(n_draws)
    return _collect([lambda s=s: draw(np.random.default_rng(s)) for s in seqs], n_draws,
                    "parametric", noise_nm)
