"""Put the scene's movable parts where a recording says, without physics (for replays).

A replay shows recorded joint positions: the arm is teleported with
:meth:`Panda.reset`, and the two parts a skill moves are placed here: the
drawer slid open by a distance along its prismatic joint, the glass moved to a
position. Nothing here steps the simulation; use it on a scene that no trial
is running in.
"""

from __future__ import annotations

import numpy as np

from robot._bullet import pb
from robot.errors import RobotError
from robot.scene import Scene


def _drawer_joint(scene: Scene) -> tuple[int, int]:
    body = scene.bodies["cabinet"]
    for j in range(pb.getNumJoints(body, physicsClientId=scene.client)):
        if pb.getJointInfo(body, j, physicsClientId=scene.client)[2] == pb.JOINT_PRISMATIC:
            return body, j
    raise RobotError("the cabinet has no prismatic drawer joint")


def set_drawer_opening(scene: Scene, opening: float) -> None:
    """Slide the drawer ``opening`` metres out (0: shut), at rest.

    Raises:
        RobotError: If ``opening`` is not finite.
    """
    if not np.isfinite(opening):
        raise RobotError(f"drawer opening must be finite, got {opening!r}")
    body, joint = _drawer_joint(scene)
    pb.resetJointState(body, joint, float(opening), 0.0, physicsClientId=scene.client)


def set_object_position(scene: Scene, name: str, position: np.ndarray) -> None:
    """Move object ``name`` (e.g. ``glass``) to ``position`` [m], keeping its orientation.

    Raises:
        RobotError: If the object is unknown or the position is not 3 finite numbers.
    """
    pos = np.asarray(position, dtype=float)
    if pos.shape != (3,) or not np.all(np.isfinite(pos)):
        raise RobotError(f"position of {name!r} must be 3 finite numbers, got {position!r}")
    _, orientation = scene.pose(name)
    pb.resetBasePositionAndOrientation(
        scene.bodies[name], pos.tolist(), orientation.tolist(), physicsClientId=scene.client
    )
