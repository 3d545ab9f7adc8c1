"""The ablation's table per variant: round 1 on each new task, and the known goals.

For a run of ``protocols/ablation.yaml`` (or any run with a ``learn`` phase of
new tasks and a ``known`` phase), per learned condition:

- ``round1``: per new task, the per-participant ratio of the first
  ``round_size`` trials' mean effort to No Assist's first ``round_size`` on the
  same task (mean and 95 % t CI over participants; the bar: upper CI <= 1.1 on
  each task), success and mean beta of those trials;
- ``known``: the per-participant ratio of the known phase's effort to the
  demonstrations' (``known_demos``), its CI, success and beta, and the paired
  difference to the default ``sari`` (mean and 95 % t CI).

Only the participants with every trial count (a run stopped early keeps its
whole participants).

``python -m study.experiments.ablation_table RUN [--json]``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from study.experiments.return_new import _ci

BAR = 1.1
"""Upper 95 % CI of the round-1 effort ratio on each new task, at most."""


def _interval(values: np.ndarray) -> dict[str, float]:
    mean, lo, hi = _ci(np.asarray(values, dtype=float))
    return {"mean": mean, "lo": lo, "hi": hi}


def ablation_table(run_dir: str | Path, round_size: int = 3) -> dict[str, Any]:
    """The numbers of the module docstring for every learned condition of the run."""
    from analysis.load import load

    trials = load(run_dir).trials
    counts = trials.groupby("participant").size()
    complete = counts[counts == counts.max()].index  # a stopped run: whole participants only
    trials = trials[trials["included"] & trials["participant"].isin(complete)].copy()
    learn = trials[trials["phase"] == "learn"].copy()
    learn["order"] = learn.groupby(["participant", "condition", "task"]).cumcount()
    first = learn[learn["order"] < round_size]
    base = first[first["condition"] == "noassist"]
    demos = trials[trials["phase"] == "known_demos"]
    demo_effort = demos.groupby("participant")["effort"].mean()
    known = trials[trials["phase"] == "known"]
    default_known = (
        known[known["condition"] == "sari"].groupby("participant")["effort"].mean() / demo_effort
    )
    out: dict[str, Any] = {}
    for cond in sorted(set(first["condition"]) - {"noassist"}):
        mine = first[first["condition"] == cond]
        row: dict[str, Any] = {"round1": {}}
        for task, rows in mine.groupby("task"):
            a = rows.groupby("participant")["effort"].mean()
            b = base[base["task"] == task].groupby("participant")["effort"].mean()
            row["round1"][str(task)] = {
                "ratio": _interval((a / b.reindex(a.index)).to_numpy(dtype=float)),
                "success": float(rows["success"].astype(float).mean()),
                "beta": float(rows["mean_beta"].astype(float).mean()),
                "trials": len(rows),
            }
        row["meets_bar"] = bool(
            all(t["ratio"]["hi"] <= BAR for t in row["round1"].values())
            and mine["success"].astype(float).mean() >= 0.95
        )
        row["success"] = float(mine["success"].astype(float).mean())
        k = known[known["condition"] == cond]
        if len(k):
            ratio = k.groupby("participant")["effort"].mean() / demo_effort
            ratio = ratio.dropna()
            diff = (ratio - default_known.reindex(ratio.index)).to_numpy(dtype=float)
            row["known"] = {
                "ratio": _interval(ratio.to_numpy(dtype=float)),
                "minus_default": _interval(diff),
                "success": float(k["success"].astype(float).mean()),
                "beta": float(k["mean_beta"].astype(float).mean()),
            }
        out[str(cond)] = row
    return {"participants": int(trials["participant"].nunique()), "conditions": out}


def markdown(table: dict[str, Any]) -> str:
    """The table as a markdown table (one row per condition)."""
    lines = [
        "| condition | cup round 1 [95 % CI] | drawer round 1 [95 % CI] | success | beta | "
        "known ratio [95 % CI] | known minus sari [95 % CI] | known success | bar met |",
        "|---|---|---|---|---|---|---|---|---|",
    ]

    def ci(x: dict[str, float]) -> str:
        return f"{x['mean']:.2f} [{x['lo']:.2f}, {x['hi']:.2f}]"

    for cond, row in table["conditions"].items():
        tasks = row["round1"]
        beta = np.mean([t["beta"] for t in tasks.values()])
        k = row.get("known")
        lines.append(
            f"| {cond} | {ci(tasks['cup']['ratio']) if 'cup' in tasks else '-'} | "
            f"{ci(tasks['drawer']['ratio']) if 'drawer' in tasks else '-'} | "
            f"{100 * row['success']:.0f} % | {beta:.2f} | "
            f"{ci(k['ratio']) if k else '-'} | {ci(k['minus_default']) if k else '-'} | "
            f"{100 * k['success']:.0f} % | {'yes' if row['meets_bar'] else 'no'} |"
            if k
            else f"| {cond} | {ci(tasks['cup']['ratio']) if 'cup' in tasks else '-'} | "
            f"{ci(tasks['drawer']['ratio']) if 'drawer' in tasks else '-'} | "
            f"{100 * row['success']:.0f} % | {beta:.2f} | - | - | - | "
            f"{'yes' if row['meets_bar'] else 'no'} |"
        )
    return "\n".join(lines)


def main() -> None:
    """Command line: print the table (markdown, or JSON with ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    table = ablation_table(args.run)
    print(json.dumps(table, indent=1) if args.json else markdown(table))


if __name__ == "__main__":
    main()
