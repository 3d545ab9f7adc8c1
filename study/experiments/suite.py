"""Running an experiment on its evaluation seeds: the JSON table and the claims it decides.

Every experiment runs on evaluation seeds (:func:`study.experiments.seeds.evaluation_seeds`)
disjoint from the seeds ``sari tune`` searched on (:data:`~study.experiments.seeds.TUNING_SEEDS`);
both lists go into the table, with the wall time and the machine's load. Each
claim is decided over the seeds by :mod:`study.experiments.claims`.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Sequence
from typing import Any

from study.experiments.new_tasks import new_tasks_seed, new_tasks_table
from study.experiments.recognition import recognition_seed, recognition_table
from study.experiments.returning import return_seed, return_table
from study.experiments.seeds import TUNING_SEEDS, evaluation_seeds, map_seeds

EXPERIMENTS = ("recognition", "return", "new-tasks")
"""The experiments ``sari experiment`` runs."""

SEEDS = {"recognition": recognition_seed, "return": return_seed, "new-tasks": new_tasks_seed}
TABLES = {"recognition": recognition_table, "return": return_table, "new-tasks": new_tasks_table}


def run_experiment(
    name: str,
    seeds: int = 10,
    workers: int | None = None,
    quick: bool = False,
    seed_list: Sequence[int] | None = None,
) -> dict[str, Any]:
    """Run one experiment and return its JSON table.

    Args:
        name: ``recognition``, ``return`` or ``new-tasks``.
        seeds: Number of evaluation seeds.
        workers: Worker processes (default: the machine's cores).
        quick: Shorter training (``recognition``, ``return``); for ``new-tasks``,
            two noise levels only.
        seed_list: Run on these seeds instead (``sari tune`` passes tuning seeds).
    """
    from study.errors import UsageError

    if name not in EXPERIMENTS:
        raise UsageError(f"unknown experiment {name!r} (known: {', '.join(EXPERIMENTS)})")
    if seeds < 1:
        raise UsageError(f"--seeds must be >= 1, got {seeds}")
    chosen = list(seed_list) if seed_list is not None else list(evaluation_seeds(seeds))
    workers = workers or os.cpu_count() or 1
    t0 = time.perf_counter()
    per_seed = map_seeds(functools.partial(SEEDS[name], quick=quick), chosen, workers)
    table: dict[str, Any] = {
        "experiment": name,
        "quick": quick,
        "evaluation_seeds": chosen,
        "tuning_seeds": list(TUNING_SEEDS),
        "seeds_disjoint": not set(chosen) & set(TUNING_SEEDS),
    }
    table.update(TABLES[name](per_seed))
    table["wall_s"] = round(time.perf_counter() - t0, 1)
    table["workers"] = workers
    table["load_average"] = [round(x, 2) for x in os.getloadavg()]
    return table
