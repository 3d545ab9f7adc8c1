"""The simulated Panda, its household scene, pictures, and the safety filter (no torch)."""

from robot.errors import AssetError, RobotError, SceneConfigError, ShapeError, SimulationError
from robot.limits import JointLimits
from robot.panda import CONTROL_DT, HOME_Q, PHYSICS_SUBSTEPS, Panda
from robot.render import Camera, render, save_png
from robot.safety import FilterConfig, FilterResult, FilterState, FilterStatus, SafetyFilter
from robot.scene import GOALS, OBJECTS, Placement, Scene, SceneConfig

__all__ = [
    "AssetError",
    "CONTROL_DT",
    "Camera",
    "FilterConfig",
    "FilterResult",
    "FilterState",
    "FilterStatus",
    "GOALS",
    "HOME_Q",
    "JointLimits",
    "OBJECTS",
    "PHYSICS_SUBSTEPS",
    "Panda",
    "Placement",
    "RobotError",
    "SafetyFilter",
    "Scene",
    "SceneConfig",
    "SceneConfigError",
    "ShapeError",
    "SimulationError",
    "render",
    "save_png",
]
