"""The report page of a run (``index.html``): one self-contained HTML document.

Run information, one section per hypothesis with its verdict in words, its
tests in APA style and its figure, further figures, the effort and power
tables, and a warning when the survey answers are synthetic. Figures are
embedded as PNG.
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.errors import AnalysisError
from analysis.export.tasks import replay_command
from analysis.figures import (
    SignificanceMark,
    beta_figure,
    effort_figure,
    figure_png,
    learning_curve_figure,
    likert_figure,
    phase_title,
    significance_marks,
    trajectory_figure,
)
from analysis.hypotheses import HypothesisResult
from analysis.load import Run
from analysis.report.counts import deviation_banner
from analysis.report.document import Statistics
from analysis.report.finished import finished_text
from analysis.report.names import conditions_text
from analysis.report.ties import ties_note
from analysis.report.variants import variants_html

HYPOTHESIS_PHASES: Mapping[str, tuple[str, ...]] = {
    "H1": ("known_demos", "known"),
    "H2": ("learn",),
    "H3": ("revisit",),
}
"""Phases of the paper's protocol whose trials each hypothesis is about (the last one
is the phase of a test that names none)."""

_DPI = 110


def _img(fig: Figure, alt: str) -> str:
    data = base64.b64encode(figure_png(fig, _DPI)).decode("ascii")
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'
        f"<figcaption>{html.escape(alt)}</figcaption></figure>"
    )


def _cell(value: Any) -> str:
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, float | np.floating):
        if not math.isfinite(float(value)):
            return "–"
        return f"{float(value):.3g}" if abs(float(value)) < 1e4 else f"{float(value):.0f}"
    if value is None or value is pd.NA:
        return "–"
    return html.escape(str(value))


def _table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str], cls: str = "") -> str:
    if not rows:
        return "<p><em>none</em></p>"
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{_cell(row.get(c))}</td>" for c in columns) + "</tr>" for row in rows
    )
    attr = f' class="{cls}"' if cls else ""
    return f"<table{attr}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _frame_table(frame: pd.DataFrame) -> str:
    rows = [{str(k): v for k, v in row.items()} for row in frame.to_dict(orient="records")]
    return _table(rows, [str(c) for c in frame.columns])


def _try_figure(make: Any, alt: str) -> str:
    try:
        return _img(make(), alt)
    except AnalysisError as exc:
        return f'<p class="missing">Figure not drawn: {html.escape(str(exc))}</p>'


def _base(name: str) -> str:
    """``H2`` of ``H2`` and of a variant's ``H2_nogate`` (see :mod:`analysis.report.variants`)."""
    return name.partition("_")[0]


def _marks(result: HypothesisResult, conditions: Iterable[str]) -> list[SignificanceMark]:
    phases = HYPOTHESIS_PHASES.get(_base(str(result.hypothesis)), ("",))
    return [
        (p or phases[-1], a, b, q) for p, a, b, q in significance_marks(result.tests, conditions)
    ]


def _hypothesis_figure(run: Run, result: HypothesisResult) -> str:
    name = str(result.hypothesis)
    phases = [p for p in HYPOTHESIS_PHASES.get(_base(name), ()) if p in run.phases]
    if name.lower() == "likert":
        return _try_figure(lambda: likert_figure(run), "Questionnaire answers per scale")
    if not phases:
        return ""
    where = phase_title(phases[-1])
    if _base(name) == "H2":
        return _try_figure(
            lambda: learning_curve_figure(run, phase=phases[-1]),
            f"{where}: human effort over the repetitions of each task (retraining marked)",
        )
    marks = _marks(result, run.conditions)
    return _try_figure(
        lambda: effort_figure(run, marks, phases=phases),
        f"{where}: human effort per condition (brackets: Holm-corrected tests)",
    )


_TEST_COLUMNS = ("test", "comparison", "report", "p_corrected", "effect_size", "n", "verdict")


_VERDICT_CLASS = {
    "supported": "yes",
    "not supported": "no",
    "not evaluable": "na",
    "not evidence": "na",
}


def _hypothesis_section(run: Run, result: HypothesisResult) -> str:
    verdict = str(result.verdict)
    rows = [t.to_dict() for t in result.tests]
    sensitivity = [t.to_dict() for t in result.sensitivity]
    reason = f" ({html.escape(result.reason)})" if result.reason else ""
    extra = (
        f"<p>Sensitivity analyses (do not decide):</p>{_table(sensitivity, _TEST_COLUMNS)}"
        if sensitivity
        else ""
    )
    margins = "".join(
        f"<li>{html.escape(str(t.to_dict()['extra'].get('sensitivity')))}</li>"
        for t in result.tests
        if t.to_dict()["extra"].get("sensitivity")
    )
    return (
        f'<section class="hypothesis" id="{html.escape(str(result.hypothesis))}">'
        f"<h2>{html.escape(str(result.hypothesis))}: {verdict}</h2>"
        f'<p class="claim"><strong>Claim and decision rule.</strong> '
        f"{html.escape(str(result.claim))}</p>"
        f'<p class="verdict {_VERDICT_CLASS.get(verdict, "na")}">Verdict: '
        f"<strong>{verdict}</strong>{reason}</p><p>{html.escape(str(result.summary))}</p>"
        f"{_table(rows, _TEST_COLUMNS, 'tests')}"
        f"{f'<ul>{margins}</ul>' if margins else ''}{extra}"
        f"{_hypothesis_figure(run, result)}</section>"
    )


def _plan_info(stats: Statistics) -> str:
    choice = stats.plan
    cls = "note" if choice.deviation or choice.registered_sha256 is None else "info-plan"
    return (
        f'<p class="{cls}"><strong>Analysis plan</strong> sha256 <code>{choice.sha256}</code>: '
        f"{html.escape(choice.note)}.</p>"
    )


