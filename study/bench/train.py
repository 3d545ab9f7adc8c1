"""``sari bench train``: one training round of the learned assistant on recordings."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from assist.base import NoAssist
from assist.data import Interaction
from assist.sari import SariAssistant
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.bench.machine import machine
from study.people.simulated import SimulatedParticipant
from study.trial.loop import run_trial
from study.trial.tasks import TASKS, get_task


def unassisted_interactions(
    n_per_task: int, seed: int, tasks: Sequence[str] = tuple(TASKS)
) -> list[Interaction]:
    """Unassisted interactions of a simulated participant, ``n_per_task`` of each task."""
    rng = np.random.default_rng(seed)
    out = []
    with Scene() as scene:
        for name in tasks:
            for _ in range(n_per_task):
                result = run_trial(
                    scene,
                    get_task(name),
                    SimulatedParticipant(),
                    NoAssist(),
                    SafetyFilter(),
                    rng=rng,
                )
                out.append(result.interaction())
    return out


def bench_train(interactions: int = 30, seed: int = 0) -> dict[str, object]:
    """``sari bench train``: one training round of the learned assistant on recordings."""
    import torch

    torch.set_num_threads(1)
    data = unassisted_interactions(max(1, round(interactions / len(TASKS))), seed)
    model = SariAssistant()
    report = model.fit(data)
    return {
        "interactions": len(data),
        "steps": int(sum(len(d) for d in data)),
        "seconds": round(report.seconds, 2),
        "final_loss": round(report.metrics["decoder_loss"], 4),
        "auc": round(report.metrics.get("auc", float("nan")), 4),
        "torch_threads": torch.get_num_threads(),
        "machine": machine(),
    }
