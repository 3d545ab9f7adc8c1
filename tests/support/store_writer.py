"""Record a fixed plan of synthetic trials, checkpoints and surveys into a run folder.

Used by the kill test in test_store.py: ``python tests/support/store_writer.py RUN`` creates
the run, or opens it and records only what is missing (as ``sari resume`` would),
then finalizes. It prints ``ready`` once the store is open. Every record is built
from its own seed, so an interrupted and resumed run must end up equal to one
done in one go, apart from the ``wall_*`` columns.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from study.store import RunStore  # noqa: E402

PARTICIPANTS = ("P01", "P02", "P03", "P04")
TRIALS = 24
ROUND_EVERY = 6
SEED = 2024
META = {"protocol": {"study": "store-kill-test", "trials": TRIALS}, "seed": SEED}
SHA = hashlib.sha256(json.dumps(META, sort_keys=True).encode()).hexdigest()


def plan() -> Iterator[tuple[str, str, int]]:
    """The records in order: (kind, participant, trial index or round)."""
    for participant in PARTICIPANTS:
        for index in range(TRIALS):
            yield "trial", participant, index
            if (index + 1) % ROUND_EVERY == 0:
                yield "model", participant, (index + 1) // ROUND_EVERY
        yield "survey", participant, 0


def trial_seed(participant: str, index: int) -> int:
    """Seed of one trial, from the run seed and the participant (no global RNG)."""
    return SEED * 1000 + PARTICIPANTS.index(participant) * 100 + index


def trial_id(index: int) -> str:
    return f"t{index:03d}"


def trial(participant: str, index: int) -> tuple[pd.DataFrame, dict[str, object]]:
    """The steps and the row of one trial; only ``wall_*`` depends on the clock."""
    start = time.time()
    rng = np.random.default_rng(trial_seed(participant, index))
    n = int(rng.integers(300, 900))
    steps = pd.DataFrame(
        {
            "t": np.arange(1, n + 1) * 0.02,
            **{f"q_{i}": rng.normal(size=n) for i in range(7)},
            "beta": rng.uniform(size=n),
            "button": rng.uniform(size=n) < 0.1,
            "filter_status": rng.integers(0, 3, size=n).astype(np.int8),
        }
    )
    row: dict[str, object] = {
        "trial": index,
        "task": ("cup", "drawer", "shelf")[index % 3],
        "condition": "sari" if index % 2 else "noassist",
        "success": bool(rng.uniform() < 0.8),
        "duration_s": n * 0.02,
        "wall_start_s": start,
        "wall_duration_s": time.time() - start,
    }
    return steps, row


def model_bytes(participant: str, round: int) -> bytes:
    rng = np.random.default_rng([SEED, PARTICIPANTS.index(participant), round])
    return rng.normal(size=4096).tobytes()


def survey(participant: str) -> pd.DataFrame:
    rng = np.random.default_rng([SEED, PARTICIPANTS.index(participant), 99])
    return pd.DataFrame(
        {
            "scale": ["trust"] * 3 + ["effort"] * 2,
            "item": ["t1", "t2", "t3", "e1", "e2"],
            "value": rng.integers(1, 8, size=5),
            "synthetic": True,
        }
    )


def run(folder: Path) -> RunStore:
    """Create or resume the run in ``folder``, record what is missing, finalize."""
    if (folder / "meta.json").exists():
        store = RunStore.open(folder, expected_sha=SHA)
    else:
        store = RunStore.create(folder, META, SHA)
    print("ready", flush=True)
    for kind, participant, number in plan():
        if kind == "trial":
            if (participant, trial_id(number)) in store.done():
                continue
            steps, row = trial(participant, number)
            store.record_trial(
                participant, trial_id(number), trial_seed(participant, number), steps, row
            )
        elif kind == "model":
            if (participant, number) in store.models():
                continue
            path = store.model_path(participant, number)
            path.write_bytes(model_bytes(participant, number))
            path.with_suffix(".json").write_text(json.dumps({"round": number}))
            store.commit_model(participant, number)
        elif participant not in store.surveyed():
            store.record_survey(participant, survey(participant))
    store.finalize()
    return store


if __name__ == "__main__":
    run(Path(sys.argv[1]))
