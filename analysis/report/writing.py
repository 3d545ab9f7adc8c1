"""Writing the report of a run (``sari report RUN_DIR``) into ``RUN_DIR/report/``.

Only the report folder is written, each file atomically (temp file, then
rename); the recordings are only read.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from analysis.errors import AnalysisError
from analysis.layout import META, MODELS, PARTS, STEPS, TRIALS
from analysis.load import Run, load
from analysis.plan import AnalysisPlan
from analysis.report.document import statistics, stats_document
from analysis.report.page import render_html

SCHEMA_PATH = Path(__file__).parents[1] / "report_schema.json"
"""JSON Schema of ``stats.json``."""

REPORT_DIR = "report"
"""Folder of the report inside the run folder."""

_PROTECTED = (STEPS, MODELS, PARTS)

FILE_MODE = 0o644
"""Mode of the written report files: readable by everyone who can reach the folder
(the temp file ``mkstemp`` makes is owner-only, 0600)."""


class ReportError(AnalysisError):
    """The report cannot be written (a bad output folder...)."""


def _atomic_write_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fchmod(handle.fileno(), FILE_MODE)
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


def write_report(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    plan: AnalysisPlan | str | Path | None = None,
    twins: str | Path | None = None,
) -> Path:
    """Write ``index.html`` and ``stats.json`` of a run (``sari report RUN_DIR``).

    Args:
        run_dir: The run folder.
        out_dir: Folder of the report (default ``RUN_DIR/report``); must not be
            the run folder or one of its recording folders.
        plan: Another analysis plan than the registered one, or a YAML file of one
            (``sari report --plan``); the report marks it as a deviation.
        twins: A run of the participants' calibrated twins (``sari report --twins``):
            adds the agreement section (:mod:`analysis.report.twins`) and ``twins.csv``.

    Returns:
        The path of ``index.html``.

    Raises:
        analysis.load.RunFolderError: If the run folder cannot be read.
        ReportError: If ``out_dir`` is the run folder or inside its recordings.
        analysis.plan.PlanError: If the plan is invalid.
    """
    run = load(run_dir)
    out = _report_folder(run, out_dir)
    stats = statistics(run, plan)
    document = stats_document(run, stats)
    extra = ""
    if twins is not None:
        from analysis.report.twins import agreement_section, agreement_table

        twin_run = load(twins)
        extra = agreement_section(run, twin_run)
        agreement_table(run, twin_run).to_csv(out / "twins.csv", index=False)
    page = render_html(run, stats, extra)
    _atomic_write_text(out / "stats.json", json.dumps(document, indent=2, allow_nan=False) + "\n")
    index = out / "index.html"
    _atomic_write_text(index, page)
    return index


def load_schema() -> dict[str, Any]:
    """The JSON Schema of ``stats.json``."""
    schema: dict[str, Any] = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    return schema
