"""A protocol's identity: the sha256 a run folder records to refuse a changed protocol."""

from __future__ import annotations

import hashlib
import json

from study.protocol.schema import Protocol


def protocol_sha256(protocol: Protocol) -> str:
    """SHA-256 of the resolved protocol as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(
        protocol.model_dump(mode="json"), sort_keys=True, separators=(",", ":"), allow_nan=False
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
