"""Where the scene's objects stand: placements, shapes, the scene config and its layout checks.

Pure geometry, no PyBullet: a :class:`SceneConfig` can be built and checked (footprints on the
table, clear of the robot base and of each other, the drawer's sweep included) without a physics
client. The reachability checks need the arm and run when :class:`robot.scene.Scene` loads.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from robot.errors import SceneConfigError

GOALS = ("notepad", "tape", "soup_can", "cup")
"""Discrete goal objects."""

OBJECTS = (*GOALS, "glass", "cabinet")
"""Every placed object."""


def _refuse_unknown_keys(cls: type, data: Mapping[str, Any], what: str) -> None:
    """Raise SceneConfigError naming the keys of ``data`` that are not fields of ``cls``."""
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise SceneConfigError(f"{what} {unknown} (known: {', '.join(sorted(known))})")


@dataclass(frozen=True)
class Placement:
    """Where an object stands on the table.

    Attributes:
        x: Position along the table [m].
        y: Lateral position [m].
        yaw: Rotation about the vertical [rad].
    """

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class SeatView:
    """The participant's camera in the GUI window: from their seat, the table and the arm.

    The default sits behind the robot's base, off to its right and above, looking
    across the table roughly along +x (the direction the up arrow moves the hand),
    so that the keys' directions match what the person sees and the arm does not
    hide the table. It looks at the middle of the objects of the default layout,
    from close enough that they fill the window's middle rather than a fifth of it.

    Attributes:
        distance: Distance of the camera from ``target`` [m].
        yaw: Camera yaw [deg] (-90 looks along +x).
        pitch: Camera pitch [deg] (negative looks down).
        target: The point looked at [m].
    """

    distance: float = 1.1
    yaw: float = -60.0
    pitch: float = -50.0
    target: tuple[float, float, float] = (0.47, -0.03, 0.10)

    def __post_init__(self) -> None:
        """Refuse a camera that cannot frame anything."""
        if not (math.isfinite(self.distance) and self.distance > 0.0):
            raise SceneConfigError(f"scene.view.distance: must be > 0 m, got {self.distance}")
        if not -90.0 < self.pitch < 90.0:
            raise SceneConfigError(f"scene.view.pitch: must be in (-90, 90) deg, got {self.pitch}")
        if len(self.target) != 3 or not all(math.isfinite(v) for v in self.target):
            raise SceneConfigError(f"scene.view.target: expected [x, y, z] [m], got {self.target}")

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> SeatView:
        """Build a view from plain data, e.g. ``{"distance": 1.6, "target": [0.4, 0, 0]}``.

        Raises:
            SceneConfigError: On unknown keys or malformed values.
        """
        _refuse_unknown_keys(cls, data, "scene.view: unknown keys")
        values: dict[str, Any] = {}
        for key, value in data.items():
            try:
                if key == "target":
                    x, y, z = value
                    values[key] = (float(x), float(y), float(z))
                else:
                    values[key] = float(value)
            except (TypeError, ValueError) as exc:
                raise SceneConfigError(f"scene.view.{key}: {exc}") from None
        return replace(cls(), **values)


@dataclass(frozen=True)
class Shape:
    """Geometry of a primitive object: a box (half extents) or an upright cylinder."""

    kind: str
    size: tuple[float, ...]
    rgba: tuple[float, float, float, float]
    mass: float = 0.0

    @property
    def height(self) -> float:
        """Height of the object [m]."""
        return 2 * self.size[2] if self.kind == "box" else self.size[1]

    @property
    def half_footprint(self) -> tuple[float, float]:
        """Half extents of the footprint rectangle (x, y) in the object frame [m]."""
        if self.kind == "box":
            return self.size[0], self.size[1]
        return self.size[0], self.size[0]


SHAPES: Mapping[str, Shape] = {
    "notepad": Shape("box", (0.075, 0.105, 0.006), (0.95, 0.85, 0.25, 1.0)),
    "tape": Shape("cylinder", (0.04, 0.05), (0.20, 0.55, 0.25, 1.0)),
    "soup_can": Shape("cylinder", (0.034, 0.10), (0.80, 0.12, 0.12, 1.0)),
    "cup": Shape("cylinder", (0.04, 0.09), (0.15, 0.35, 0.80, 1.0)),
    "glass": Shape("cylinder", (0.032, 0.12), (0.70, 0.90, 0.95, 0.6), mass=0.2),
}

CABINET_HALF = (0.15, 0.17)
"""Half footprint of the cabinet (x, y) in its own frame [m]."""
CABINET_HEIGHT = 0.20
DRAWER_TRAVEL = 0.22
"""Full travel of the drawer [m]."""
HANDLE_OFFSET = (0.19, 0.0, 0.10)
"""Handle position in the cabinet frame at a closed drawer [m]."""
GLASS_GRASP_FRACTION = 0.5
"""Grasp point of the glass as a fraction of its height."""


@dataclass(frozen=True)
class SceneConfig:
    """Placement of every object and the checks applied at load.

    Attributes:
        notepad: Placement of the notepad.
        tape: Placement of the tape measure.
        soup_can: Placement of the soup can.
        cup: Placement of the cup.
        glass: Placement of the glass.
        cabinet: Placement of the drawer cabinet; its drawer opens along the
            cabinet's +x axis (yaw = pi faces the robot from the far side).
        table_x: Table extent along x [m].
        table_y: Table extent along y [m].
        approach_height: Height of a goal's target point above the object's top [m].
        clearance: Smallest allowed gap between two footprints [m].
        path_separation: Smallest distance of a target from the straight path
            between the home pose and any other target [m].
        view: The participant's camera in the GUI window.
    """

    notepad: Placement = Placement(0.42, 0.30)
    tape: Placement = Placement(0.62, 0.12)
    soup_can: Placement = Placement(0.50, -0.08)
    cup: Placement = Placement(0.24, -0.50)
    glass: Placement = Placement(0.22, 0.46)
    cabinet: Placement = Placement(0.80, -0.33, math.pi)
    table_x: tuple[float, float] = (-0.30, 1.00)
    table_y: tuple[float, float] = (-0.80, 0.80)
    approach_height: float = 0.06
    clearance: float = 0.02
    path_separation: float = 0.08
    view: SeatView = SeatView()

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> SceneConfig:
        """Build a config from plain data, e.g. ``{"cup": {"x": 0.3, "y": -0.5}}``.

        Raises:
            SceneConfigError: On unknown keys or malformed values.
        """
        _refuse_unknown_keys(cls, data, "unknown scene keys")
        values: dict[str, Any] = {}
        for key, value in data.items():
            try:
                if key in OBJECTS:
                    values[key] = (
                        value if isinstance(value, Placement) else Placement(**dict(value))
                    )
                elif key == "view":
                    values[key] = (
                        value if isinstance(value, SeatView) else SeatView.from_mapping(dict(value))
                    )
                elif key in ("table_x", "table_y"):
                    lo, hi = value
                    values[key] = (float(lo), float(hi))
                else:
                    values[key] = float(value)
            except (TypeError, ValueError) as exc:
                raise SceneConfigError(f"scene.{key}: {exc}") from None
        return replace(cls(), **values)

    def placement(self, name: str) -> Placement:
        """The placement of object ``name``."""
        if name not in OBJECTS:
            raise SceneConfigError(f"unknown object {name!r} (known: {', '.join(OBJECTS)})")
        placement: Placement = getattr(self, name)
        return placement


def _rect_corners(cx: float, cy: float, yaw: float, hx: float, hy: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.array([cx, cy])


def _rect_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Separation of two convex polygons along the best separating axis (< 0: overlap)."""
    best = -math.inf
    for poly in (a, b):
        for i in range(len(poly)):
            edge = poly[(i + 1) % len(poly)] - poly[i]
            axis = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
            pa, pb_ = a @ axis, b @ axis
            best = max(best, pb_.min() - pa.max(), pa.min() - pb_.max())
    return best


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance [m] of point ``p`` from the segment from ``a`` to ``b``."""
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def check_layout(cfg: SceneConfig) -> None:
    """Check that every object is on the table, off the robot base and clear of the others.

    Raises:
        SceneConfigError: Naming the object (or pair of objects) at fault.
    """
    rects: dict[str, np.ndarray] = {}
    for name in OBJECTS:
        pl = cfg.placement(name)
        if name == "cabinet":
            hx, hy = CABINET_HALF
            rects[name] = _rect_corners(pl.x, pl.y, pl.yaw, hx, hy)
            # The open drawer and its handle sweep the area in front of the cabinet.
            reach = DRAWER_TRAVEL + (HANDLE_OFFSET[0] - hx) + 0.01
            cx = pl.x + math.cos(pl.yaw) * (hx + reach / 2)
            cy = pl.y + math.sin(pl.yaw) * (hx + reach / 2)
            rects["drawer sweep"] = _rect_corners(cx, cy, pl.yaw, reach / 2, 0.15)
        else:
            hx, hy = SHAPES[name].half_footprint
            rects[name] = _rect_corners(pl.x, pl.y, pl.yaw, hx, hy)
    (x0, x1), (y0, y1) = cfg.table_x, cfg.table_y
    for name, rect in rects.items():
        if (
            rect[:, 0].min() < x0
            or rect[:, 0].max() > x1
            or rect[:, 1].min() < y0
            or rect[:, 1].max() > y1
        ):
            raise SceneConfigError(
                f"scene: {name} is not entirely on the table "
                f"(x in {cfg.table_x}, y in {cfg.table_y})"
            )
        base = _rect_corners(0.0, 0.0, 0.0, 0.11, 0.11)
        if _rect_gap(rect, base) < cfg.clearance:
            raise SceneConfigError(f"scene: {name} overlaps the robot base")
    names = list(rects)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            if {a, b} == {"cabinet", "drawer sweep"}:
                continue
            gap = _rect_gap(rects[a], rects[b])
            if gap < cfg.clearance:
                raise SceneConfigError(
                    f"scene: {a} and {b} overlap or are closer than {cfg.clearance} m "
                    f"(gap {gap:.3f} m)"
                )
