"""New tasks and noise (paper Fig. 8, 9): the seen drawer and the unseen soup can."""

from __future__ import annotations

from typing import Any

import numpy as np

from assist.base import NoAssist
from assist.sari import SariAssistant
from study.experiments.common import (
    SIGMAS,
    configs,
    record_demos,
)
from study.trial.participants import SimulatedConfig, SimulatedParticipant
from study.trial.tasks import get_task


def new_tasks_seed(seed: int, quick: bool = False) -> dict[str, Any]:
    """One independent seed of the new-tasks experiment."""
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.trial.loop import run_trial

    rng = np.random.default_rng([seed, 4])
    seen, new = "drawer", "soup_can"
    reps = 2
    out: dict[str, Any] = {"seed": seed, "effort": {}, "success": {}}
    with Scene() as scene:
        demos = record_demos(scene, seen, 5, SimulatedConfig(sigma=0.1), rng)
        # One fit only, so even a quick run trains it fully: a short fit makes a
        # slower, less confident helper that a participant pushes along.
        sari = SariAssistant(configs(seed, quick=False)[0])
        sari.fit(demos)
        for sigma in (SIGMAS[0], SIGMAS[-1]) if quick else SIGMAS:
            config = SimulatedConfig(sigma=sigma)
            results: dict[str, dict[str, list[Any]]] = {}
            for name, model in (("noassist", NoAssist()), ("sari", sari)):
                person = SimulatedParticipant(config)
                trial_rng = np.random.default_rng([seed, 5, round(sigma * 1000)])
                runs: dict[str, list[Any]] = {seen: [], new: []}
                for _ in range(reps):
                    for task in (seen, new):  # the participant alternates
                        runs[task].append(
                            run_trial(
                                scene, get_task(task), person, model, SafetyFilter(), rng=trial_rng
                            )
                        )
                results[name] = runs
            for task, key in ((seen, "seen"), (new, "new")):
                base = [r for r in results["noassist"][task] if r.success]
                reference = float(np.mean([r.duration_s for r in base])) if base else float("nan")
                for name in ("noassist", "sari"):
                    efforts = [r.metrics(reference)["effort"] for r in results[name][task]]
                    wins = [r.success for r in results[name][task]]
                    out["effort"].setdefault(key, {}).setdefault(name, {})[str(sigma)] = float(
                        np.mean(efforts)
                    )
                    out["success"].setdefault(key, {}).setdefault(name, {})[str(sigma)] = float(
                        np.mean(wins)
                    )
    return out
