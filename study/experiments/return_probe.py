"""Why control is or is not returned on a new task: a step-by-step probe of the learned assistant.

The learned assistant is fit on unassisted demonstrations of the known tasks
(notepad, tape). A scripted person who pushes throughout (never lets go to
watch) then heads for a new goal (cup or drawer) under shared control, and at
every control step the probe logs:

- ``dist_q`` / ``dist_hand``: the arm's distance from the nearest seen path,
  in joint space [rad] and at the hand [m] (point-to-polyline over every
  demonstration, :func:`path_distance`);
- ``confidence`` (C), the discriminator's ``logit`` and each input group's
  contribution: the logit minus the logit with that group replaced by its
  mean over the training positives (``contrib_<group>``);
- ``beta``; the robot's pull against the person: ``cos`` of a_R to a_H and
  ``oppose``, the length of a_R's component against a_H [rad/s];
- ``v_perp``: the length of the person's command across the nearest seen
  path (its tangent removed) [rad/s], and ``predicted``: the offset
  :func:`settled_offset` predicts for this step's beta and ``v_perp``.

The *corrective-label trap*: a decoder trained with corrective labels pulls the
arm back to the seen path with a gain k (``SariConfig.correction_gain``), so
under the blend the offset obeys ``d' = (1 - beta) v_perp - beta k d`` and
settles at ``d* = (1 - beta) v_perp / (beta k)``. With ``--beta`` the probe
holds beta fixed (the robot's proposal still the learned one) so that the
measured offset can be set against the formula; ``gain_probe`` measures the
decoder's own pull-back gain along the perpendicular.

``python -m study.experiments.return_probe VARIANT --seed 20 --out DIR``
(a variant of :data:`study.experiments.return_new.VARIANTS`); tuning seeds only.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from assist.authors.geometry import hand_position
from assist.base import Assistant
from assist.data import Interaction
from assist.sari import SariAssistant
from study.protocol.assistants import learner_config

KNOWN = ("notepad", "tape")
NEW = ("cup", "drawer")
FIELDS = ("t", "active", "confidence", "logit", "beta", "cos", "oppose", "dist_q", "dist_hand")


def settled_offset(beta: float, v_perp: float, gain: float) -> float:
    """Fixed point of ``d' = (1 - beta) v_perp - beta gain d``: ``(1 - beta) v_perp / (beta gain)``.

    Infinite when the robot takes no control or does not pull back (beta or gain 0).
    """
    if beta <= 0.0 or gain <= 0.0:
        return float("inf")
    return (1.0 - beta) * v_perp / (beta * gain)


def path_distance(points: np.ndarray, paths: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each point (N, D) from the nearest polyline, and that segment's unit tangent.

    Each path (T_i, D) is a polyline through its rows; a path of one row is a point.

    Returns:
        Distances (N,) and tangents (N, D) (zero where the nearest piece is a point).
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    a_list, d_list = [], []
    for path in paths:
        p = np.atleast_2d(np.asarray(path, dtype=float))
        if len(p) == 1:
            a_list.append(p)
            d_list.append(np.zeros_like(p))
        else:
            a_list.append(p[:-1])
            d_list.append(np.diff(p, axis=0))
    a, d = np.concatenate(a_list), np.concatenate(d_list)  # segments a + s d, s in [0, 1]
    length2 = np.einsum("ij,ij->i", d, d)
    best = np.full(len(pts), np.inf)
    tangent = np.zeros_like(pts)
    for start in range(0, len(pts), 256):  # in blocks: (block, segments, D) temporaries
        x = pts[start : start + 256]
        rel = x[:, None, :] - a[None, :, :]
        s = np.einsum("nsd,sd->ns", rel, d) / np.where(length2 > 0, length2, 1.0)
        s = np.clip(np.where(length2 > 0, s, 0.0), 0.0, 1.0)
        gap = rel - s[:, :, None] * d[None, :, :]
        dist = np.sqrt(np.einsum("nsd,nsd->ns", gap, gap))
        k = np.argmin(dist, axis=1)
        best[start : start + 256] = dist[np.arange(len(x)), k]
        norm = np.sqrt(length2[k])
        tangent[start : start + 256] = d[k] / np.where(norm > 0, norm, 1.0)[:, None]
    return best, tangent


class Probe(Assistant):
    """Wraps a fitted learned assistant, logging what it computes at each step.

    Args:
        inner: The fitted assistant.
        means: Mean discriminator input over the training positives (for contributions).
        beta: Hold beta at this value instead of the arbitration's (None: the arbitration's).
    """

    def __init__(self, inner: SariAssistant, means: np.ndarray, beta: float | None = None) -> None:
        self.inner, self.means, self.fixed = inner, means, beta
        self.name = f"probe-{inner.name}"
        self.rows: list[dict[str, Any]] = []

    def reset(self) -> None:
        """Start a trial: empty log."""
        self.inner.reset()
        self.rows = []

    def act(self, q: np.ndarray, a_h: np.ndarray) -> tuple[np.ndarray, float]:
        """The inner assistant's step, logged (beta replaced when it is held fixed)."""
        active = bool(np.any(a_h != 0.0))
        row: dict[str, Any] = {"q": np.array(q, dtype=float), "a_h": np.array(a_h, dtype=float)}
        if active:
            x = self.inner.discriminator_input(q, a_h)
            full = self.inner.discriminator_logit(x)
            for name, part in self.inner.input_groups().items():
                other = x.copy()
                other[part] = self.means[part]
                row[f"contrib_{name}"] = full - self.inner.discriminator_logit(other)
        a_r, beta = self.inner.act(q, a_h)
        if self.fixed is not None:
            beta = self.fixed
        row.update(a_r=np.array(a_r, dtype=float), beta=float(beta), active=active)
        row["confidence"] = float(self.inner.confidence)
        self.rows.append(row)
        return a_r, beta


