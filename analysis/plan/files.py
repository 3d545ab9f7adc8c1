"""Reading a plan from a YAML file (``sari report RUN --plan other.yaml``)."""

from __future__ import annotations

from pathlib import Path

import yaml

from analysis.plan.hypothesis import AnalysisPlan
from analysis.plan.mapping import plan_from_mapping
from analysis.plan.model import PlanError


def load_plan_file(path: str | Path) -> AnalysisPlan:
    """The analysis plan of a YAML file: a protocol with an ``analysis:`` section, or the section.

    Args:
        path: A protocol file, a file whose top key is ``analysis``, or one whose
            top key is ``hypotheses``.

    Raises:
        PlanError: For a missing or unreadable file, invalid YAML, or an invalid
            plan (the message names the file and the key path).
    """
    source = str(path)
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PlanError(f"{source}: no such file") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise PlanError(f"{source}: cannot read the plan ({exc})") from None
    if isinstance(data, dict) and "analysis" in data:
        data = data["analysis"]
    elif not (isinstance(data, dict) and "hypotheses" in data):
        raise PlanError(f"{source}: expected an 'analysis:' section or a 'hypotheses:' mapping")
    try:
        return plan_from_mapping(data, source=source)
    except PlanError as err:
        where = ".".join(str(p) for p in ("analysis", *err.path))
        raise PlanError(f"{source}: {where}: {err.reason}") from None
