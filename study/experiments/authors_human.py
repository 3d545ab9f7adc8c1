"""The authors' simulated human of the recognition experiment (paper Fig. 6), as their code ran it.

Their E1 script (``simulations/play_task1_bc.py``) has no joystick: the
"human" is a proportional controller in joint space towards the goal's joint
configuration. For the first :data:`LEAD` seconds of a trial it commands, per
joint, ``clip(q_goal - q, ±SPEED) + clip(n, ±NOISE_CLIP)`` with one
``n ~ N(0, NOISE_SD)`` per joint drawn for the trial, ramped in by
``RAMP``, ``2 RAMP``, ... of itself over the first commands; then the robot
acts alone (beta 1) with whatever the learned model proposes (their factor 4
on their policies is the model's own ``gain``). Before every trial the home
pose is randomised: ``U(±π/8)`` on the first joint, ``U(±π/16)`` on the second
and third (:data:`HOME_SPREAD`). Their trial ends once the arm is within
:data:`STOP_DISTANCE` of the goal configuration (joint-space norm) or the hand
is below :data:`STOP_HEIGHT` in the arm's base frame; here the arm is then held
still for the rest of the horizon, so the distance measured at the end is the
one where their trial stopped.

Here the person's joint command is what the model is given as ``a_H`` during
the lead, and what the arm executes (the loop's blend at beta 1), so a model
that reads the person's commands (sari's) sees them; the joystick stays idle.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from assist.authors.geometry import hand_position
from assist.base import Assistant
from study.trial.tasks import Task
from study.trial.teleop import IDLE, JoystickCommand, Observation, Participant

LEAD = 0.5
"""How long the person leads, from the trial's first step [s]."""
SPEED = 0.1
"""Largest per-joint command of the proportional controller [rad/s] (gain 1 /s)."""
NOISE_SD = 0.1
"""Std of the per-joint noise drawn once per trial [rad/s]."""
NOISE_CLIP = 0.075
"""Bound of that noise per joint [rad/s]."""
RAMP = 0.2
"""Share of its command the person gives at the first step, growing by as much per step to 1."""
HOME_SPREAD = (np.pi / 8, np.pi / 16, np.pi / 16)
"""Half-widths of the uniform offsets of the first three joints' home positions [rad]."""
STOP_DISTANCE = 0.02
"""Joint-space distance to the goal configuration at which their trial ends [rad]."""
STOP_HEIGHT = 0.15
"""Hand height in the arm's base frame below which their trial ends [m]."""


def home_offsets(rng: np.random.Generator) -> np.ndarray:
    """One trial's offsets (7,) of the home pose [rad]: the first three joints, uniform."""
    out = np.zeros(7)
    out[:3] = rng.uniform(-1.0, 1.0, size=3) * np.asarray(HOME_SPREAD)
    return out


def lead_command(q: np.ndarray, goal: np.ndarray, noise: np.ndarray, k: int) -> np.ndarray:
    """The person's joint command [rad/s] at the ``k``-th step (from 0) of the lead."""
    scale = min(1.0, RAMP * (k + 1))
    return scale * (np.clip(goal - q, -SPEED, SPEED) + np.clip(noise, -NOISE_CLIP, NOISE_CLIP))


class RandomHome:
    """A scene whose every reset puts the arm at the home pose plus a fresh random offset.

    Everything else is the wrapped scene's; the offsets come from ``rng`` in order.
    """

    def __init__(self, scene: Any, rng: np.random.Generator) -> None:
        self._scene = scene
        self._rng = rng

    def __getattr__(self, name: str) -> Any:
        """Everything but :meth:`reset` is the wrapped scene's."""
        return getattr(self._scene, name)

    def reset(self) -> None:
        """The wrapped scene's reset, then the arm teleported to its randomised home."""
        self._scene.reset()
        panda = self._scene.panda
        panda.reset(panda.q + home_offsets(self._rng), gripper=panda.gripper_opening)


class Hands(Participant):
    """A participant who never touches the joystick (the authors' person acts in joint space)."""

    def reset(self, task: Task, rng: np.random.Generator) -> None:
        """Nothing to prepare."""

    def command(self, obs: Observation) -> JoystickCommand:
        """Always idle."""
        return IDLE


class JointLead(Assistant):
    """The authors' person for :data:`LEAD` seconds, then ``model`` alone.

    Args:
        model: The trained model (its ``act`` gets the person's command as ``a_H``).
        goal: The goal's joint configuration [rad].
        rng: Draws the person's noise at every reset.
        dt: Control period [s].
    """

    def __init__(
        self, model: Assistant, goal: np.ndarray, rng: np.random.Generator, dt: float
    ) -> None:
        self.inner = model
        self.name = f"{model.name}-authors-lead"
        self.goal = np.asarray(goal, dtype=float)
        self.rng = rng
        self.lead_steps = round(LEAD / dt)
        self.noise = np.zeros(7)
        self.k = 0
        self.stopped = False

    def reset(self) -> None:
        """A new trial: the model's reset and the person's noise for it."""
        self.inner.reset()
        self.noise = self.rng.normal(0.0, NOISE_SD, size=7)
        self.k = 0
        self.stopped = False

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The person's command during the lead, then the model's proposal; beta 1 throughout.

        Once their trial would have ended (:data:`STOP_DISTANCE`, :data:`STOP_HEIGHT`)
        the command is zero for good.
        """
        q = np.asarray(q, dtype=float)
        self.stopped = self.stopped or bool(
            np.linalg.norm(q - self.goal) <= STOP_DISTANCE or hand_position(q)[2] < STOP_HEIGHT
        )
        if self.stopped:
            out: np.ndarray = np.zeros(7)
        elif self.k < self.lead_steps:
            person = lead_command(q, self.goal, self.noise, self.k)
            self.inner.act(q, person)
            out = person
        else:
            out, _ = self.inner.act(q, np.zeros(7))
            out = np.asarray(out, dtype=float)
        self.k += 1
        return np.asarray(out, dtype=float), 1.0
