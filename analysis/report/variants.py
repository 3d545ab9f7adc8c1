"""The report's "Assistant variants" section: every variant's verdicts, effort and round-1 bar.

A run whose protocol has an ``assistants:`` section (assistant variants as
conditions) gets this section. Hypotheses are grouped into *families* by name:
``H1``, ``H2``, ``H3`` are the shipped assistant's, ``H1_nogate``, ``H2_nogate``...
one variant's (the part after the first ``_`` names the family). Per family:

- the verdict of each of its hypotheses;
- the return bar on the learning hypothesis' phase: round-1 effort of the
  family's learning condition over No Assist's, a ratio of participant means
  with a 95 % percentile bootstrap interval over participants (seeded with the
  run seed), and round-1 success over the trials with a 95 % Wilson interval
  (trials of one participant are not independent: read it as descriptive);
  the bar is met when the ratio's estimate is at most the plan's
  ``return_bar.ratio`` and the success rate at least its ``return_bar.success``
  (:class:`~analysis.plan.model.ReturnBar`).

A second table gives every condition's mean effort per phase (the learning
phase per round, No Assist's too) with its 95 % Student-t interval over participant means, and
a figure (:func:`analysis.figures.variants_figure`) the effort per round.
Conditions are named by the variant's ``label`` (else its name).
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from analysis.errors import AnalysisError
from analysis.figures import figure_png, label, mean_ci, round_means, variants_figure
from analysis.hypotheses import HypothesisResult
from analysis.load import Run
from analysis.plan import AnalysisPlan, HypothesisPlan, LearningRule, ReturnBar, Rounds

_COLUMNS = ("participant", "phase", "condition", "repetition", "effort", "success")
"""Trial columns the section reads."""

_BOOTSTRAP = 2000
"""Bootstrap resamples of the round-1 ratio."""


def labels_of(protocol: Mapping[str, Any]) -> dict[str, str]:
    """Name in words of every condition of a resolved protocol (variants: label, else name)."""
    out: dict[str, str] = {}
    for phase in protocol.get("phases", []):
        for condition in phase.get("conditions", []):
            out[str(condition)] = label(str(condition))
    for name, variant in (protocol.get("assistants") or {}).items():
        out[str(name)] = str(variant.get("label") or name)
    return out


def families(plan: AnalysisPlan) -> dict[str, dict[str, HypothesisPlan]]:
    """Hypotheses by family (``""``: the shipped assistant's) and base name (``H1``...)."""
    out: dict[str, dict[str, HypothesisPlan]] = {}
    for h in plan.hypotheses:
        if h.rule == "likert":
            continue
        base, _, family = h.name.partition("_")
        out.setdefault(family, {})[base] = h
    return out


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The 95 % Wilson score interval of a proportion (NaN for ``n = 0``)."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def ratio_ci(
    new: pd.Series, reference: pd.Series, seed: int, level: float = 0.95
) -> tuple[float, float, float, int]:
    """Ratio of means of paired participant values, its percentile bootstrap interval, n.

    Args:
        new: Per-participant values of the numerator (indexed by participant).
        reference: Per-participant values of the denominator.
        seed: Seed of the resampling.
        level: Confidence level.

    Returns:
        ``(ratio, low, high, n)`` over the participants with both values; NaN
        where there are too few (no interval below 2 participants).
    """
    both = pd.concat([new.rename("a"), reference.rename("b")], axis=1).dropna()
    n = len(both)
    if n == 0 or float(both["b"].mean()) <= 0:
        return math.nan, math.nan, math.nan, n
    a, b = both["a"].to_numpy(), both["b"].to_numpy()
    ratio = float(a.mean() / b.mean())
    if n < 2:
        return ratio, math.nan, math.nan, n
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, n, size=(_BOOTSTRAP, n))
    ratios = a[picks].mean(axis=1) / b[picks].mean(axis=1)
    tail = (1 - level) / 2 * 100
    low, high = np.percentile(ratios[np.isfinite(ratios)], [tail, 100 - tail])
    return ratio, float(low), float(high), n


