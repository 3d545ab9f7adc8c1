"""The statistics of an exported feature, with the keys LeRobot's own writer uses.

LeRobot's v3.0 writer stores, per feature, ``min``, ``max``, ``mean``,
``std``, ``count`` and the quantiles ``q01``, ``q10``, ``q50``, ``q90``,
``q99`` (its ``QUANTILES`` normalisation reads ``q01``/``q99``,
``QUANTILE10`` reads ``q10``/``q90``). It keeps them twice: over the whole
dataset in ``meta/stats.json`` and per episode as ``stats/<feature>/<stat>``
columns of ``meta/episodes``.

LeRobot estimates its quantiles from a 5000-bin histogram and, over the
dataset, averages the episodes' quantiles weighted by their frame counts. Here
every quantile is exact: numpy's ``quantile`` (linear interpolation between
order statistics) over the frames it describes, the whole dataset's over all
frames at once. The two agree to about a histogram bin on large data; exact
values are what a test can check.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np
import pyarrow as pa

QUANTILES: Mapping[str, float] = MappingProxyType(
    {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}
)
"""LeRobot's quantile keys and the probabilities they stand for."""

STAT_KEYS: tuple[str, ...] = ("min", "max", "mean", "std", "count", *QUANTILES)
"""Every statistic written per feature, in LeRobot's order."""


def feature_stats(values: np.ndarray) -> dict[str, list[float] | list[int]]:
    """The statistics of one feature over some frames, per component.

    Args:
        values: The feature's values, one row per frame, ``(frames, width)``;
            booleans and integers are read as floats.

    Returns:
        ``min``, ``max``, ``mean``, ``std`` (population, as LeRobot's) and each
        quantile of :data:`QUANTILES` as a list of ``width`` floats, and
        ``count`` as ``[frames]``.
    """
    x = np.asarray(values).astype(np.float64)
    if x.ndim != 2 or not len(x):
        raise ValueError(f"feature_stats needs a (frames, width) array with frames, got {x.shape}")
    out: dict[str, list[float] | list[int]] = {
        "min": x.min(axis=0).tolist(),
        "max": x.max(axis=0).tolist(),
        "mean": x.mean(axis=0).tolist(),
        "std": x.std(axis=0).tolist(),
        "count": [len(x)],
    }
    qs = np.quantile(x, list(QUANTILES.values()), axis=0)
    for key, row in zip(QUANTILES, qs, strict=True):
        out[key] = row.tolist()
    return out


def episode_stat_columns(
    per_episode: Sequence[Mapping[str, np.ndarray]], names: Sequence[str]
) -> dict[str, pa.Array]:
    """The ``stats/<feature>/<stat>`` columns of ``meta/episodes``, one row per episode.

    Args:
        per_episode: Each episode's feature arrays, by feature name.
        names: The features to describe, in column order.

    Returns:
        Columns of lists: ``int64`` for ``count``, ``float64`` for the rest.
    """
    columns: dict[str, pa.Array] = {}
    stats = [{name: feature_stats(ep[name]) for name in names} for ep in per_episode]
    for name in names:
        for key in STAT_KEYS:
            kind = pa.int64() if key == "count" else pa.float64()
            columns[f"stats/{name}/{key}"] = pa.array([s[name][key] for s in stats], pa.list_(kind))
    return columns
