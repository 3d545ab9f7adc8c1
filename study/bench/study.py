"""``sari bench study``: wall time of the paper protocol on one and on two workers."""

from __future__ import annotations

import os
import time

from analysis.schema import WALL_COLUMNS
from study.bench.machine import machine


def bench_study(
    participants: int = 4,
    seed: int = 1,
    protocol: str | os.PathLike[str] | None = None,
    backend: str = "process",
) -> dict[str, object]:
    """Wall time of the paper protocol with ``participants`` simulated people on 1 and 2 workers.

    Both runs go to temporary folders and must record the same trials (apart
    from the ``wall_*`` columns); the check is part of the result.
    """
    import tempfile
    from pathlib import Path

    import pandas as pd

    from study.run.runner import run

    path = (
        Path(protocol) if protocol else Path(__file__).resolve().parents[2] / "protocols/paper.yaml"
    )
    seconds: dict[int, float] = {}
    tables: dict[int, pd.DataFrame] = {}
    with tempfile.TemporaryDirectory(prefix="sari-bench-") as tmp:
        for workers in (1, 2):
            t0 = time.perf_counter()
            folder = run(
                path,
                Path(tmp) / f"w{workers}",
                participants,
                workers,
                seed,
                backend=backend,
                progress=False,
            )
            seconds[workers] = time.perf_counter() - t0
            trials = pd.read_parquet(folder / "trials.parquet")
            tables[workers] = trials.drop(columns=list(WALL_COLUMNS), errors="ignore")
    same = tables[1].equals(tables[2])
    return {
        "participants": participants,
        "trials": int(len(tables[1])),
        "backend": backend,
        "seconds_1": round(seconds[1], 1),
        "seconds_2": round(seconds[2], 1),
        "speedup": round(seconds[1] / seconds[2], 2),
        "same_trials": same,
        **machine(),
    }