def _round1(run: Run, h: HypothesisPlan, bar: ReturnBar) -> dict[str, Any]:
    trials = run.trials
    phase, na_phase = h.phase, h.noassist_phase or h.phase
    size = h.decided_by(LearningRule).rounds.size
    firsts = round_means(trials, phase, h.new, size)
    first = firsts[firsts["round"] == 1].set_index("participant")["effort"]
    na = trials[(trials["phase"] == na_phase) & (trials["condition"].astype(str) == h.noassist)]
    na_means = na.groupby(na["participant"].astype(str))["effort"].mean()
    ratio, low, high, n = ratio_ci(first, na_means, run.seed or 0)
    rows = trials[(trials["phase"] == phase) & (trials["condition"].astype(str) == h.new)]
    rows = rows[rows["repetition"].astype(int) < size]
    ok = pd.to_numeric(rows["success"], errors="coerce").dropna()
    wins, total = int(ok.sum()), len(ok)
    s_low, s_high = wilson(wins, total)
    rate = wins / total if total else math.nan
    return {
        "ratio": ratio,
        "ratio_low": low,
        "ratio_high": high,
        "n": n,
        "success": rate,
        "success_low": s_low,
        "success_high": s_high,
        "success_trials": total,
        "bar_met": bool(ratio <= bar.ratio and rate >= bar.success),
    }


def variants_record(run: Run, plan: AnalysisPlan, results: Sequence[HypothesisResult]) -> Any:
    """The section as data (for ``stats.json``); None when the run has no variants.

    Returns:
        ``{"bar": {...}, "families": [{family, label, condition, verdicts,
        round1}], "effort": [{condition, label, phase, round, mean, low, high, n}]}``.

    Raises:
        AnalysisError: If the trials table lacks a column the section reads.
    """
    if not run.protocol.get("assistants"):
        return None
    missing = sorted(set(_COLUMNS) - set(run.trials.columns))
    if missing:
        raise AnalysisError(f"the trials table lacks columns {missing}")
    names = labels_of(run.protocol)
    verdict = {str(r.hypothesis): str(r.verdict) for r in results}
    rows = []
    for family, members in families(plan).items():
        learning = next((h for h in members.values() if h.rule == "learning"), None)
        subject = learning or next(iter(members.values()))
        rows.append(
            {
                "family": family or "shipped",
                "condition": subject.new,
                "label": names.get(subject.new, subject.new),
                "verdicts": {base: verdict.get(h.name, "–") for base, h in members.items()},
                "round1": _round1(run, learning, plan.return_bar) if learning is not None else None,
            }
        )
    learning_phases = {
        h.phase: h for m in families(plan).values() for h in m.values() if h.rule == "learning"
    }
    return {
        "bar": {"ratio": plan.return_bar.ratio, "success": plan.return_bar.success},
        "families": rows,
        "effort": _effort_rows(run, names, learning_phases),
    }


def _effort_rows(
    run: Run, names: Mapping[str, str], learning: Mapping[str, HypothesisPlan]
) -> list[dict[str, Any]]:
    trials = run.trials
    out = []
    for phase in run.phases:
        in_phase = trials[trials["phase"] == phase]
        seen = list(dict.fromkeys(in_phase["condition"].astype(str)))
        listed = [c for c in names if c in seen]  # the protocol's order
        for condition in listed + [c for c in seen if c not in listed]:
            h = learning.get(phase)
            size = h.decided_by(LearningRule).rounds.size if h is not None else 0
            means = round_means(trials, phase, condition, size or 10**9)
            rounds = sorted(means["round"].unique()) if size else [1]
            for r in rounds:
                mean, half = mean_ci(means.loc[means["round"] == r, "effort"].to_numpy())
                out.append(
                    {
                        "condition": condition,
                        "label": names.get(condition, condition),
                        "phase": phase,
                        "round": int(r) if size else None,
                        "mean": mean,
                        "low": mean - half,
                        "high": mean + half,
                        "n": int((means["round"] == r).sum()),
                    }
                )
    return out


def _ci_text(mean: float, low: float, high: float, fmt: str = "{:.2f}") -> str:
    if not math.isfinite(mean):
        return "–"
    if not (math.isfinite(low) and math.isfinite(high)):
        return fmt.format(mean)
    return f"{fmt.format(mean)} [{fmt.format(low)}, {fmt.format(high)}]"


def _html_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"


