"""A sweep over participant variants: verdicts, effort, observed power, the session's course.

A ``sari sweep --vary variation=...`` keeps every study's run folder (unless
``--drop-recordings``). For each grid point's study :func:`point_rows` reads its
run (:func:`analysis.report.statistics`): each hypothesis' verdict, its decisive
p value and the observed power of its whole decision rule by resampling the
participants (with the interval over participants that the analysis gives),
and the mean effort of each condition the hypotheses compare.
:func:`session_course` sets two points' runs side by side trial by trial: the
points share their study seeds (the same simulated people, the same trial
noise), so the ratio of a trial's duration in one to the other is the effect of
the setting that differs, by the trial's place in the session.

Run it as ``python -m study.studies.participant_sweep SWEEP_FOLDER OUT.png [BASE FATIGUED]``:
it prints the tables (and the course of point ``FATIGUED`` against ``BASE``)
and draws the figure.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from study.studies.plan import StudiesPlan
from study.studies.work import study_folder

PANELS: tuple[tuple[str, tuple[tuple[str, str, str], ...]], ...] = (
    ("H1", (("known_demos", "noassist", "No Assist"), ("known", "bayes", "Bayes"),
            ("known", "sari", "Ours"))),
    ("H2", (("learn", "noassist", "No Assist"), ("learn", "sari round 1", "Ours r1"),
            ("learn", "sari round 2", "r2"), ("learn", "sari round 3", "r3"))),
    ("H3", (("revisit", "noassist", "No Assist"), ("revisit", "sari_task", "Ours (task)"),
            ("revisit", "sari_all", "Ours (all)"))),
)  # fmt: skip
"""Per hypothesis of the paper protocol: (phase, condition, label) of the conditions it compares."""

PHASES = ("known_demos", "known", "learn", "revisit")
"""The paper protocol's phases in session order."""


def _label(plan: StudiesPlan, point: int) -> str:
    return ", ".join(plan.labels()[point].values()) or "base"


def point_rows(folder: Path, n_sim: int = 1000) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per finished point (study 0): the hypotheses' rows and the effort rows.

    Returns:
        ``hypotheses``: point, variant, hypothesis, verdict, p (the largest
        decision p after correction), power, power_low, power_high, n;
        ``effort``: point, variant, phase, condition, n, mean, sd.
    """
    from analysis.load import load
    from analysis.report import statistics

    plan = StudiesPlan.from_dict(json.loads((Path(folder) / "plan.json").read_text()))
    rows, effort = [], []
    for point in range(len(plan.points)):
        run_dir = study_folder(Path(folder), point, 0)
        if not (run_dir / "finished.json").is_file():
            continue
        stats = statistics(load(run_dir), n_sim=n_sim)
        power = stats.rule_power.set_index("hypothesis")
        for result in stats.results:
            if result.hypothesis not in power.index or result.hypothesis not in dict(PANELS):
                continue
            p_values = [t.p if t.p_corrected is None else t.p_corrected for t in result.tests]
            row: dict[str, Any] = {
                str(k): v for k, v in power[power.index == result.hypothesis].iloc[0].items()
            }
            rows.append(
                {
                    "point": point,
                    "variant": _label(plan, point),
                    "hypothesis": result.hypothesis,
                    "verdict": result.verdict,
                    "p": max(p_values) if p_values else float("nan"),
                    "power": float(row["power_at_observed"]),
                    "power_low": float(row["observed_power_low"]),
                    "power_high": float(row["observed_power_high"]),
                    "n": int(row["n_observed"]),
                }
            )
        label = {"point": point, "variant": _label(plan, point)}
        for _, e in stats.effort.iterrows():
            effort.append(label | {k: e[k] for k in ("phase", "condition", "n", "mean", "sd")})
        effort += [label | row for row in round_effort(load(run_dir).trials)]
    return pd.DataFrame(rows), pd.DataFrame(effort)


def round_effort(trials: pd.DataFrame, size: int = 3) -> list[dict[str, Any]]:
    """The learning phase's assisted effort per round of ``size`` repetitions of a task.

    Each participant's mean per round, then their mean and SD (as the effort table's rows,
    condition ``sari round R``).
    """
    learn = trials[(trials["phase"] == "learn") & (trials["condition"] == "sari")]
    if "included" in learn:
        learn = learn[learn["included"].astype(bool)]
    rounds = learn.assign(round=learn["repetition"] // size + 1)
    out = []
    for r in sorted(int(x) for x in rounds["round"].unique()):
        mine = rounds[rounds["round"] == r]
        per = mine.groupby("participant")["effort"].mean()
        out.append(
            {
                "phase": "learn",
                "condition": f"sari round {r}",
                "n": int(per.size),
                "mean": float(per.mean()),
                "sd": float(per.std(ddof=1)),
            }
        )
    return out


def session_order(trials: pd.DataFrame) -> pd.DataFrame:
    """``trials`` with ``session_trial``, each participant's 1-based count in session order."""
    rank = {p: i for i, p in enumerate(PHASES)}
    out = trials.assign(_phase=trials["phase"].map(rank)).sort_values(
        ["participant", "_phase", "trial"]
    )
    out["session_trial"] = out.groupby("participant").cumcount() + 1
    return out.drop(columns="_phase").reset_index(drop=True)


