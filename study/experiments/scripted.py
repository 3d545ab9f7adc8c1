"""Scripted people and assistants of the paper's simulations, and demonstrations recorded with them.

:class:`Detour` starts a trial from another pose, :class:`LeadThenLetGo`
pushes briefly then lets go, :class:`Autonomous` takes over once the person
stops; :func:`record_demos` records unassisted demonstrations and
:func:`replayed_confidences` replays recorded inputs through a model.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from assist.base import Assistant, NoAssist
from assist.data import Interaction
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.trial.tasks import Task, get_task
from study.trial.teleop import IDLE, JoystickCommand, Observation, Participant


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


def replayed_confidences(model: Any, inter: Interaction, onset: int = 0) -> np.ndarray:
    """``model.confidence`` after every human-input step of ``inter`` from ``onset`` (replayed)."""
    model.reset()
    out = []
    for k, (q, a_h) in enumerate(zip(inter.q, inter.a_h, strict=True)):
        model.act(q, a_h)
        if k >= onset and np.any(a_h != 0.0):
            out.append(model.confidence)
    return np.asarray(out)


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
