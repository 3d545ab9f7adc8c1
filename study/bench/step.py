"""``sari bench step``: the assisted control step, the assistant's ``act`` and the physics.

Every step is timed from one observer call to the next; the arm's ``apply``
(motor command, PyBullet steps, state read-back) is timed inside the same
steps, so ``control_over_physics`` (the step minus its physics, over its
physics, summed over all steps) compares the two side by side in one run.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from assist.base import Assistant
from assist.sari import SariAssistant
from robot.panda import CONTROL_DT
from robot.safety import SafetyFilter
from robot.scene import Scene
from study.bench.machine import machine
from study.bench.train import unassisted_interactions
from study.people.simulated import SimulatedParticipant
from study.trial.loop import run_trial
from study.trial.tasks import get_task


class _Timed(Assistant):
    """Measures the wall time of every ``act`` of the wrapped assistant."""

    def __init__(self, inner: Assistant) -> None:
        self.inner, self.name = inner, inner.name
        self.times: list[int] = []

    def reset(self) -> None:
        self.inner.reset()

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        t0 = time.perf_counter_ns()
        out = self.inner.act(q, a_h)
        self.times.append(time.perf_counter_ns() - t0)
        return out


def bench_step(trials: int = 6, seed: int = 0) -> dict[str, object]:
    """``sari bench step``: the assisted control step (participant, act, blend, filter, physics)."""
    import torch

    torch.set_num_threads(1)
    demos = unassisted_interactions(5, seed, tasks=("drawer",))
    model = SariAssistant()
    model.fit(demos)
    timed = _Timed(model)
    step_ns: list[int] = []
    physics_ns: list[int] = []
    last, inside = [0], [0]

    def tick(k: int, _: Scene) -> None:
        now = time.perf_counter_ns()
        if k > 0:
            step_ns.append(now - last[0])
            physics_ns.append(inside[0])
        last[0], inside[0] = now, 0

    rng = np.random.default_rng(seed + 1)
    with Scene() as scene:
        apply = scene.panda.apply

        def timed_apply(*args: Any, **kwargs: Any) -> None:
            t0 = time.perf_counter_ns()
            apply(*args, **kwargs)
            inside[0] += time.perf_counter_ns() - t0

        scene.panda.apply = timed_apply  # type: ignore[method-assign]
        for i in range(trials):
            task = get_task("drawer" if i % 2 == 0 else "soup_can")
            run_trial(
                scene, task, SimulatedParticipant(), timed, SafetyFilter(), rng=rng, observer=tick
            )
    steps = np.array(step_ns) / 1e3
    acts = np.array(timed.times) / 1e3
    physics = np.array(physics_ns) / 1e3
    return {
        "steps": len(steps),
        "step_p50_us": round(float(np.percentile(steps, 50)), 1),
        "step_p99_us": round(float(np.percentile(steps, 99)), 1),
        "act_p50_us": round(float(np.percentile(acts, 50)), 1),
        "act_p99_us": round(float(np.percentile(acts, 99)), 1),
        "physics_p50_us": round(float(np.percentile(physics, 50)), 1),
        "control_over_physics": round(float((steps.sum() - physics.sum()) / physics.sum()), 3),
        "control_hz": round(1.0 / CONTROL_DT, 1),
        "machine": machine(),
    }
