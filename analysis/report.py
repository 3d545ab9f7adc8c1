"""The HTML report and the statistics file of a run (``sari report RUN_DIR``).

:func:`write_report` loads a run, tests the study's hypotheses
(:func:`analysis.hypotheses.evaluate`), estimates their power
(:func:`analysis.power.power_analysis`) and writes, into ``RUN_DIR/report/``:

- ``stats.json``: run, seed, protocol sha256, every hypothesis with its tests,
  the per-condition effort table and the power table; it follows the JSON
  Schema ``analysis/report_schema.json`` (:data:`SCHEMA_PATH`). Numbers that
  are not finite are written as ``null``.
- ``index.html``: a single self-contained page (figures embedded as PNG):
  run information, one section per hypothesis with its verdict in words, its
  tests in APA style and its figure, further figures, the effort and power
  tables, and a warning when the survey answers are synthetic.

Only the report folder is written, each file atomically (temp file, then
rename); the recordings are only read.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.errors import AnalysisError
from analysis.hypotheses import HypothesisResult, effort_table, evaluate
from analysis.load import META, STEPS, TRIALS, Run, load
from analysis.power import power_analysis
from analysis.study_figures import (
    SignificanceMark,
    beta_figure,
    effort_figure,
    learning_curve_figure,
    likert_figure,
    phase_title,
    significance_marks,
    trajectory_figure,
)

SCHEMA_PATH = Path(__file__).with_name("report_schema.json")
"""JSON Schema of ``stats.json``."""

REPORT_DIR = "report"
"""Folder of the report inside the run folder."""

HYPOTHESIS_PHASES: Mapping[str, tuple[str, ...]] = {
    "H1": ("known_demos", "known"),
    "H2": ("learn",),
    "H3": ("revisit",),
}
"""Phases of the paper's protocol whose trials each hypothesis is about (the last one
is the phase of a test that names none)."""

_DPI = 110
_PROTECTED = (STEPS, "models", "parts")


class ReportError(AnalysisError):
    """The report cannot be written (a bad output folder...)."""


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


# ---------------------------------------------------------------- HTML parts


def figure_png(fig: Figure, dpi: int = _DPI) -> bytes:
    """``fig`` as PNG bytes; the figure is closed."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    return buffer.getvalue()


def _img(fig: Figure, alt: str) -> str:
    data = base64.b64encode(figure_png(fig)).decode("ascii")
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


def _marks(result: HypothesisResult, conditions: Iterable[str]) -> list[SignificanceMark]:
    phases = HYPOTHESIS_PHASES.get(str(result.hypothesis), ("",))
    return [
        (p or phases[-1], a, b, q) for p, a, b, q in significance_marks(result.tests, conditions)
    ]


def _hypothesis_figure(run: Run, result: HypothesisResult) -> str:
    name = str(result.hypothesis)
    phases = [p for p in HYPOTHESIS_PHASES.get(name, ()) if p in run.phases]
    if name.lower() == "likert":
        return _try_figure(lambda: likert_figure(run), "Questionnaire answers per scale")
    if not phases:
        return ""
    where = phase_title(phases[-1])
    if name == "H2":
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


def _hypothesis_section(run: Run, result: HypothesisResult) -> str:
    supported = bool(result.supported)
    verdict = "supported" if supported else "not supported"
    rows = [t.to_dict() for t in result.tests]
    return (
        f'<section class="hypothesis" id="{html.escape(str(result.hypothesis))}">'
        f"<h2>{html.escape(str(result.hypothesis))}: {verdict}</h2>"
        f'<p class="claim"><strong>Claim.</strong> {html.escape(str(result.claim))}</p>'
        f'<p class="verdict {"yes" if supported else "no"}">Verdict: <strong>{verdict}</strong>'
        f"</p><p>{html.escape(str(result.summary))}</p>"
        f"{_table(rows, _TEST_COLUMNS, 'tests')}"
        f"{_hypothesis_figure(run, result)}</section>"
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
        ("trials", f"{len(trials)} ({int(success.sum())} successful)"),
        ("created", run.meta.get("created", "?")),
        ("finished", run.meta.get("finished", "not recorded")),
        ("training overrides", json.dumps(run.meta.get("train") or {})),
    ]
    versions = run.meta.get("versions") or {}
    rows.append(("versions", ", ".join(f"{k} {v}" for k, v in versions.items())))
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{_cell(v)}</td></tr>" for k, v in rows)
    return f'<table class="info">{body}</table>'


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ddd;padding:.25em .6em;text-align:left;vertical-align:top}
thead th{background:#f2f2f2}table.info th{background:#f7f7f7;width:12em}
.verdict.yes strong{color:#0072B2}.verdict.no strong{color:#D55E00}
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


def render_html(run: Run, stats: Statistics) -> str:
    """The report page of a run.

    Args:
        run: The run.
        stats: Its statistics (:func:`statistics`).

    Returns:
        A self-contained HTML document.
    """
    title = f"sari study report: {run.protocol.get('study', run.name)} ({run.name})"
    summary = "".join(
        f'<li><a href="#{html.escape(str(r.hypothesis))}">{html.escape(str(r.hypothesis))}</a>: '
        f"{'supported' if r.supported else 'not supported'} – {html.escape(str(r.claim))}</li>"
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
        f"<h1>{html.escape(title)}</h1><p>Generated {generated} by analysis.report.</p>"
        f"{note}<h2>Run</h2>{_run_info(run)}"
        f'<h2>Hypotheses</h2><ul class="summary">{summary}</ul>{sections}'
        f"<h2>Further figures</h2>{further}"
        "<h2>Effort per phase and condition</h2>"
        "<p>Human effort: time with joystick input divided by the participant's mean "
        "successful No-Assist completion time of the task, over the whole run.</p>"
        f"{_frame_table(stats.effort)}"
        f"<h2>Power</h2>{_frame_table(stats.power)}"
        "</body></html>\n"
    )


# ---------------------------------------------------------------- writing


def _atomic_write_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _report_folder(run: Run, out_dir: str | Path | None) -> Path:
    folder = run.folder.resolve()
    out = (folder / REPORT_DIR) if out_dir is None else Path(out_dir).resolve()
    bad = out == folder or any(out == folder / p or folder / p in out.parents for p in _PROTECTED)
    if bad or (out / META).exists() or (out / TRIALS).exists():
        raise ReportError(
            f"refusing to write the report into {out}: it is a run folder or holds its "
            f"recordings (use a folder of its own, default {folder / REPORT_DIR})"
        )
    out.mkdir(parents=True, exist_ok=True)
    return out


def write_report(run_dir: str | Path, out_dir: str | Path | None = None) -> Path:
    """Write ``index.html`` and ``stats.json`` of a run (``sari report RUN_DIR``).

    Args:
        run_dir: The run folder.
        out_dir: Folder of the report (default ``RUN_DIR/report``); must not be
            the run folder or one of its recording folders.

    Returns:
        The path of ``index.html``.

    Raises:
        analysis.load.RunFolderError: If the run folder cannot be read.
        ReportError: If ``out_dir`` is the run folder or inside its recordings.
    """
    run = load(run_dir)
    out = _report_folder(run, out_dir)
    stats = statistics(run)
    document = stats_document(run, stats)
    page = render_html(run, stats)
    _atomic_write_text(out / "stats.json", json.dumps(document, indent=2, allow_nan=False) + "\n")
    index = out / "index.html"
    _atomic_write_text(index, page)
    return index


def load_schema() -> dict[str, Any]:
    """The JSON Schema of ``stats.json``."""
    schema: dict[str, Any] = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    return schema
