"""The learned assistant's configuration: network sizes, training and arbitration settings."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from assist.arbitration import ArbitrationConfig
from assist.deform import DeformConfig
from assist.errors import AssistError
from assist.recipe_config import Recipe, flat, nested
from assist.sari.departures import MODES

FORMAT_VERSION = 1
"""Version of the checkpoint metadata written by :meth:`SariAssistant.save`."""

DISC_INPUTS = ("history", "positions")
"""What the discriminator reads (``SariConfig.disc_input``)."""

OPTIONAL = {"disc_input": "history", "neg_home": False}
"""Fields added after checkpoints were first recorded, with the value every checkpoint
without them had: left out of :meth:`SariConfig.to_dict` at that value, so a checkpoint
of a run with them off stays byte for byte what it was, and filled in with it by
:meth:`SariConfig.from_dict` whatever today's default (``start_delay`` of the arbitration
likewise, 0)."""

SARI_RECIPE = Recipe(kl_weight=1.65e-3, earlier_prefix=0.563)
"""The learned assistant's recipe: the shared one with its latent terms (``kl_weight``,
``earlier_prefix``: what ``sari tune sari`` chose, see :class:`SariConfig`)."""

CHECKPOINT_LAYOUT = (
    "latent",
    "hidden",
    "decoder_hidden",
    "steps",
    "disc_steps",
    "batch",
    "lr",
    "lr_final",
    "kl_weight",
    "earlier_prefix",
    "negatives_per_interaction",
    "holdout",
    "warm_steps",
    "warm_start",
    "state_noise",
    "correction_gain",
    "positive_noise",
    "dropout",
    "disc_residual",
    "seed",
    "trainer",
    "departures",
    "departure_bound",
    "departure_mode",
    "confidence_window",
    "rollouts",
    "rollout_beta",
    "disc_input",
    "neg_home",
    "deform",
    "arbitration",
)
"""The keys of a checkpoint's ``config``, in their written order: flat, the recipe's
fields among the others (:func:`assist.recipe_config.flat`), as checkpoints were
first recorded, so that a checkpoint stays byte for byte what it was."""


@dataclass(frozen=True)
class SariConfig:
    """Sizes and training settings of the learned assistant.

    ``latent`` and the recipe's ``kl_weight`` and ``earlier_prefix`` are what ``sari
    tune sari`` chose (8 configurations on tuning seeds 0-2, E1's final distance with 3
    demonstrations; log: ``study/experiments/tuned/tune_sari.json``), rounded to three
    digits (:data:`SARI_RECIPE`). The rest of the recipe is shared with DAgger
    (:class:`assist.recipe_config.Recipe`) and not searched.

    Attributes:
        latent: Dimension of the latent task space.
        hidden: Width of the encoder's and discriminator's hidden layers.
        decoder_hidden: Width of the decoder's hidden layers.
        steps: Gradient steps of the encoder-decoder per training round.
        disc_steps: Gradient steps of the discriminator per training round.
        recipe: Minibatch size, learning rate and its cosine decay (for each network),
            corrective labels, the latent's KL weight and earlier prefixes, trainer
            (:class:`assist.recipe_config.Recipe`; the discriminator trains with its
            batch, rate and trainer too).
        negatives_per_interaction: Deformed copies per recorded interaction.
        holdout: Share of interactions held out to measure the discriminator's AUC.
        warm_steps: Gradient steps of a warm-started round (each network), and of the
            discriminator's continuation on the held-out interactions.
        warm_start: A study's refit of the same model (the next round of a phase's
            model) continues from the previous round's weights and normalizer with
            ``warm_steps`` steps instead of starting afresh (a speed-up; False: every
            round is fit from scratch, as the paper does).
        positive_noise: Largest std of the noise [rad/s] on the human commands of the
            extra, noisier copy of each recorded interaction shown to the
            discriminator as seen behaviour.
        dropout: Dropout probability on the decoder's hidden layers in training (0:
            none; :class:`assist.dropout.DropoutDAgger` trains with it and samples it).
        disc_residual: Feed the discriminator the residual between the human's action
            and the decoder's prediction (False: that input is zero in training and at
            run time, so the network cannot use it; the ablation's ``sari_noresidual``).
        seed: Seed of every random choice in training.
        departures: Departure negatives (:mod:`assist.sari.departures`) per deformed
            negative step (0: none, the paper's negatives only).
        departure_bound: Largest cosine of a departure to the decoder's proposal.
        departure_mode: Where a departure's action comes from (``other``, ``random``).
        confidence_window: Input steps over which the discriminator's logit is
            averaged (exponentially) before it becomes the confidence C, so C judges
            the interaction so far rather than one step (0: the current step alone).
            With the gate off, 25 (the gate's window, not searched) took round-1
            effort from 1.73 to 1.07 x No Assist on tuning seed 20 but failed a
            participant on seed 21, so it is off by default (log:
            ``study/experiments/tuned/return_new_log.md``).
        rollouts: Shared-control rollouts (:mod:`assist.sari.rollouts`) of each kind,
            seen and unseen, per recorded interaction (0: none).
        rollout_beta: The robot's share of control in those rollouts.
        disc_input: What the discriminator reads: ``history`` (the history summary,
            state, human action and decoder residual) or ``positions`` (the hand's
            position at the interaction's start and now, 6 numbers, the authors'
            choice; :mod:`assist.sari.positions`).
        neg_home: Negatives keep their steps before the deformation's onset (the
            shared start near home, labelled unseen as well as seen, as the
            authors' overlapping negatives do; False: those steps are dropped).
        deform: How negatives are made.
        arbitration: How confidence becomes beta.
    """

    latent: int = 4
    hidden: int = 64
    decoder_hidden: int = 128
    steps: int = 2500
    disc_steps: int = 1000
    recipe: Recipe = SARI_RECIPE
    negatives_per_interaction: int = 3
    holdout: float = 0.2
    warm_steps: int = 400
    warm_start: bool = False
    positive_noise: float = 0.1
    dropout: float = 0.0
    disc_residual: bool = True
    seed: int = 0
    departures: float = 0.0
    departure_bound: float = 0.3
    departure_mode: str = "other"
    confidence_window: int = 0
    rollouts: float = 0.0
    rollout_beta: float = 0.6
    disc_input: str = "history"
    neg_home: bool = False
    deform: DeformConfig = field(default_factory=DeformConfig)
    arbitration: ArbitrationConfig = field(default_factory=ArbitrationConfig)

    def __post_init__(self) -> None:
        """Accept plain mappings for ``recipe``, ``deform`` and ``arbitration``; check the ranges.

        A mapping for ``recipe`` overrides fields of :data:`SARI_RECIPE`.
        """
        if isinstance(self.recipe, dict):
            object.__setattr__(self, "recipe", replace(SARI_RECIPE, **self.recipe))
        if not isinstance(self.recipe, Recipe):
            raise AssistError(f"SariConfig.recipe must be a Recipe, got {self.recipe!r}")
        if isinstance(self.deform, dict):
            fields: dict[str, Any] = {
                k: tuple(v) if isinstance(v, list) else v for k, v in self.deform.items()
            }
            object.__setattr__(self, "deform", DeformConfig(**fields))
        if isinstance(self.arbitration, dict):
            object.__setattr__(self, "arbitration", ArbitrationConfig(**self.arbitration))
        if not self.departures >= 0:
            raise AssistError(f"SariConfig.departures must be >= 0, got {self.departures}")
        if self.confidence_window < 0:
            raise AssistError(
                f"SariConfig.confidence_window must be >= 0, got {self.confidence_window}"
            )
        if not self.rollouts >= 0:
            raise AssistError(f"SariConfig.rollouts must be >= 0, got {self.rollouts}")
        if not 0.0 <= self.rollout_beta <= 1.0:
            raise AssistError(f"SariConfig.rollout_beta must be in [0, 1], got {self.rollout_beta}")
        if not -1.0 < self.departure_bound <= 1.0:
            raise AssistError(
                f"SariConfig.departure_bound must be in (-1, 1], got {self.departure_bound}"
            )
        if self.disc_input not in DISC_INPUTS:
            raise AssistError(
                f"SariConfig.disc_input must be one of {', '.join(DISC_INPUTS)}, "
                f"got {self.disc_input!r}"
            )
        if self.disc_input == "positions" and self.departures > 0:
            raise AssistError(
                "SariConfig: departures change actions only; positions cannot see them"
            )
        if self.departure_mode not in MODES:
            raise AssistError(
                f"SariConfig.departure_mode must be one of {', '.join(MODES)}, "
                f"got {self.departure_mode!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: flat (:data:`CHECKPOINT_LAYOUT`), :data:`OPTIONAL` at default out."""
        out = flat(self, CHECKPOINT_LAYOUT)
        for key, default in OPTIONAL.items():
            if out[key] == default:
                del out[key]
        if out["arbitration"]["start_delay"] == 0.0:
            del out["arbitration"]["start_delay"]
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SariConfig:
        """Inverse of :meth:`to_dict` (the flat recipe keys go back into ``recipe``)."""
        data = nested(cls, data)
        fields: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in data.pop("deform").items()
        }
        deform = DeformConfig(**fields)
        arbitration = ArbitrationConfig(**{"start_delay": 0.0, **data.pop("arbitration")})
        return cls(**{**OPTIONAL, **data}, deform=deform, arbitration=arbitration)
