"""Who the participant is and which run folder a session records into.

- **Pseudonym and index**: a pseudonym is checked against the protocol's rule
  (never a name). The runner seeds a participant's streams and picks its row
  of the Latin square from its index, which for a real participant is its
  position in ``participants.real.ids`` when the protocol lists ids, and
  otherwise ``int(sha256(pseudonym)) % HASHED_INDICES`` (stable across days and
  machines, but rows are then effectively random: list the ids to
  counterbalance exactly).
- **Opening the folder**: a folder without a run is created (and ``resume``
  refused); a folder with a run must hold the same protocol and the same
  training overrides. A participant with recorded data is continued only with
  ``resume``, and ``resume`` for a participant with nothing recorded is
  refused, so a mistyped pseudonym neither overwrites nor silently starts a
  second session.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from analysis.plan import plan_sha256
from study.errors import UsageError
from study.protocol import Protocol, RealSpec, protocol_sha256
from study.store import META, RunStore

HASHED_INDICES = 10_000
"""Unlisted pseudonyms get an index in ``range(HASHED_INDICES)`` from their sha256."""


def participant_index(protocol: Protocol, pseudonym: str) -> int:
    """The runner's index of a real participant (see the module docstring).

    Raises:
        UsageError: If the protocol lists ids and ``pseudonym`` is not one of them.
    """
    real = protocol.participants.real
    ids = list(real.ids) if real is not None else []
    if ids:
        if pseudonym not in ids:
            raise UsageError(
                f"participant {pseudonym!r} is not in {protocol.source}: "
                f"participants.real.ids (listed: {', '.join(ids)})"
            )
        return ids.index(pseudonym)
    digest = hashlib.sha256(pseudonym.encode("utf-8")).hexdigest()
    return int(digest, 16) % HASHED_INDICES


def check_pseudonym(participant: str, input_kind: str) -> None:
    """Refuse anything but a pseudonym by the protocol's rule.

    Raises:
        UsageError: If ``participant`` is not a pseudonym (e.g. a name).
    """
    try:
        RealSpec.model_validate({"input": input_kind, "ids": [participant]})
    except ValidationError:
        raise UsageError(
            f"participant {participant!r} is not a pseudonym: expected 1-3 capital letters "
            "and 2-4 digits, like P07 (never a name)"
        ) from None


def _normalized(train: Mapping[str, Any] | None) -> dict[str, Any]:
    return dict(json.loads(json.dumps(dict(train or {}))))


def open_store(
    protocol: Protocol,
    folder: Path,
    participant: str,
    input_kind: str,
    resume: bool,
    train: Mapping[str, Any] | None,
) -> tuple[RunStore, dict[str, Any]]:
    """The run store for this session and the training overrides it uses.

    Args:
        protocol: The protocol of the session.
        folder: The run folder (created when it holds no run).
        participant: The pseudonym.
        input_kind: ``keyboard`` or ``joystick`` (recorded with a new run).
        resume: Continue this participant's session.
        train: Learner config overrides; None takes the recorded ones.

    Returns:
        The store and the training overrides recorded with the run.

    Raises:
        UsageError: If ``resume`` does not match what ``folder`` holds, or the
            training overrides differ from the recorded ones.
        RecordingError: If ``folder`` holds a run of another protocol.
    """
    sha = protocol_sha256(protocol)
    if not (folder / META).exists():
        if resume:
            raise UsageError(f"nothing to resume: {folder} holds no run (leave out --resume)")
        meta = {
            "protocol": protocol.model_dump(mode="json"),
            "seed": protocol.seed,
            "participants": 1,
            "session": {"participant": participant, "input": input_kind},
            "train": _normalized(train),
        }
        if protocol.analysis is not None:  # the registered plan's identity, read by the report
            meta["plan_sha256"] = plan_sha256(protocol.plan)
        return RunStore.create(folder, meta, sha), _normalized(train)
    store = RunStore.open(folder, expected_sha=sha)
    recorded = _normalized(store.meta.get("train"))
    if train is not None and _normalized(train) != recorded:
        raise UsageError(
            f"{folder} was recorded with training overrides {recorded}, not {_normalized(train)}"
        )
    has_data = any(p == participant for p, _ in store.done()) or participant in store.surveyed()
    if has_data and not resume:
        raise UsageError(
            f"{participant} already has recorded data in {folder}: add --resume to continue "
            "their session (or check the pseudonym)"
        )
    if resume and not has_data:
        known = sorted({p for p, _ in store.done()} | store.surveyed())
        raise UsageError(
            f"nothing to resume for {participant} in {folder} (recorded participants: "
            f"{', '.join(known) or 'none'}); check the pseudonym, or leave out --resume"
        )
    return store, recorded


def ran_phases(store: RunStore, participant: str) -> set[str]:
    """Phases in which a trial of ``participant`` has run (skipped trials do not count)."""
    trials = store.trials()
    if not len(trials):
        return set()
    mine = trials[(trials["participant"] == participant) & (trials["outcome"] != "skipped")]
    return {str(phase) for phase in mine["phase"]}
