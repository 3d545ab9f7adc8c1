"""A tiny protocol for studies of studies, and the subprocess of their kill test.

``python tests/support/studies_writer.py OUT`` runs (or, when ``OUT`` holds it,
resumes) :func:`tiny_plan`'s power study into ``OUT`` with one worker.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from study.protocol import Protocol, load_protocol, with_overrides  # noqa: E402
from study.studies import StudiesPlan, execute, new_plan  # noqa: E402

TRAIN = {"sari": {"steps": 20, "disc_steps": 5, "warm_steps": 5}}


def tiny_studies_protocol() -> Protocol:
    """smoke.yaml cut down: demos of notepad, then Bayes vs. ours on it; H1 and Likert from 3."""
    base = load_protocol(Path(__file__).resolve().parents[2] / "protocols" / "smoke.yaml")
    phases = [p.model_dump() for p in base.phases]
    demos = {**phases[0], "tasks": ["notepad"]}
    known = {**phases[1], "tasks": ["notepad"], "known_goals": ["notepad", "tape"]}
    analysis: dict[str, Any] = dict(base.analysis or {})
    hypotheses = analysis["hypotheses"]
    small = {"n": 3, "reason": "the tests' tiny studies"}
    plan = {
        "hypotheses": {
            "H1": {**hypotheses["H1"], "min_complete": small},
            "Likert": {**hypotheses["Likert"], "min_complete": small},
        }
    }
    return with_overrides(base, phases=[demos, known], analysis=plan)


def tiny_plan(ns: tuple[int, ...] = (3, 4), studies: int = 2, seed: int = 5) -> StudiesPlan:
    """A power plan of the tiny protocol with short training."""
    return new_plan(
        "power", tiny_studies_protocol(), ns=ns, studies=studies, seed=seed, train=TRAIN
    )


if __name__ == "__main__":
    execute(tiny_plan(), Path(sys.argv[1]), progress=False)
