"""The simulated Franka Panda, its household scene, pictures, and the safety filter (no torch).

Inside: ``limits`` (Franka's joint limits, optional jerk bound and libfranka epsilons),
``state`` (the arm's state as the filter sees it), ``command`` (:class:`SafeCommand`, the only
command the arm accepts), ``checks`` (strict validation of array arguments),
``model`` (timing, home pose, link indices, loading the URDF), ``kinematics`` (frames and damped
least squares), ``grasp`` (attachment constraints), ``panda`` (the arm in its own PyBullet
client), ``layout`` (object placements and their checks), ``scene`` (the table scene),
``safety/`` (the filter: config, QP rows, persistent OSQP, DAQP and the recovery QP, the braking
fallback, the filter itself), ``render``
(offscreen pictures), ``gui`` (public PyBullet helpers for the GUI and the trial loop: keyboard,
status text, pacing) and ``errors`` (:class:`RobotError` and its subclasses).
"""

from robot.command import SafeCommand
from robot.errors import AssetError, RobotError, SceneConfigError, ShapeError, SimulationError
from robot.gui import DebugText, Pacer
from robot.limits import LIBFRANKA_EPS, N_JOINTS, JointLimits
from robot.model import CONTROL_DT, HOME_Q, PHYSICS_SUBSTEPS
from robot.panda import Panda
from robot.render import Camera, render, save_png
from robot.safety import (
    BOX_KINDS,
    FilterConfig,
    FilterResult,
    FilterStatus,
    SafetyFilter,
    build_problem,
    violation,
)
from robot.scene import GOALS, OBJECTS, Placement, Scene, SceneConfig
from robot.state import FilterState

__all__ = [
    "AssetError",
    "BOX_KINDS",
    "CONTROL_DT",
    "Camera",
    "DebugText",
    "FilterConfig",
    "FilterResult",
    "FilterState",
    "FilterStatus",
    "GOALS",
    "HOME_Q",
    "JointLimits",
    "LIBFRANKA_EPS",
    "N_JOINTS",
    "OBJECTS",
    "PHYSICS_SUBSTEPS",
    "Pacer",
    "Panda",
    "Placement",
    "RobotError",
    "SafeCommand",
    "SafetyFilter",
    "Scene",
    "SceneConfig",
    "SceneConfigError",
    "ShapeError",
    "SimulationError",
    "build_problem",
    "render",
    "save_png",
    "violation",
]
