"""Run (or resume) a tiny two-participant protocol: the subprocess of the runner kill test.

``python tests/support/runner_writer.py RUN [WORKERS]`` starts the run in ``RUN``, or
resumes it when ``RUN`` already holds one. The protocol and the shortened
training are those of ``tiny_protocol`` so the test can compare with a run
made in its own process.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from study.protocol import Protocol, load_protocol, with_overrides  # noqa: E402
from study.run.runner import resume, run  # noqa: E402

TRAIN = {"sari": {"steps": 20, "disc_steps": 5, "warm_steps": 5}}


def tiny_protocol(participants: int = 2) -> Protocol:
    """smoke.yaml cut down: demos of one known task, then one new task retrained every trial."""
    base = load_protocol(Path(__file__).resolve().parents[2] / "protocols" / "smoke.yaml")
    phases = [p.model_dump() for p in base.phases]
    demos = {**phases[0], "tasks": ["notepad"]}
    learn = {**phases[2], "tasks": ["cup"], "requires": ["known_demos"], "retrain_every": 1}
    # the smoke plan names phases this cut-down protocol lacks: no registered plan
    return with_overrides(
        base, phases=[demos, learn], analysis=None, **{"participants.simulated.count": participants}
    )


if __name__ == "__main__":
    folder = Path(sys.argv[1])
    workers = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    if (folder / "meta.json").is_file():
        resume(folder, workers=workers, progress=False)
    else:
        run(tiny_protocol(), folder, workers=workers, train=TRAIN, progress=False)
