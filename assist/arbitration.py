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
        agreement_window: Input steps over which the agreement between the human's
            and the robot's actions is averaged (exponentially; 0 turns the gate off:
            the paper's rule alone, the ``sari_nogate`` variant).
        agreement_full: Mean cosine of agreement at and above which the gate is open.
        agreement_zero: Mean cosine at and below which the gate is shut (beta 0).
        confidence: ``learned`` (the discriminator's C) or ``fixed`` (C taken as 1, so
            the gate alone returns control: the ablation's ``sari_gateonly``).
        start_delay: Time [s] from the interaction's first control step during which
            the robot takes no control, with or without input (the authors' 2 s
            human-only start; 0: none, only ``warmup``). Counted in control steps
            of the period the model was fit on (:meth:`Arbiter.set_period`).
    """

    gain: float = 1.3
    offset: float = 0.3
    beta_max: float = 0.9
    warmup: int = 10
    smoothing: float = 0.0
    agreement_window: int = 25
    agreement_full: float = 0.5
    agreement_zero: float = 0.0
    confidence: str = "learned"
    start_delay: float = 0.0

    def __post_init__(self) -> None:
        """Validate the ranges."""
        checks = {
            "gain": self.gain > 0,
            "offset": 0 <= self.offset < 1,
            "beta_max": 0 <= self.beta_max <= 1,
            "warmup": self.warmup >= 0,
            "smoothing": 0 <= self.smoothing < 1,
            "agreement_window": self.agreement_window >= 0,
            "agreement_zero": -1 <= self.agreement_zero < self.agreement_full <= 1,
            "confidence": self.confidence in ("learned", "fixed"),
            "start_delay": 0 <= self.start_delay < float("inf"),
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise AssistError(f"ArbitrationConfig: out of range: {', '.join(bad)} ({self})")


class Arbiter:
    """Turns a stream of confidences into beta, one control step at a time.

    Besides the discriminator's confidence C, beta passes an *agreement gate*:
    the exponential mean, over input steps, of the cosine between the human's
    command and the robot's proposal. A person who keeps pushing against what
    the robot replicates is not doing a seen interaction, whatever C says, so
    the gate shuts and the person has the arm back within a fraction of a
    second. The discriminator is a classifier trained near the recorded
    interactions; where a new task leads the arm back through seen states with
    the person working against the robot, it can be confidently wrong, and the
    gate is what still returns control. ``agreement_window = 0`` gives the
    paper's rule alone; on the return experiment's tuning seeds it did not return control on
    every participant's first encounter with a new task, even with the
    confidence judged over the interaction (``SariConfig.confidence_window``),
    so the gate stays in the default.
    """

    def __init__(self, config: ArbitrationConfig | None = None, dt: float | None = None) -> None:
        self.config = config or ArbitrationConfig()
        self.hold = 0
        if dt is not None:
            self.set_period(dt)
        self.reset()

    def set_period(self, dt: float) -> None:
        """The control period [s]: ``start_delay`` becomes ``round(start_delay / dt)`` steps."""
        if not dt > 0:
            raise AssistError(f"Arbiter: the control period must be > 0, got {dt}")
        self.hold = round(self.config.start_delay / dt)

    def reset(self) -> None:
        """A new interaction: no input seen, no control taken."""
        self.beta = 0.0
        self.inputs = 0
        self.steps = 0
        self.agreement = 1.0

    def step(self, confidence: float, active: bool, cosine: float | None = None) -> float:
        """Beta for this step.

        Args:
            confidence: The discriminator's C for the interaction so far, in [0, 1].
            active: Whether the human gave input at this step (counts towards the warm-up).
            cosine: Cosine between the human's command and the robot's proposal at
                this step (None or NaN: no update, e.g. either one is zero).
        """
        cfg = self.config
        self.steps += 1
        if active:
            self.inputs += 1
            if cfg.agreement_window > 0 and cosine is not None and cosine == cosine:
                rate = 1.0 / cfg.agreement_window
                self.agreement += rate * (min(1.0, max(-1.0, cosine)) - self.agreement)
        if cfg.confidence == "fixed":
            confidence = 1.0
        target = 0.0
        started = self.steps > self.hold  # step k (from 0) is at k * dt: none before the delay
        if started and self.inputs >= cfg.warmup and confidence == confidence:  # NaN: no control
            target = min(cfg.beta_max, max(0.0, cfg.gain * (confidence - cfg.offset)))
            target *= self.gate()
        self.beta = cfg.smoothing * self.beta + (1.0 - cfg.smoothing) * target
        return self.beta

    def gate(self) -> float:
        """The agreement gate in [0, 1] (1 when it is off)."""
        cfg = self.config
        if cfg.agreement_window == 0:
            return 1.0
        span = cfg.agreement_full - cfg.agreement_zero
        return min(1.0, max(0.0, (self.agreement - cfg.agreement_zero) / span))
