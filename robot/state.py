"""The arm's state as the safety filter sees it (kept apart so the arm need not import the filter).

:class:`robot.panda.Panda` builds a :class:`FilterState` every control step
(:meth:`~robot.panda.Panda.filter_state`); :class:`robot.safety.SafetyFilter` reads it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FilterState:
    """What the filter needs to know about the arm at one step.

    Attributes:
        q: Joint positions, shape (7,) [rad].
        a_prev: Joint velocity commanded at the previous step, shape (7,) [rad/s]; None lets the
            filter use its own previous output (what it owns); an array replays a recording.
        heights: Heights of the guarded points above the table top, shape (m,) [m].
        jac_z: z-rows of the guarded points' linear Jacobians, shape (m, 7) [m/rad].
        a_prev2: The command two steps back (7,) [rad/s], read only with a jerk bound; None: the
            filter's own.
    """

    q: np.ndarray
    a_prev: np.ndarray | None
    heights: np.ndarray
    jac_z: np.ndarray
    a_prev2: np.ndarray | None = None
