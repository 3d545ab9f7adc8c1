"""What the arm reads from PyBullet at one joint state, each read made at most once.

A control step asks for the hand's position several times (the trial loop, the task, the
participant, Bayes), for the hand's and the wrist's link states and Jacobians (teleoperation, the
safety filter) and for the SVD of the hand's Jacobian (the person's and the Bayes robot's command
mapping). :class:`StateReads` keeps each answer until :meth:`~StateReads.clear`, which
:class:`robot.panda.Panda` calls whenever its joint state changes (``refresh``); the answers are
the numbers a fresh read gives, bit for bit (``tests/test_panda_cache.py``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from robot._bullet import pb
from robot.kinematics import Svd, frame_from_com
from robot.limits import N_JOINTS


class StateReads:
    """Per-state cache of the arm's link states, points, Jacobians and hand-Jacobian SVD.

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
        self.clear([0.0] * dofs)

    def clear(self, positions: list[float]) -> None:
        """Forget every read: the arm is now at ``positions`` (PyBullet's DoF order) [rad, m]."""
        self.positions = positions
        self._states: dict[int, tuple[Any, ...]] = {}
        self._points: dict[str, np.ndarray] = {}
        self._jacobians: dict[str, np.ndarray] = {}
        self._svd: tuple[np.ndarray, Svd] | None = None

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
        """Geometric Jacobian (6, 7) of a named point (read-only), finger columns dropped."""
        cached = self._jacobians.get(name)
        if cached is None:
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
            cached = np.array((*lin, *ang))[:, :N_JOINTS].copy()
            cached.setflags(write=False)
            self._jacobians[name] = cached
        return cached

    def svd(self, name: str = "ee") -> Svd:
        """``np.linalg.svd`` of :meth:`jacobian` (thin), kept for the state."""
        jac = self.jacobian(name)
        cached = self._svd
        if cached is None or cached[0] is not jac:
            cached = self._svd = (jac, np.linalg.svd(jac, full_matrices=False))
        return cached[1]
