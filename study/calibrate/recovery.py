"""Parameter recovery: simulated people with known settings, recorded, then calibrated.

:func:`recovery` draws ``n`` participants with a seeded generator
(:func:`draw_truth`: every motor parameter, a style per task, and a rule from
:func:`~study.calibrate.rule.draw_rule`), writes each as a calibration file
whose every parameter is "identified", runs them as calibrated twins through a
small protocol (:func:`recovery_protocol`: No Assist trials, then Bayes-assisted
trials of two goals), calibrates each from its recordings, and writes the
truth next to the estimates: ``recovery.csv`` (one row per participant and
parameter), ``recovery.json`` (the summary per parameter: how many were
identified, the interval coverage among those with its exact binomial CI and test
against 0.95, the median absolute error; the style classification accuracy; and the
same test over all identified numeric parameters), ``recovery.md`` and ``recovery.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from study.calibrate.coverage import coverage_test
from study.calibrate.fit import calibrate, config_dict
from study.calibrate.rule import draw_rule
from study.people.config import SimulatedConfig
from study.people.files import FORMAT, write_calibration
from study.people.table import STYLES, motor_draws

TASKS = ("notepad", "tape")
"""Tasks of the recovery protocol."""

MOTOR_DRAWS: dict[str, tuple[float, float]] = motor_draws()
"""Ranges the motor parameters are drawn from (uniform), from the parameter table."""


def draw_truth(rng: np.random.Generator) -> SimulatedConfig:
    """A participant with every fitted parameter drawn from ``rng``."""
    values: dict[str, Any] = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in MOTOR_DRAWS.items()}
    values["styles"] = {t: STYLES[int(rng.integers(len(STYLES)))] for t in TASKS}
    values.update(draw_rule(rng))
    return SimulatedConfig(**values)


def truth_document(name: str, config: SimulatedConfig) -> dict[str, Any]:
    """A calibration document that states ``config`` as known (every parameter identified)."""
    values = config_dict(config)
    params = {
        k: {"name": k, "value": v, "low": v, "high": v, "method": "truth", "identifiable": True}
        for k, v in values.items()
        if isinstance(v, float)
        and k not in ("arc_rise", "cautious_speed", "cautious_height", "trust_max")
    }
    return {
        "format": FORMAT,
        "participant": name,
        "config": values,
        "parameters": params,
        "styles": dict(config.styles),
    }


def recovery_protocol(files: list[str], trials_per_task: int, seed: int) -> dict[str, Any]:
    """The recorded protocol: the truths as twins; No Assist, then Bayes-assisted trials."""
    return {
        "study": "recovery",
        "version": "1",
        "seed": seed,
        "participants": {
            "simulated": {"count": len(files), "calibrated": {"files": files, "draw": "twins"}}
        },
        "phases": [
            {
                "name": "noassist",
                "tasks": list(TASKS),
                "conditions": ["noassist"],
                "trials_per_task": trials_per_task,
            },
            {
                "name": "assisted",
                "requires": ["noassist"],
                "tasks": list(TASKS),
                "conditions": ["bayes"],
                "known_goals": list(TASKS),
                "trials_per_task": trials_per_task,
            },
        ],
    }


def _rows(name: str, truth: SimulatedConfig, doc: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for param, est in doc["parameters"].items():
        true = float(getattr(truth, param))
        rows.append(
            {
                "participant": name,
                "parameter": param,
                "truth": true,
                "estimate": est["value"],
                "low": est["low"],
                "high": est["high"],
                "identifiable": bool(est["identifiable"]),
                "covered": bool(est["low"] <= true <= est["high"]),
                "note": est.get("note", ""),
            }
        )
    for task in TASKS:
        rows.append(
            {
                "participant": name,
                "parameter": f"style:{task}",
                "truth": truth.style_for(task),
                "estimate": doc["styles"].get(task),
                "low": None,
                "high": None,
                "identifiable": True,
                "covered": doc["styles"].get(task) == truth.style_for(task),
                "note": "",
            }
        )
    return rows


def summarize(table: pd.DataFrame) -> pd.DataFrame:
    """Per parameter, and over every identified numeric parameter (``all``): the coverage test.

    Columns: participants, identified, covered, coverage, its Clopper-Pearson 95 %
    CI, the one-sided exact binomial p-value against 0.95 and its verdict
    (:func:`~study.calibrate.coverage.coverage_test`), the median absolute error.
    Which parameters are identified is decided per participant by the fit's own
    rule (recorded in ``recovery.csv``), never by whether the interval covers.
    """
    out = []
    numeric = table[~table["parameter"].astype(str).str.startswith("style:")]
    groups = [*table.groupby("parameter", sort=False), ("all", numeric)]
    for param, rows in groups:
        ident = rows[rows["identifiable"].astype(bool)]
        is_numeric = not str(param).startswith("style:")
        err = (
            float(np.median(np.abs(ident["estimate"].astype(float) - ident["truth"].astype(float))))
            if is_numeric and len(ident) and param != "all"
            else float("nan")
        )
        covered = int(ident["covered"].astype(bool).sum())
        test = coverage_test(covered, len(ident))
        out.append(
            {
                "parameter": param,
                "participants": len(rows),
                "identified": len(ident),
                "covered": covered,
                **test,
                "median_abs_error": err,
            }
        )
    return pd.DataFrame(out)


def recovery(
    n: int, out: str | Path, *, seed: int = 0, trials_per_task: int = 3, n_random: int = 160
) -> pd.DataFrame:
    """Run the parameter recovery of ``n`` participants into the folder ``out``.

    Args:
        n: Participants.
        out: Output folder (the run goes to ``out/run``).
        seed: Seed of the truths and the run.
        trials_per_task: Trials per task and phase.
        n_random: Random candidates of each rule search.

    Returns:
        The summary per parameter (also written as ``recovery.json`` and ``recovery.md``).
    """
    from study.protocol import load_protocol
    from study.run.runner import run

    folder = Path(out)
    (folder / "truth").mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    truths = [draw_truth(rng) for _ in range(n)]
    files = []
    for i, truth in enumerate(truths):
        name = f"S{i + 1:02d}"
        write_calibration(truth_document(name, truth), folder / "truth" / f"{name}.json")
        files.append(f"truth/{name}.json")
    proto_path = folder / "recovery.yaml"
    proto_path.write_text(
        yaml.safe_dump(recovery_protocol(files, trials_per_task, seed), sort_keys=False),
        encoding="utf-8",
    )
    run_dir = folder / "run"
    if not (run_dir / "trials.parquet").exists():
        run(load_protocol(proto_path), run_dir, progress=False)
    from analysis.load import load

    loaded = load(run_dir)
    for i in range(n):
        name = f"S{i + 1:02d}"
        doc = calibrate(loaded, name, seed=seed, check=False, n_random=n_random)
        write_calibration(doc, folder / "fitted" / f"{name}.json")
    return summarize_folder(folder, seed=seed)


def summarize_folder(folder: str | Path, *, seed: int | None = None) -> pd.DataFrame:
    """Rebuild a recovery folder's ``recovery.csv/json/md/png`` from ``truth/`` and ``fitted/``.

    Args:
        folder: The recovery folder.
        seed: The recovery's seed (named in ``recovery.md``).

    Returns:
        The summary per parameter.
    """
    from study.calibrate.recovery_report import figure, markdown
    from study.people.files import read_calibration

    folder = Path(folder)
    rows: list[dict[str, Any]] = []
    for path in sorted((folder / "fitted").glob("S*.json")):
        truth_doc = read_calibration(folder / "truth" / path.name)
        truth = SimulatedConfig(**truth_doc["config"])
        rows += _rows(path.stem, truth, read_calibration(path))
    table = pd.DataFrame(rows)
    table.to_csv(folder / "recovery.csv", index=False)
    summary = summarize(table)
    summary.to_json(folder / "recovery.json", orient="records", indent=1)
    (folder / "recovery.md").write_text(markdown(summary, table, seed), encoding="utf-8")
    figure(table, folder / "recovery.png")
    return summary
