"""What the report says about a run, as data: the statistics and ``stats.json``'s content.

``stats.json`` holds the run, seed, protocol sha256, the analysis plan used
(its sha256, the registered one's, whether it deviates), every hypothesis with
its verdict and tests, the per-condition effort table, the power of each single
test and of each hypothesis' whole decision rule; it follows the JSON
Schema ``analysis/report_schema.json``. Numbers that are not finite are written
as ``null``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.errors import AnalysisError
from analysis.hypotheses import HypothesisResult, effort_table, evaluate
from analysis.load import Run, load
from analysis.plan import AnalysisPlan
from analysis.power import power_analysis, rule_power
from analysis.report.counts import attempts_table, design_of, provenance, success_table
from analysis.report.plan_choice import PlanChoice, choose_plan
from analysis.report.variants import variants_record


@dataclass(frozen=True)
class Statistics:
    """What the report says about a run.

    Attributes:
        results: One result per hypothesis.
        effort: Effort per phase and condition (:func:`analysis.hypotheses.effort_table`).
        power: Power of each comparison (:func:`analysis.power.power_analysis`).
        plan: The plan used and how it relates to the registered one.
        rule_power: Power of each hypothesis' decision rule (:func:`analysis.power.rule_power`).
        success: Success per phase and condition with Wilson intervals.
        attempts: Planned trials and every attempt (kept, redone, skipped) per cell.
    """

    results: list[HypothesisResult]
    effort: pd.DataFrame
    power: pd.DataFrame
    plan: PlanChoice
    rule_power: pd.DataFrame
    success: pd.DataFrame = field(default_factory=pd.DataFrame)
    attempts: pd.DataFrame = field(default_factory=pd.DataFrame)


# ---------------------------------------------------------------- statistics


def statistics(
    run: Run, plan: AnalysisPlan | str | Path | None = None, *, n_sim: int = 1000
) -> Statistics:
    """Test the plan's hypotheses on a loaded run and estimate their power.

    Args:
        run: The run.
        plan: Another plan than the registered one (a deviation), or a YAML file of one.
        n_sim: Resamples per participant number of the rule power.

    Returns:
        The results, the effort table, both power tables and the plan used.

    Raises:
        analysis.plan.PlanError: If the plan is invalid.
    """
    choice = choose_plan(run, plan)
    survey = None if run.survey.empty else run.survey
    design = design_of(run)
    results = list(evaluate(run.trials, survey, plan=choice.plan, design=design))
    rules = rule_power(run.trials, survey, choice.plan, n_sim=n_sim, seed=run.seed or 0)
    return Statistics(
        results,
        effort_table(run.trials),
        power_analysis(results),
        choice,
        rules,
        success_table(run.trials),
        attempts_table(run, design),
    )


def power_document(run_dir: str | Path, plan: str | Path | None = None) -> dict[str, Any]:
    """``sari power RUN --json``: the plan, each rule's and each test's power.

    Args:
        run_dir: The run folder.
        plan: Another plan's YAML file (a deviation), as ``sari report --plan``.

    Returns:
        A JSON-ready mapping: ``plan``, ``rules`` (one row per hypothesis, the
        whole decision rule by simulation) and ``tests`` (one row per single test).
    """
    stats = statistics(load(run_dir), plan)
    return jsonable(
        {
            "run": str(run_dir),
            "plan": stats.plan.record(),
            "rules": _records(stats.rule_power),
            "tests": _records(stats.power),
        }
    )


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
        verdict=str(result.verdict),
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
            "plan_sha256": stats.plan.sha256,
            "plan": stats.plan.record(),
            "deviations": stats.plan.deviations,
            "provenance": {
                **provenance(),
                "recording_code_revision": run.meta.get("code_revision"),
            },
            "participants": list(run.participants),
            "trials": len(run.trials),
            "synthetic_survey": run.synthetic_survey,
            "generated": datetime.now(UTC).isoformat(timespec="seconds"),
            "hypotheses": [_hypothesis_record(r) for r in stats.results],
            "effort": _records(stats.effort),
            "success": _records(stats.success),
            "attempts": _records(stats.attempts),
            "power": _records(stats.power),
            "rule_power": _records(stats.rule_power),
            **_variants(run, stats),
        }
    )


def _variants(run: Run, stats: Statistics) -> dict[str, Any]:
    try:
        record = variants_record(run, stats.plan.plan, stats.results)
    except AnalysisError as exc:
        return {"variants": {"error": str(exc)}}
    return {} if record is None else {"variants": record}
