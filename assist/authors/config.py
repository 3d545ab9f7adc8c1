"""The authors' recipe as configs: every choice their public code made, one field each.

The defaults are what the authors' released code ran (``docs/authors_recipe.md``
lists where each comes from and where their code leaves a choice open). A
protocol selects them with ``recipe: authors`` on an assistant variant and may
override any single field, as it overrides sari's own config fields.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from assist.errors import AssistError

ENCODER_INPUTS = ("start_current", "current")
"""What the encoder sees: the start and the current joint positions (theirs), or the
current ones alone."""

POLICIES = ("latent", "state")
"""``latent``: the decoder sees the encoder's latent and the state (their method);
``state``: no encoder, the policy sees the encoder's input alone (their behaviour cloning)."""

DISCRIMINATOR_INPUTS = ("start_current_ee", "start_current_joint")
"""What the discriminator sees: start and current end-effector positions (theirs,
6 numbers) or start and current joint positions (14)."""


@dataclass(frozen=True)
class AuthorsConfig:
    """The authors' learned assistant (encoder, decoder, discriminator, blend).

    Attributes:
        log_period: Period at which a recorded interaction is sampled for training,
            the rate their demonstrations were logged at [s].
        lookahead: Logged steps between a state and the state its label points at.
        label_noise: Std of the Gaussian noise added to the current state in a label [rad].
        label_copies: Noisy labels drawn per logged state.
        encoder_input: One of :data:`ENCODER_INPUTS`.
        policy: One of :data:`POLICIES`.
        latent: Size of the deterministic latent.
        encoder_hidden: Widths of the encoder's hidden layers.
        decoder_hidden: Widths of the decoder's hidden layers.
        dropout: Dropout probability on the decoder's hidden layers in training
            (their Dropout baseline: 0.1).
        epochs: Passes over the data per fit (each network).
        lr: Adam learning rate of the encoder-decoder at the first epoch.
        lr_step: Epochs between learning-rate decays (both networks).
        lr_gamma: Factor of each decay (both networks).
        batch_share: Minibatch size as a share of the samples.
        discriminator_input: One of :data:`DISCRIMINATOR_INPUTS`.
        discriminator_hidden: Widths of the discriminator's hidden layers.
        discriminator_lr: Adam learning rate of the discriminator at the first epoch.
        halves: Pieces each interaction is cut into before it is deformed.
        deformations: Cumulative deformations of each piece (each a negative).
        impulse: Largest per-joint impulse of a deformation [rad] (uniform in ±).
        gain: Factor on the decoder's output in the command (their 2.5).
        start_delay: Human-only time at the start of every trial [s].
        seed: Seed of every random choice in training.
    """

    log_period: float = 0.1
    lookahead: int = 5
    label_noise: float = 0.05
    label_copies: int = 5
    encoder_input: str = "start_current"
    policy: str = "latent"
    latent: int = 1
    encoder_hidden: tuple[int, ...] = (7,)
    decoder_hidden: tuple[int, ...] = (30, 15)
    dropout: float = 0.0
    epochs: int = 500
    lr: float = 0.01
    lr_step: int = 200
    lr_gamma: float = 0.1
    batch_share: float = 0.1
    discriminator_input: str = "start_current_ee"
    discriminator_hidden: tuple[int, ...] = (7,)
    discriminator_lr: float = 0.005
    halves: int = 2
    deformations: int = 2
    impulse: float = 0.05
    gain: float = 2.5
    start_delay: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        """Validate the ranges and choices."""
        checks = {
            "log_period": self.log_period > 0,
            "lookahead": self.lookahead >= 1,
            "label_noise": self.label_noise >= 0,
            "label_copies": self.label_copies >= 1,
            "encoder_input": self.encoder_input in ENCODER_INPUTS,
            "policy": self.policy in POLICIES,
            "latent": self.latent >= 1,
            "encoder_hidden": all(w >= 1 for w in self.encoder_hidden),
            "decoder_hidden": all(w >= 1 for w in self.decoder_hidden),
            "dropout": 0 <= self.dropout < 1,
            "epochs": self.epochs >= 1,
            "lr": self.lr > 0,
            "lr_step": self.lr_step >= 1,
            "lr_gamma": 0 < self.lr_gamma <= 1,
            "batch_share": 0 < self.batch_share <= 1,
            "discriminator_input": self.discriminator_input in DISCRIMINATOR_INPUTS,
            "discriminator_hidden": all(w >= 1 for w in self.discriminator_hidden),
            "discriminator_lr": self.discriminator_lr > 0,
            "halves": self.halves >= 1,
            "deformations": self.deformations >= 1,
            "impulse": self.impulse >= 0,
            "gain": self.gain > 0,
            "start_delay": self.start_delay >= 0,
        }
        _refuse(self, checks)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> AuthorsConfig:
        """Inverse of :meth:`to_dict`."""
        fields: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in data.items()
        }
        return cls(**fields)


@dataclass(frozen=True)
class AuthorsBayesConfig:
    """The authors' policy blending over known goals.

    Attributes:
        rationality: ``beta`` of the belief ``exp(-beta (|x - s| + |x - g|)) / exp(-beta |s - g|)``
            [1/m].
        cap: Largest blend weight (the belief's maximum is capped at it).
        speed: Per-axis bound of the robot's Cartesian velocity ``clip(g - x)`` [m/s].
        start_delay: Human-only time at the start of every trial [s].
    """

    rationality: float = 1.0
    cap: float = 0.75
    speed: float = 0.07
    start_delay: float = 2.0

    def __post_init__(self) -> None:
        """Validate the ranges."""
        checks = {
            "rationality": self.rationality >= 0,
            "cap": 0 <= self.cap <= 1,
            "speed": self.speed > 0,
            "start_delay": self.start_delay >= 0,
        }
        _refuse(self, checks)


def _refuse(config: object, checks: dict[str, bool]) -> None:
    """Raise naming every field of ``config`` whose check failed."""
    bad = [k for k, ok in checks.items() if not ok]
    if bad:
        name = type(config).__name__
        raise AssistError(f"{name}: out of range: {', '.join(bad)} ({config})")
