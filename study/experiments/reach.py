"""A scripted, unassisted reach through the safety filter.

This is the longest real path of the harness until participants exist: a
Cartesian waypoint follower (a stand-in for the joystick) whose joint-velocity
commands go through :class:`robot.safety.SafetyFilter` before the physics. It
backs ``sari demo`` (which also drives the hand into the table to show the
barrier holding) and ``sari bench sim``.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from robot.safety import FilterStatus, SafetyFilter
from robot.scene import Scene


@dataclass(frozen=True)
class Waypoint:
    """A Cartesian point to reach.

    Attributes:
        position: Target end-effector position [m].
        label: Name shown in summaries.
        tolerance: Distance at which the waypoint counts as reached [m].
        timeout: Longest time spent on the waypoint [s].
        grasp: Object to grasp once the waypoint is reached (``drawer`` or ``glass``).
        release: Release what is held once the waypoint is reached.
    """

    position: tuple[float, float, float]
    label: str
    tolerance: float = 0.01
    timeout: float = 8.0
    grasp: str | None = None
    release: bool = False


@dataclass
class ReachLog:
    """What happened during a scripted reach, one entry per control step."""

    t: list[float] = field(default_factory=list)
    q: list[np.ndarray] = field(default_factory=list)
    ee: list[np.ndarray] = field(default_factory=list)
    command: list[np.ndarray] = field(default_factory=list)
    safe: list[np.ndarray] = field(default_factory=list)
    status: list[int] = field(default_factory=list)
    active: Counter[str] = field(default_factory=Counter)
    reached: dict[str, float | None] = field(default_factory=dict)
    solve_us: list[float] = field(default_factory=list)

    def summary(self, scene: Scene, flt: SafetyFilter) -> dict[str, object]:
        """Plain-data summary: counts per filter status, binding constraints, extremes."""
        status = np.array(self.status)
        ee = np.array(self.ee)
        safe = np.array(self.safe)
        return {
            "steps": len(self.t),
            "sim_time_s": round(self.t[-1], 3) if self.t else 0.0,
            "pass": int(np.sum(status == FilterStatus.PASS)),
            "clamped": int(np.sum(status == FilterStatus.CLAMPED)),
            "faults": int(np.sum(status == FilterStatus.FAULT)),
            "binding": dict(self.active.most_common(8)),
            "reached_s": self.reached,
            "min_ee_height_m": round(float(ee[:, 2].min() - scene.panda.table_z), 4),
            "table_margin_m": flt.config.table_margin,
            "max_joint_speed_frac": round(float(np.max(np.abs(safe) / flt.limits.v_max)), 3),
            "filter_p50_us": round(float(np.median(self.solve_us)), 1),
            "drawer_opening_m": round(scene.part("drawer").achieved(), 4),
        }


def scripted_reach(
    scene: Scene,
    flt: SafetyFilter,
    waypoints: Sequence[Waypoint],
    speed: float = 0.25,
    gain: float = 3.0,
) -> ReachLog:
    """Follow ``waypoints`` with a proportional Cartesian controller through the filter.

    Args:
        scene: Scene whose arm moves (not reset here).
        flt: The safety filter every command passes.
        waypoints: Points to reach in order.
        speed: Cartesian speed cap [m/s].
        gain: Proportional gain [1/s] on the position error.

    Returns:
        The per-step log.
    """
    panda = scene.panda
    dt = panda.dt
    a_prev = np.zeros(7)
    log = ReachLog()
    t = 0.0
    for wp in waypoints:
        target = np.asarray(wp.position, dtype=float)
        log.reached[wp.label] = None
        start = t
        while t - start < wp.timeout:
            ee = panda.point("ee")
            err = target - ee
            if np.linalg.norm(err) < wp.tolerance:
                log.reached[wp.label] = round(t - start, 3)
                if wp.grasp:
                    scene.grasp(wp.grasp)
                if wp.release:
                    scene.release()
                break
            v = gain * err
            norm = float(np.linalg.norm(v))
            if norm > speed:
                v *= speed / norm
            a_cmd = panda.cartesian_to_joint(
                v, posture_gain=1.0, orientation=panda.home_orientation
            )
            result = flt(panda.filter_state(a_prev), a_cmd)
            panda.apply(result.safe)
            a_prev = result.command
            t += dt
            log.t.append(t)
            log.q.append(panda.q)
            log.ee.append(panda.point("ee"))
            log.command.append(a_cmd)
            log.safe.append(result.command)
            log.status.append(int(result.status))
            log.solve_us.append(result.solve_us)
            log.active.update(result.active)
    return log


def demo_waypoints(scene: Scene) -> list[Waypoint]:
    """Reach above the notepad, push down into the table, then open the drawer by its handle."""
    above = scene.target("notepad")
    into_table = above.copy()
    into_table[2] = scene.panda.table_z - 0.10  # 10 cm below the table top: the filter must stop it
    lifted = above.copy()
    lifted[2] = 0.30
    handle = scene.target("drawer")
    before_handle = handle + 0.10 * scene.part("drawer").direction()
    before_handle[2] += 0.05
    pulled = handle + 0.15 * scene.part("drawer").direction()
    return [
        Waypoint(tuple(above), "notepad"),
        Waypoint(tuple(into_table), "into the table", timeout=2.0),
        Waypoint(tuple(lifted), "lift", tolerance=0.03),
        Waypoint(tuple(before_handle), "before the handle", tolerance=0.02),
        Waypoint(tuple(handle), "drawer handle", grasp="drawer"),
        Waypoint(tuple(pulled), "pull the drawer", tolerance=0.015, release=True),
    ]
