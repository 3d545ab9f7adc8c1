"""The short summary of a protocol that ``sari validate`` prints."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from study.protocol.assistants import AssistantVariant
from study.protocol.identity import protocol_sha256
from study.protocol.schema import Protocol


def _trials(n: int) -> str:
    return f"{n} trial" if n == 1 else f"{n} trials"


def _flat(config: Mapping[str, Any], prefix: str = "") -> list[str]:
    out: list[str] = []
    for key, value in config.items():
        if isinstance(value, Mapping):
            out += _flat(value, f"{prefix}{key}.")
        else:
            out.append(f"{prefix}{key}={value}")
    return out


def variant_summary(variant: AssistantVariant) -> str:
    """One line of what a variant is: kind, scope, overrides (dotted paths) and label."""
    scope = f", scope {variant.scope}" if variant.scope else ""
    scope = f", {variant.recipe} recipe{scope}" if variant.recipe != "sari" else scope
    overrides = ", ".join(_flat(variant.config)) or "no overrides"
    label = f" ({variant.label!r})" if variant.label else ""
    return f"{variant.kind}{scope}: {overrides}{label}"


def describe(protocol: Protocol) -> str:
    """A short human summary: participants, phases, trials per participant and in total."""
    parts = protocol.participants
    if parts.simulated is not None:
        who = f"{parts.simulated.count} simulated participants"
    else:
        device = parts.real.input if parts.real is not None else "?"
        who = f"{parts.count or 'session-time'} real participants ({device})"
    lines = [
        f"{protocol.study} v{protocol.version} (sha256 {protocol_sha256(protocol)[:12]}): "
        f"{who}, seed {protocol.seed}"
    ]
    for i, phase in enumerate(protocol.phases, 1):
        notes = [phase.order]
        if phase.practice:
            notes.insert(0, "PRACTICE (recorded, left out of the analysis)")
        if len(phase.conditions) > 1:
            notes.append("counterbalanced" if protocol.counterbalanced(phase) else "fixed order")
        if phase.retrain_every:
            notes.append(f"retrain every {phase.retrain_every}")
        if any(
            protocol.variant(c).learns and protocol.variant(c).scope is None
            for c in phase.conditions
        ):
            notes.append(f"data scope {phase.data_scope}")
        if not phase.share_data:
            notes.append("each condition learns from its own trials of the phase")
        if phase.requires:
            notes.append(f"requires {', '.join(phase.requires)}")
        lines.append(
            f"  {i}. {phase.name}: {', '.join(phase.tasks)} x{phase.trials_per_task} | "
            f"{', '.join(phase.conditions)} | {'; '.join(notes)} -> {_trials(phase.trials)}"
        )
    for name, variant in protocol.assistants.items():
        lines.append(f"  assistant {name}: {variant_summary(variant)}")
    if protocol.display.show_beta:
        lines.append("  display: the participant sees how much the robot helps (beta bar)")
    if protocol.survey is not None:
        s = protocol.survey
        lines.append(
            f"  survey: {len(s.scales)} scales, {s.items} items, {s.low}-{s.high}"
            + (f" (synthetic responder: {s.responder.model})" if s.synthetic else "")
        )
    per = protocol.trials_per_participant
    total = f"{per * parts.count}" if parts.count else "per participant only"
    lines.append(f"  trials: {per} per participant, {total} in total")
    return "\n".join(lines)
