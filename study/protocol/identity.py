"""A protocol's identity: the sha256 a run folder records to refuse a changed protocol."""

from __future__ import annotations

import hashlib
import json

from study.protocol.responder import Responder
from study.protocol.schema import Protocol


def protocol_sha256(protocol: Protocol) -> str:
    """SHA-256 of the resolved protocol as canonical JSON (sorted keys, no spaces).

    A protocol without an ``analysis:`` section, or whose survey has the default
    (uniform) responder, hashes as before the section existed, so runs recorded
    then still resume.
    """
    data = protocol.model_dump(mode="json")
    if data.get("analysis") is None:
        data.pop("analysis", None)
    survey = data.get("survey")
    if survey is not None and survey.get("responder") == Responder().model_dump(mode="json"):
        survey.pop("responder")
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
