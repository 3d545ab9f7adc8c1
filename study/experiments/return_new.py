"""Return on a new task: round 1 of the learn phase, the learned assistant against No Assist.

A cut-down form of ``protocols/paper.yaml``: the known-task
demonstrations, the known phase with the learned assistant only (is there
still help on seen tasks?), and the first round of the learn phase (cup and
drawer, three trials each, the model fit on the notepad and tape data only),
the learned assistant against No Assist. A *variant* is a set of
:class:`assist.sari.SariConfig` overrides (``train={"sari": ...}`` of
:func:`study.run.runner.run`); :data:`VARIANTS` names the ones of the tuning log.

Measured per variant (participant means; CIs are t intervals over participants):

- ``learn_ratio``: round-1 learn effort of the assistant over No Assist's (the
  bar for returning control: at most 1.1), ``learn_success``, ``learn_beta``;
- ``known_ratio``: effort on the known tasks over the demonstrations' (help on
  seen tasks: well below 1), ``known_success``, ``known_beta``.

Run it on tuning run seeds only (20-29): ``python -m study.experiments.return_new
VARIANT --seed 20 --participants 6 --out /tmp/runs``; the report seeds are 1-3.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

GATE_OFF: dict[str, Any] = {"arbitration": {"agreement_window": 0}, "confidence_window": 0}
"""The paper's rule alone, per step: beta from the discriminator's confidence, no gate."""

VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "shipped": {"arbitration": {"agreement_window": 25}, "confidence_window": 0},
    "gate_off": GATE_OFF,
    "dep_other": {**GATE_OFF, "departures": 1.0, "departure_mode": "other"},
    "dep_random": {**GATE_OFF, "departures": 1.0, "departure_mode": "random"},
    "rollouts": {**GATE_OFF, "rollouts": 1.0},
    "window": {**GATE_OFF, "confidence_window": 25},
    "window_dep": {**GATE_OFF, "confidence_window": 25, "departures": 1.0},
    "rollouts_dep": {**GATE_OFF, "rollouts": 1.0, "departures": 1.0},
    # the authors' choices, each alone and combined, gate off
    "labels_off": {**GATE_OFF, "state_noise": 0.0},
    "positions": {**GATE_OFF, "disc_input": "positions"},
    "start2s": {**GATE_OFF, "arbitration": {"agreement_window": 0, "start_delay": 2.0}},
    "neg_home": {**GATE_OFF, "neg_home": True},
    "authors_all": {
        **GATE_OFF,
        "state_noise": 0.0,
        "disc_input": "positions",
        "neg_home": True,
        "arbitration": {"agreement_window": 0, "start_delay": 2.0},
    },
    # what the probe points to: the positions discriminator with sari's corrective labels,
    # plus one of the authors' ways of keeping beta down near home
    "pos_start": {
        **GATE_OFF,
        "disc_input": "positions",
        "arbitration": {"agreement_window": 0, "start_delay": 2.0},
    },
    "pos_home": {**GATE_OFF, "disc_input": "positions", "neg_home": True},
    "pos_gate": {"disc_input": "positions", "arbitration": {"agreement_window": 25}},
    "history_all": {
        **GATE_OFF,
        "state_noise": 0.0,
        "neg_home": True,
        "arbitration": {"agreement_window": 0, "start_delay": 2.0},
    },
}
"""Named variants of the tuning log (SariConfig overrides, explicit about the gate and the
window so that they mean the same whatever the defaults; ``shipped`` is the default, kept
after the tuning log's comparison (docs/ablation.md); ``window`` was the default at DISC-READY)."""

PAPER = Path(__file__).resolve().parents[2] / "protocols" / "paper.yaml"


def cut_protocol(path: Path = PAPER, learn_trials: int = 3, known_trials: int = 2) -> Any:
    """The paper's protocol cut to the demonstrations, a known phase and learn round 1."""
    from study.protocol.loader import parse_protocol

    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    data.pop("analysis", None)
    data.pop("survey", None)
    data["study"] = "return_new"
    phases = {p["name"]: p for p in data["phases"]}
    known = dict(phases["known"], conditions=["sari"], trials_per_task=known_trials)
    known.pop("known_goals", None)
    learn = dict(phases["learn"], trials_per_task=learn_trials, retrain_every=learn_trials)
    data["phases"] = [phases["known_demos"], known, learn]
    return parse_protocol(data, source=f"{path} (cut for return_new)")


def _ci(values: np.ndarray) -> tuple[float, float, float]:
    """Mean and 95 % t interval of ``values``."""
    from scipy import stats

    values = values[np.isfinite(values)]
    if len(values) == 0:
        return math.nan, math.nan, math.nan
    mean = float(values.mean())
    if len(values) < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / math.sqrt(len(values)))
    return mean, mean - half, mean + half


