"""What the paper's simulations share: scripted participants, learner settings, seeds in workers."""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from assist.base import Assistant, NoAssist
from assist.dagger import DaggerConfig
from assist.data import Interaction
from assist.sari import SariConfig
from study.trial.participants import SimulatedConfig, SimulatedParticipant
from study.trial.tasks import Task, get_task
from study.trial.teleop import IDLE, JoystickCommand, Observation, Participant

EXPERIMENTS = ("recognition", "return", "new-tasks")
SIGMAS = (0.05, 0.1, 0.2, 0.3)
DROPOUT_QUANTILES = (0.5, 0.8, 0.95)
"""Thresholds of DropoutDAgger tried in ``return``, as quantiles of its training spread
(0.95, its default, is the one the claim compares against)."""
"""Noise levels of ``new-tasks`` [full joystick deflection]."""


class LeadThenLetGo(Participant):
    """A participant who pushes for ``lead`` seconds of input, then lets go for good."""

    def __init__(self, inner: Participant, lead: float = 0.5, dt: float = 0.02) -> None:
        self.inner, self.lead_steps = inner, round(lead / dt)
        self.pushed = 0

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Start a trial."""
        self.inner.reset(task, rng)
        self.pushed = 0

    def command(self, obs: Observation) -> JoystickCommand:
        """The inner participant's command until the lead is used up, then nothing."""
        if self.pushed >= self.lead_steps:
            return IDLE
        cmd = self.inner.command(obs)
        if cmd.active:
            self.pushed += 1
        return cmd


class Autonomous(Assistant):
    """Wraps an assistant: human-only while the human pushes, full autonomy once they stop."""

    def __init__(self, inner: Assistant) -> None:
        self.inner = inner
        self.name = f"{inner.name}-autonomous"
        self.started = False

    def reset(self) -> None:
        """Start a trial."""
        self.inner.reset()
        self.started = False

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The inner action at beta 0 while there is input, at beta 1 after the lead."""
        a_r, _ = self.inner.act(q, a_h)
        active = bool(np.any(a_h != 0.0))
        self.started = self.started or active
        return a_r, 1.0 if (self.started and not active) else 0.0


def configs(seed: int, quick: bool) -> tuple[SariConfig, DaggerConfig]:
    """Training settings of the learners for one seed (``quick``: fewer steps, for smoke runs)."""
    sari, dagger = SariConfig(seed=seed), DaggerConfig(seed=seed)
    if quick:
        sari = dataclasses.replace(sari, steps=900, disc_steps=500, warm_steps=150)
        dagger = dataclasses.replace(dagger, steps=700)
    return sari, dagger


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


def record_demos(
    scene: Any, task: str, n: int, config: SimulatedConfig, rng: np.random.Generator
) -> list[Interaction]:
    """``n`` unassisted demonstrations of ``task`` by a simulated participant."""
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial

    out = []
    for _ in range(n):
        result = run_trial(
            scene, get_task(task), SimulatedParticipant(config), NoAssist(), SafetyFilter(), rng=rng
        )
        out.append(result.interaction())
    return out