def _run_info(run: Run) -> str:
    protocol = run.protocol
    trials = run.trials
    success = trials["success"].astype("boolean").fillna(False).astype(bool)
    rows = [
        ("run folder", str(run.folder.resolve())),
        ("study", f"{protocol.get('study', '?')} (version {protocol.get('version', '?')})"),
        ("protocol sha256", run.meta.get("protocol_sha256", "?")),
        ("seed", run.seed),
        ("participants", f"{len(run.participants)}: {', '.join(run.participants)}"),
        ("phases", ", ".join(run.phases)),
        ("conditions", conditions_text(run)),
        ("trials", f"{len(trials)} ({int(success.sum())} successful)"),
        ("created", run.meta.get("created", "?")),
        ("finished", finished_text(run)),
        ("training overrides", json.dumps(run.meta.get("train") or {})),
    ]
    versions = run.meta.get("versions") or {}
    rows.append(("versions", ", ".join(f"{k} {v}" for k, v in versions.items())))
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{_cell(v)}</td></tr>" for k, v in rows)
    return f'<table class="info">{body}</table>'


_TRIAL_COLUMNS = ("participant", "trial_id", "phase", "task", "condition", "outcome", "effort")


def _trials_section(run: Run) -> str:
    """Every trial that counts, each with the command that replays it (collapsed)."""
    rows = [
        {
            **{c: row.get(c) for c in _TRIAL_COLUMNS},
            "replay": replay_command(run.folder, str(row["participant"]), str(row["trial_id"])),
        }
        for row in run.trials.to_dict("records")
    ]
    table = _table(rows, [*_TRIAL_COLUMNS, "replay"], cls="trials")
    return (
        f"<details><summary>{len(rows)} trials; each one's <code>sari replay</code> "
        f"command shows it again</summary>{table}</details>"
    )


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ddd;padding:.25em .6em;text-align:left;vertical-align:top}
thead th{background:#f2f2f2}table.info th{background:#f7f7f7;width:12em}
.verdict.yes strong{color:#0072B2}.verdict.no strong{color:#D55E00}
.verdict.na strong{color:#777}
.note{background:#fff4e0;border-left:4px solid #E69F00;padding:.6em 1em}
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}.missing{color:#999;font-style:italic}
ul.summary li{margin:.2em 0}
"""

_SYNTHETIC_NOTE = (
    '<p class="note"><strong>Note:</strong> the survey answers of this run are '
    "<em>synthetic</em>: the simulated participants' responder drew them, no person "
    "gave them. The questionnaire figure and the Likert statistics test the pipeline, "
    "not the method.</p>"
)


def render_html(run: Run, stats: Statistics, extra: str = "") -> str:
    """The report page of a run.

    Args:
        run: The run.
        stats: Its statistics (:func:`statistics`).
        extra: HTML sections put before the trials (e.g. the twins' agreement).

    Returns:
        A self-contained HTML document.
    """
    title = f"sari study report: {run.protocol.get('study', run.name)} ({run.name})"
    summary = "".join(
        f'<li><a href="#{html.escape(str(r.hypothesis))}">{html.escape(str(r.hypothesis))}</a>: '
        f"{html.escape(str(r.verdict))} – {html.escape(str(r.claim))}</li>"
        for r in stats.results
    )
    note = _SYNTHETIC_NOTE if run.synthetic_survey else ""
    sections = "".join(_hypothesis_section(run, r) for r in stats.results)
    all_marks = [m for r in stats.results for m in _marks(r, run.conditions)]
    further = "".join(
        [
            _try_figure(lambda: effort_figure(run, all_marks), "Human effort in every phase"),
            _try_figure(lambda: beta_figure(run), "The robot's share of control over a trial"),
            _try_figure(lambda: trajectory_figure(run), "End-effector paths seen from above"),
        ]
    )
    if not any(str(r.hypothesis).lower() == "likert" for r in stats.results):
        further += _try_figure(lambda: likert_figure(run), "Questionnaire answers per scale")
    generated = datetime.now(UTC).isoformat(timespec="seconds")
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
        f"<h1>{html.escape(title)}</h1>{deviation_banner(stats.plan.deviations)}"
        f"<p>Generated {generated} by analysis.report.</p>"
        f"{note}{_plan_info(stats)}<h2>Run</h2>{_run_info(run)}"
        f'<h2>Hypotheses</h2><ul class="summary">{summary}</ul>{sections}'
        f"{variants_html(run, stats.plan.plan, stats.results)}"
        f"<h2>Further figures</h2>{further}"
        "<h2>Effort per phase and condition</h2>"
        "<p>Human effort: time with joystick input divided by the participant's mean "
        "successful noassist completion time of the task, over the whole run.</p>"
        f"{_frame_table(stats.effort)}{ties_note(run)}"
        "<h2>Success per phase and condition</h2><p>Kept trials, pooled over participants, "
        "with Wilson 95 % intervals.</p>"
        f"{_frame_table(stats.success)}"
        "<h2>Attempts per phase and condition</h2><p>Planned trials (per participant times "
        "the planned participants) against every recorded attempt: kept, redone (superseded "
        "by a later attempt of the same trial) and skipped.</p>"
        f"{_frame_table(stats.attempts)}"
        "<h2>Power</h2><p>Of each hypothesis' whole decision rule (every test, the "
        "correction, all must pass), by resampling the observed participants:</p>"
        f"{_frame_table(stats.rule_power)}<p>Of each single test (closed form):</p>"
        f"{_frame_table(stats.power)}"
        f"{extra}<h2>Trials</h2>{_trials_section(run)}"
        "</body></html>\n"
    )
