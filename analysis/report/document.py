"""What the report says about a run, as data: the statistics and ``stats.json``'s content.

``stats.json`` holds the run, seed, protocol sha256, every hypothesis with its
tests, the per-condition effort table and the power table; it follows the JSON
Schema ``analysis/report_schema.json``. Numbers that are not finite are written
as ``null``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.hypotheses import HypothesisResult, effort_table, evaluate
from analysis.load import Run, load
from analysis.power import power_analysis


@dataclass(frozen=True)
class Statistics:
    """What the report says about a run.

    Attributes:
        results: One result per hypothesis.
        effort: Effort per phase and condition (:func:`analysis.hypotheses.effort_table`).
        power: Power of each comparison (:func:`analysis.power.power_analysis`).
    """

    results: list[HypothesisResult]
    effort: pd.DataFrame
    power: pd.DataFrame


# ---------------------------------------------------------------- statistics


def statistics(run: Run) -> Statistics:
    """Test the hypotheses on a loaded run and estimate their power.

    Args:
        run: The run.

    Returns:
        The results, the effort table and the power table.
    """
    survey = None if run.survey.empty else run.survey
    results = list(evaluate(run.trials, survey))
    return Statistics(results, effort_table(run.trials), power_analysis(results))


def power_table(run_dir: str | Path) -> pd.DataFrame:
    """The power table of a run (``sari power RUN_DIR``).

    Args:
        run_dir: The run folder.

    Returns:
        One row per comparison: ``hypothesis``, ``comparison``, ``effect``,
        ``effect_size``, ``n_observed``, ``n_required``, ``achieved_power``.

    Raises:
        analysis.load.RunFolderError: If the run folder cannot be read.
    """
    return statistics(load(run_dir)).power


def jsonable(value: Any) -> Any:
    """``value`` with numpy scalars as Python numbers and non-finite floats as ``None``."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | np.ndarray | pd.Series):
        return [jsonable(v) for v in list(value)]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, bool | int | str):
        return value
    if value is pd.NA or value is pd.NaT:
        return None
    if isinstance(value, Path):
        return str(value)
    return str(value)


def _records(frame: pd.DataFrame) -> list[dict[str, Any]]:
    return [jsonable(row) for row in frame.to_dict(orient="records")]


def _hypothesis_record(result: HypothesisResult) -> dict[str, Any]:
    record = dict(result.to_dict())
    record.update(
        hypothesis=str(result.hypothesis),
        supported=bool(result.supported),
        claim=str(result.claim),
        summary=str(result.summary),
        tests=[t.to_dict() for t in result.tests],
    )
    return jsonable(record)


def stats_document(run: Run, stats: Statistics) -> dict[str, Any]:
    """The content of ``stats.json`` (see ``analysis/report_schema.json``).

    Args:
        run: The run.
        stats: Its statistics (:func:`statistics`).

    Returns:
        A JSON-ready mapping.
    """
    return jsonable(
        {
            "run": run.name,
            "folder": str(run.folder.resolve()),
            "study": run.protocol.get("study"),
            "seed": run.seed,
            "protocol_sha256": run.meta.get("protocol_sha256"),
            "participants": list(run.participants),
            "trials": len(run.trials),
            "synthetic_survey": run.synthetic_survey,
            "generated": datetime.now(UTC).isoformat(timespec="seconds"),
            "hypotheses": [_hypothesis_record(r) for r in stats.results],
            "effort": _records(stats.effort),
            "power": _records(stats.power),
        }
    )
