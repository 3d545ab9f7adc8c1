"""One interaction, end to end: participant, assistant, blend, safety filter, arm, record.

:func:`run_trial` runs the control step of DESIGN §2 until the task succeeds,
times out, or the participant stops it, and returns every step as columnar
arrays in a :class:`TrialResult`. Headless (DIRECT) trials run as fast as the
machine allows; with ``paced=True`` (the GUI) each step waits for the wall
clock, the window shows the participant's display (:mod:`study.trial.display`:
instruction, time left, trial k of n, countdown, end message) and the trial
records the control rate it achieved (``achieved_hz``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd

from analysis.metrics import METRIC_COLUMNS, trial_metrics
from analysis.schema import STEP_FIELDS, STEP_KEY
from assist.base import Assistant
from assist.data import Interaction
from robot.gui import Pacer
from robot.safety import FilterStatus, SafetyFilter
from robot.scene import Scene
from study.errors import StudyError
from study.trial.display import DisplaySpec, TrialDisplay
from study.trial.tasks import Task
from study.trial.teleop import InterfaceConfig, Observation, Participant, joystick_to_joint

Outcome = Literal["success", "timeout", "aborted"]

Observer = Callable[[int, Scene], None]
"""Called after every control step with the step index and the scene (e.g. to render)."""


@dataclass(frozen=True)
class TrialResult:
    """Everything one trial recorded.

    Attributes:
        task: Task name.
        outcome: ``success``, ``timeout`` or ``aborted``.
        duration_s: Time until the trial ended [s].
        dt: Control period [s].
        steps: Per-step arrays by field (see :data:`analysis.schema.STEP_FIELDS`), one
            row per step.
        q_start: Joint positions before the first step [rad].
        target: End-effector position that completes the task [m].
        final_error_m: Distance of the hand from ``target`` at the end [m].
        achieved_hz: Control steps per wall-clock second of a paced trial [1/s]
            (None: not paced, it ran as fast as the machine allows).
    """

    task: str
    outcome: Outcome
    duration_s: float
    dt: float
    steps: Mapping[str, np.ndarray]
    q_start: np.ndarray
    target: np.ndarray
    final_error_m: float
    achieved_hz: float | None = None

    @property
    def success(self) -> bool:
        """Whether the task succeeded."""
        return self.outcome == "success"

    @property
    def n_steps(self) -> int:
        """Number of control steps."""
        return len(self.steps["t"])

    @property
    def faults(self) -> int:
        """Number of steps at which the safety filter used its fail-safe."""
        return int(np.sum(self.steps["filter_status"] == int(FilterStatus.FAULT)))

    @property
    def mean_beta(self) -> float:
        """Mean arbitration over the trial."""
        return float(np.mean(self.steps["beta"])) if self.n_steps else 0.0

    def step_frame(self, trial: int | None = None) -> pd.DataFrame:
        """The steps as a flat table with the columns of :data:`analysis.schema.STEP_COLUMNS`.

        Args:
            trial: The trial's index in its phase, put in front as the ``trial``
                column (None: no such column).
        """
        columns: dict[str, np.ndarray] = {}
        for f in STEP_FIELDS:
            values = self.steps[f.name]
            if f.width == 1:
                columns[f.name] = values
            else:
                for i, col in enumerate(f.columns):
                    columns[col] = values[:, i]
        frame = pd.DataFrame(columns)
        if trial is not None:
            frame.insert(0, STEP_KEY, trial)
        return frame

    def trial_row(self, trial: int = 0) -> dict[str, object]:
        """What this trial measured, as columns of :data:`analysis.schema.TRIAL_COLUMNS`.

        Nothing derived: the metrics are computed from the steps on read.
        """
        row: dict[str, object] = {
            "trial": trial,
            "task": self.task,
            "outcome": self.outcome,
            "success": float(self.success),  # a float column: NaN marks a skipped trial
            "dt": self.dt,
        }
        row.update({f"target_{axis}": float(v) for axis, v in zip("xyz", self.target, strict=True)})
        row.update({f"q_start_{i}": float(v) for i, v in enumerate(self.q_start)})
        # Steps times the control period, as analysis.metrics defines a trial's
        # duration (the loop's clock, ``duration_s``, sums k·dt + dt and can differ
        # from it in the last bit).
        row["duration_s"] = self.dt * self.n_steps
        if self.achieved_hz is not None:  # paced trials only: unpaced rows stay as they were
            row["achieved_hz"] = self.achieved_hz
        return row

    def metrics(self, reference_time_s: float = float("nan")) -> dict[str, float]:
        """DESIGN §9 metrics of this trial alone; effort is against ``reference_time_s`` [s].

        A trial stopped before its first step (the person pressed stop at once) did
        nothing: no input, no time, no success, and no measure of how it went (NaN).
        """
        if not self.n_steps:
            nothing = {"input_time_s": 0.0, "duration_s": 0.0, "faults": 0.0, "success": 0.0}
            return {
                **dict.fromkeys(METRIC_COLUMNS, float("nan")),
                **nothing,
                "final_error_m": float(self.final_error_m),
            }
        trials = pd.DataFrame([{**self.trial_row(0), "reference_time_s": reference_time_s}])
        table = trial_metrics(self.step_frame(trial=0), trials)
        return {str(key): _plain(value) for key, value in table.iloc[0].items()}

    def interaction(self) -> Interaction:
        """The human's side of the trial, for training an assistant.

        The state paired with each command is the one it was issued from, so
        the joint positions are shifted by one step (``q_start`` first).
        """
        q_before = (
            np.vstack([self.q_start[None, :], self.steps["q"][:-1]])
            if self.n_steps
            else self.q_start[None, :]
        )
        a_h = self.steps["a_h"] if self.n_steps else np.zeros((1, 7))
        return Interaction(q=q_before, a_h=a_h, task=self.task, dt=self.dt)


def _plain(value: object) -> float:
    """A metric value as a JSON-ready float (bools and counts included)."""
    return float(value)  # type: ignore[arg-type]


class _Recorder:
    """Each field's per-step values in a list, made into arrays at the end.

    A value is kept by reference: the loop appends only objects nothing changes later
    (fresh arrays, read-only ones, floats and bools), so the arrays hold the values
    each step had, as preallocated rows written in place would.
    """

    def __init__(self) -> None:
        self.columns: dict[str, list[object]] = {f.name: [] for f in STEP_FIELDS}

    @property
    def n(self) -> int:
        """Steps recorded."""
        return len(self.columns["t"])

    def trimmed(self) -> dict[str, np.ndarray]:
        out = {}
        for f in STEP_FIELDS:
            values = self.columns[f.name]
            arr = np.array(values, dtype=f.dtype) if values else f.empty(0)
            arr.setflags(write=False)
            out[f.name] = arr
        return out


def run_trial(
    scene: Scene,
    task: Task,
    participant: Participant,
    assistant: Assistant,
    safety: SafetyFilter,
    *,
    rng: np.random.Generator,
    interface: InterfaceConfig | None = None,
    paced: bool = False,
    observer: Observer | None = None,
    display: DisplaySpec | None = None,
) -> TrialResult:
    """Run one trial of ``task`` from the scene's initial state.

    Args:
        scene: The scene; it is reset first.
        task: The task the participant has in mind (the assistant is not told).
        participant: Produces the joystick commands.
        assistant: Proposes ``a_R`` and ``beta`` (given ``a_H`` read-only: it is recorded).
        safety: The safety filter every command passes.
        rng: The participant's randomness for this trial.
        interface: Joystick-to-arm mapping.
        paced: Wait for the wall clock every step, show the participant's
            display and record the rate achieved (for the GUI and real participants).
        observer: Called after every step (rendering, live plots).
        display: What a paced trial's window shows (default: the task, the
            time left and the keyboard's keys).

    Returns:
        The recorded trial.
    """
    iface = interface or InterfaceConfig()
    panda = scene.panda
    safety.check_arm(panda)  # the filter must be built for this arm's dt and limits
    dt = panda.dt
    scene.reset()
    run = task.begin(scene)
    screen = TrialDisplay(scene, task, display or DisplaySpec()) if paced else None
    if screen is not None:
        screen.countdown()  # the start pose is on screen; keys held now act at the first step
    participant.reset(task, rng)
    assistant.reset()
    q_start = panda.q
    capacity = int(np.ceil(task.timeout / dt)) + 1
    rec = _Recorder()
    cols = rec.columns
    t_col, q_col, u_col, button_col, a_h_col = (
        cols["t"],
        cols["q"],
        cols["u_h"],
        cols["button"],
        cols["a_h"],
    )
    a_r_col, beta_col, a_col, safe_col, status_col = (
        cols["a_r"],
        cols["beta"],
        cols["a"],
        cols["a_safe"],
        cols["filter_status"],
    )
    ee_col, progress_col, grasped_col = cols["ee"], cols["progress"], cols["grasped"]
    fault_code = int(FilterStatus.FAULT)
    a_prev = np.zeros(7)
    ee = panda.point("ee")
    ee.setflags(write=False)
    ee_velocity = np.zeros(3)
    progress = run.progress()
    outcome: Outcome = "timeout"
    pacer = Pacer(dt) if paced else None
    for k in range(capacity):
        t = k * dt
        obs = Observation(t, ee, ee_velocity, run.grasped, progress, run.target())
        cmd = participant.command(obs)
        if cmd.stop:
            outcome = "aborted"
            break
        q = panda.q
        a_h = joystick_to_joint(panda, cmd, iface)
        a_h.setflags(write=False)  # recorded as it is: the assistant reads it, never changes it
        a_r, beta = assistant.act(q, a_h)
        a_r = np.array(a_r, dtype=float)  # the loop's own copy (recorded)
        if a_r.shape != (7,):
            raise StudyError(
                f"{assistant.name}.act returned a_R of shape {a_r.shape}, expected (7,)"
            )
        beta = float(beta)
        beta = min(1.0, max(0.0, beta)) if math.isfinite(beta) else 0.0
        # A non-finite proposal is a fault of this step: the human's command alone is
        # filtered and applied (beta * NaN is NaN even at beta = 0).
        assistant_fault = not all(map(math.isfinite, a_r.tolist()))
        a = a_h.copy() if assistant_fault else beta * a_r + (1.0 - beta) * a_h
        result = safety(panda.filter_state(a_prev), a)
        panda.apply(result.safe)
        a_prev = result.command
        a_prev.setflags(write=False)  # recorded, and the next step's filter state
        run.step()
        ee_new = panda.point("ee")
        ee_new.setflags(write=False)  # recorded, and what the participant sees next
        ee_velocity = (ee_new - ee) / dt
        ee = ee_new
        t_col.append(t + dt)
        q_col.append(panda.q)
        u_col.append(cmd.translation)
        button_col.append(cmd.button)
        a_h_col.append(a_h)
        a_r_col.append(a_r)
        beta_col.append(beta)
        a_col.append(a)
        safe_col.append(result.command)
        status_col.append(fault_code if assistant_fault else int(result.status))
        ee_col.append(ee)
        progress = run.progress()  # also what the participant sees at the next step
        progress_col.append(progress)
        grasped_col.append(run.grasped)
        if observer is not None:
            observer(k, scene)
        if screen is not None and pacer is not None:
            screen.update(t + dt, beta, len(t_col), pacer)
            pacer.wait(k + 1)
        if run.succeeded():
            outcome = "success"
            break
    steps = rec.trimmed()
    n = len(t_col)
    duration = float(steps["t"][-1]) if n else 0.0
    result_trial = TrialResult(
        task=task.name,
        outcome=outcome,
        duration_s=duration,
        dt=dt,
        steps=steps,
        q_start=q_start,
        target=run.final_target(),
        final_error_m=run.final_error(),
        achieved_hz=None if pacer is None else pacer.achieved_hz(n),
    )
    participant.end_trial(
        result_trial.success, assisted=result_trial.mean_beta > 0.05, task=task.name
    )
    if screen is not None:
        screen.finish(outcome)
    return result_trial