def gain_probe(
    model: SariAssistant,
    demos: Sequence[Interaction],
    rng: np.random.Generator,
    eps: float = 0.02,
    samples: int = 200,
) -> float:
    """The decoder's pull-back gain [1/s] across the seen paths, median over sampled states.

    At a recorded state q (latent of the interaction so far, replayed) the change of
    the proposal along a random direction n across the path, per radian moved:
    ``-(a_R(q + eps n) - a_R(q)) . n / eps``.
    """
    gains: list[float] = []
    per = max(1, samples // max(1, len(demos)))
    for inter in demos:
        q_all, a_all = np.asarray(inter.q), np.asarray(inter.a_h)
        picks = set(rng.choice(len(q_all), size=min(per, len(q_all)), replace=False).tolist())
        model.reset()
        tangent = np.gradient(q_all, axis=0)
        for k, (q, a_h) in enumerate(zip(q_all, a_all, strict=True)):
            if k in picks:
                n = rng.standard_normal(7)
                t = tangent[k] / max(np.linalg.norm(tangent[k]), 1e-12)
                n -= (n @ t) * t
                n /= np.linalg.norm(n)
                base = model.proposal(q)
                moved = model.proposal(q + eps * n)
                gains.append(-float((moved - base) @ n) / eps)
            model.act(q, a_h)
    return float(np.median(gains))


def summarize(
    rows: list[dict[str, Any]],
    demos: Sequence[Interaction],
    dt: float,
    gain: float,
    settle: float = 1.0,
) -> dict[str, Any]:
    """Per-step arrays and their summary (medians over the active steps after ``settle`` s)."""
    q = np.array([r["q"] for r in rows])
    a_h = np.array([r["a_h"] for r in rows])
    a_r = np.array([r["a_r"] for r in rows])
    paths_q = [np.asarray(i.q) for i in demos]
    dist_q, tangent = path_distance(q, paths_q)
    dist_hand, _ = path_distance(hand_position(q), [hand_position(p) for p in paths_q])
    along = np.einsum("ij,ij->i", a_h, tangent)
    v_perp = np.linalg.norm(a_h - along[:, None] * tangent, axis=1)
    nh, nr = np.linalg.norm(a_h, axis=1), np.linalg.norm(a_r, axis=1)
    cos = np.where(
        nh * nr > 1e-12, np.einsum("ij,ij->i", a_h, a_r) / np.maximum(nh * nr, 1e-12), np.nan
    )
    unit_h = a_h / np.maximum(nh, 1e-12)[:, None]
    oppose = np.maximum(0.0, -np.einsum("ij,ij->i", a_r, unit_h))
    beta = np.array([r["beta"] for r in rows])
    active = np.array([r["active"] for r in rows])
    predicted = np.array([settled_offset(b, v, gain) for b, v in zip(beta, v_perp, strict=True)])
    t = dt * np.arange(1, len(rows) + 1)
    late = active & (t >= settle)
    groups = sorted({k for r in rows for k in r if k.startswith("contrib_")})
    steps: dict[str, list[float]] = {
        "t": t.tolist(),
        "active": active.astype(float).tolist(),
        "beta": beta.tolist(),
        "confidence": [r["confidence"] for r in rows],
        "cos": cos.tolist(),
        "oppose": oppose.tolist(),
        "dist_q": dist_q.tolist(),
        "dist_hand": dist_hand.tolist(),
        "v_perp": v_perp.tolist(),
        "predicted": predicted.tolist(),
    }
    for g in groups:
        steps[g] = [float(r.get(g, np.nan)) for r in rows]

    def med(x: np.ndarray, where: np.ndarray = late) -> float:
        x = np.asarray(x, dtype=float)[where]
        x = x[np.isfinite(x)]
        return float(np.median(x)) if len(x) else float("nan")

    home = active & (t < 1.0)
    summary = {
        "steps": len(rows),
        "active_steps": int(active.sum()),
        "dist_q": med(dist_q),
        "dist_hand": med(dist_hand),
        "predicted": med(predicted),
        "v_perp": med(v_perp),
        "beta": med(beta),
        "cos": med(cos),
        "oppose": med(oppose),
        "confidence": med(np.array(steps["confidence"])),
        "confidence_first_s": med(np.array(steps["confidence"]), home),
        "dist_q_max": float(dist_q[active].max()) if active.any() else float("nan"),
        "dist_hand_max": float(dist_hand[active].max()) if active.any() else float("nan"),
        "contrib": {g: med(np.array(steps[g])) for g in groups},
        "contrib_first_s": {g: med(np.array(steps[g]), home) for g in groups},
    }
    return {"summary": summary, "steps": steps}


def probe(
    variant: dict[str, Any],
    seed: int,
    tasks: Sequence[str] = NEW,
    betas: Sequence[float | None] = (None, 0.8),
    demos_per_task: int = 3,
) -> dict[str, Any]:
    """Fit on the known tasks' demonstrations, probe a pushing person on each new task.

    Args:
        variant: ``SariConfig`` overrides (as :data:`study.experiments.return_new.VARIANTS`).
        seed: Seed of the demonstrations, the fit and the trials.
        tasks: The new tasks to head for.
        betas: Runs per task: None the arbitration's beta, a number beta held there.
        demos_per_task: Demonstrations of each known task.
    """
    from robot.safety import SafetyFilter
    from robot.scene import Scene
    from study.experiments.scripted import record_demos
    from study.people.config import SimulatedConfig
    from study.people.simulated import SimulatedParticipant
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task

    rng = np.random.default_rng([seed, 25])
    config = learner_config("sari", variant, {"seed": seed, "trainer": "lean"})
    person = SimulatedConfig(sigma=0.1)
    pushing = dataclasses.replace(person, probe_after=1e6, probe_max=1e6)
    out: dict[str, Any] = {"seed": seed, "variant": variant, "runs": []}
    with Scene() as scene:
        demos = [
            d for task in KNOWN for d in record_demos(scene, task, demos_per_task, person, rng)
        ]
        model = SariAssistant(config)
        model.fit(demos)
        means = model.training_inputs(demos).mean(axis=0)
        gain = gain_probe(model, demos, np.random.default_rng([seed, 26]))
        out["gain_learned"] = gain
        recipe = config.recipe
        out["gain_nominal"] = recipe.correction_gain if recipe.state_noise > 0 else 0.0
        for task in tasks:
            trial_seed = int(rng.integers(2**31))
            for beta in betas:
                wrapped = Probe(model, means, beta)
                result = run_trial(
                    scene,
                    get_task(task),
                    SimulatedParticipant(pushing),
                    wrapped,
                    SafetyFilter(),
                    rng=np.random.default_rng(trial_seed),
                )
                info = summarize(wrapped.rows, demos, result.dt, gain)
                info["summary"].update(
                    task=task,
                    fixed_beta=beta,
                    success=bool(result.success),
                    duration=float(result.duration_s),
                )
                out["runs"].append(info)
    return out


def main() -> None:
    """Command line: probe one variant, write the per-step log, print the summaries."""
    from study.experiments.return_new import VARIANTS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variant", choices=sorted(VARIANTS))
    parser.add_argument("--seed", type=int, default=20)
    parser.add_argument("--out", required=True, help="folder for the JSON log")
    parser.add_argument(
        "--beta",
        type=float,
        action="append",
        default=None,
        help="also run with beta held at this value (repeatable)",
    )
    args = parser.parse_args()
    if args.seed in (1, 2, 3):
        parser.error("run seeds 1-3 are the held-out report seeds; probe on 20-29")
    betas: list[float | None] = [None, *(args.beta or [])]
    result = probe(VARIANTS[args.variant], args.seed, betas=betas)
    folder = Path(args.out)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"probe-{args.variant}-s{args.seed}.json"
    path.write_text(json.dumps(result))
    summaries = [r["summary"] for r in result["runs"]]
    print(
        json.dumps(
            {
                "gain_learned": result["gain_learned"],
                "gain_nominal": result["gain_nominal"],
                "runs": summaries,
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
