"""What the paper's simulations share: scripted participants, learner settings, seeds in workers."""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from assist.authors import AuthorsConfig
from assist.base import Assistant, NoAssist
from assist.dagger import DaggerConfig
from assist.data import Interaction
from assist.sari import SariConfig
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.tasks import Task, get_task
from study.trial.teleop import IDLE, JoystickCommand, Observation, Participant

EXPERIMENTS = ("recognition", "return", "new-tasks")
SIGMAS = (0.05, 0.1, 0.2, 0.3)
"""Noise levels of the Fig. 9 sweep in ``new-tasks`` [full joystick deflection]."""

TUNING_SEEDS = tuple(range(10))
"""Seeds that ``sari tune`` searches hyperparameters on (never evaluated on)."""

EVALUATION_BASE = 1000
"""The evaluation seeds of an experiment are EVALUATION_BASE, EVALUATION_BASE + 1, ..."""


def evaluation_seeds(n: int) -> tuple[int, ...]:
    """The first ``n`` evaluation seeds (disjoint from :data:`TUNING_SEEDS`)."""
    return tuple(range(EVALUATION_BASE, EVALUATION_BASE + n))


class Detour(Participant):
    """Starts from another pose: pushes in one random direction for ``duration``, then the task.

    The direction (horizontal, half deflection) is drawn from the trial's rng at
    reset, so a test-time start-pose deviation is as reproducible as the trial.
    """

    def __init__(self, inner: Participant, duration: float = 0.3, dt: float = 0.02) -> None:
        self.inner, self.steps = inner, round(duration / dt)
        self.k = 0
        self.direction = np.zeros(3)

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Start a trial: draw the detour's direction."""
        angle = rng.uniform(0.0, 2.0 * np.pi)
        self.direction = 0.5 * np.array([np.cos(angle), np.sin(angle), 0.0])
        self.k = 0
        self.inner.reset(task, rng)

    def command(self, obs: Observation) -> JoystickCommand:
        """The detour's push, then the inner participant's commands."""
        self.k += 1
        if self.k <= self.steps:
            return JoystickCommand(translation=self.direction)
        return self.inner.command(obs)


def detour_trial(scene: Any, config: SimulatedConfig, seed: int, assistant: Assistant) -> Any:
    """One glass trial of a person who takes the detour (:class:`Detour`) under ``assistant``."""
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial

    return run_trial(
        scene,
        get_task("glass"),
        Detour(SimulatedParticipant(config)),
        assistant,
        SafetyFilter(),
        rng=np.random.default_rng(seed),
    )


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
    """Training settings of the learners for one seed (``quick``: fewer steps, for smoke runs).

    DAgger and Dropout share the learned assistant's recipe (steps included), so a
    quick run shortens all of them alike.
    """
    sari, dagger = SariConfig(seed=seed), DaggerConfig(seed=seed)
    if quick:
        sari = dataclasses.replace(sari, steps=900, disc_steps=500, warm_steps=150)
        dagger = dataclasses.replace(dagger, steps=900)
    return sari, dagger


QUICK_EPOCHS = 50
"""Epochs of each of the authors' networks in a quick (smoke) run; theirs are 500."""


def authors_config(seed: int, quick: bool) -> AuthorsConfig:
    """The authors' recipe for one seed (``quick``: :data:`QUICK_EPOCHS`, for smoke runs only)."""
    theirs = AuthorsConfig(seed=seed)
    return dataclasses.replace(theirs, epochs=QUICK_EPOCHS) if quick else theirs


def replayed_confidences(model: Any, inter: Interaction, onset: int = 0) -> np.ndarray:
    """``model.confidence`` after every human-input step of ``inter`` from ``onset`` (replayed)."""
    model.reset()
    out = []
    for k, (q, a_h) in enumerate(zip(inter.q, inter.a_h, strict=True)):
        model.act(q, a_h)
        if k >= onset and np.any(a_h != 0.0):
            out.append(model.confidence)
    return np.asarray(out)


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
    scene: Any,
    task: str | Task,
    n: int,
    config: SimulatedConfig,
    rng: np.random.Generator,
    participant: Participant | None = None,
) -> list[Interaction]:
    """``n`` unassisted demonstrations of ``task`` by a simulated participant."""
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial

    spec = get_task(task) if isinstance(task, str) else task
    out = []
    for _ in range(n):
        person = participant or SimulatedParticipant(config)
        result = run_trial(scene, spec, person, NoAssist(), SafetyFilter(), rng=rng)
        out.append(result.interaction())
    return out
