"""The scene side of each task kind: the part a task concerns and what the hand can do with it.

A task's object in the scene is one of three kinds of part, each a class here:

- :class:`Goal` (kind ``reach``): a fixed point above a goal object; nothing
  moves and nothing can be grasped.
- :class:`Drawer` (kind ``drawer``): the cabinet's drawer, reached at its
  handle, grasped by attaching the handle to the hand, opened along its
  prismatic joint.
- :class:`Glass` (kind ``glass``): a free body, reached at its centre, grasped
  by attaching it to the hand, lifted off the table.

Every part answers the same questions (where the hand should go first, along
which axis a grasped part moves, how far it has moved), so the scene and the
trial ask the part instead of branching on its name. The posing methods
(:meth:`Drawer.set_opening`, :meth:`Glass.place`) put a part where a recording
says without physics, for replays; use them on a scene no trial is running in.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from robot._bullet import pb
from robot.errors import RobotError
from robot.panda import Panda

_UP = (0.0, 0.0, 1.0)

GRASPABLE = ("drawer", "glass")
"""The kinds of part the hand can grasp."""


class Part(ABC):
    """What the hand can do with one task's object (the default: reach it, grasp nothing)."""

    kind: ClassVar[str]
    """The task kind this part serves (the key of the trial's registry of kinds)."""

    name: str
    """The task (and object) name."""

    held_links: tuple[tuple[int, int], ...] = ()
    """``(body, link)`` pairs the hand must not collide with (a grasp attaches them)."""

    @abstractmethod
    def target(self) -> np.ndarray:
        """The part's end-effector target at the initial layout [m] (checked at load)."""

    @abstractmethod
    def reach_point(self) -> np.ndarray:
        """Where the hand goes first, now [m]."""

    def direction(self) -> np.ndarray:
        """Unit vector along which a grasped part moves (world frame)."""
        return np.array(_UP)

    def achieved(self) -> float:
        """How far the part has moved from where it started [m] (0 for a fixed goal)."""
        return 0.0

    def hold(self, panda: Panda) -> None:
        """Attach the part to the hand.

        Raises:
            RobotError: The part cannot be grasped.
        """
        raise RobotError(f"cannot grasp {self.name!r} (graspable: {', '.join(GRASPABLE)})")

    def reset(self) -> None:
        """Restore what a saved physics state does not (after :func:`pybullet.restoreState`)."""
        return  # a part whose state the saved physics state covers: nothing more


class Goal(Part):
    """A goal object's target: a fixed point above it to reach.

    Args:
        name: The task (and object) name.
        point: The target point [m].
    """

    kind: ClassVar[str] = "reach"

    def __init__(self, name: str, point: np.ndarray) -> None:
        self.name = name
        self._point = np.asarray(point, dtype=float)

    def target(self) -> np.ndarray:
        """The target point [m]."""
        return self._point.copy()

    def reach_point(self) -> np.ndarray:
        """The target point (it never moves) [m]."""
        return self._point.copy()


class Drawer(Part):
    """The cabinet's drawer: its handle is reached, grasped and pulled along the drawer's axis.

    Args:
        name: The task name (``drawer``).
        panda: The arm whose client holds the cabinet.
        body: The cabinet's body id.
        yaw: The cabinet's yaw [rad] (the drawer opens along it).
    """

    kind: ClassVar[str] = "drawer"

    JOINT: ClassVar[int] = 0
    """The drawer's prismatic joint in the cabinet's URDF."""

    HANDLE: ClassVar[int] = 1
    """The handle's link in the cabinet's URDF."""

    def __init__(self, name: str, panda: Panda, body: int, yaw: float) -> None:
        self.name = name
        self.client = panda.client
        self.body = body
        self.yaw = yaw
        self.held_links = ((body, self.JOINT), (body, self.HANDLE))

    def target(self) -> np.ndarray:
        """The handle of the drawer as it stands (shut at load) [m]."""
        return self.reach_point()

    def reach_point(self) -> np.ndarray:
        """Current position of the drawer handle's centre [m]."""
        state = pb.getLinkState(
            self.body, self.HANDLE, computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(state[0])

    def direction(self) -> np.ndarray:
        """Unit vector along which the drawer opens (world frame)."""
        return np.array([math.cos(self.yaw), math.sin(self.yaw), 0.0])

    def achieved(self) -> float:
        """How far the drawer is pulled out [m] (0 shut)."""
        return float(pb.getJointState(self.body, self.JOINT, physicsClientId=self.client)[0])

    def hold(self, panda: Panda) -> None:
        """Attach the handle (the drawer's sliding link) to the hand."""
        panda.attach(self.body, self.JOINT)

    def reset(self) -> None:
        """Let the prismatic joint move freely apart from its URDF damping (no motor)."""
        pb.setJointMotorControl2(
            self.body, self.JOINT, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=self.client
        )

    def set_opening(self, opening: float) -> None:
        """Slide the drawer ``opening`` metres out (0: shut), at rest, without physics.

        Raises:
            RobotError: If ``opening`` is not finite.
        """
        if not np.isfinite(opening):
            raise RobotError(f"drawer opening must be finite, got {opening!r}")
        pb.resetJointState(self.body, self.JOINT, float(opening), 0.0, physicsClientId=self.client)


class Glass(Part):
    """The glass: reached at its centre, grasped, lifted off the table.

    Args:
        name: The task name (``glass``).
        panda: The arm whose client holds the glass.
        body: The glass's body id.
        grasp_point: Its grasp point at the initial layout [m] (the load-time target).
        height: The glass's height [m].
    """

    kind: ClassVar[str] = "glass"

    def __init__(
        self, name: str, panda: Panda, body: int, grasp_point: np.ndarray, height: float
    ) -> None:
        self.name = name
        self._grasp_point = np.asarray(grasp_point, dtype=float)
        self.client = panda.client
        self.body = body
        self.height = height
        self.held_links = ((body, -1),)
        self._rest_z = self._bottom()

    def _position(self) -> np.ndarray:
        pos, _ = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        return np.array(pos)

    def _bottom(self) -> float:
        return float(self._position()[2] - self.height / 2)

    def target(self) -> np.ndarray:
        """The glass's grasp point where it stood at load [m]."""
        return self._grasp_point.copy()

    def reach_point(self) -> np.ndarray:
        """The glass's centre, wherever it stands now [m]."""
        return self._position()

    def lift(self) -> float:
        """Height of the glass's bottom above where it stood [m] (0 on the table)."""
        return self._bottom() - self._rest_z

    def achieved(self) -> float:
        """How far the glass is lifted [m] (never below 0)."""
        return max(0.0, self.lift())

    def hold(self, panda: Panda) -> None:
        """Attach the glass to the hand."""
        panda.attach(self.body)

    def place(self, position: np.ndarray) -> None:
        """Move the glass's centre to ``position`` [m], keeping its orientation, without physics.

        Raises:
            RobotError: If the position is not 3 finite numbers.
        """
        pos = np.asarray(position, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise RobotError(
                f"position of {self.name!r} must be 3 finite numbers, got {position!r}"
            )
        _, orientation = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        pb.resetBasePositionAndOrientation(
            self.body, pos.tolist(), list(orientation), physicsClientId=self.client
        )
