"""A cheap stand-in for a simulated study: verdicts drawn from its seed, nothing run.

:func:`fake_study` answers a :class:`~study.studies.StudyJob` at once with
verdicts that depend only on the study's seed and ``n`` (H1 supported with a
probability that grows with ``n``; H2 never supported), so the rounds of a plan
sized by its precision can be run, killed and resumed in a test in seconds. It
lives in a module of its own so that spawned workers can import it.
"""

from __future__ import annotations

import numpy as np

from study.studies import StudyJob, StudyResult

P_H1 = {3: 0.5, 4: 0.97}
"""P(H1 supported) at each n of the tiny plan."""


def fake_verdicts(seed: int, n: int) -> dict[str, str]:
    """The verdicts of the study with run seed ``seed`` analysed at ``n``."""
    draw = np.random.default_rng([seed, n]).random()
    return {
        "H1": "supported" if draw < P_H1.get(n, 0.5) else "not supported",
        "H2": "not evaluable",
    }


def fake_study(job: StudyJob) -> StudyResult:
    """The records of ``job`` (``participants`` notes the count the job would run)."""
    count = int(job.protocol["participants"]["simulated"]["count"])
    records = tuple(
        {
            "point": job.point,
            "study": job.study,
            "seed": job.seed,
            "n": n,
            "verdicts": fake_verdicts(job.seed, n),
            "participants": count,
        }
        for n in job.ns
    )
    return StudyResult(job.point, job.study, records)
