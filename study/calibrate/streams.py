"""A participant's recorded trials as the streams the participant model saw and did.

A run folder records, per control step, the hand's position *after* the step,
the task's progress and grasp, and the joystick command ``u_h``
(:data:`analysis.schema.STEP_FIELDS`). The participant decided step ``k``'s
command from the :class:`~study.trial.teleop.Observation` made *before* it:
the position recorded at step ``k - 1`` (the start pose at ``k = 0``), its
velocity over that step, the grasp and progress of step ``k - 1``, and the
task's target. :func:`streams_of` rebuilds those observations exactly (the same
floating-point operations as :func:`study.trial.loop.run_trial`): the start
pose and the skills' reach targets come from the run's scene, a skill's target
after the grasp from the recorded grasp point.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from analysis.load import Run
from study.errors import UsageError
from study.trial.tasks import TaskRun, get_task
from study.trial.teleop import Observation

NOASSIST = "noassist"
"""The condition whose trials carry the motor parameters (no assistant moves the arm)."""

ASSISTED_BETA = 0.05
"""Mean beta above which a trial counts as assisted (as the runner tells the participant)."""

_COLUMNS = ["t", "u_h_0", "u_h_1", "u_h_2", "ee_x", "ee_y", "ee_z", "progress", "grasped", "beta"]


@dataclass(frozen=True)
class TrialStream:
    """One recorded trial as the participant saw it, step by step.

    Attributes:
        trial_id: The trial's id in the run.
        task: Task name.
        condition: The trial's condition.
        success: Whether the task succeeded.
        assisted: Whether the mean beta exceeded :data:`ASSISTED_BETA`.
        dt: Control period [s].
        ee: Hand position seen before each step [m], shape (n, 3).
        velocity: Hand velocity over the step before [m/s], shape (n, 3).
        grasped: Grasp seen before each step, shape (n,).
        progress: Progress seen before each step, shape (n,).
        target: The task's target before each step [m], shape (n, 3).
        u: The recorded joystick command of each step, shape (n, 3).
    """

    trial_id: str
    task: str
    condition: str
    success: bool
    assisted: bool
    dt: float
    ee: np.ndarray
    velocity: np.ndarray
    grasped: np.ndarray
    progress: np.ndarray
    target: np.ndarray
    u: np.ndarray

    @property
    def n(self) -> int:
        """Number of control steps."""
        return len(self.u)

    @property
    def noassist(self) -> bool:
        """Whether this is a No Assist trial."""
        return self.condition == NOASSIST

    @property
    def active(self) -> np.ndarray:
        """Whether any axis was deflected at each step."""
        return np.any(self.u != 0.0, axis=1)

    def observations(self) -> list[Observation]:
        """The observations the participant decided from, one per step."""
        return [
            Observation(
                k * self.dt,
                self.ee[k],
                self.velocity[k],
                bool(self.grasped[k]),
                float(self.progress[k]),
                self.target[k],
            )
            for k in range(self.n)
        ]


@dataclass(frozen=True)
class _TaskGeometry:
    start: np.ndarray
    reach: np.ndarray
    direction: np.ndarray


def _geometry(protocol: dict[str, Any], tasks: Sequence[str]) -> dict[str, _TaskGeometry]:
    """Start pose, reach target and pull/lift direction of each task, from the run's scene."""
    from robot.scene import Scene
    from study.protocol import parse_protocol

    parsed = parse_protocol(protocol, "meta.json")
    out: dict[str, _TaskGeometry] = {}
    with Scene(parsed.scene_config()) as scene:
        for name in tasks:
            scene.reset()
            run = TaskRun(get_task(name), scene)
            out[name] = _TaskGeometry(
                scene.panda.point("ee").copy(), run.reach_target().copy(), run.direction().copy()
            )
    return out


def _stream(row: pd.Series, steps: pd.DataFrame, geo: _TaskGeometry) -> TrialStream:
    task = get_task(str(row["task"]))
    dt = float(row["dt"])
    ee_rec = steps[["ee_x", "ee_y", "ee_z"]].to_numpy(dtype=float)
    n = len(ee_rec)
    ee = np.vstack([geo.start[None, :], ee_rec[:-1]]) if n else np.zeros((0, 3))
    velocity = np.zeros_like(ee)
    if n > 1:
        velocity[1:] = (ee[1:] - ee[:-1]) / dt
    grasped_rec = steps["grasped"].to_numpy(dtype=bool)
    grasped = np.concatenate([[False], grasped_rec[:-1]]) if n else np.zeros(0, bool)
    progress_rec = steps["progress"].to_numpy(dtype=float)
    progress = np.concatenate([[0.0], progress_rec[:-1]]) if n else np.zeros(0)
    if task.kind == "goal":
        point = row[["target_x", "target_y", "target_z"]].to_numpy(dtype=float)
        target = np.repeat(point[None, :], n, axis=0)
    else:
        target = np.repeat(geo.reach[None, :], n, axis=0)
        held = np.flatnonzero(grasped_rec)
        if len(held):
            j = int(held[0])
            target[j + 1 :] = ee_rec[j] + (task.amount + 0.02) * geo.direction
    beta = steps["beta"].to_numpy(dtype=float)
    u = steps[["u_h_0", "u_h_1", "u_h_2"]].to_numpy(dtype=float)
    return TrialStream(
        trial_id=str(row["trial_id"]),
        task=task.name,
        condition=str(row["condition"]),
        success=bool(row["success"]),
        assisted=bool(n and float(np.mean(beta)) > ASSISTED_BETA),
        dt=dt,
        ee=ee,
        velocity=velocity,
        grasped=grasped,
        progress=progress,
        target=target,
        u=u,
    )


def streams_of(run: Run, participant: str) -> list[TrialStream]:
    """Every trial of ``participant`` that counts, in the order it ran.

    Args:
        run: A loaded run (:func:`analysis.load.load`).
        participant: The participant's pseudonym.

    Returns:
        The trials' streams, phase by phase in protocol order, trial by trial.

    Raises:
        UsageError: If the run has no trials of that participant.
    """
    trials = run.trials[run.trials["participant"] == participant]
    if trials.empty:
        known = ", ".join(run.participants) or "none"
        raise UsageError(f"{run.folder}: no trials of participant {participant!r} (known: {known})")
    order = {p: i for i, p in enumerate(run.phases)}
    trials = trials.assign(_order=trials["phase"].map(order)).sort_values(["_order", "trial"])
    steps = run.steps_of(participant, columns=_COLUMNS)
    geometry = _geometry(run.protocol, sorted(set(trials["task"])))
    by_trial = dict(tuple(steps.groupby("trial_id", sort=False)))
    out = []
    for _, row in trials.iterrows():
        frame = by_trial.get(row["trial_id"], steps.iloc[:0]).sort_values("t")
        out.append(_stream(row, frame, geometry[str(row["task"])]))
    return out
