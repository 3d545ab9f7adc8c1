"""The experiments' seeds, tuning and evaluation apart, and the workers that run one seed each.

``sari tune`` searches on :data:`TUNING_SEEDS`; every reported experiment runs
on :func:`evaluation_seeds`, which never overlap them. :func:`map_seeds` runs
a function of one seed per spawned process, each with one torch thread.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

TUNING_SEEDS = tuple(range(10))
"""Seeds that ``sari tune`` searches hyperparameters on (never evaluated on)."""

EVALUATION_BASE = 1000
"""The evaluation seeds of an experiment are EVALUATION_BASE, EVALUATION_BASE + 1, ..."""


def evaluation_seeds(n: int) -> tuple[int, ...]:
    """The first ``n`` evaluation seeds (disjoint from :data:`TUNING_SEEDS`)."""
    return tuple(range(EVALUATION_BASE, EVALUATION_BASE + n))


def worker_init() -> None:
    """Set up a worker process: one torch thread."""
    import torch

    torch.set_num_threads(1)


def map_seeds(
    fn: Callable[[int], dict[str, Any]], seeds: Sequence[int], workers: int
) -> list[dict[str, Any]]:
    """``fn`` of every seed, on ``workers`` spawned processes (1: in this process)."""
    if workers <= 1 or len(seeds) <= 1:
        worker_init()
        return [fn(s) for s in seeds]
    ctx = mp.get_context("spawn")
    with ctx.Pool(min(workers, len(seeds)), initializer=worker_init) as pool:
        return pool.map(fn, seeds)
