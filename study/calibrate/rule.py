"""The intervention rule by replay: when the participant lets go, watches, and pushes again.

The rule (:class:`~study.people.simulated.SimulatedParticipant`'s probes,
patience, agreement test, impatience and trust) has no likelihood to speak
of: it is a deterministic function of what the participant saw. What it
predicts can still be checked step by step: run the model, with the motor
parameters already fitted and no noise, on the *recorded* observations of
every trial in the order they ran, and count the steps where it has the hand
on the joystick and the recording does not, or the other way round (a short
idle run between inputs is a deadband drop and counts as hand on). With the
participant's true rule the count is zero.

The count comes from the teacher-forced state machine of :mod:`study.calibrate.machine`
(it matches the participant model step for step). The search (:func:`fit_rule`)
evaluates a seeded random design over :data:`RANGES`, a compass (pattern) search from
each of its best few points, random candidates around the best (wide, then narrow: they
trace ridges such as ``probe_after`` times ``probe_backoff``), a fine scan of each
parameter through it and grids over pairs that can trade off (:data:`_PAIRS`).
Intervals: a bootstrap over trials (resampled trials' counts summed, the best candidate
taken, ties broken at random), 95 % percentile, widened to every candidate within one
step per trial of the best, and by one control step for the times (a switch moved by
less than a step cannot be seen; for ``probe_backoff`` the change that moves the first
backed-off probe, ``probe_after * probe_backoff``, by one step). A parameter is
*not identifiable* when its interval spans more than :data:`WIDE` of its range or
its profile over the design (best count per bin of its values) is flat within one
step per trial; its value is then the base config's, not a guess.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from study.calibrate.estimate import Estimate
from study.calibrate.intended import short_idle
from study.calibrate.machine import count_mismatches, seen_of
from study.calibrate.streams import TrialStream
from study.errors import StudyError
from study.people.config import SimulatedConfig
from study.people.simulated import SimulatedParticipant
from study.people.table import search_ranges
from study.trial.tasks import get_task
from study.trial.teleop import InterfaceConfig, Observation

RANGES: dict[str, tuple[float, float]] = search_ranges()
"""The rule's parameters and the ranges searched, from the parameter table (impatience: 0
is off, else 1 to 3)."""

_TIMES = ("probe_after", "probe_max", "patience")

_PAIRS = (
    ("probe_backoff", "probe_max"),
    ("agree_cos", "agree_speed"),
    ("probe_after", "trust_rate"),
    ("probe_after", "probe_backoff"),
)
"""Parameters that can trade off against each other (e.g. only min(after x backoff, max) seen)."""

WIDE = 0.6
"""Share of the range above which an interval says the data do not identify the parameter."""


def draw_rule(rng: np.random.Generator) -> dict[str, float]:
    """One rule drawn uniformly from :data:`RANGES` (impatience off a quarter of the time)."""
    out = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in RANGES.items()}
    out["impatience"] = 0.0 if rng.random() < 0.25 else float(rng.uniform(1.0, 3.0))
    out["probe_max"] = max(out["probe_max"], out["probe_after"])
    return out


@dataclass(frozen=True)
class RuleFit:
    """The intervention rule of one participant.

    Attributes:
        estimates: One estimate per parameter of :data:`RANGES`.
        mismatch: Steps where the fitted rule and the recording disagree, per trial.
        hand_off: Per trial, the share of steps the hand was off: (recorded, replayed).
        evaluated: Candidates evaluated.
    """

    estimates: dict[str, Estimate]
    mismatch: list[int]
    hand_off: list[tuple[float, float]]
    evaluated: int

    def config(self, base: SimulatedConfig) -> SimulatedConfig:
        """``base`` with the fitted rule."""
        values: dict[str, Any] = {k: e.value for k, e in self.estimates.items()}
        return replace(base, **values)


def hand_on(stream: TrialStream, lag: int) -> np.ndarray:
    """Whether the recorded hand was on the joystick at each step (deadband drops count as on)."""
    active = stream.active
    return active | short_idle(active, lag)


def replay(
    streams: Sequence[TrialStream],
    cfg: SimulatedConfig,
    interface: InterfaceConfig,
    observations: Sequence[Sequence[Observation]] | None = None,
) -> list[np.ndarray]:
    """The model's hand-on state at every step of every trial, run on the recorded observations.

    Args:
        streams: The trials, in the order they ran.
        cfg: The participant config (its noise and deadband are ignored).
        interface: The teleoperation interface.
        observations: Each stream's observations, if already built.
    """
    model = SimulatedParticipant(replace(cfg, sigma=0.0, deadband=0.0), interface)
    rng = np.random.default_rng(0)
    obs = observations if observations is not None else [s.observations() for s in streams]
    out = []
    for s, seen in zip(streams, obs, strict=True):
        model.reset(get_task(s.task), rng)
        out.append(np.array([model.command(o).active for o in seen], dtype=bool))
        model.end_trial(s.success, assisted=s.assisted)
    return out


def _candidate(base: SimulatedConfig, values: Mapping[str, Any]) -> SimulatedConfig | None:
    try:
        return replace(base, **dict(values))
    except StudyError:
        return None


def _pattern_search(
    evaluate: Callable[[dict[str, float]], float], here: dict[str, float], total: float
) -> tuple[dict[str, float], float]:
    """Compass search: each parameter up and down by its step; halve the steps when stuck."""
    step = {k: 0.1 * (hi - lo) for k, (lo, hi) in RANGES.items()}
    while any(step[k] > 0.004 * (hi - lo) for k, (lo, hi) in RANGES.items()):
        improved = False
        for name, (lo, hi) in RANGES.items():
            for sign in (1.0, -1.0):
                value = float(np.clip(here[name] + sign * step[name], lo, hi))
                if value == here[name]:
                    continue
                trial = {**here, name: value}
                if name == "impatience" and 0.0 < value < 1.0:
                    trial[name] = 1.0 if sign > 0 else 0.0
                t = evaluate(trial)
                if t < total:
                    here, total, improved = trial, t, True
                    break
        if not improved:
            step = {k: 0.5 * v for k, v in step.items()}
    return here, total


def fit_rule(
    streams: Sequence[TrialStream],
    base: SimulatedConfig,
    interface: InterfaceConfig,
    lag: int,
    *,
    n_random: int = 400,
    restarts: int = 5,
    n_local: int = 150,
    scan: int = 41,
    pair_grid: int = 15,
    n_boot: int = 300,
    seed: int = 0,
) -> RuleFit:
    """Fit the rule on all of one participant's trials, in the order they ran.

    Args:
        streams: The trials.
        base: The participant's config with the motor parameters fitted.
        interface: The teleoperation interface of the run.
        lag: The fitted reaction lag [control steps] (hand-on before it is not counted).
        n_random: Random candidates.
        restarts: Designs the pattern search starts from (the best ones).
        n_local: Candidates drawn around the best after the search, twice
            (within 10 %, then 3 % of each range).
        scan: Values of each parameter in the fine scans through the best.
        pair_grid: Values per parameter of the grids over pairs through the best.
        n_boot: Bootstrap resamples.
        seed: Seed of the design and the bootstrap.

    Returns:
        The fit.
    """
    rng = np.random.default_rng(seed)
    on = [hand_on(s, lag) for s in streams]
    seen = [seen_of(s, base, interface, lag, o) for s, o in zip(streams, on, strict=True)]
    dt = streams[0].dt if streams else 0.02
    names = list(RANGES)
    rows: list[dict[str, float]] = []
    counts: list[list[int]] = []

    def evaluate(values: dict[str, float]) -> float:
        cfg = _candidate(base, values)
        if cfg is None:
            return np.inf
        c, _ = count_mismatches(seen, cfg, dt)
        rows.append(dict(values))
        counts.append(c)
        return float(sum(c))

    designs = [{k: float(getattr(base, k)) for k in names}]
    designs += [draw_rule(rng) for _ in range(n_random)]
    totals = [evaluate(v) for v in designs]
    best, best_total = dict(designs[int(np.argmin(totals))]), min(totals)
    for start in np.argsort(totals)[:restarts]:  # a pattern search from the best few designs
        here, here_total = _pattern_search(evaluate, dict(designs[int(start)]), totals[int(start)])
        if here_total < best_total:
            best, best_total = here, here_total
    for j in range(2 * n_local):  # the neighbourhood of the best, for the intervals
        width = 0.1 if j < n_local else 0.03
        near = {}
        for name in names:
            lo, hi = RANGES[name]
            near[name] = float(np.clip(best[name] + rng.normal(0, width * (hi - lo)), lo, hi))
        if best["impatience"] == 0.0 or 0.0 < near["impatience"] < 1.0:
            near["impatience"] = 0.0 if best["impatience"] == 0.0 else 1.0
        near["probe_max"] = max(near["probe_max"], near["probe_after"])
        total = evaluate(near)
        if total < best_total:
            best, best_total = near, total
    for name in names:  # fine scans through the best, one parameter at a time
        lo, hi = RANGES[name]
        for value in np.linspace(lo, hi, scan):
            evaluate({**best, name: float(value)})
    for first, second in _PAIRS:  # grids through the best over pairs told only jointly
        for va in np.linspace(*RANGES[first], pair_grid):
            for vb in np.linspace(*RANGES[second], pair_grid):
                evaluate({**best, first: float(va), second: float(vb)})
    matrix = np.array(counts, dtype=float)  # candidates x trials
    params = np.array([[r[k] for k in names] for r in rows])
    boot = np.empty((n_boot, len(names)))
    n_trials = len(streams)
    for b in range(n_boot):
        idx = rng.integers(0, n_trials, n_trials)
        total = matrix[:, idx].sum(axis=1) + rng.random(len(matrix)) * 1e-3
        boot[b] = params[int(np.argmin(total))]
    full = matrix.sum(axis=1)
    estimates = {}
    for i, name in enumerate(names):
        lo, hi = RANGES[name]
        low, high = (float(v) for v in np.percentile(boot[:, i], [2.5, 97.5]))
        near_best = params[full <= best_total + n_trials, i]
        pad = dt if name in _TIMES else 0.0  # a count cannot see less than a step
        if name == "probe_backoff":  # nor a backed-off probe time moved by less than one
            pad = dt / max(best["probe_after"], dt)
        low = max(lo, min(low, best[name], float(near_best.min())) - pad)
        high = min(hi, max(high, best[name], float(near_best.max())) + pad)
        bins = np.linspace(lo, hi, 7)
        which = np.clip(np.digitize(params[:, i], bins) - 1, 0, 5)
        prof = [full[which == j].min() for j in range(6) if np.any(which == j)]
        flat = max(prof) - min(prof) <= n_trials
        wide = high - low > WIDE * (hi - lo)
        ok = not (flat or wide)
        note = "" if ok else ("flat profile" if flat else "interval spans most of the range")
        value = best[name] if ok else float(getattr(base, name))
        estimates[name] = Estimate(name, value, low, high, "replay-bootstrap", ok, note)
    final = _candidate(base, {k: e.value for k, e in estimates.items()}) or _candidate(base, best)
    assert final is not None  # best was evaluated, so it is a valid config
    mism, _ = count_mismatches(seen, final, dt)
    _, pred = count_mismatches(seen, final, dt, forced=False)
    off = [
        (
            float(1 - np.mean(o[lag:])) if len(o) > lag else 0.0,
            float(1 - np.mean(p[lag:])) if len(p) > lag else 0.0,
        )
        for p, o in zip(pred, on, strict=True)
    ]
    return RuleFit(estimates, mism, off, len(rows))
