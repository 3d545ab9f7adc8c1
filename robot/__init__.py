"""The simulated Franka Panda, its household scene, pictures, and the safety filter (no torch).

Inside: ``limits`` (Franka's joint limits, optional jerk bound and libfranka epsilons),
``state`` (the arm's state as the filter sees it), ``command`` (:class:`SafeCommand`, the only
command the arm accepts), ``checks`` (strict validation of array arguments),
``model`` (timing, home pose, link indices, loading the URDF), ``kinematics`` (frames and damped
least squares, SVD form), ``dls`` (the same map from one Cholesky factor per state),
``grasp`` (attachment constraints), ``reads`` (the arm's simulator reads at one state, each made
once), ``panda`` (the arm in its own PyBullet client), ``layout`` (object
placements and their checks), ``parts`` (each task kind's part: a goal point, the drawer,
the glass), ``scene`` (the table scene),
``safety/`` (the filter: config, QP rows, persistent OSQP, DAQP and the recovery QP, the braking
fallback, the filter itself), ``render``
(offscreen pictures), ``gui`` (public PyBullet helpers for the GUI and the trial loop: keyboard,
status text, pacing) and ``errors`` (:class:`RobotError` and its subclasses).

Every name loads on first use, so importing one module of the package stays light.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from robot.errors import AssetError, RobotError, SceneConfigError, ShapeError, SimulationError

if TYPE_CHECKING:
    from robot.command import SafeCommand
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

_LAZY = {
    "BOX_KINDS": "robot.safety",
    "CONTROL_DT": "robot.model",
    "Camera": "robot.render",
    "DebugText": "robot.gui",
    "FilterConfig": "robot.safety",
    "FilterResult": "robot.safety",
    "FilterState": "robot.state",
    "FilterStatus": "robot.safety",
    "GOALS": "robot.scene",
    "HOME_Q": "robot.model",
    "JointLimits": "robot.limits",
    "LIBFRANKA_EPS": "robot.limits",
    "N_JOINTS": "robot.limits",
    "OBJECTS": "robot.scene",
    "PHYSICS_SUBSTEPS": "robot.model",
    "Pacer": "robot.gui",
    "Panda": "robot.panda",
    "Placement": "robot.scene",
    "SafeCommand": "robot.command",
    "SafetyFilter": "robot.safety",
    "Scene": "robot.scene",
    "SceneConfig": "robot.scene",
    "build_problem": "robot.safety",
    "render": "robot.render",
    "save_png": "robot.render",
    "violation": "robot.safety",
}


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'robot' has no attribute {name!r}")


__all__ = [
    "BOX_KINDS",
    "CONTROL_DT",
    "GOALS",
    "HOME_Q",
    "LIBFRANKA_EPS",
    "N_JOINTS",
    "OBJECTS",
    "PHYSICS_SUBSTEPS",
    "AssetError",
    "Camera",
    "DebugText",
    "FilterConfig",
    "FilterResult",
    "FilterState",
    "FilterStatus",
    "JointLimits",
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
