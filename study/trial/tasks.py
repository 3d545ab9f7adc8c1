"""The six study tasks: four discrete goals and two continuous skills.

Goals (``notepad``, ``tape``, ``soup_can``, ``cup``) succeed when the end
effector comes within ``tolerance`` of the point above the object. Skills
grasp automatically once the hand is within ``tolerance`` of the part:
``drawer`` then succeeds when the drawer is pulled ``amount`` metres open
along its axis, ``glass`` when it is lifted ``amount`` metres. Progress is the
share of the way done: for goals the distance covered, for skills half for the
reach and half for the pull or lift.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from study.errors import StudyError

if TYPE_CHECKING:
    from robot.scene import Scene


@dataclass(frozen=True)
class Task:
    """A task definition (geometry comes from the scene at run time).

    Attributes:
        name: Task name, also the scene object it concerns.
        kind: ``goal`` (reach a point) or ``skill`` (grasp, then pull or lift).
        timeout: Longest trial [s]. A safety net, not part of the measure: about
            twice what the slowest simulated style takes alone (cautious: 11 s
            for the cup, 13 s for the drawer), so help that is slower than the
            person but that they accept is not cut off.
        tolerance: Goals: success radius around the target [m]. Skills: radius
            around the handle or glass within which the grasp closes [m].
        amount: Skills: how far the drawer must open / the glass rise [m].
    """

    name: str
    kind: Literal["goal", "skill"]
    timeout: float
    tolerance: float
    amount: float = 0.0

    def begin(self, scene: Scene) -> TaskRun:
        """Start a trial of this task in ``scene`` (the scene should be freshly reset)."""
        return TaskRun(self, scene)


TASKS: Mapping[str, Task] = {
    "notepad": Task("notepad", "goal", timeout=25.0, tolerance=0.02),
    "tape": Task("tape", "goal", timeout=25.0, tolerance=0.02),
    "soup_can": Task("soup_can", "goal", timeout=25.0, tolerance=0.02),
    "cup": Task("cup", "goal", timeout=25.0, tolerance=0.02),
    "drawer": Task("drawer", "skill", timeout=25.0, tolerance=0.02, amount=0.15),
    "glass": Task("glass", "skill", timeout=25.0, tolerance=0.02, amount=0.10),
}
"""Every task by name."""


def get_task(name: str) -> Task:
    """Look a task up by name.

    Raises:
        StudyError: For an unknown name, listing the known ones.
    """
    try:
        return TASKS[name]
    except KeyError:
        raise StudyError(f"unknown task {name!r} (known: {', '.join(TASKS)})") from None


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """Euclidean distance of two points [m] (plain floats: this runs every control step)."""
    dx, dy, dz = (
        (float(a[0]) - float(b[0])),
        (float(a[1]) - float(b[1])),
        (float(a[2]) - float(b[2])),
    )
    return math.sqrt(dx * dx + dy * dy + dz * dz)


class TaskRun:
    """One trial's view of a task: its moving target, progress and success.

    Call :meth:`step` once per control step after the physics; it closes the
    automatic grasp of a skill.
    """

    def __init__(self, task: Task, scene: Scene) -> None:
        self.task = task
        self.scene = scene
        self.grasped = False
        self._grasp_point: np.ndarray | None = None
        self._start_distance = max(
            float(np.linalg.norm(self.reach_target() - scene.panda.point("ee"))), 1e-6
        )

    # ------------------------------------------------------------------ geometry
    def reach_target(self) -> np.ndarray:
        """Where the hand goes first: the goal point, or the part to grasp [m]."""
        if self.task.name == "drawer":
            return self.scene.handle_position()
        if self.task.name == "glass":
            return self.scene.pose("glass")[0]  # its centre, wherever it stands now
        return self.scene.target(self.task.name)

    def direction(self) -> np.ndarray:
        """Unit vector along which a skill pulls or lifts once grasped."""
        if self.task.name == "drawer":
            return self.scene.drawer_axis()
        return np.array([0.0, 0.0, 1.0])

    def target(self) -> np.ndarray:
        """Where the hand should go now [m]: past the required pull or lift once grasped."""
        if self.task.kind == "goal" or self._grasp_point is None:
            return self.reach_target()
        return self._grasp_point + (self.task.amount + 0.02) * self.direction()

    def final_target(self) -> np.ndarray:
        """The end-effector position that completes the task [m]."""
        if self.task.kind == "goal":
            return self.reach_target()
        start = self._grasp_point if self._grasp_point is not None else self.reach_target()
        return start + self.task.amount * self.direction()

    # ------------------------------------------------------------------ progress
    def achieved(self) -> float:
        """Skills: how far the drawer is open / the glass lifted [m] (0 for goals)."""
        if self.task.name == "drawer":
            return self.scene.drawer_opening()
        if self.task.name == "glass":
            return max(0.0, self.scene.glass_height())
        return 0.0

    def progress(self) -> float:
        """Share of the task done, in [0, 1]."""
        ee = self.scene.panda.point("ee")
        reach = 1.0 - _distance(self.reach_target(), ee) / self._start_distance
        reach = min(1.0, max(0.0, reach))
        if self.task.kind == "goal":
            return reach
        if not self.grasped:
            return 0.5 * reach
        return 0.5 + 0.5 * min(1.0, self.achieved() / self.task.amount)

    def succeeded(self) -> bool:
        """Whether the success predicate holds now."""
        if self.task.kind == "goal":
            ee = self.scene.panda.point("ee")
            return _distance(self.reach_target(), ee) <= self.task.tolerance
        return self.grasped and self.achieved() >= self.task.amount

    def final_error(self) -> float:
        """Distance of the hand from :meth:`final_target` [m]."""
        return float(np.linalg.norm(self.final_target() - self.scene.panda.point("ee")))

    # ------------------------------------------------------------------ grasping
    def step(self) -> None:
        """Close the automatic grasp when the hand reaches a skill's part."""
        if self.task.kind != "skill" or self.grasped:
            return
        ee = self.scene.panda.point("ee")
        part = self.reach_target()
        if _distance(part, ee) <= self.task.tolerance:
            self.scene.grasp(self.task.name)
            self.grasped = True
            self._grasp_point = ee.copy()