def measure(run_dir: str | Path) -> dict[str, Any]:
    """The numbers of one run folder (see the module docstring)."""
    from analysis.load import load  # not ``analysis.load``: the submodule shadows the name

    trials = load(run_dir).trials
    trials = trials[trials["included"]]
    out: dict[str, Any] = {}
    for name, phase, base_phase in (("learn", "learn", "learn"), ("known", "known", "known_demos")):
        mine = trials[(trials["phase"] == phase) & (trials["condition"] == "sari")]
        base = trials[(trials["phase"] == base_phase) & (trials["condition"] == "noassist")]
        a = mine.groupby("participant")["effort"].mean()
        b = base.groupby("participant")["effort"].mean().reindex(a.index)
        ratio = (a / b).to_numpy(dtype=float)
        mean, lo, hi = _ci(ratio)
        out[f"{name}_ratio"] = {"mean": mean, "lo": lo, "hi": hi}
        out[f"{name}_ratio_of_means"] = float(a.mean() / b.mean())
        out[f"{name}_effort"] = float(a.mean())
        out[f"{name}_noassist_effort"] = float(b.mean())
        out[f"{name}_success"] = float(mine["success"].astype(float).mean())
        out[f"{name}_beta"] = float(mine["mean_beta"].astype(float).mean())
        per_task = {}
        for task, rows in mine.groupby("task"):
            ta = rows.groupby("participant")["effort"].mean()
            tb = base[base["task"] == task].groupby("participant")["effort"].mean()
            t_mean, t_lo, t_hi = _ci((ta / tb.reindex(ta.index)).to_numpy(dtype=float))
            per_task[str(task)] = {
                "success": float(rows["success"].astype(float).mean()),
                "effort": float(rows["effort"].mean()),
                "beta": float(rows["mean_beta"].astype(float).mean()),
                "ratio": {"mean": t_mean, "lo": t_lo, "hi": t_hi},
            }
        out[f"{name}_tasks"] = per_task
    out["participants"] = int(trials["participant"].nunique())
    return out


def return_new(
    variant: str | dict[str, Any], out: str | Path, participants: int, seed: int, workers: int = 1
) -> dict[str, Any]:
    """Run the cut-down protocol with a variant's overrides and measure it.

    Args:
        variant: A name of :data:`VARIANTS` or the overrides themselves.
        out: A new run folder.
        participants: Simulated participants.
        seed: Run seed (tuning: 20-29).
        workers: Parallel participants.
    """
    from study.run.runner import run

    overrides = VARIANTS[variant] if isinstance(variant, str) else variant
    folder = run(
        cut_protocol(),
        out,
        participants=participants,
        seed=seed,
        workers=workers,
        train={"sari": overrides},
        progress=False,
    )
    result = measure(folder)
    result["variant"] = variant if isinstance(variant, str) else "custom"
    result["overrides"] = overrides
    result["seed"] = seed
    return result


def main() -> None:
    """Command line: run one variant and print its numbers as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variant", choices=sorted(VARIANTS))
    parser.add_argument("--out", required=True, help="folder the run folder goes into")
    parser.add_argument("--participants", type=int, default=6)
    parser.add_argument("--seed", type=int, default=20)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    if args.seed in (1, 2, 3):
        parser.error("run seeds 1-3 are the held-out report seeds; tune on 20-29")
    folder = Path(args.out) / f"{args.variant}-s{args.seed}-p{args.participants}"
    result = return_new(args.variant, folder, args.participants, args.seed, args.workers)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
