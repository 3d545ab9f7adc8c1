"""What the arm reads from PyBullet at one joint state, each read made at most once.

A control step asks for the hand's position several times (the trial loop, the task, the
participant, Bayes), for the hand's and the wrist's link states and Jacobians (teleoperation, the
safety filter) and for the damped inverse of the hand's Jacobian (the person's and the Bayes
robot's command mapping). :class:`StateReads` keeps each answer until :meth:`~StateReads.clear`,
which :class:`robot.panda.Panda` calls whenever its joint state changes (``refresh``); link states,
points and PyBullet's Jacobians are the numbers a fresh read gives, bit for bit
(``tests/test_panda_cache.py``).

A point on the same rigid body as another (the wrist on the hand: no joint between them) can get
its Jacobian from the other's instead of from PyBullet (:meth:`StateReads.share_body`): every
joint turns both points with the same angular velocity, so ``J_v(p) = J_v(b) + J_w x (p - b)``
column by column and ``J_w(p) = J_w(b)``; PyBullet's own answer agrees within 1e-15 (same test).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from robot._bullet import pb
from robot.dls import DampedInverse
from robot.kinematics import frame_from_com, rotated, rotation_error
from robot.limits import N_JOINTS


class StateReads:
    """Per-state cache of the arm's link states, points, Jacobians and hand-Jacobian inverse.

    Args:
        client: PyBullet client id.
        body: The arm's body id.
        links: Named points -> link index (``ee``, ``wrist``).
        com_offsets: Named points -> the link frame's origin in its centre-of-mass frame [m].
        dofs: Number of PyBullet degrees of freedom (arm and fingers).
    """

    def __init__(
        self,
        client: int,
        body: int,
        links: Mapping[str, int],
        com_offsets: Mapping[str, Sequence[float]],
        dofs: int,
    ) -> None:
        self.client, self.body = client, body
        self.links, self.com_offsets = dict(links), dict(com_offsets)
        self._batch = list(self.links.values())  # read together: every step needs them all
        self._origin = [0.0, 0.0, 0.0]
        self._zeros = [0.0] * dofs
        # named point -> (the point whose Jacobian it is derived from, its offset [m] in that
        # point's centre-of-mass frame)
        self._shared: dict[str, tuple[str, tuple[float, float, float]]] = {}
        self._shift = np.eye(6)  # scratch: the twist shift of the derived Jacobian
        self.clear([0.0] * dofs)

    def clear(self, positions: list[float]) -> None:
        """Forget every read: the arm is now at ``positions`` (PyBullet's DoF order) [rad, m]."""
        self.positions = positions
        self._states: dict[int, tuple[Any, ...]] = {}
        self._points: dict[str, np.ndarray] = {}
        self._jacobians: dict[str, np.ndarray] = {}
        self._inverse: DampedInverse | None = None
        self._turn: tuple[tuple[float, ...], np.ndarray] | None = None

    def link_state(self, link: int) -> tuple[Any, ...]:
        """PyBullet's ``getLinkState`` of ``link`` with forward kinematics."""
        state = self._states.get(link)
        if state is None:
            if link in self._batch:
                # one call and one forward-kinematics pass for every named link: the same
                # numbers as a getLinkState per link
                both = pb.getLinkStates(
                    self.body,
                    self._batch,
                    computeForwardKinematics=True,
                    physicsClientId=self.client,
                )
                self._states.update(zip(self._batch, both, strict=True))
                return self._states[link]
            state = pb.getLinkState(
                self.body, link, computeForwardKinematics=True, physicsClientId=self.client
            )
            self._states[link] = state
        return state

    def point(self, name: str) -> np.ndarray:
        """World position [m] of a named point's frame origin (read-only; copy before changing)."""
        cached = self._points.get(name)
        if cached is None:
            state = self.link_state(self.links[name])
            # The link-frame fields of getLinkState are single precision; rebuild the
            # frame origin from the (double precision) centre-of-mass pose instead.
            cached = frame_from_com(state[0], state[1], self.com_offsets[name])
            cached.setflags(write=False)
            self._points[name] = cached
        return cached

    def jacobian(self, name: str) -> np.ndarray:
        """Geometric Jacobian (6, 7) of a named point (read-only), finger columns dropped.

        PyBullet's ``calculateJacobian`` at the link's frame origin, or for a point registered
        with :meth:`share_body`, derived from its base point's.
        """
        cached = self._jacobians.get(name)
        if cached is None:
            shared = self._shared.get(name)
            if shared is not None:
                return self._derived(name, *shared)
            cached = self.pybullet_jacobian(name)
            self._jacobians[name] = cached
        return cached

    def pybullet_jacobian(self, name: str) -> np.ndarray:
        """:meth:`jacobian` straight from PyBullet (read-only; not cached)."""
        lin, ang = pb.calculateJacobian(
            self.body,
            self.links[name],
            self._origin,
            self.positions,
            self._zeros,
            self._zeros,
            physicsClientId=self.client,
        )
        # one (6, 9) array, the finger columns dropped: the values of stacking the two
        # (3, 7) blocks, in one allocation
        jac = np.array((*lin, *ang))[:, :N_JOINTS].copy()
        jac.setflags(write=False)
        return jac

    def share_body(self, name: str, base: str, offset: tuple[float, float, float]) -> None:
        """Derive ``name``'s Jacobian from ``base``'s from now on: both are on one rigid body.

        Args:
            name: The derived point.
            base: The point PyBullet's Jacobian is read for.
            offset: ``name``'s Jacobian point minus ``base``'s, in the frame of ``base``'s
                centre of mass [m] (constant on a rigid body).
        """
        self._shared[name] = (base, offset)
        self._jacobians.pop(name, None)

    def _derived(self, name: str, base: str, offset: tuple[float, float, float]) -> np.ndarray:
        jac = self.jacobian(base)
        dx, dy, dz = rotated(self.link_state(self.links[base])[1], offset)
        # [[I, -[d]x], [0, I]]: v(p) = v(b) + w x d; the angular rows are copied exactly
        shift = self._shift
        shift[0, 4], shift[0, 5], shift[1, 3] = dz, -dy, -dz
        shift[1, 5], shift[2, 3], shift[2, 4] = dx, dy, -dx
        cached = np.dot(shift, jac)
        cached.setflags(write=False)
        self._jacobians[name] = cached
        return cached

    def orientation_error(self, target: Sequence[float] | np.ndarray) -> np.ndarray:
        """:func:`~robot.kinematics.rotation_error` from the hand (``ee``) to ``target``.

        Kept for the state and the last target's values (read-only; copy before changing).
        """
        key = tuple(target.tolist() if isinstance(target, np.ndarray) else target)
        cached = self._turn
        if cached is None or cached[0] != key:
            error = rotation_error(self.link_state(self.links["ee"])[1], key)
            error.setflags(write=False)
            cached = self._turn = (key, error)
        return cached[1]

    def damped_inverse(self, damping: float, band: float, name: str = "ee") -> DampedInverse:
        """The :class:`~robot.dls.DampedInverse` of :meth:`jacobian`, kept for the state."""
        jac = self.jacobian(name)
        cached = self._inverse
        if cached is not None and cached.jac is jac:
            if cached.damping == damping and cached.band == band:
                return cached
        cached = self._inverse = DampedInverse(jac, damping, band)
        return cached
