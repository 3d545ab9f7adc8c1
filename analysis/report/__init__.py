"""The HTML report and the statistics file of a run (``sari report RUN_DIR``).

:func:`write_report` loads a run, tests the study's hypotheses
(:func:`analysis.hypotheses.evaluate`), estimates their power
(:func:`analysis.power.power_analysis`) and writes, into ``RUN_DIR/report/``,
``stats.json`` (following :data:`SCHEMA_PATH`) and ``index.html``.

- :mod:`~analysis.report.document`: the statistics and ``stats.json``'s content.
- :mod:`~analysis.report.plan_choice`: the plan used (registered, other, default).
- :mod:`~analysis.report.page`: the HTML page.
- :mod:`~analysis.report.variants`: the "Assistant variants" section (a run with
  ``assistants:`` in its protocol).
- :mod:`~analysis.report.writing`: the report folder, atomic writes, the schema.
- :mod:`~analysis.report.twins`: the participants next to their calibrated twins.
"""

from __future__ import annotations

from analysis.figures import figure_png
from analysis.report.document import (
    Statistics,
    jsonable,
    power_document,
    power_table,
    statistics,
    stats_document,
)
from analysis.report.page import HYPOTHESIS_PHASES, render_html
from analysis.report.plan_choice import PlanChoice, choose_plan, registered_plan
from analysis.report.writing import (
    REPORT_DIR,
    SCHEMA_PATH,
    ReportError,
    load_schema,
    write_report,
)

__all__ = [
    "HYPOTHESIS_PHASES",
    "REPORT_DIR",
    "SCHEMA_PATH",
    "PlanChoice",
    "ReportError",
    "Statistics",
    "choose_plan",
    "figure_png",
    "jsonable",
    "load_schema",
    "power_document",
    "power_table",
    "registered_plan",
    "render_html",
    "statistics",
    "stats_document",
    "write_report",
]
