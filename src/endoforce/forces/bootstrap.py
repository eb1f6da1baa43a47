"""The bootstrap over traced halves, shared by ``endoforce forces --bands`` and bootstrap
studies (docs/model.md §12.7, docs/studies.md "Uncertainty bands"): the resampled index sets,
drawn from one seeded generator, and the percentile bands of the samples.

Imports numpy only, so that the forces stage and the study package use the same draws without
importing each other.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Percentiles of a band (docs/model.md §12.7; docs/studies.md: 5-95 % bands).
BAND_PERCENTILES = (5.0, 95.0)


@dataclass(frozen=True)
class BootstrapDraw:
    """One resample: the drawn halves and the sampled parameters.

    Attributes
    ----------
    halves : indices into the loaded halves, in the order drawn (repeats allowed); None when
        the halves are not resampled.
    params : parameter name -> value drawn uniformly in its range, canonical units.
    """

    halves: tuple[int, ...] | None
    params: dict[str, float]


def bootstrap_draws(n_halves: int, n_draws: int, seed: int = 0,
                    ranges: Sequence[tuple[str, float, float]] = ()) -> list[BootstrapDraw]:
    """``n_draws`` resamples of ``n_halves`` halves with replacement, deterministic in ``seed``.

    Each draw takes, from one generator in this order, ``n_halves`` indices in [0, n_halves)
    (none when ``n_halves`` is 0: the halves are not resampled) and then one uniform value per
    ``(name, low, high)`` of ``ranges``. The same seed gives the same draws, so a study's point
    keys and a command's bands are reproducible.
    """
    if n_halves < 0 or n_draws < 0:
        raise ValueError(f"bootstrap_draws: n_halves={n_halves} and n_draws={n_draws} must "
                         "be >= 0")
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(n_draws):
        halves = (tuple(int(i) for i in rng.integers(0, n_halves, n_halves))
                  if n_halves else None)
        values = {name: float(rng.uniform(lo, hi)) for name, lo, hi in ranges}
        draws.append(BootstrapDraw(halves, values))
    return draws


def percentile_band(samples: np.ndarray, percentiles: Sequence[float] = BAND_PERCENTILES,
                    axis: int | None = None) -> np.ndarray:
    """The ``percentiles`` of the finite ``samples`` (along ``axis``: one band per column of a
    curve); NaN where no sample is finite. Non-finite samples (a failed draw, an output a
    sample does not define) are left out, never counted."""
    x = np.asarray(samples, dtype=float)
    q = np.asarray(percentiles, dtype=float)
    x = np.where(np.isfinite(x), x, np.nan)
    if axis is None:
        x = x.ravel()
        if not np.isfinite(x).any():
            return np.full(q.shape, np.nan)
        return np.percentile(x[np.isfinite(x)], q)
    if x.shape[axis] == 0:
        shape = list(x.shape)
        del shape[axis]
        return np.full((q.size, *shape), np.nan)
    with warnings.catch_warnings():  # a column no sample reaches is NaN, as documented
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanpercentile(x, q, axis=axis)
