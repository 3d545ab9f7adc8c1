"""One trial of one task: what the person wants, how it reaches the arm, the control loop.

- :mod:`~study.trial.tasks`: the tasks (goals and skills), their success tests and timeouts.
- :mod:`~study.trial.teleop`: the joystick command, what a participant observes, the
  participant and device interfaces, the device-driven participant, and the
  joystick-to-joint mapping (the simulated participant is :mod:`study.people`).
- :mod:`~study.trial.devices`: input devices for people (gamepad, keyboard, replay).
- :mod:`~study.trial.loop`: :func:`run_trial`, the control step of DESIGN §2, and
  :class:`TrialResult`.

The names load on first use, so ``import study.trial.teleop`` does not start PyBullet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from analysis.lazy import lazy_names

if TYPE_CHECKING:
    from study.trial.loop import TrialResult, run_trial
    from study.trial.tasks import TASKS, Task, get_task
    from study.trial.teleop import (
        IDLE,
        DeviceParticipant,
        InputDevice,
        InterfaceConfig,
        JoystickCommand,
        Observation,
        Participant,
        joystick_to_joint,
    )

_LAZY = {
    "DeviceParticipant": "study.trial.teleop",
    "IDLE": "study.trial.teleop",
    "InputDevice": "study.trial.teleop",
    "InterfaceConfig": "study.trial.teleop",
    "JoystickCommand": "study.trial.teleop",
    "Observation": "study.trial.teleop",
    "Participant": "study.trial.teleop",
    "TASKS": "study.trial.tasks",
    "Task": "study.trial.tasks",
    "TrialResult": "study.trial.loop",
    "get_task": "study.trial.tasks",
    "joystick_to_joint": "study.trial.teleop",
    "run_trial": "study.trial.loop",
}


__getattr__ = lazy_names(__name__, _LAZY)


__all__ = [
    "IDLE",
    "TASKS",
    "DeviceParticipant",
    "InputDevice",
    "InterfaceConfig",
    "JoystickCommand",
    "Observation",
    "Participant",
    "Task",
    "TrialResult",
    "get_task",
    "joystick_to_joint",
    "run_trial",
]
