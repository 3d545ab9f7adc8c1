"""One simulated study: run (or resume) it into its folder, then analyse it at each n.

A :class:`StudyJob` is plain data that pickles (it crosses a process or Ray
boundary). :func:`run_study` runs it where it lands: a new study runs with
:func:`study.run.runner.run` (one process, torch and BLAS on one thread); a
study whose folder already holds a run (a killed one) continues with
:func:`study.run.runner.resume`, which runs only what its journal lacks. Then
the recording is loaded once (:func:`analysis.load.load`) and analysed with
the protocol's registered plan (:func:`analysis.hypotheses.evaluate`) on the
first ``n`` participants for each ``n`` asked for. The worker writes only its
study's run folder; the records go back to the driver, the journal's one writer.
"""

from __future__ import annotations

import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

RUNS = "runs"
"""Subfolder of the results folder holding one run folder per study."""


def study_folder(out: Path, point: int, study: int) -> Path:
    """The run folder of ``study`` of grid ``point`` in the results folder ``out``."""
    return Path(out) / RUNS / f"p{point:03d}" / f"s{study:04d}"


@dataclass(frozen=True)
class StudyJob:
    """One simulated study, as data that pickles.

    Attributes:
        protocol: The point's protocol as plain data, with ``max(ns)`` participants.
        point: The grid point.
        study: The study's index.
        seed: The study's run seed.
        ns: The participant numbers still to analyse.
        folder: The study's run folder.
        train: Learner config overrides.
    """

    protocol: dict[str, Any]
    point: int
    study: int
    seed: int
    ns: tuple[int, ...]
    folder: str
    train: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StudyResult:
    """What a study gives back: one record per n, or the error that stopped it.

    Attributes:
        point: The grid point.
        study: The study's index.
        records: One record per analysed n (see :mod:`analysis.power.simulated`).
        error: The traceback of a failure (then ``records`` is empty).
    """

    point: int
    study: int
    records: tuple[dict[str, Any], ...] = ()
    error: str | None = None


def analyse(folder: Path, protocol: Any, ns: tuple[int, ...]) -> list[dict[str, Any]]:
    """The verdicts of the run in ``folder`` on its first ``n`` participants, for each n.

    Args:
        folder: A finished run folder.
        protocol: Its :class:`~study.protocol.Protocol`.
        ns: Participant numbers, each at most the run's.

    Returns:
        One record per n, without ``point``, ``study`` and ``seed``.
    """
    from analysis.hypotheses import evaluate
    from analysis.load import load

    run = load(folder)
    plan = protocol.plan
    ids = protocol.participants.ids()
    records = []
    for n in ns:
        first = set(ids[:n])
        trials = run.trials[run.trials["participant"].isin(first)].reset_index(drop=True)
        survey = None
        if not run.survey.empty:
            survey = run.survey[run.survey["participant"].isin(first)].reset_index(drop=True)
        results = evaluate(trials, survey, plan=plan)
        records.append(
            {
                "n": int(n),
                "verdicts": {r.hypothesis: r.verdict for r in results},
                "reasons": {r.hypothesis: r.reason for r in results if r.reason},
            }
        )
    return records


def run_study(job: StudyJob) -> StudyResult:
    """Run (or resume) ``job``'s study and analyse it; a failure is returned, not raised."""
    from study.protocol import parse_protocol
    from study.run.runner import resume, run

    try:
        protocol = parse_protocol(job.protocol, f"study {job.study} of point {job.point}")
        folder = Path(job.folder)
        if (folder / "meta.json").is_file():
            resume(folder, progress=False)
        else:
            run(protocol, folder, seed=job.seed, train=job.train, progress=False)
        records = tuple(
            {"point": job.point, "study": job.study, "seed": job.seed, **record}
            for record in analyse(folder, protocol, job.ns)
        )
    except Exception:
        return StudyResult(job.point, job.study, error=traceback.format_exc())
    return StudyResult(job.point, job.study, records)
