"""Run folders shared by the analysis tests: one real smoke run, tiny synthetic ones.

``smoke_run_folder(tmp_path_factory)`` records ``protocols/smoke.yaml`` (two
simulated participants, short training) once per test session, also under
pytest-xdist: the workers share ``getbasetemp().parent`` and a file lock, so
the first one records it and the others wait and reuse it. Tests must not write
into it (copy it first, see :func:`copy_run`).

``write_tiny_run(folder)`` writes a hand-made run folder (no simulation) whose
effort values can be computed by hand; ``write_study_run(folder)`` a synthetic
run of the paper's protocol (enough participants and repetitions for every
hypothesis test), with short made-up step tables.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import filelock
import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
SMOKE_PROTOCOL = ROOT / "protocols" / "smoke.yaml"
SMOKE_TRAIN = {"sari": {"steps": 300, "disc_steps": 150}, "dagger": {}}
SMOKE_NAME = "sari-smoke-run"


def _shared_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.getbasetemp()
    # Under xdist each worker has basetemp/popen-gwN; their parent is the session's.
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


def smoke_run_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's smoke run folder, recorded on first use (about 20 s)."""
    root = _shared_root(tmp_path_factory)
    folder = root / SMOKE_NAME
    with filelock.FileLock(str(root / f"{SMOKE_NAME}.lock")):
        if not (folder / "trials.parquet").is_file():
            from study.run.runner import run

            partial = root / f"{SMOKE_NAME}.partial"
            shutil.rmtree(partial, ignore_errors=True)
            shutil.rmtree(folder, ignore_errors=True)
            run(SMOKE_PROTOCOL, partial, participants=2, workers=1, seed=1, train=SMOKE_TRAIN)
            partial.rename(folder)
    return folder


def copy_run(source: Path, target: Path) -> Path:
    """A copy of a run folder's recordings (meta, tables, steps) in ``target``."""
    target.mkdir(parents=True)
    for name in ("meta.json", "trials.parquet", "survey.parquet", "journal.jsonl"):
        if (source / name).exists():
            shutil.copy2(source / name, target / name)
    shutil.copytree(source / "steps", target / "steps")
    return target


# ---------------------------------------------------------------- tiny synthetic run

TINY_DT = 0.5
TINY_META = {
    "format_version": 1,
    "created": "2026-01-01T00:00:00+00:00",
    "protocol_sha256": "0" * 64,
    "versions": {"python": "3.11", "sari": "0.1.0"},
    "seed": 7,
    "participants": 2,
    "protocol": {
        "study": "tiny",
        "version": "1",
        "phases": [
            {"name": "known", "conditions": ["bayes", "sari", "noassist"], "retrain_every": 0},
            {"name": "learn", "conditions": ["sari", "noassist"], "retrain_every": 1},
        ],
        "survey": {"scales": {"recognize": 1, "prefer": 1}, "low": 1, "high": 7},
    },
}

# (participant, phase, task, condition, repetition, success, duration_s, input_time_s)
# The assisted trials come first, so the runner's online effort of them is NaN.
TINY_TRIALS = [
    ("P1", "known", "notepad", "sari", 0, 1.0, 4.0, 1.0),
    ("P1", "known", "notepad", "bayes", 0, 1.0, 5.0, 2.0),
    ("P1", "known", "notepad", "noassist", 0, 1.0, 6.0, 5.0),
    ("P1", "known", "notepad", "noassist", 1, 1.0, 10.0, 8.0),
    ("P1", "known", "notepad", "noassist", 2, 0.0, 30.0, 29.0),  # failed: not in the reference
    ("P1", "learn", "cup", "sari", 0, 1.0, 5.0, 3.0),
    ("P1", "learn", "cup", "sari", 1, 1.0, 5.0, 2.0),
    ("P1", "learn", "cup", "noassist", 0, 1.0, 4.0, 3.5),
    ("P2", "known", "notepad", "sari", 0, 1.0, 3.0, 0.5),
    ("P2", "known", "notepad", "bayes", 0, 1.0, 3.0, 1.5),
    ("P2", "known", "notepad", "noassist", 0, 1.0, 4.0, 3.0),
    ("P2", "learn", "cup", "sari", 0, 1.0, 5.0, 4.0),
    ("P2", "learn", "cup", "sari", 1, 1.0, 4.0, 2.0),
    ("P2", "learn", "cup", "noassist", 0, 0.0, 9.0, 8.0),  # no successful No-Assist cup
]
"""The tiny run's trials; the recomputed efforts are in :data:`TINY_EFFORT`."""

TINY_EFFORT = [1.0 / 8, 2.0 / 8, 5.0 / 8, 8.0 / 8, 29.0 / 8, 3.0 / 4, 2.0 / 4, 3.5 / 4]
TINY_EFFORT += [0.5 / 4, 1.5 / 4, 3.0 / 4, np.nan, np.nan, np.nan]
"""Effort by hand: P1 notepad reference (6 + 10) / 2 = 8 s, P1 cup 4 s, P2 notepad 4 s."""


