"""The assistant interface shared by the learned method and every baseline.

Per control step the trial loop calls :meth:`Assistant.act` with the joint
positions and the human's command and blends the answer as
``a = beta * a_R + (1 - beta) * a_H`` (paper Eq. 2). Between trials a protocol
may call :meth:`Assistant.fit` with the interactions recorded so far.
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from assist.data import Interaction
from assist.errors import AssistError


@dataclass(frozen=True)
class FitReport:
    """What a training round did.

    Attributes:
        interactions: Number of interactions trained on.
        seconds: Wall time of the round [s].
        losses: Training loss per epoch (empty for assistants that do not train).
        metrics: Further numbers, e.g. ``{"auc": 0.97}``.
    """

    interactions: int
    seconds: float = 0.0
    losses: tuple[float, ...] = ()
    metrics: dict[str, float] = field(default_factory=dict)


class Assistant(ABC):
    """Something that proposes an action and how much to trust it."""

    name: str = "assistant"
    """Short name used in recordings and protocols."""

    @abstractmethod
    def reset(self) -> None:
        """Forget the current interaction (a new trial starts)."""

    @abstractmethod
    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The robot's action ``a_R`` (7,) [rad/s] and the arbitration ``beta`` in [0, 1].

        Args:
            q: Joint positions (7,) [rad].
            a_h: The human's command at this step (7,) [rad/s]; zero when idle.
        """

    def fit(self, interactions: Sequence[Interaction]) -> FitReport:
        """Train on recorded interactions (assistants that do not learn ignore them)."""
        return FitReport(interactions=len(interactions))

    def metadata(self) -> dict[str, Any]:
        """JSON-ready description saved beside a checkpoint."""
        return {"kind": self.name}

    def save(self, path: str | Path) -> Path:
        """Write the assistant to ``path`` (a JSON file for assistants without weights)."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(self.metadata(), indent=2) + "\n")
        return out


class NoAssist(Assistant):
    """The human acts alone: ``beta = 0`` and no robot action."""

    name = "noassist"

    def reset(self) -> None:
        """Nothing to forget."""

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """Always ``(0, 0.0)``."""
        return np.zeros(7), 0.0

    @classmethod
    def load(cls, path: str | Path) -> NoAssist:
        """Read a saved NoAssist (checks that the file describes one)."""
        try:
            meta = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise AssistError(f"cannot read assistant file {path}: {exc}") from exc
        if meta.get("kind") != cls.name:
            raise AssistError(f"{path} holds a {meta.get('kind')!r} assistant, not {cls.name!r}")
        return cls()
