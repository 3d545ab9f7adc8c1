"""The training recipe's settings (:class:`Recipe`), and the flat layout of older records.

Every learner that trains a policy with :func:`assist.recipe.fit_policy` (the
learned assistant, its Dropout form, DAgger) carries one :class:`Recipe` as its
config's ``recipe`` field. Before the recipe was its own config its fields sat
at the top of each learner's config, and that flat layout is still what some
records hold: the checkpoints' metadata, run ``train`` mappings, protocol
overrides such as ``{state_noise: 0.0}``. :func:`nested` and :func:`flat` are
the one place the two layouts meet: ``nested`` moves a mapping's flat recipe
keys under ``recipe``, ``flat`` lifts a config's recipe back to the top.

No torch here: a protocol's overrides are checked without loading it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from assist.errors import AssistError

TRAINERS = ("autograd", "lean")
"""How a gradient step is computed: torch autograd and ``torch.optim.Adam`` (the
paper's), or the hand-written step of :mod:`assist.lean` (same loss, gradient and
update to float rounding, a fraction of the overhead)."""

RECIPE_FIELD = "recipe"
"""The name of the recipe's field in every learner config that has one."""


def check_trainer(name: str) -> str:
    """``name`` if it is a known trainer.

    Raises:
        AssistError: If it is not one of :data:`TRAINERS`.
    """
    if name not in TRAINERS:
        raise AssistError(f"unknown trainer {name!r} (known: {', '.join(TRAINERS)})")
    return name


@dataclass(frozen=True)
class Recipe:
    """How a policy is trained (the defaults are the learned assistant's and DAgger's).

    Attributes:
        batch: Minibatch size [samples].
        lr: Adam learning rate at the first step.
        lr_final: Share of ``lr`` the cosine schedule reaches at the last step (1: constant).
        state_noise: Std of the training-state perturbation (normalized units) for
            corrective labels; 0 trains on the recorded states only.
        correction_gain: Gain [1/s] of the corrective pull back to the recorded state.
        kl_weight: Weight of the latent's KL divergence to the unit Gaussian (latent only).
        earlier_prefix: Share of samples whose latent comes from an earlier prefix
            (latent only).
        trainer: How a gradient step is computed (:data:`TRAINERS`).
    """

    batch: int = 128
    lr: float = 3e-3
    lr_final: float = 0.05
    state_noise: float = 0.15
    correction_gain: float = 2.0
    kl_weight: float = 0.0
    earlier_prefix: float = 0.0
    trainer: str = "autograd"

    def __post_init__(self) -> None:
        """Validate the ranges and the trainer."""
        checks = {
            "batch": self.batch > 1,
            "lr": self.lr > 0,
            "lr_final": 0 < self.lr_final <= 1,
            "state_noise": self.state_noise >= 0,
            "correction_gain": self.correction_gain >= 0,
            "kl_weight": self.kl_weight >= 0,
            "earlier_prefix": 0 <= self.earlier_prefix <= 1,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise AssistError(f"Recipe: out of range: {', '.join(bad)} ({self})")
        check_trainer(self.trainer)

    @property
    def latent_free(self) -> bool:
        """Whether the latent-only terms are off (a learner without a latent needs that)."""
        return self.kl_weight == 0.0 and self.earlier_prefix == 0.0


RECIPE_KEYS = tuple(f.name for f in dataclasses.fields(Recipe))
"""The recipe's fields, the keys :func:`nested` moves under ``recipe``."""


class LayoutError(AssistError):
    """A recipe field given twice, flat and under ``recipe``; ``path`` is its key path."""

    def __init__(self, message: str, path: tuple[str, ...]) -> None:
        super().__init__(message)
        self.path = path


def has_recipe(cls: type) -> bool:
    """Whether the config class ``cls`` carries a :class:`Recipe` field."""
    return dataclasses.is_dataclass(cls) and any(
        f.name == RECIPE_FIELD for f in dataclasses.fields(cls)
    )


def nested(cls: type, values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` (overrides or a record of ``cls``) with flat recipe keys moved under ``recipe``.

    A config class without a recipe gets ``values`` back unchanged.

    Raises:
        LayoutError: If a recipe field is given both flat and under ``recipe``.
    """
    out = dict(values)
    if not has_recipe(cls):
        return out
    lifted = {k: out.pop(k) for k in RECIPE_KEYS if k in out}
    if not lifted:
        return out
    inner = out.get(RECIPE_FIELD, {})
    if not isinstance(inner, Mapping):
        return {**out, **lifted}  # let the builder refuse the malformed recipe
    both = sorted(set(lifted) & set(inner))
    if both:
        raise LayoutError(
            f"given both flat ({both[0]}) and under {RECIPE_FIELD}", (RECIPE_FIELD, both[0])
        )
    out[RECIPE_FIELD] = {**inner, **lifted}
    return out


def flat(config: Any, order: Sequence[str] | None = None) -> dict[str, Any]:
    """``dataclasses.asdict(config)`` with its recipe's fields at the top (the older layout).

    Args:
        config: A learner config (one without a recipe comes back as ``asdict``).
        order: The keys' order in the result (every key once); None: the config's
            fields in order, the recipe's in its place.
    """
    out: dict[str, Any] = {}
    for key, value in dataclasses.asdict(config).items():
        if key == RECIPE_FIELD and has_recipe(type(config)):
            out.update(value)
        else:
            out[key] = value
    if order is None:
        return out
    if sorted(order) != sorted(out):
        raise AssistError(f"flat: the layout's keys differ from {type(config).__name__}'s")
    return {k: out[k] for k in order}