def tiny_steps(trials: pd.DataFrame, participant: str) -> pd.DataFrame:
    """Straight-line control steps of ``participant``'s trials, as the recorder writes them.

    A trial has ``duration_s / dt`` steps; the joystick is deflected in the first
    ``input_time_s / dt`` of them, so the metrics computed on read give back the
    trials' ``duration_s`` and ``input_time_s``.
    """
    frames = []
    for _, row in trials[trials["participant"] == participant].iterrows():
        dt = float(row["dt"])
        n = max(2, int(round(row["duration_s"] / dt)))
        n_input = min(n, int(round(row["input_time_s"] / dt)))
        s = np.linspace(0.0, 1.0, n)
        frame = pd.DataFrame(
            {
                "participant": participant,
                "trial_id": row["trial_id"],
                "trial": row["trial"],
                "t": dt * np.arange(1, n + 1),
                "beta": 0.0 if row["condition"] == "noassist" else s * 0.8,
                "filter_status": np.zeros(n, dtype=np.int8),
                "ee_x": 0.3 + s * (row["target_x"] - 0.3),
                "ee_y": s * row["target_y"],
                "ee_z": 0.3 + 0 * s,
            }
        )
        for i in range(7):
            frame[f"q_{i}"] = s * 0.1 * i
            frame[f"a_h_{i}"] = 0.0
            frame[f"a_r_{i}"] = 0.0
        for i in range(3):
            frame[f"u_h_{i}"] = np.where(np.arange(n) < n_input, 0.5, 0.0)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


DERIVED = ("input_time_s", "effort", "reference_time_s")
"""Columns the test tables carry to build the steps, which a recorder does not store."""


def write_trials(folder: Path, trials: pd.DataFrame, stored_metrics: bool = False) -> None:
    """Write ``trials.parquet`` and the step files of ``trials`` into ``folder``.

    Args:
        folder: The run folder.
        trials: The trials, with the ``input_time_s`` the steps realize.
        stored_metrics: Keep the derived columns (as an older recorder did).
    """
    (folder / "steps").mkdir(exist_ok=True)
    for participant in trials["participant"].unique():
        tiny_steps(trials, participant).to_parquet(
            folder / "steps" / f"{participant}.parquet", index=False
        )
    stored = trials if stored_metrics else trials.drop(columns=[*DERIVED], errors="ignore")
    stored.to_parquet(folder / "trials.parquet", index=False)


def tiny_trials() -> pd.DataFrame:
    """The trials table of the tiny run, with the input times its steps realize."""
    columns = [
        "participant",
        "phase",
        "task",
        "condition",
        "repetition",
        "success",
        "duration_s",
        "input_time_s",
    ]
    frame = pd.DataFrame(TINY_TRIALS, columns=columns)
    frame["trial"] = frame.groupby(["participant", "phase"]).cumcount()
    frame["trial_id"] = frame["phase"] + "-" + frame["trial"].map("{:03d}".format)
    frame["seed"] = np.arange(len(frame), dtype=np.int64)
    frame["dt"] = TINY_DT
    targets = {"notepad": (0.42, 0.30, 0.07), "cup": (0.24, -0.50, 0.15)}
    for axis, i in (("x", 0), ("y", 1), ("z", 2)):
        frame[f"target_{axis}"] = frame["task"].map(lambda task, i=i: targets[task][i])
    frame["attempt"] = 1  # a column the loader does not know: kept as it is
    return frame


def write_journal_header(folder: Path, meta: dict) -> None:
    """The journal a run starts with: its first line, the hashes of what it registered.

    The synthetic runs write their tables directly, not through the store's parts, so
    the journal holds that line only (as a run's does before its first trial).
    """
    from analysis.plan.identity import header_line

    line = header_line(meta, meta["protocol_sha256"])
    (folder / "journal.jsonl").write_text(json.dumps(line, separators=(",", ":")) + "\n")


def write_tiny_run(folder: Path, survey: bool = True, stored_metrics: bool = False) -> Path:
    """Write the tiny run into ``folder`` (created) and return it.

    With ``stored_metrics`` its trials table also holds made-up stored metrics
    (``input_time_s``, NaN ``effort`` and ``reference_time_s``), as an older
    recorder wrote them.
    """
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "meta.json").write_text(json.dumps(TINY_META, indent=2))
    write_journal_header(folder, TINY_META)
    trials = tiny_trials()
    write_trials(folder, trials.assign(effort=np.nan, reference_time_s=np.nan), stored_metrics)
    if survey:
        answers = pd.DataFrame(
            {
                "participant": ["P1", "P1", "P2", "P2"],
                "scale": ["recognize", "prefer", "recognize", "prefer"],
                "item": ["recognize_1", "prefer_1", "recognize_1", "prefer_1"],
                "value": [6.0, 4.0, 2.0, 7.0],
                "synthetic": [True, True, True, True],
            }
        )
        answers.to_parquet(folder / "survey.parquet", index=False)
    return folder


