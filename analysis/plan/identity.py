"""What a run registered, made tamper-evident: the hashes journaled when it started.

When a run starts, the first line of its journal (``journal.jsonl``, append-only and
fsynced) records three sha256s (:func:`header_line`):

- ``protocol_sha256``: the protocol's identity as the study computes it (also in
  ``meta.json``);
- ``protocol_json_sha256``: :func:`canonical_sha256` of the resolved protocol exactly as
  ``meta.json`` stores it, so any later edit of it shows, whatever it touched;
- ``plan_sha256``: the registered analysis plan's (None without one).

:func:`hash_deviations` compares them with ``meta.json`` at report time; each mismatch
is one sentence of a DEVIATION, stated at the top of the report. A journal without the
line (a run recorded before it existed, or the line removed) cannot be verified: that
is a deviation too. Standard library only.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from analysis.plan.mapping import plan_from_mapping, plan_sha256
from analysis.plan.model import PlanError

HEADER_KIND = "run"
"""The ``kind`` of the journal's first line."""

HEADER_FIELDS: tuple[str, ...] = ("protocol_sha256", "protocol_json_sha256", "plan_sha256")
"""The hashes the first line holds (``plan_sha256`` may be null)."""


def canonical_sha256(value: Any) -> str:
    """SHA-256 of ``value`` as canonical JSON (sorted keys, no spaces, no NaN)."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def header_line(meta: Mapping[str, Any], protocol_sha: str) -> dict[str, Any]:
    """The journal's first line for a new run whose ``meta.json`` holds ``meta``."""
    return {
        "kind": HEADER_KIND,
        "protocol_sha256": protocol_sha,
        "protocol_json_sha256": canonical_sha256(meta.get("protocol")),
        "plan_sha256": meta.get("plan_sha256"),
    }


def read_header(journal: Path) -> dict[str, Any] | None:
    """The journal's first line if it is the hashes' line, else None (also for no journal)."""
    try:
        with journal.open("rb") as handle:
            first = handle.readline()
    except OSError:
        return None
    try:
        obj = json.loads(first.decode())
    except (UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(obj, dict) or obj.get("kind") != HEADER_KIND:
        return None
    return obj


def _registered_plan_sha(protocol: Mapping[str, Any]) -> str | None:
    section = protocol.get("analysis")
    if section is None:
        return None
    try:
        return plan_sha256(plan_from_mapping(section))
    except PlanError as err:
        return f"invalid plan ({err})"


def hash_deviations(meta: Mapping[str, Any], header: Mapping[str, Any] | None) -> list[str]:
    """Every way ``meta.json`` differs from what the journal registered, one sentence each.

    Args:
        meta: The content of ``meta.json``.
        header: The journal's first line (:func:`read_header`), None if it has none.

    Returns:
        An empty list when everything matches.
    """
    if header is None:
        return [
            "the journal records no hashes of the protocol and plan (a run recorded before "
            "they were journaled, or its first line removed): the registered plan cannot be "
            "verified"
        ]
    out = []
    protocol = meta.get("protocol")
    protocol = protocol if isinstance(protocol, Mapping) else {}
    if header.get("protocol_sha256") != meta.get("protocol_sha256"):
        out.append(
            f"meta.json's protocol_sha256 {str(meta.get('protocol_sha256'))[:12]} is not the "
            f"one journaled at the start ({str(header.get('protocol_sha256'))[:12]})"
        )
    stored = canonical_sha256(meta.get("protocol"))
    if header.get("protocol_json_sha256") != stored:
        out.append(
            f"the protocol stored in meta.json was changed after the run started (sha256 "
            f"{stored[:12]}, journaled {str(header.get('protocol_json_sha256'))[:12]})"
        )
    registered = _registered_plan_sha(protocol)
    journaled = header.get("plan_sha256")
    if registered != journaled:
        out.append(
            f"the analysis plan in meta.json (sha256 {str(registered)[:12]}) is not the plan "
            f"registered when the run started ({str(journaled)[:12]})"
        )
    if meta.get("plan_sha256") != journaled:
        out.append(
            f"meta.json's plan_sha256 ({str(meta.get('plan_sha256'))[:12]}) is not the "
            f"journaled one ({str(journaled)[:12]})"
        )
    return out
