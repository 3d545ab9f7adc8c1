"""``sari bench study``: CPU time per participant of a protocol, and old against new settings.

Runs the protocol's simulated participants twice on the same run seed, once
with each training profile (:data:`study.run.learners.TRAINING_PROFILES`,
``paper`` and ``fast`` by default), each in a process of its own (its
participants one after the other, ``workers=1``) under a
:class:`~study.bench.cpu.CpuLedger`, and reports for each:

- per participant, CPU seconds (process time) split into training, simulation
  (with its physics share), recording and other;
- the verdict of every hypothesis of the protocol's plan;
- the mean effort of each phase and condition over participant means, with its
  95 % t confidence interval.

Side by side, it says whether the verdicts agree and whether each pair of
effort intervals overlaps: a faster setting must not change what the study
measures. With fewer participants than the plan's minimum the verdicts are
"not evaluable" for both; the efforts still compare.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from study.bench.machine import machine


def effort_cells(trials: Any) -> list[dict[str, object]]:
    """Mean effort of each phase and condition over participant means, with a 95 % t CI."""
    from scipy import stats

    rows: list[dict[str, object]] = []
    data = trials.dropna(subset=["effort"])
    means = data.groupby(["phase", "condition", "participant"], sort=False)["effort"].mean()
    for (phase, condition), values in means.groupby(level=[0, 1], sort=False):
        x = values.to_numpy(dtype=float)
        mean = float(np.mean(x))
        half = (
            float(stats.t.ppf(0.975, len(x) - 1) * np.std(x, ddof=1) / np.sqrt(len(x)))
            if len(x) > 1
            else float("nan")
        )
        rows.append(
            {
                "phase": str(phase),
                "condition": str(condition),
                "n": len(x),
                "mean": round(mean, 4),
                "ci": [round(mean - half, 4), round(mean + half, 4)],
            }
        )
    return rows


def _one(path: Path, out: Path, participants: int, seed: int, profile: str) -> dict[str, Any]:
    """Run one setting under the ledger; its CPU split, verdicts and efforts."""
    from analysis.hypotheses import evaluate
    from analysis.load import load
    from study.bench.cpu import CpuLedger
    from study.protocol import load_protocol
    from study.run.runner import run

    ledger = CpuLedger()
    with ledger.active():
        folder = run(path, out, participants, 1, seed, train={"profile": profile}, progress=False)
    loaded = load(folder)
    plan = load_protocol(path).plan
    results = evaluate(loaded.trials, loaded.survey, plan=plan)
    rows = ledger.per_participant()
    keys = ("total", "training", "simulation", "physics", "recording", "other")
    mean = {k: round(float(np.mean([r[k] for r in rows])), 2) for k in keys}
    sim, phys = mean["simulation"], mean["physics"]
    return {
        "profile": profile,
        "cpu_s_per_participant": mean,
        "control_over_physics": round((sim - phys) / phys, 3) if phys > 0 else None,
        "participants": rows,
        "verdicts": {r.hypothesis: r.verdict for r in results},
        "effort": effort_cells(loaded.trials),
    }


def _isolated(path: Path, out: Path, participants: int, seed: int, profile: str) -> dict[str, Any]:
    """:func:`_one` with one torch and one BLAS thread (a worker of its own, or this process)."""
    import torch
    from threadpoolctl import threadpool_limits

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with threadpool_limits(limits=1):
            return _one(path, out, participants, seed, profile)
    finally:
        torch.set_num_threads(before)


def _overlap(a: Sequence[float], b: Sequence[float]) -> bool | None:
    if any(not np.isfinite(v) for v in (*a, *b)):
        return None
    return bool(a[0] <= b[1] and b[0] <= a[1])


def compare(old: dict[str, Any], new: dict[str, Any]) -> dict[str, object]:
    """Verdicts and effort intervals of two settings, side by side."""
    new_cells = {(c["phase"], c["condition"]): c for c in new["effort"]}
    cells = []
    for c in old["effort"]:
        other = new_cells.get((c["phase"], c["condition"]))
        if other is None:
            continue
        cells.append(
            {
                "phase": c["phase"],
                "condition": c["condition"],
                "old": c["mean"],
                "old_ci": c["ci"],
                "new": other["mean"],
                "new_ci": other["ci"],
                "overlap": _overlap(c["ci"], other["ci"]),
            }
        )
    verdicts = {
        h: {"old": v, "new": new["verdicts"].get(h), "same": v == new["verdicts"].get(h)}
        for h, v in old["verdicts"].items()
    }
    return {
        "verdicts": verdicts,
        "effort": cells,
        "verdicts_agree": all(v["same"] for v in verdicts.values()),
        "efforts_agree": all(c["overlap"] is not False for c in cells),
    }


def bench_study(
    participants: int = 4,
    seed: int = 1,
    protocol: str | os.PathLike[str] | None = None,
    profiles: Sequence[str] = ("paper", "fast"),
    workers: int = 2,
) -> dict[str, object]:
    """``sari bench study``: each profile's CPU split, verdicts and efforts, and their agreement.

    Args:
        participants: Simulated participants per setting.
        seed: The run seed (the same for every setting).
        protocol: The protocol file (default: ``protocols/paper.yaml``).
        profiles: Training profiles to run (one or more); the first is the reference
            (old) of the comparisons and CPU ratios (none with one profile).
        workers: Run the profiles in this many spawned processes at once (1: one
            after the other in this process); each process measures its own CPU time.

    Returns:
        One entry per profile under ``settings``; each profile's control step over
        its physics (``control_over_physics``: the simulation's CPU minus the arm's
        ``apply``, over the ``apply``, in the same run) and CPU seconds per
        participant; the comparison of the first with each other under ``compare``,
        the CPU ratio and the machine.
    """
    import tempfile

    path = (
        Path(protocol) if protocol else Path(__file__).resolve().parents[2] / "protocols/paper.yaml"
    )
    with tempfile.TemporaryDirectory(prefix="sari-bench-") as tmp:
        if workers > 1 and len(profiles) > 1:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(min(workers, len(profiles)), mp_context=ctx) as pool:
                futures = {
                    p: pool.submit(_isolated, path, Path(tmp) / p, participants, seed, p)
                    for p in profiles
                }
                settings = {p: f.result() for p, f in futures.items()}
        else:
            settings = {p: _isolated(path, Path(tmp) / p, participants, seed, p) for p in profiles}
    ref = settings[profiles[0]]
    total = float(ref["cpu_s_per_participant"]["total"])
    return {
        "protocol": str(path),
        "participants": participants,
        "seed": seed,
        "settings": settings,
        "control_over_physics": {p: settings[p]["control_over_physics"] for p in profiles},
        "cpu_s_per_participant": {
            p: settings[p]["cpu_s_per_participant"]["total"] for p in profiles
        },
        "compare": {p: compare(ref, settings[p]) for p in profiles[1:]},
        "cpu_ratio": {
            p: round(float(settings[p]["cpu_s_per_participant"]["total"]) / total, 3)
            for p in profiles[1:]
        },
        **machine(),
    }
