"""The household table scene: four goal objects, a glass to lift and a drawer to open.

World frame: the robot base sits at the origin on the table top (z = 0), x points
away from the robot across the table, y to its left. Goal objects (notepad, tape,
soup can, cup) are static: they are places to reach, not things to move. The
glass is a free body that can be grasped and lifted; the cabinet's drawer slides
on a prismatic joint and is opened by pulling its handle.

Object poses come from a frozen :class:`SceneConfig`. Loading checks that every
object lies on the table, that no two footprints (nor the drawer's sweep)
overlap, that every target point is reachable by the arm within Franka's limits
with the gripper pointing down, and that no target lies close to the straight
path from the home pose to another target (else reaching one would look like
reaching the other).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from robot._bullet import pb
from robot.errors import AssetError, RobotError, SceneConfigError
from robot.layout import (
    CABINET_HALF,
    CABINET_HEIGHT,
    DRAWER_TRAVEL,
    GLASS_GRASP_FRACTION,
    GOALS,
    HANDLE_OFFSET,
    OBJECTS,
    SHAPES,
    Placement,
    SceneConfig,
    Shape,
    check_layout,
    segment_distance,
)
from robot.panda import FINGER_JOINTS, HOME_Q, N_JOINTS, Panda
from robot.parts import Drawer, Glass, Goal, Part
from robot.view import apply_seat_view

__all__ = [
    "CABINET_HALF",
    "CABINET_HEIGHT",
    "DRAWER_TRAVEL",
    "GLASS_GRASP_FRACTION",
    "GOALS",
    "HANDLE_OFFSET",
    "OBJECTS",
    "SHAPES",
    "Placement",
    "Scene",
    "SceneConfig",
    "Shape",
]


@dataclass
class _Bodies:
    ids: dict[str, int] = field(default_factory=dict)
    table: int = -1
    parts: dict[str, Part] = field(default_factory=dict)


class Scene:
    """The table scene with a Panda, in one PyBullet client owned by the Panda.

    Args:
        config: Object placements (the default layout when omitted).
        gui: Open the PyBullet GUI, showing the participant's view (``config.view``).
        visuals: Load the arm's visual meshes (False: headless runs that take no pictures
            start faster, with the same physics; see :class:`robot.panda.Panda`).

    Raises:
        SceneConfigError: When the config places an object off the table, on
            top of another, out of the arm's reach, or on another's path.
    """

    def __init__(
        self, config: SceneConfig | None = None, *, gui: bool = False, visuals: bool = True
    ) -> None:
        self.config = config or SceneConfig()
        check_layout(self.config)
        self.panda = Panda(gui=gui, visuals=visuals)
        self.client = self.panda.client
        self._home_down: np.ndarray | None = None
        try:
            self._bodies = self._load()
            self._targets = {name: part.target() for name, part in self._bodies.parts.items()}
            self._check_targets()
        except Exception:
            self.panda.close()
            raise
        self._home_ee = self.panda.point("ee")
        self._state = pb.saveState(physicsClientId=self.client)
        if gui:
            apply_seat_view(self.client, self.config.view)

    # ------------------------------------------------------------------ loading
    def _load(self) -> _Bodies:
        cid = self.client
        bodies = _Bodies()
        (x0, x1), (y0, y1) = self.config.table_x, self.config.table_y
        half = [(x1 - x0) / 2, (y1 - y0) / 2, 0.02]
        bodies.table = pb.createMultiBody(
            0.0,
            pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid),
            pb.createVisualShape(
                pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.88, 0.86, 0.80, 1], physicsClientId=cid
            ),
            basePosition=[(x0 + x1) / 2, (y0 + y1) / 2, -0.02],
            physicsClientId=cid,
        )
        for name, shape in SHAPES.items():
            pl = self.config.placement(name)
            if shape.kind == "box":
                col = pb.createCollisionShape(
                    pb.GEOM_BOX, halfExtents=shape.size, physicsClientId=cid
                )
                vis = pb.createVisualShape(
                    pb.GEOM_BOX, halfExtents=shape.size, rgbaColor=shape.rgba, physicsClientId=cid
                )
            else:
                r, h = shape.size
                col = pb.createCollisionShape(
                    pb.GEOM_CYLINDER, radius=r, height=h, physicsClientId=cid
                )
                vis = pb.createVisualShape(
                    pb.GEOM_CYLINDER, radius=r, length=h, rgbaColor=shape.rgba, physicsClientId=cid
                )
            bodies.ids[name] = pb.createMultiBody(
                shape.mass,
                col,
                vis,
                basePosition=[pl.x, pl.y, shape.height / 2 + 1e-4],
                baseOrientation=pb.getQuaternionFromEuler([0, 0, pl.yaw]),
                physicsClientId=cid,
            )
        pl = self.config.cabinet
        path = resources.files("robot") / "assets" / "drawer_cabinet.urdf"
        if not path.is_file():
            raise AssetError(f"missing asset {path}")
        try:
            bodies.ids["cabinet"] = pb.loadURDF(
                str(path),
                basePosition=[pl.x, pl.y, 0.0],
                baseOrientation=pb.getQuaternionFromEuler([0, 0, pl.yaw]),
                useFixedBase=True,
                physicsClientId=cid,
            )
        except pb.error as exc:
            raise AssetError(f"could not load {path}: {exc}") from exc
        bodies.parts = self._parts(bodies.ids)
        for part in bodies.parts.values():
            part.reset()
        # Grasped parts would otherwise be pushed away by the closing fingers: the
        # grasp is an attachment, so the hand does not collide with them.
        for link in (8, *FINGER_JOINTS, 11):
            for part in bodies.parts.values():
                for body, held in part.held_links:
                    pb.setCollisionFilterPair(
                        self.panda.body, body, link, held, 0, physicsClientId=cid
                    )
        return bodies

    def _parts(self, ids: Mapping[str, int]) -> dict[str, Part]:
        """Every task's part by task name: the goals, the glass, the drawer (in this order)."""
        parts: dict[str, Part] = {}
        for name in GOALS:
            pl = self.config.placement(name)
            point = np.array([pl.x, pl.y, SHAPES[name].height + self.config.approach_height])
            parts[name] = Goal(name, point)
        pl, height = self.config.glass, SHAPES["glass"].height
        grasp = np.array([pl.x, pl.y, height * GLASS_GRASP_FRACTION])
        parts["glass"] = Glass("glass", self.panda, ids["glass"], grasp, height)
        parts["drawer"] = Drawer("drawer", self.panda, ids["cabinet"], self.config.cabinet.yaw)
        return parts

    def _solve_ik(self, target: np.ndarray) -> tuple[np.ndarray, float]:
        """Joint positions putting the hand at ``target`` with the gripper down, and the error [m].

        PyBullet's IK (with Franka's limits less 0.05 rad) is iterated from the
        home pose five times; the arm is back at home afterwards.
        """
        panda = self.panda
        _, down = panda.ee_pose() if self._home_down is None else (None, self._home_down)
        ll, ul = panda.limits.q_min + 0.05, panda.limits.q_max - 0.05
        q = HOME_Q.copy()
        for _ in range(5):
            panda.reset(q)
            sol = pb.calculateInverseKinematics(
                panda.body,
                11,
                target.tolist(),
                list(down),
                lowerLimits=ll.tolist() + [0.0, 0.0],
                upperLimits=ul.tolist() + [0.04, 0.04],
                jointRanges=(ul - ll).tolist() + [0.04, 0.04],
                restPoses=HOME_Q.tolist() + [0.04, 0.04],
                maxNumIterations=200,
                residualThreshold=1e-6,
                physicsClientId=self.client,
            )
            q = np.array(sol[:N_JOINTS])
        err = float(np.linalg.norm(panda.forward_kinematics(q) - target))
        panda.reset(HOME_Q)
        return q, err

    def _check_targets(self) -> None:
        panda = self.panda
        home_ee = panda.point("ee")
        self._home_down = panda.ee_pose()[1]
        self._goal_q: dict[str, np.ndarray] = {}
        for name, target in self._targets.items():
            q, err = self._solve_ik(target)
            if err > 0.01 or not panda.limits.contains(q, margin=0.02):
                raise SceneConfigError(
                    f"scene: the target of {name} at {np.round(target, 3).tolist()} is not "
                    f"reachable with the gripper down within Franka's limits (IK error {err:.3f} m)"
                )
            self._goal_q[name] = q
        panda.reset(HOME_Q)
        sep = self.config.path_separation
        for a, ta in self._targets.items():
            for b, tb in self._targets.items():
                if a != b and segment_distance(tb, home_ee, ta) < sep:
                    raise SceneConfigError(
                        f"scene: the target of {b} lies within {sep} m of the path from home to {a}"
                    )

    # ------------------------------------------------------------------ queries
    @property
    def bodies(self) -> Mapping[str, int]:
        """PyBullet body ids by object name (and ``table``)."""
        return {**self._bodies.ids, "table": self._bodies.table}

    def goal_configuration(self, name: str) -> np.ndarray:
        """Joint positions [rad] that put the hand on ``target(name)``, gripper down.

        Solved once at load (it is also the reachability check): the goals in joint
        space that the authors' simulated human leads towards.
        """
        try:
            return self._goal_q[name].copy()
        except KeyError:
            raise RobotError(f"no target {name!r} (known: {', '.join(self._goal_q)})") from None

    def part(self, name: str) -> Part:
        """The part task ``name`` concerns (see :mod:`robot.parts`)."""
        try:
            return self._bodies.parts[name]
        except KeyError:
            known = ", ".join(self._bodies.parts)
            raise RobotError(f"no task part {name!r} (known: {known})") from None

    def target(self, name: str) -> np.ndarray:
        """End-effector target point [m] of a task object at the initial layout.

        For goals: above the object's top by ``approach_height``. For ``glass``:
        its grasp point. For ``drawer``: the handle of the closed drawer.
        """
        try:
            return self._targets[name].copy()
        except KeyError:
            raise RobotError(f"no target {name!r} (known: {', '.join(self._targets)})") from None

    @property
    def home_ee(self) -> np.ndarray:
        """End-effector position at the home pose [m]."""
        return self._home_ee.copy()

    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Current position [m] and orientation (quaternion x, y, z, w) of an object."""
        if name not in self._bodies.ids:
            raise RobotError(f"unknown object {name!r} (known: {', '.join(self._bodies.ids)})")
        pos, orn = pb.getBasePositionAndOrientation(
            self._bodies.ids[name], physicsClientId=self.client
        )
        return np.array(pos), np.array(orn)

    # ------------------------------------------------------------------ grasping
    def grasp(self, name: str) -> None:
        """Close the gripper and attach task ``name``'s part (the glass, the drawer handle).

        Raises:
            RobotError: For a part that cannot be grasped (a goal) or an unknown name.
        """
        self.part(name).hold(self.panda)
        self.panda.set_gripper(0.0)

    def release(self) -> None:
        """Open the gripper and detach whatever is held."""
        self.panda.detach()
        self.panda.set_gripper(0.08)

    # ------------------------------------------------------------------ life cycle
    def reset(self) -> None:
        """Restore the initial state exactly: arm at home, objects in place, drawer shut."""
        self.panda.detach()
        pb.restoreState(self._state, physicsClientId=self.client)
        self.panda.hold()
        self.panda.set_gripper(0.08)
        for part in self._bodies.parts.values():
            part.reset()
        self.panda.refresh()

    def close(self) -> None:
        """Disconnect the physics client."""
        self.panda.close()

    def __enter__(self) -> Scene:
        """Use the scene as a context manager that closes it."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the scene."""
        self.close()