# ---------------------------------------------------------------- synthetic paper-sized study

STUDY_PHASES = [
    # name, tasks, conditions, repetitions, retrain_every
    ("known_demos", ("notepad", "tape"), ("noassist",), 3, 0),
    ("known", ("notepad", "tape"), ("bayes", "sari"), 3, 0),
    ("learn", ("cup", "drawer"), ("sari", "noassist"), 9, 3),
    ("revisit", ("notepad", "tape"), ("noassist", "sari_task", "sari_all"), 3, 0),
]
STUDY_DT = 0.05
_STUDY_EFFORT = {"noassist": 0.8, "bayes": 0.5, "sari": 0.3, "sari_task": 0.3, "sari_all": 0.28}
_TARGETS = {
    "notepad": (0.42, 0.30, 0.07),
    "tape": (0.62, 0.12, 0.11),
    "cup": (0.24, -0.50, 0.15),
    "drawer": (0.46, -0.33, 0.10),
}


def study_trials(participants: int = 6, seed: int = 0) -> pd.DataFrame:
    """Trials of a made-up paper study: assistance lowers effort, learning lowers it more."""
    rng = np.random.default_rng(seed)
    rows = []
    for p in range(participants):
        pid = f"S{p + 1:02d}"
        speed = rng.uniform(0.8, 1.2)
        for phase, tasks, conditions, reps, _ in STUDY_PHASES:
            k = 0
            for cond in conditions:
                for task in tasks:
                    for rep in range(reps):
                        duration = float(6.0 * speed + rng.normal(0, 0.3))
                        level = _STUDY_EFFORT[cond]
                        if phase == "learn" and cond == "sari":
                            level = 0.9 - 0.07 * rep
                        effort = max(0.02, level + rng.normal(0, 0.05))
                        if cond == "noassist":
                            input_time = effort * duration
                        else:
                            input_time = effort * 6.0 * speed
                        rows.append(
                            {
                                "participant": pid,
                                "trial_id": f"{phase}-{k:03d}",
                                "seed": int(rng.integers(2**62)),
                                "trial": k,
                                "task": task,
                                "outcome": "success",
                                "success": 1.0,
                                "dt": STUDY_DT,
                                "target_x": _TARGETS[task][0],
                                "target_y": _TARGETS[task][1],
                                "target_z": _TARGETS[task][2],
                                "duration_s": duration,
                                "phase": phase,
                                "condition": cond,
                                "repetition": rep,
                                "model_round": -1 if cond == "noassist" else rep // 3,
                                "input_time_s": input_time,
                            }
                        )
                        k += 1
    return pd.DataFrame(rows)


def write_study_run(folder: Path, participants: int = 6, seed: int = 0, plan: bool = False) -> Path:
    """Write a synthetic run of the paper's protocol into ``folder`` (created).

    With ``plan`` the protocol registers the default analysis plan with
    ``min_complete`` lowered to ``participants`` (and ``meta.json`` its sha256);
    without, the run is one recorded before plans existed.
    """
    folder.mkdir(parents=True, exist_ok=True)
    meta = json.loads(json.dumps(TINY_META))
    meta["participants"] = participants
    meta["seed"] = seed
    meta["protocol"] = {
        "study": "synthetic-paper",
        "version": "1",
        "phases": [
            {"name": n, "tasks": list(t), "conditions": list(c), "retrain_every": r}
            for n, t, c, _, r in STUDY_PHASES
        ],
        "survey": {
            "scales": {s: 3 for s in ("recognize", "replicate", "return", "improve", "prefer")},
            "low": 1,
            "high": 7,
            "synthetic": True,
        },
    }
    if plan:
        from dataclasses import replace

        from analysis.plan import AnalysisPlan, default_plan, plan_sha256, plan_to_mapping

        registered = AnalysisPlan(
            tuple(replace(h, min_complete=participants) for h in default_plan().hypotheses)
        )
        meta["protocol"]["analysis"] = plan_to_mapping(registered)
        meta["plan_sha256"] = plan_sha256(registered)
    (folder / "meta.json").write_text(json.dumps(meta, indent=2))
    write_journal_header(folder, meta)
    trials = study_trials(participants, seed)
    write_trials(folder, trials)
    rng = np.random.default_rng(seed + 1)
    answers = [
        {
            "participant": pid,
            "scale": scale,
            "item": f"{scale}_{i + 1}",
            "value": float(rng.integers(4, 8)),
            "synthetic": True,
        }
        for pid in trials["participant"].unique()
        for scale in meta["protocol"]["survey"]["scales"]
        for i in range(3)
    ]
    pd.DataFrame(answers).to_parquet(folder / "survey.parquet", index=False)
    return folder
