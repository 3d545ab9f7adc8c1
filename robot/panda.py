"""The simulated Franka Emika Panda: state, kinematics, velocity control, gripper.

The arm is the ``franka_panda/panda.urdf`` model of ``pybullet_data`` with a fixed
base. It is commanded in joint velocity: :meth:`Panda.apply` hands the command to
PyBullet's velocity motors (torque-limited by Franka's torque limits) and steps
the physics, so that ``q`` advances as ``q + dt * a`` up to a small tracking error
(measured in ``tests/test_panda.py``). The URDF's inertias are placeholders
(0.1 kg m^2 for every link, the fingers included), so PyBullet computes them
from the collision meshes instead; with the placeholders, joint 7 lags a
0.6 rad/s velocity step by 0.016 rad, with mesh inertias by 1e-5 rad.

Timing: the control period is :data:`CONTROL_DT` = 20 ms (50 Hz), split into
:data:`PHYSICS_SUBSTEPS` = 2 physics steps of 10 ms. At this rate a control step
(physics, kinematics and safety filter) costs well under a millisecond, so
simulated studies run two orders of magnitude faster than real time, while
velocity tracking stays within a few 1e-4 rad per step (see ``sari bench sim``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from robot._bullet import connect, pb
from robot.checks import real_array
from robot.command import SafeCommand, check_velocity
from robot.errors import RobotError, SimulationError
from robot.grasp import attach_fixed
from robot.kinematics import (
    as_vector,
    com_height,
    frame_from_com,
    point_offset,
    rotated,
)
from robot.limits import N_JOINTS, JointLimits
from robot.model import (
    ARM_JOINTS,
    CONTROL_DT,
    EE_LINK,
    FINGER_JOINTS,
    GRIPPER_OPEN,
    HOME_Q,
    PHYSICS_SUBSTEPS,
    POINT_LINKS,
    SINGULAR_BAND,
    WRIST_LINK,
    load_panda,
)
from robot.reads import StateReads
from robot.state import FilterState


class Panda:
    """A Panda arm in its own PyBullet physics client.

    Args:
        gui: Open the PyBullet GUI instead of the headless DIRECT client.
        base_position: Position of the robot base in the world [m].
        table_z: Height of the table top in the world [m]; guarded points are
            measured from it.
        limits: Joint limits (Franka's by default).
        dt: Control period [s].
        substeps: Physics steps per control period.
        visuals: Load the arm's visual meshes (False: a faster start, the same physics, no arm
            in pictures; headless only).
    """

    def __init__(
        self,
        *,
        gui: bool = False,
        base_position: Sequence[float] = (0.0, 0.0, 0.0),
        table_z: float = 0.0,
        limits: JointLimits | None = None,
        dt: float = CONTROL_DT,
        substeps: int = PHYSICS_SUBSTEPS,
        visuals: bool = True,
    ) -> None:
        if dt <= 0 or substeps < 1:
            raise RobotError(f"dt must be > 0 and substeps >= 1, got dt={dt}, substeps={substeps}")
        if gui and not visuals:
            raise RobotError("visuals=False is for headless arms (gui=False) only")
        self.limits = limits or JointLimits()
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.table_z = float(table_z)
        self.client = connect(gui)
        if self.client < 0:
            raise SimulationError("could not start a PyBullet client (is a display available?)")
        self.gui = gui
        cid = self.client
        self.body, self._movable = load_panda(cid, base_position, self.dt / self.substeps, visuals)
        # Where each guarded link's frame origin sits in its centre-of-mass frame
        # (for forward kinematics from the double-precision COM pose). Note that
        # calculateJacobian takes its point in link-frame coordinates in this
        # PyBullet build (checked against finite differences in the tests), so
        # the Jacobian of a frame origin uses the local point (0, 0, 0).
        self._com_offsets = {
            name: self._frame_origin_in_com(link) for name, link in POINT_LINKS.items()
        }
        self._forces = list(self.limits.tau_max)
        self._reads = StateReads(cid, self.body, POINT_LINKS, self._com_offsets, len(self._movable))
        self._attachment: int | None = None
        # the last (arm limits, command limits) pair found equal: limits are immutable,
        # so a command filtered against the same objects needs no value-by-value check
        self._matched: tuple[JointLimits, JointLimits] | None = None
        self.reset(HOME_Q)
        self._share_wrist()
        self.home_orientation = self.ee_pose()[1]
        """Hand orientation at :data:`HOME_Q` (gripper down), the default to hold."""

    # ------------------------------------------------------------------ life cycle
    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if self.client >= 0 and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = -1

    def __enter__(self) -> Panda:
        """Use the arm as a context manager that closes its client."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the client."""
        self.close()

    def _check_open(self) -> None:
        if self.client < 0:
            raise SimulationError("this Panda's physics client is closed")

    # ------------------------------------------------------------------ state
    def reset(
        self, q: Sequence[float] | np.ndarray = HOME_Q, gripper: float = GRIPPER_OPEN
    ) -> None:
        """Teleport the arm to ``q`` at rest, gripper at ``gripper`` [m] opening.

        This bypasses the physics: use it between trials, never to execute a command.
        """
        self._check_open()
        q = as_vector(q, N_JOINTS, "q")
        for j, qj in zip(ARM_JOINTS, q, strict=True):
            pb.resetJointState(self.body, j, qj, 0.0, physicsClientId=self.client)
        for j in FINGER_JOINTS:
            pb.resetJointState(self.body, j, gripper / 2, 0.0, physicsClientId=self.client)
        self.hold()
        self.set_gripper(gripper)
        self.refresh()

    def hold(self) -> None:
        """Command zero joint velocity (the motors brake and hold the arm)."""
        pb.setJointMotorControlArray(
            self.body,
            ARM_JOINTS,
            pb.VELOCITY_CONTROL,
            targetVelocities=[0.0] * N_JOINTS,
            forces=self._forces,
            physicsClientId=self.client,
        )

    def refresh(self) -> None:
        """Re-read the joint state from the simulator (after a reset or restore)."""
        states = pb.getJointStates(self.body, self._movable, physicsClientId=self.client)
        self._positions = [s[0] for s in states]  # arm and fingers, PyBullet's DoF order
        self._q = np.array(self._positions[:N_JOINTS])
        self._dq = np.array([s[1] for s in states[:N_JOINTS]])
        self._reads.clear(self._positions)

    def _link_state(self, link: int) -> tuple[Any, ...]:
        """PyBullet's link state at the current joint state (cached until the state changes)."""
        return self._reads.link_state(link)

    @property
    def q(self) -> np.ndarray:
        """Joint positions [rad] (a copy)."""
        return self._q.copy()

    @property
    def dq(self) -> np.ndarray:
        """Joint velocities [rad/s] (a copy)."""
        return self._dq.copy()

    # ------------------------------------------------------------------ control
    def apply(self, command: SafeCommand, dt: float | None = None) -> None:
        """Execute a filtered joint velocity for one control period through the physics.

        Args:
            command: The safety filter's command for this arm (``FilterResult.safe``); a raw
                array is refused.
            dt: Must equal the control period the client was set up with (the
                argument documents intent; a different value is an error).

        Raises:
            RobotError: If ``command`` is not a :class:`SafeCommand`, was filtered for another
                control period or other limits, or is not finite and within ``v_max``.
        """
        self._check_open()
        if not isinstance(command, SafeCommand):
            raise RobotError(
                f"apply: expected the SafeCommand of a SafetyFilter result (result.safe), got "
                f"{type(command).__name__}; filter the command first (tests and calibration: "
                "SafeCommand.unfiltered)"
            )
        if abs(command.dt - self.dt) > 1e-12:
            raise RobotError(f"apply: command filtered for dt={command.dt} s, arm at {self.dt} s")
        matched = self._matched
        if matched is None or matched[0] is not self.limits or matched[1] is not command.limits:
            if not self.limits.matches(command.limits):
                raise RobotError("apply: the command was filtered against other joint limits")
            self._matched = (self.limits, command.limits)
        if dt is not None and abs(dt - self.dt) > 1e-12:
            raise RobotError(f"apply: dt={dt} differs from the control period {self.dt}")
        check_velocity(command.velocity, self.limits)
        pb.setJointMotorControlArray(
            self.body,
            ARM_JOINTS,
            pb.VELOCITY_CONTROL,
            targetVelocities=list(command.velocity),
            forces=self._forces,
            physicsClientId=self.client,
        )
        for _ in range(self.substeps):
            pb.stepSimulation(physicsClientId=self.client)
        self.refresh()

    def set_gripper(self, opening: float) -> None:
        """Drive the fingers towards ``opening`` [m] (0 closed, 0.08 open)."""
        width = float(np.clip(opening, 0.0, GRIPPER_OPEN))
        pb.setJointMotorControlArray(
            self.body,
            FINGER_JOINTS,
            pb.POSITION_CONTROL,
            targetPositions=[width / 2] * 2,
            forces=[20.0, 20.0],
            physicsClientId=self.client,
        )

    @property
    def gripper_opening(self) -> float:
        """Current finger opening [m]."""
        states = pb.getJointStates(self.body, FINGER_JOINTS, physicsClientId=self.client)
        return float(states[0][0] + states[1][0])

    # ------------------------------------------------------------------ kinematics
    def _frame_origin_in_com(self, link: int) -> list[float]:
        info = pb.getDynamicsInfo(self.body, link, physicsClientId=self.client)
        pos, orn = info[3], info[4]
        inv_pos, _ = pb.invertTransform(pos, orn)
        return list(inv_pos)

    def _share_wrist(self) -> None:
        """Derive the wrist's Jacobian from the hand's from now on (one rigid body after joint 7).

        The offset between the two Jacobian points is fitted once from PyBullet's two Jacobians
        at the current state and kept in the hand's frame. It is not the difference of the two
        :meth:`point` values: those rebuild the wrist's frame origin from a centre-of-mass
        offset that PyBullet reports in single precision (2e-9 m off the point its Jacobian is
        taken at).
        """
        reads = self._reads
        offset = point_offset(reads.pybullet_jacobian("ee"), reads.pybullet_jacobian("wrist"))
        x, y, z, w = self._link_state(EE_LINK)[1]
        local = rotated((-x, -y, -z, w), offset.tolist())  # into the hand's frame
        reads.share_body("wrist", "ee", local)

    def point(self, name: str = "ee") -> np.ndarray:
        """World position [m] of a named point (``ee`` or ``wrist``) at the current state."""
        self._link(name)  # a clear error for an unknown name
        return self._reads.point(name).copy()

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """End-effector position [m] and orientation quaternion (x, y, z, w)."""
        return self._reads.point("ee").copy(), np.array(self._link_state(EE_LINK)[5])

    def _link(self, name: str) -> int:
        try:
            return POINT_LINKS[name]
        except KeyError:
            raise RobotError(
                f"unknown point {name!r} (known: {', '.join(sorted(POINT_LINKS))})"
            ) from None

    def jacobian(self, name: str = "ee") -> np.ndarray:
        """Geometric Jacobian (6, 7) of a named point: rows are linear [m/rad] then angular.

        Evaluated at the current state. PyBullet's 9-DoF argument lists (arm and
        fingers) are filled in here and the finger columns dropped.
        """
        self._link(name)
        return self._reads.jacobian(name)

    def forward_kinematics(self, q: np.ndarray, name: str = "ee") -> np.ndarray:
        """World position [m] of a named point at configuration ``q`` (state is restored)."""
        q = as_vector(q, N_JOINTS, "q")
        saved_q, saved_dq = self._q.copy(), self._dq.copy()
        for j, qj in zip(ARM_JOINTS, q, strict=True):
            pb.resetJointState(self.body, j, qj, physicsClientId=self.client)
        state = pb.getLinkState(
            self.body, self._link(name), computeForwardKinematics=True, physicsClientId=self.client
        )
        pos = frame_from_com(state[0], state[1], self._com_offsets[name])
        for j in ARM_JOINTS:
            pb.resetJointState(self.body, j, saved_q[j], saved_dq[j], physicsClientId=self.client)
        return pos

    def filter_state(self, a_prev: np.ndarray | None = None) -> FilterState:
        """The safety filter's view of the current state.

        Args:
            a_prev: The command executed during the previous control period [rad/s]; None lets
                the filter use its own previous output.
        """
        heights = []
        for link, name in ((EE_LINK, "ee"), (WRIST_LINK, "wrist")):
            state = self._link_state(link)
            # the z of frame_from_com(...), in the same floating-point operations
            heights.append(com_height(state[0], state[1], self._com_offsets[name]) - self.table_z)
        return FilterState(
            q=self._q.copy(),
            a_prev=None if a_prev is None else real_array(a_prev, "a_prev", (N_JOINTS,)),
            heights=np.array(heights),
            jac_z=np.array((self.jacobian("ee")[2], self.jacobian("wrist")[2])),
        )

    def orientation_error(self, target: Sequence[float] | np.ndarray) -> np.ndarray:
        """Rotation vector [rad] that turns the current hand orientation into ``target``.

        Args:
            target: Desired orientation as a quaternion (x, y, z, w).
        """
        return self._reads.orientation_error(target).copy()

    def cartesian_to_joint(
        self,
        v: np.ndarray,
        omega: np.ndarray | None = None,
        damping: float = 0.05,
        posture_gain: float = 0.0,
        orientation: Sequence[float] | np.ndarray | None = None,
        orientation_gain: float = 2.0,
    ) -> np.ndarray:
        """Damped least-squares joint velocity for an end-effector twist.

        ``a = Jᵀ (J Jᵀ + λ² I)⁻¹ [v; ω]`` with the 6-row Jacobian, so translation
        is followed while the hand turns at ``omega`` (plus a proportional
        correction towards ``orientation`` when given). An optional null-space
        term pulls the arm towards its home posture, away from the joint limits.

        Args:
            v: Linear end-effector velocity (3,) [m/s].
            omega: Angular velocity (3,) [rad/s]; zero keeps the orientation.
            damping: Largest λ [m/s per rad/s], reached at a singularity; bounds joint
                speeds there at the price of accuracy.
            posture_gain: Gain [1/s] of the null-space pull towards :data:`HOME_Q`.
            orientation: Hand orientation to hold, quaternion (x, y, z, w).
            orientation_gain: Gain [1/s] of the correction towards ``orientation``.

        Returns:
            Joint velocity (7,) [rad/s].
        """
        v = as_vector(v, 3, "v")
        w = np.zeros(3) if omega is None else as_vector(omega, 3, "omega")
        if orientation is not None:
            # kept for the state: the person's and the Bayes robot's commands share it
            w = w + orientation_gain * self._reads.orientation_error(orientation)
        twist = np.concatenate([v, w])
        # Null-space pull towards the home posture, away from the joint limits.
        pull = posture_gain * (HOME_Q - self._q) if posture_gain > 0.0 else None
        # the factored inverse is kept for the state: the person's and the Bayes robot's
        # commands share it (robot.dls: the SVD form's map, from one 6x6 Cholesky factor)
        return self._reads.damped_inverse(damping, SINGULAR_BAND).solve(twist, pull)

    # ------------------------------------------------------------------ grasping
    def attach(self, body: int, link: int = -1, max_force: float = 300.0) -> int:
        """Rigidly attach ``body``'s ``link`` to the end effector at their current relative pose.

        Returns:
            The PyBullet constraint id.
        """
        if self._attachment is not None:
            raise RobotError("attach: something is already attached; detach it first")
        constraint = attach_fixed(self.client, self.body, EE_LINK, body, link, max_force)
        self._attachment = constraint
        return constraint

    def detach(self) -> None:
        """Release whatever is attached (no-op when nothing is)."""
        if self._attachment is not None:
            pb.removeConstraint(self._attachment, physicsClientId=self.client)
            self._attachment = None

    @property
    def attached(self) -> bool:
        """Whether an object is attached to the end effector."""
        return self._attachment is not None
