"""Exceptions raised by the robot package."""

from __future__ import annotations


class RobotError(Exception):
    """Root of every error raised by :mod:`robot`."""


class ShapeError(RobotError, ValueError):
    """An array argument has the wrong shape or dtype."""


class SceneConfigError(RobotError):
    """A scene configuration is invalid (unreachable or overlapping objects...)."""


class AssetError(RobotError):
    """A model file shipped with the package is missing or cannot be loaded."""


class SimulationError(RobotError):
    """The physics client failed or was used after being closed."""
