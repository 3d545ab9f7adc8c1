"""Show a recorded trial again: its joint positions in the scene, as pictures or in the window.

No physics runs: each shown step teleports the arm to the recorded ``q``
(gripper closed while ``grasped``), and the part a skill moves follows the
recording, as its task kind's :meth:`~study.trial.tasks.TaskRun.show` says:
the drawer opens by the share of the pull its recorded ``progress`` says, the
glass, once grasped, keeps the offset from the hand it had at the grasp, as
the grasp constraint does. Each picture carries
the trial's task sentence, condition, participant and id, and the step's
time and β (drawn with PIL on the TinyRenderer picture).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from analysis.export.tasks import task_sentence
from robot.gui import DebugText, Pacer
from robot.render import Camera, render, save_gif
from robot.scene import Scene
from study.errors import UsageError
from study.replay.recorded_trial import RecordedTrial
from study.trial.tasks import Held, get_task, kind_of

GRIPPER_CLOSED, GRIPPER_OPEN = 0.0, 0.08
"""Gripper openings shown with and without a grasp [m]."""

BANNER_HEIGHT = 34
"""Height of the text band at the top of each picture [px]."""


def caption(trial: RecordedTrial, k: int) -> tuple[str, str]:
    """The two text lines of step ``k``: what the trial is, and where it is."""
    row = trial.row
    beta = float(trial.column("beta")[k])
    t = float(trial.column("t")[k])
    who = f"{row['participant']} {row['trial_id']}"
    first = f"{task_sentence(row['task'])} | {row['condition']} | {who}"
    second = f"t = {t:5.2f} s   beta = {beta:.2f}   step {k + 1}/{len(trial.steps)}"
    return first, second


def _annotate(image: np.ndarray, lines: tuple[str, str]) -> np.ndarray:
    canvas = Image.fromarray(image)
    draw = ImageDraw.Draw(canvas)
    draw.rectangle([0, 0, canvas.width, BANNER_HEIGHT], fill=(255, 255, 255))
    draw.text((6, 3), lines[0], fill=(20, 20, 20))
    draw.text((6, 18), lines[1], fill=(0, 90, 160))
    return np.asarray(canvas)


class Replayer:
    """Poses a scene as a recorded trial was, step by step.

    Args:
        scene: A scene with the run's layout (not running a trial).
        trial: The recorded trial.
    """

    def __init__(self, scene: Scene, trial: RecordedTrial) -> None:
        self.scene = scene
        self.trial = trial
        self.task = get_task(str(trial.row["task"]))
        self.part = scene.part(self.task.name)
        self.kind = kind_of(self.task, self.part)
        self.q = trial.column("q")
        self.ee = trial.column("ee")
        self.progress = trial.column("progress")
        self.grasped = trial.column("grasped").astype(bool)
        self._held: Held | None = None
        scene.reset()

    def __len__(self) -> int:
        """Number of recorded steps."""
        return len(self.q)

    def pose(self, k: int) -> None:
        """Put the arm and the task's part where they were after step ``k``."""
        grasped = bool(self.grasped[k])
        self.scene.panda.reset(self.q[k], gripper=GRIPPER_CLOSED if grasped else GRIPPER_OPEN)
        if grasped:
            if self._held is None:
                self._held = Held(self.ee[k], self.part.reach_point())
            self.kind.show(self.task, self.part, float(self.progress[k]), self.ee[k], self._held)

    def frames(self, fps: float, camera: Camera | None = None) -> Iterator[np.ndarray]:
        """Annotated pictures, one per ``1/fps`` of trial time, and the last step's.

        Args:
            fps: Pictures per second of trial time [1/s].
            camera: The view (a 480x360 three-quarter view when omitted).
        """
        if not fps > 0:
            raise UsageError(f"--fps must be positive, got {fps}")
        cam = camera or Camera(width=480, height=360)
        every = max(1, round(1.0 / (fps * self.trial.dt)))
        shown = list(range(0, len(self), every))
        if shown[-1] != len(self) - 1:
            shown.append(len(self) - 1)
        for k in shown:
            self.pose(k)
            yield _annotate(render(self.scene.client, cam), caption(self.trial, k))

    def gui(self, speed: float = 1.0) -> None:
        """Play every step in the scene's window at ``speed`` times real time."""
        text = DebugText(self.scene.client, (0.0, -0.6, 0.75), size=1.2)
        pacer = Pacer(self.trial.dt / speed)
        for k in range(len(self)):
            self.pose(k)
            text.show("   ".join(caption(self.trial, k)))
            pacer.wait(k + 1)


def replay_gif(trial: RecordedTrial, path: str | Path, fps: float = 10.0) -> tuple[Path, int]:
    """Write the trial as an animated GIF (rendered headless).

    Returns:
        The GIF's path and its number of pictures.
    """
    with Scene(trial.scene) as scene:
        frames = list(Replayer(scene, trial).frames(fps))
    return save_gif(frames, path, fps=fps), len(frames)


def replay_gui(trial: RecordedTrial, speed: float = 1.0) -> None:
    """Play the trial in the PyBullet window."""
    with Scene(trial.scene, gui=True) as scene:
        Replayer(scene, trial).gui(speed)
