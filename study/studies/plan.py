"""The plan of a study of studies: which simulated studies run, with which seeds and protocols.

A :class:`StudiesPlan` names a base protocol, the grid points (protocol
overrides: none for ``sari power --simulate``, one combination of the varied
values per point for ``sari sweep``), the participant numbers ``ns`` at which
every study is analysed, the number of studies ``K`` per point and the base
seed ``S``.

Seeds: study ``k`` runs with the run seed ``seed_of(S, STUDY_TAG, k)``
(:func:`study_seed`), the same at every grid point, so the points of a sweep
compare on common random numbers (the same simulated people, the same trial
noise, only the varied assumption differs).

Precision: with ``precision`` set, ``studies`` is a cap, and studies are added
in rounds of ``batch`` to each (point, n) until its intervals are at most
``+-precision`` (:mod:`analysis.power.precision`; :mod:`study.studies.rounds`).

Nesting: study ``k`` of a point runs once with ``max(ns)`` participants and is
analysed at each ``n`` on its first ``n`` participants. A participant's
recordings depend only on the run seed and its index (:mod:`study.run.seeds`;
its Latin-square row is its index too, :func:`study.protocol.condition_order`),
so the first ``n`` participants of a run of ``max(ns)`` are exactly a run of
``n``: the curve across ``n`` shares participants (common random numbers), which
is fine for a power curve and costs ``K * max(ns)`` participants instead of
``K * sum(ns)``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from study.errors import UsageError
from study.protocol import Protocol, parse_protocol, with_overrides
from study.run.learners import DEFAULT_PROFILE
from study.run.seeds import seed_of
from study.studies.grid import point_overrides

STUDY_TAG = 1_000_101
"""Entropy tag of a simulated study's run seed (far from the run's own tags)."""

KINDS: tuple[str, ...] = ("power", "sweep")
"""What a plan is for: a power curve over ``n``, or a sweep over protocol overrides."""

ROUND = 10
"""Studies per round of a plan sized by its precision (a fixed number, so the studies
each cell counts do not depend on the workers)."""

MAX_STUDIES = 200
"""The default cap of studies per cell of a plan sized by its precision."""


def study_seed(seed: int, study: int) -> int:
    """The run seed of study ``study`` (0-based) of a plan with base seed ``seed``."""
    return seed_of(seed, STUDY_TAG, study)


def describe_value(value: Any) -> str:
    """A varied value in words, as the tables and figures show it (lists as YAML flow)."""
    if isinstance(value, list | tuple):
        return "[" + ", ".join(describe_value(v) for v in value) + "]"
    return str(value)


@dataclass(frozen=True)
class StudiesPlan:
    """Which simulated studies run and how each is analysed.

    Attributes:
        kind: One of :data:`KINDS`.
        protocol: The base protocol as plain data (``model_dump(mode="json")``).
        source: Where the base protocol came from (a file path).
        points: The overrides of each grid point (dotted key -> value); ``({},)``
            for a power run.
        ns: Participant numbers at which every study is analysed, increasing.
        studies: Studies per point (K); with ``precision``, the most per point and n.
        seed: The base seed (S).
        train: Learner config overrides handed to the runner, with the training
            profile under ``"profile"`` (:data:`study.run.learners.TRAINING_PROFILES`).
        precision: None (run ``studies`` studies), or the largest half-width of
            every interval of P(supported), in (0, 0.5]: studies are added in rounds.
        batch: Studies per round (with ``precision``).
    """

    kind: str
    protocol: dict[str, Any]
    source: str
    points: tuple[dict[str, Any], ...]
    ns: tuple[int, ...]
    studies: int
    seed: int
    train: dict[str, Any] = field(default_factory=dict)
    precision: float | None = None
    batch: int = ROUND

    def __post_init__(self) -> None:
        """Check the numbers (the protocols are checked by :meth:`protocol_of`)."""
        if self.kind not in KINDS:
            raise UsageError(f"unknown plan kind {self.kind!r} (known: {', '.join(KINDS)})")
        if not self.ns or any(n < 1 for n in self.ns) or list(self.ns) != sorted(set(self.ns)):
            raise UsageError(
                f"participant numbers must be increasing integers >= 1, got {list(self.ns)}"
            )
        if self.studies < 1:
            raise UsageError(f"studies must be >= 1, got {self.studies}")
        if not self.points:
            raise UsageError("a plan needs at least one grid point")
        if self.seed < 0:
            raise UsageError(f"the seed must be >= 0, got {self.seed}")
        if self.precision is not None and not 0.0 < self.precision <= 0.5:
            raise UsageError(f"the precision must be in (0, 0.5], got {self.precision}")
        if self.batch < 1:
            raise UsageError(f"studies per round must be >= 1, got {self.batch}")

    @property
    def n_max(self) -> int:
        """Participants each study runs (the largest n)."""
        return self.ns[-1]

    @property
    def keys(self) -> list[str]:
        """The varied keys, in the order first given."""
        return list(dict.fromkeys(k for point in self.points for k in point))

    def labels(self) -> dict[int, dict[str, str]]:
        """Each point's varied values in words, by point index."""
        return {
            i: {k: describe_value(v) for k, v in point.items()}
            for i, point in enumerate(self.points)
        }

    def protocol_of(self, point: int, count: int | None = None) -> Protocol:
        """The protocol of grid point ``point``, with ``count`` (default ``n_max``) participants.

        Raises:
            ProtocolError: If the point's overrides name a key that does not
                exist or give an invalid value (the message names the key).
        """
        base = parse_protocol(self.protocol, self.source)
        if base.participants.simulated is None:
            raise UsageError(f"{self.source}: studies of studies need simulated participants")
        changes = {
            **point_overrides(self.points[point]),
            "participants.simulated.count": self.n_max if count is None else count,
        }
        return with_overrides(base, **changes)

    def units(self) -> list[tuple[int, int]]:
        """Every (point, study) of the plan, point by point."""
        return [(p, k) for p in range(len(self.points)) for k in range(self.studies)]

    def to_dict(self) -> dict[str, Any]:
        """The plan as JSON-able data (``plan.json``; a plan without precision has no such keys)."""
        sized = {"precision": self.precision, "batch": self.batch} if self.precision else {}
        return {
            "kind": self.kind,
            "source": self.source,
            "points": [dict(p) for p in self.points],
            "ns": list(self.ns),
            "studies": self.studies,
            **sized,
            "seed": self.seed,
            "train": dict(self.train),
            "protocol": self.protocol,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> StudiesPlan:
        """The plan of :meth:`to_dict`'s data (one naming no profile trained as ``paper``).

        Raises:
            UsageError: If a key is missing.
        """
        try:
            return cls(
                kind=str(data["kind"]),
                protocol=dict(data["protocol"]),
                source=str(data["source"]),
                points=tuple(dict(p) for p in data["points"]),
                ns=tuple(int(n) for n in data["ns"]),
                studies=int(data["studies"]),
                seed=int(data["seed"]),
                train={"profile": "paper", **(data.get("train") or {})},
                precision=None if data.get("precision") is None else float(data["precision"]),
                batch=int(data.get("batch", ROUND)),
            )
        except KeyError as exc:
            raise UsageError(f"a studies plan lacks {exc.args[0]!r}") from None

    def differences(self, other: StudiesPlan) -> list[str]:
        """The top-level keys in which ``other`` differs from this plan (source aside)."""
        mine, theirs = self.to_dict(), other.to_dict()
        return [
            k
            for k in mine
            if k != "source"
            and json.dumps(mine[k], sort_keys=True) != json.dumps(theirs[k], sort_keys=True)
        ]


def new_plan(
    kind: str,
    protocol: Protocol,
    *,
    ns: Sequence[int],
    studies: int,
    seed: int | None = None,
    points: Sequence[Mapping[str, Any]] = ({},),
    train: Mapping[str, Any] | None = None,
    precision: float | None = None,
    batch: int = ROUND,
) -> StudiesPlan:
    """A plan over ``protocol``, every grid point's protocol validated now.

    Args:
        kind: ``power`` or ``sweep``.
        protocol: The base protocol (with simulated participants).
        ns: Participant numbers (any order; sorted, duplicates refused).
        studies: Studies per point (with ``precision``: the cap per point and n).
        seed: Base seed (default: the protocol's seed).
        points: Overrides of each grid point.
        train: Learner config overrides handed to the runner; its ``"profile"``
            is the training profile (default :data:`study.run.learners.DEFAULT_PROFILE`).
        precision: Size each (point, n) by its intervals' half-width (see the module).
        batch: Studies per round with ``precision``.

    Raises:
        UsageError: For bad numbers or a protocol without simulated participants.
        ProtocolError: For a point whose overrides do not validate (naming the key).
    """
    if len(set(ns)) != len(list(ns)):
        raise UsageError(f"participant numbers repeat: {list(ns)}")
    plan = StudiesPlan(
        kind=kind,
        protocol=protocol.model_dump(mode="json"),
        source=protocol.source,
        points=tuple(dict(p) for p in points),
        ns=tuple(sorted(int(n) for n in ns)),
        studies=int(studies),
        seed=protocol.seed if seed is None else int(seed),
        train={"profile": DEFAULT_PROFILE, **(train or {})},
        precision=None if precision is None else float(precision),
        batch=int(batch),
    )
    for i in range(len(plan.points)):
        plan.protocol_of(i)
    return plan
