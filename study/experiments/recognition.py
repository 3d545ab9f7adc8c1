"""Recognition (paper Fig. 6): the person leads for 0.5 s, the robot finishes alone."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from assist.base import Assistant
from assist.dagger import DAgger
from assist.sari import SariAssistant
from study.experiments.common import (
    Autonomous,
    LeadThenLetGo,
    configs,
    record_demos,
)
from study.trial.participants import SimulatedConfig, SimulatedParticipant
from study.trial.tasks import get_task


def recognition_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    """One independent seed of the recognition experiment."""
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.trial.loop import run_trial

    goals = ("soup_can", "notepad", "tape")
    rng = np.random.default_rng([seed, 1])
    config = SimulatedConfig(sigma=0.1, delay=0.0)
    errors: dict[str, dict[str, list[float]]] = {"sari": {}, "dagger": {}}
    with Scene() as scene:
        demos = {g: record_demos(scene, g, 5, config, rng) for g in goals}
        for n in (3, 5):
            data = [d for g in goals for d in demos[g][:n]]
            sari_config, dagger_config = configs(seed, quick)
            models: dict[str, Assistant] = {
                "sari": SariAssistant(sari_config),
                "dagger": DAgger(dagger_config),
            }
            for name, model in models.items():
                model.fit(data)
                errs = []
                for g in goals:
                    # a task that never "succeeds": run the full horizon, then measure
                    task = dataclasses.replace(get_task(g), tolerance=0.0, timeout=8.0)
                    lead = LeadThenLetGo(SimulatedParticipant(config))
                    result = run_trial(
                        scene, task, lead, Autonomous(model), SafetyFilter(), rng=rng
                    )
                    errs.append(result.final_error_m)
                errors[name][str(n)] = errs
    return {"seed": seed, "errors": errors}
