"""What the report counts besides effort: success per condition, every attempt, provenance.

- :func:`success_table`: per phase and condition, the kept trials' successes with a
  Wilson 95 % interval (over trials pooled across participants).
- :func:`attempts_table`: per phase and condition, the planned trials against every
  recorded attempt: kept (the last attempt that ran), redone (superseded by a later
  attempt), skipped; a real session lets the experimenter redo a trial after seeing it,
  so the redo count is part of the evidence.
- :func:`provenance`: the analysis code's revision (sha256 of its source files) and
  the versions of the definitions a verdict rests on that live outside the plan's hash.
"""

from __future__ import annotations

import hashlib
import html
import math
from pathlib import Path
from typing import Any

import pandas as pd

from analysis.hypotheses.design import Design
from analysis.load import Run
from analysis.stats.binomial import wilson_interval

DEFINITIONS: dict[str, str] = {
    "effort": "1: time with input above the deadband / the participant's mean successful "
    "No-Assist completion time of the task over the run",
    "complete": "2: every planned trial of every cell of the hypothesis kept with a value",
    "round": "2: the rank of the recorded model round within participant and task",
    "failed_trials": "1: effort as recorded up to the trial's end (censored at the timeout); "
    "success a co-primary criterion where the plan registers one",
    "direction": "1: each decision test's estimate on the claimed side of 0",
}
"""The definitions a verdict depends on outside the plan, each with its version."""

_PACKAGE = Path(__file__).resolve().parents[1]


def source_sha256(root: Path = _PACKAGE, pattern: str = "**/*.py") -> str:
    """SHA-256 over the files under ``root`` matching ``pattern`` (path and bytes, sorted)."""
    digest = hashlib.sha256()
    for path in sorted(root.glob(pattern)):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def provenance() -> dict[str, Any]:
    """The ``provenance`` object of ``stats.json``."""
    return {
        "analysis_source_sha256": source_sha256(),
        "metrics_sha256": source_sha256(_PACKAGE, "metrics.py"),
        "definitions": dict(DEFINITIONS),
    }


def design_of(run: Run) -> Design | None:
    """The planned design of ``run`` from its protocol (None if it records no count).

    Raises:
        HypothesisError: If the protocol's phases are malformed.
    """
    if not run.protocol.get("phases"):
        return None
    count = run.meta.get("participants")
    simulated = (run.protocol.get("participants") or {}).get("simulated") or {}
    if count is None and simulated.get("count") is None:
        return None  # a protocol of real people without a recorded count
    return Design.from_protocol(run.protocol, count)


def success_table(trials: pd.DataFrame, level: float = 0.95) -> pd.DataFrame:
    """Successes of the kept trials per phase and condition, with Wilson intervals."""
    columns = ["phase", "condition", "trials", "successes", "rate", "low", "high"]
    if "success" not in trials or trials.empty:
        return pd.DataFrame(columns=columns)
    rows = []
    values = trials.assign(success=pd.to_numeric(trials["success"], errors="coerce"))
    for (phase, condition), group in values.groupby(["phase", "condition"], sort=False):
        known = group["success"].dropna()
        n, k = int(known.size), int((known > 0.5).sum())
        low, high = wilson_interval(k, n, level) if n else (math.nan, math.nan)
        rate = k / n if n else math.nan
        values_ = [str(phase), str(condition), n, k, rate, low, high]
        rows.append(dict(zip(columns, values_, strict=True)))
    return pd.DataFrame(rows, columns=columns)


def attempts_table(run: Run, design: Design | None) -> pd.DataFrame:
    """Planned trials and every recorded attempt per phase and condition."""
    columns = ["phase", "condition", "planned", "kept", "redone", "skipped", "short"]
    table = run.all_trials if not run.all_trials.empty else run.trials
    if table.empty or "phase" not in table:
        return pd.DataFrame(columns=columns)
    included = table["included"] if "included" in table else pd.Series(True, index=table.index)
    skipped = table["outcome"].eq("skipped") if "outcome" in table else included & False
    rows = []
    for (phase, condition), group in table.groupby(["phase", "condition"], sort=False):
        idx = group.index
        per = None if design is None else design.planned(str(phase))
        planned = None if per is None or design is None else per * design.participants
        kept = int((included[idx] & ~skipped[idx]).sum())
        rows.append(
            {
                "phase": str(phase),
                "condition": str(condition),
                "planned": planned,
                "kept": kept,
                "redone": int((~included[idx] & ~skipped[idx]).sum()),
                "skipped": int(skipped[idx].sum()),
                "short": None if planned is None else max(0, planned - kept),
            }
        )
    return pd.DataFrame(rows, columns=columns)


def deviation_banner(deviations: list[str]) -> str:
    """The DEVIATION box at the top of the report (empty when there is none)."""
    if not deviations:
        return ""
    items = "".join(f"<li>{html.escape(line)}</li>" for line in deviations)
    return (
        '<div class="note deviation"><strong>DEVIATION: this report does not analyse the run '
        f"as registered.</strong><ul>{items}</ul></div>"
    )
