"""Recorded interactions: what an assistant may learn from.

An interaction is the human's side of one trial: the joint positions ``q``
and the human's joint-velocity commands ``a_H`` at every control step. The
task label travels along for analysis and for the "this task only" training
scope of a protocol; learners never read it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from assist.errors import AssistError


@dataclass(frozen=True)
class Interaction:
    """One recorded interaction.

    Attributes:
        q: Joint positions, shape (T, 7) [rad].
        a_h: Human joint-velocity commands, shape (T, 7) [rad/s]; all zero on idle steps.
        task: Task name (for analysis and data scopes only, never a model input).
        dt: Control period [s].
    """

    q: np.ndarray
    a_h: np.ndarray
    task: str = ""
    dt: float = 0.02

    def __post_init__(self) -> None:
        """Validate shapes and values, and freeze the arrays."""
        q = np.array(self.q, dtype=np.float64)
        a_h = np.array(self.a_h, dtype=np.float64)
        if q.ndim != 2 or q.shape[1] != 7 or a_h.shape != q.shape:
            raise AssistError(
                f"Interaction: q and a_h must both be (T, 7), got {q.shape} and {a_h.shape}"
            )
        if len(q) == 0:
            raise AssistError("Interaction: empty (no steps)")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(a_h))):
            raise AssistError("Interaction: q and a_h must be finite")
        if not self.dt > 0:
            raise AssistError(f"Interaction.dt must be > 0, got {self.dt}")
        for name, arr in (("q", q), ("a_h", a_h)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        """Number of control steps."""
        return len(self.q)
