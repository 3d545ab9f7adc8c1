"""How much control the robot takes: beta from the discriminator's confidence (paper Eq. 6)."""

from __future__ import annotations

from dataclasses import dataclass

from assist.errors import AssistError


@dataclass(frozen=True)
class ArbitrationConfig:
    """Parameters of ``beta = clip(gain * (C - offset), 0, beta_max)``.

    Attributes:
        gain: Slope of beta over the confidence C in [0, 1].
        offset: Confidence below which the robot takes no control.
        beta_max: Largest share of control the robot takes.
        warmup: Human input steps before the robot may take any control (a short
            human-only start, while the history is too short to judge).
        smoothing: Factor s in [0, 1) of ``beta_t = s * beta_{t-1} + (1 - s) * target``.
    """

    gain: float = 1.3
    offset: float = 0.3
    beta_max: float = 0.9
    warmup: int = 10
    smoothing: float = 0.0

    def __post_init__(self) -> None:
        """Validate the ranges."""
        checks = {
            "gain": self.gain > 0,
            "offset": 0 <= self.offset < 1,
            "beta_max": 0 <= self.beta_max <= 1,
            "warmup": self.warmup >= 0,
            "smoothing": 0 <= self.smoothing < 1,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise AssistError(f"ArbitrationConfig: out of range: {', '.join(bad)} ({self})")


class Arbiter:
    """Turns a stream of confidences into beta, one control step at a time."""

    def __init__(self, config: ArbitrationConfig | None = None) -> None:
        self.config = config or ArbitrationConfig()
        self.reset()

    def reset(self) -> None:
        """A new interaction: no input seen, no control taken."""
        self.beta = 0.0
        self.inputs = 0

    def step(self, confidence: float, active: bool) -> float:
        """Beta for this step.

        Args:
            confidence: The discriminator's C for the interaction so far, in [0, 1].
            active: Whether the human gave input at this step (counts towards the warm-up).
        """
        cfg = self.config
        if active:
            self.inputs += 1
        target = 0.0
        if self.inputs >= cfg.warmup and confidence == confidence:  # NaN confidence: no control
            target = min(cfg.beta_max, max(0.0, cfg.gain * (confidence - cfg.offset)))
        self.beta = cfg.smoothing * self.beta + (1.0 - cfg.smoothing) * target
        return self.beta
