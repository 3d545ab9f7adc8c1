"""The Panda model: control timing, home pose, joint and link indices, loading the URDF."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pybullet_data

from robot._bullet import pb
from robot.errors import SimulationError
from robot.limits import N_JOINTS

CONTROL_DT = 0.02
"""Control period [s]."""

PHYSICS_SUBSTEPS = 2
"""Physics steps per control period."""

HOME_Q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
"""Home configuration [rad]: gripper pointing down above the table."""

ARM_JOINTS = tuple(range(N_JOINTS))
FINGER_JOINTS = (9, 10)
EE_LINK = 11
"""``panda_grasptarget``: the point between the fingertips."""
WRIST_LINK = 6
"""``panda_link7``: the flange side of the wrist."""

GRIPPER_OPEN = 0.08
"""Maximum finger opening [m] (both fingers together)."""

SINGULAR_BAND = 0.1
"""Smallest singular value of the Jacobian [m/rad] below which DLS damping starts."""

POINT_LINKS = {"ee": EE_LINK, "wrist": WRIST_LINK}
"""Named points of the arm and their PyBullet links."""


def load_panda(
    client: int, base_position: Sequence[float], physics_dt: float, visuals: bool = True
) -> tuple[int, list[int]]:
    """Set up the physics of ``client`` and load the arm with a fixed base, undamped.

    Args:
        client: PyBullet client id (disconnected if the model cannot be loaded).
        base_position: Position of the robot base in the world [m].
        physics_dt: Physics time step [s].
        visuals: Load the visual meshes (9 of every 10 ms of the load); without them the
            physics is the same (collision shapes and inertias come from the collision meshes),
            but a picture shows no arm.

    Returns:
        The body id and the indices of its movable joints (arm and fingers, PyBullet's order).

    Raises:
        SimulationError: If the model cannot be loaded.
    """
    cid = client
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
    pb.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
    pb.setPhysicsEngineParameter(fixedTimeStep=physics_dt, numSubSteps=0, physicsClientId=cid)
    try:
        body = int(
            pb.loadURDF(
                "franka_panda/panda.urdf",
                basePosition=list(base_position),
                useFixedBase=True,
                flags=0 if visuals else pb.URDF_IGNORE_VISUAL_SHAPES,
                physicsClientId=cid,
            )
        )
    except pb.error as exc:  # pragma: no cover - pybullet_data ships the model
        pb.disconnect(cid)
        raise SimulationError(f"could not load the Panda model: {exc}") from exc
    for link in range(-1, pb.getNumJoints(body, physicsClientId=cid)):
        pb.changeDynamics(
            body,
            link,
            linearDamping=0.0,
            angularDamping=0.0,
            jointDamping=0.0,
            physicsClientId=cid,
        )
    movable = [
        j
        for j in range(pb.getNumJoints(body, physicsClientId=cid))
        if pb.getJointInfo(body, j, physicsClientId=cid)[2] != pb.JOINT_FIXED
    ]
    return body, movable