def _families_table(record: Mapping[str, Any]) -> str:
    bases = list(dict.fromkeys(b for f in record["families"] for b in f["verdicts"]))
    head = ["assistant", "condition", *bases, "round-1 effort / noassist [95 % CI]"]
    head += ["round-1 success [95 % CI]", "bar met"]
    rows = []
    for f in record["families"]:
        r1 = f["round1"] or {}
        ratio = _ci_text(
            r1.get("ratio", math.nan), r1.get("ratio_low", math.nan), r1.get("ratio_high", math.nan)
        )
        success = _ci_text(
            r1.get("success", math.nan),
            r1.get("success_low", math.nan),
            r1.get("success_high", math.nan),
            "{:.0%}",
        )
        if r1:
            ratio += f" (n = {r1['n']})"
            success += f" ({r1['success_trials']} trials)"
        met = "–" if not r1 else ("yes" if r1["bar_met"] else "no")
        verdicts = [f["verdicts"].get(b, "–") for b in bases]
        rows.append([f["label"], f["condition"], *verdicts, ratio, success, met])
    return _html_table(head, rows)


def _effort_table(record: Mapping[str, Any]) -> str:
    columns: list[tuple[str, int | None]] = list(
        dict.fromkeys((e["phase"], e["round"]) for e in record["effort"])
    )
    cells: dict[str, dict[tuple[str, int | None], str]] = {}
    order: dict[str, str] = {}
    for e in record["effort"]:
        order.setdefault(e["condition"], e["label"])
        cells.setdefault(e["condition"], {})[e["phase"], e["round"]] = _ci_text(
            e["mean"], e["low"], e["high"]
        )
    head = ["condition"] + [p if r is None else f"{p} r{r}" for p, r in columns]
    rows = [[order[c], *(cells[c].get(k, "") for k in columns)] for c in order]
    return _html_table(head, rows)


def variants_html(run: Run, plan: AnalysisPlan, results: Sequence[HypothesisResult]) -> str:
    """The "Assistant variants" section of the report page ("" for a run without variants)."""
    try:
        record = variants_record(run, plan, results)
    except AnalysisError as exc:
        return (
            '<h2 id="variants">Assistant variants</h2>'
            f'<p class="missing">Not computed: {html.escape(str(exc))}</p>'
        )
    if record is None:
        return ""
    spec = "".join(
        f"<li><b>{html.escape(str(name))}</b> ({html.escape(str(v.get('label') or name))}): "
        f"kind {html.escape(str(v.get('kind')))}"
        + (f", scope {html.escape(str(v['scope']))}" if v.get("scope") else "")
        + f", overrides <code>{html.escape(str(v.get('config') or {}))}</code></li>"
        for name, v in run.protocol["assistants"].items()
    )
    learning = next(
        (h for m in families(plan).values() for h in m.values() if h.rule == "learning"), None
    )
    rounds = learning.decided_by(LearningRule).rounds if learning else Rounds()
    try:
        fig = variants_figure(
            run,
            phase=learning.phase if learning else "learn",
            round_size=rounds.size,
            n_rounds=rounds.count,
            labels=labels_of(run.protocol),
        )
        data = figure_png(fig, 110)
        img = (
            f'<figure><img src="data:image/png;base64,{base64.b64encode(data).decode()}" '
            'alt="effort per round and assistant"><figcaption>Effort per retraining round of '
            "every assistant (mean over participants, 95 % CI); noassist dashed, its CI "
            "shaded.</figcaption></figure>"
        )
    except AnalysisError as exc:
        img = f'<p class="missing">Figure not drawn: {html.escape(str(exc))}</p>'
    return (
        '<h2 id="variants">Assistant variants</h2>'
        f"<p>The protocol's <code>assistants:</code> section:</p><ul>{spec}</ul>"
        f"<p>Verdicts of each assistant's hypotheses (H1-H3 with it in the role of Ours) "
        f"and the return bar on the first round of the new tasks: effort at most "
        f"{plan.return_bar.ratio:g} times noassist's and success at least "
        f"{plan.return_bar.success:.0%} (point "
        "estimates; ratio interval: percentile bootstrap over participants; success "
        "interval: Wilson, over trials).</p>"
        f"{_families_table(record)}"
        "<p>Mean effort per phase (the learning phase per round) with 95 % CI over "
        f"participant means:</p>{_effort_table(record)}{img}"
    )