def session_course(base_run: Path, other_run: Path) -> pd.DataFrame:
    """Trial by trial, the other run's duration and effort over the base run's (paired).

    Returns:
        One row per trial of the base run found in the other: participant,
        session_trial, phase, condition, task, the two durations, their ratio and
        the two efforts.
    """
    from analysis.load import load

    keys = ["participant", "phase", "trial"]
    base = session_order(load(base_run).trials)
    other = load(other_run).trials[[*keys, "duration_s", "effort"]]
    both = base.merge(other, on=keys, suffixes=("_base", "_other"))
    both["ratio"] = both["duration_s_other"] / both["duration_s_base"]
    return both[
        [
            "participant", "session_trial", "phase", "condition", "task",
            "duration_s_base", "duration_s_other", "ratio", "effort_base", "effort_other",
        ]
    ]  # fmt: skip


def course_table(course: pd.DataFrame, width: int = 9) -> pd.DataFrame:
    """The course in blocks of ``width`` session trials: mean ratio with a 95 % t interval."""
    from scipy import stats

    blocks = course.assign(block=(course["session_trial"] - 1) // width)
    out = []
    for block in sorted(int(b) for b in blocks["block"].unique()):
        part = blocks[blocks["block"] == block]
        # one value per participant (its mean log ratio): the trials of a person are not independent
        per = np.log(part["ratio"]).groupby(part["participant"]).mean()
        mean, se = float(per.mean()), float(per.std(ddof=1) / np.sqrt(len(per)))
        half = float(stats.t.ppf(0.975, len(per) - 1)) * se if len(per) > 1 else float("nan")
        out.append(
            {
                "trials": f"{block * width + 1}-{block * width + width}",
                "phases": "/".join(dict.fromkeys(part["phase"])),
                "ratio": float(np.exp(mean)),
                "low": float(np.exp(mean - half)),
                "high": float(np.exp(mean + half)),
                "participants": len(per),
            }
        )
    return pd.DataFrame(out)


def variants_figure(hypotheses: pd.DataFrame, effort: pd.DataFrame, title: str = "") -> Any:
    """Two rows: mean effort per compared condition, and the observed power, per variant."""
    from analysis.figures.style import subplots

    variants = list(dict.fromkeys(hypotheses["variant"]))
    fig, axes = subplots(2, len(PANELS), figsize=(12, 6.4), squeeze=False)
    width = 0.8 / max(1, len(variants))
    for col, (name, conditions) in enumerate(PANELS):
        ax, low_ax = axes[0][col], axes[1][col]
        for v, variant in enumerate(variants):
            mine = effort[effort["variant"] == variant].set_index(["phase", "condition"])
            means = [float(mine.loc[(p, c), "mean"]) for p, c, _ in conditions]
            half = [
                1.96 * float(mine.loc[(p, c), "sd"]) / np.sqrt(float(mine.loc[(p, c), "n"]))
                for p, c, _ in conditions
            ]
            row = hypotheses[
                (hypotheses["variant"] == variant) & (hypotheses["hypothesis"] == name)
            ]
            verdict = row["verdict"].iloc[0] if len(row) else "?"
            x = np.arange(len(conditions)) + (v - (len(variants) - 1) / 2) * width
            ax.bar(x, means, width, yerr=half, capsize=2, label=f"{variant}: {verdict}")
            if len(row):
                r = row.iloc[0]
                bars = [[r["power"] - r["power_low"]], [r["power_high"] - r["power"]]]
                low_ax.errorbar([v], [r["power"]], yerr=bars, fmt="o", capsize=4)
        ax.set_xticks(np.arange(len(conditions)), [lbl for _, _, lbl in conditions])
        ax.set_title(f"{name}: mean effort (participant means, 95 % CI)")
        ax.set_ylim(0, 1.3)
        ax.legend(fontsize=7, loc="upper right")
        low_ax.set_xticks(range(len(variants)), variants, rotation=20)
        low_ax.set_ylim(-0.03, 1.03)
        low_ax.axhline(0.8, color="grey", lw=0.8, ls="--")
        low_ax.set_title(f"{name}: observed power of the rule (95 % interval)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def main(argv: list[str] | None = None) -> None:
    """``SWEEP_FOLDER OUT.png [BASE FATIGUED]``: print the tables, draw the figure."""
    from analysis.figures import figure_png

    args = sys.argv[1:] if argv is None else argv
    if len(args) not in (2, 4):
        raise SystemExit(
            "usage: python -m study.studies.participant_sweep SWEEP_FOLDER OUT.png [BASE FATIGUED]"
        )
    folder, out = Path(args[0]), Path(args[1])
    plan = StudiesPlan.from_dict(json.loads((folder / "plan.json").read_text()))
    hypotheses, effort = point_rows(folder)
    pd.set_option("display.width", 200)
    print(hypotheses.to_string(index=False))
    print(effort.to_string(index=False))
    title = (
        f"{Path(plan.source).name}, {plan.n_max} participants, 1 study per variant "
        f"(seed {plan.seed}, common random numbers)"
    )
    out.write_bytes(figure_png(variants_figure(hypotheses, effort, title), dpi=110))
    if len(args) == 4:
        base, other = (study_folder(folder, int(a), 0) for a in args[2:])
        course = session_course(base, other)
        print(course_table(course).to_string(index=False))
        for (phase, condition), part in course.groupby(["phase", "condition"], sort=False):
            print(
                f"{phase}/{condition}: duration ratio {part['ratio'].mean():.3f}, "
                f"effort {part['effort_base'].mean():.3f} -> {part['effort_other'].mean():.3f}"
            )


if __name__ == "__main__":
    main()
