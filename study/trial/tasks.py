"""The six study tasks: four discrete goals and two continuous skills.

Goals (``notepad``, ``tape``, ``soup_can``, ``cup``) succeed when the end
effector comes within ``tolerance`` of the point above the object. Skills
grasp automatically once the hand is within ``tolerance`` of the part:
``drawer`` then succeeds when the drawer is pulled ``amount`` metres open
along its axis, ``glass`` when it is lifted ``amount`` metres. Progress is the
share of the way done: for goals the distance covered, for skills half for the
reach and half for the pull or lift.

Each kind is a class (:class:`TaskRun` for a reach, :class:`DrawerRun`,
:class:`GlassRun`), registered in :data:`KINDS` by the kind of its scene part
(:mod:`robot.parts`): the trial loop and the replay call the kind, never test
a task's name.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Literal, NamedTuple

import numpy as np

from study.errors import StudyError

if TYPE_CHECKING:
    from robot.parts import Part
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
        return kind_of(self, scene.part(self.name))(self, scene)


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


class Held(NamedTuple):
    """Where the hand and the part were at a recorded grasp [m] (for replays)."""

    ee: np.ndarray
    point: np.ndarray


class TaskRun:
    """One trial of a reach task (a goal): its target, progress and success.

    The base of the task kinds: a kind's class is picked by the kind of the
    scene part the task concerns (:data:`KINDS`, :mod:`robot.parts`), so
    nothing here branches on a task's name. Call :meth:`step` once per control
    step after the physics; it closes the automatic grasp of a skill.
    """

    kind: ClassVar[str] = "reach"
    """The part kind this class runs (see :attr:`robot.parts.Part.kind`)."""

    skill: ClassVar[bool] = False
    """Whether the task grasps its part, then pulls or lifts it."""

    def __init__(self, task: Task, scene: Scene) -> None:
        self.task = task
        self.scene = scene
        self.part = scene.part(task.name)
        self.grasped = False
        self._grasp_point: np.ndarray | None = None
        # the part's reach point at the physics state since the last step (read-only)
        self._reach_point: np.ndarray | None = None
        self._start_distance = max(
            float(np.linalg.norm(self.reach_target() - scene.panda.point("ee"))), 1e-6
        )

    # ------------------------------------------------------------------ geometry
    def reach_target(self) -> np.ndarray:
        """Where the hand goes first: the goal point, or the part to grasp [m] (a copy).

        Read from the scene once per physics state: the loop's :meth:`step` after the
        physics forgets it (the target, progress and the next step's view share one read).
        """
        return self._reached().copy()

    def _reached(self) -> np.ndarray:
        point = self._reach_point
        if point is None:
            point = self._reach_point = self.part.reach_point()
            point.setflags(write=False)
        return point

    def direction(self) -> np.ndarray:
        """Unit vector along which a skill pulls or lifts once grasped."""
        return self.part.direction()

    def target(self) -> np.ndarray:
        """Where the hand should go now [m]."""
        return self.reach_target()

    def final_target(self) -> np.ndarray:
        """The end-effector position that completes the task [m]."""
        return self.reach_target()

    # ------------------------------------------------------------------ progress
    def achieved(self) -> float:
        """Skills: how far the drawer is open / the glass lifted [m] (0 for goals)."""
        return self.part.achieved()

    def _reach(self) -> float:
        ee = self.scene.panda.point("ee")
        reach = 1.0 - _distance(self._reached(), ee) / self._start_distance
        return min(1.0, max(0.0, reach))

    def progress(self) -> float:
        """Share of the task done, in [0, 1]."""
        return self._reach()

    def succeeded(self) -> bool:
        """Whether the hand is within the tolerance of the goal."""
        ee = self.scene.panda.point("ee")
        return _distance(self._reached(), ee) <= self.task.tolerance

    def final_error(self) -> float:
        """Distance of the hand from :meth:`final_target` [m]."""
        return float(np.linalg.norm(self.final_target() - self.scene.panda.point("ee")))

    def step(self) -> None:
        """After the physics: forget the reach point read before (a goal is only reached)."""
        self._reach_point = None

    # ------------------------------------------------------------------ replays
    @classmethod
    def show(cls, task: Task, part: Part, progress: float, ee: np.ndarray, held: Held) -> None:
        """Pose the part as a recorded grasped step had it, without physics (replays).

        Args:
            task: The recorded task.
            part: Its part in a scene no trial is running in.
            progress: The step's recorded progress.
            ee: The step's recorded hand position [m].
            held: The recorded hand position and the part's reach point at the
                first grasped step [m].
        """


class SkillRun(TaskRun):
    """A skill: grasp the part automatically within the tolerance, then pull or lift it."""

    skill: ClassVar[bool] = True

    def target(self) -> np.ndarray:
        """Where the hand should go now [m]: past the required pull or lift once grasped."""
        if self._grasp_point is None:
            return self.reach_target()
        return self._grasp_point + (self.task.amount + 0.02) * self.direction()

    def final_target(self) -> np.ndarray:
        """The end-effector position that completes the task [m]."""
        start = self._grasp_point if self._grasp_point is not None else self.reach_target()
        return start + self.task.amount * self.direction()

    def progress(self) -> float:
        """Share of the task done, in [0, 1]: half for the reach, half for the pull or lift."""
        reach = self._reach()
        if not self.grasped:
            return 0.5 * reach
        return 0.5 + 0.5 * min(1.0, self.achieved() / self.task.amount)

    def succeeded(self) -> bool:
        """Whether the part is grasped and moved by the required amount."""
        return self.grasped and self.achieved() >= self.task.amount

    def step(self) -> None:
        """Close the automatic grasp when the hand reaches the part."""
        self._reach_point = None  # the physics moved on
        if self.grasped:
            return
        ee = self.scene.panda.point("ee")
        part = self._reached()
        if _distance(part, ee) <= self.task.tolerance:
            self.scene.grasp(self.task.name)
            self.grasped = True
            self._grasp_point = ee.copy()


class DrawerRun(SkillRun):
    """The drawer: grasp its handle, pull it open along its axis."""

    kind: ClassVar[str] = "drawer"

    @classmethod
    def show(cls, task: Task, part: Part, progress: float, ee: np.ndarray, held: Held) -> None:
        """Open the drawer by the share of the pull the recorded progress says.

        Progress is half reach, half pull, so a grasped step at progress ``p`` has
        the drawer ``(p - 0.5) / 0.5`` of the required amount open.
        """
        from robot.parts import Drawer  # pybullet: only replays pose parts

        if not isinstance(part, Drawer):
            raise StudyError(f"the {task.name} replay needs a drawer, got a {part.kind} part")
        share = float(np.clip((progress - 0.5) / 0.5, 0.0, 1.0))
        part.set_opening(share * task.amount)


class GlassRun(SkillRun):
    """The glass: grasp it, lift it off the table."""

    kind: ClassVar[str] = "glass"

    @classmethod
    def show(cls, task: Task, part: Part, progress: float, ee: np.ndarray, held: Held) -> None:
        """Keep the glass at the offset from the hand it had at the grasp, as the grasp does."""
        from robot.parts import Glass  # pybullet: only replays pose parts

        if not isinstance(part, Glass):
            raise StudyError(f"the {task.name} replay needs a glass, got a {part.kind} part")
        part.place(ee + (held.point - held.ee))


KINDS: Mapping[str, type[TaskRun]] = {run.kind: run for run in (TaskRun, DrawerRun, GlassRun)}
"""Every task kind's trial class, by the kind of the scene part it runs."""


def kind_of(task: Task, part: Part) -> type[TaskRun]:
    """The trial class of ``task``, whose part is ``part``.

    Raises:
        StudyError: For a part kind with no trial class, or one that disagrees
            with the task's (a goal on a graspable part, a skill on a goal).
    """
    try:
        run = KINDS[part.kind]
    except KeyError:
        known = ", ".join(KINDS)
        raise StudyError(f"no task kind {part.kind!r} for {task.name} (known: {known})") from None
    if run.skill != (task.kind == "skill"):
        raise StudyError(f"task {task.name} is a {task.kind}, but its part is a {part.kind} part")
    return run
