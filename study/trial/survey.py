"""The synthetic survey responder of a simulated participant: answers from what they experienced.

A simulated participant answers the Likert survey after the last phase. Two
responders exist, named in the protocol's ``survey.responder.model``:

- ``uniform``: every item an independent uniform draw over ``low..high`` (the
  old behaviour; answers carry no structure).
- ``experience``: each answer follows from the participant's own recorded
  trials, through the features below, a person-level bias and ordinal noise.

The experience features (one participant, the trials that ran; every metric
comes from :mod:`analysis.metrics`: effort and conflict per trial by
:func:`~analysis.metrics.trial_metrics`, the No-Assist reference by
:func:`~analysis.metrics.reference_times`, effort by :func:`~analysis.metrics.effort`,
the round trend by :func:`analysis.stats.participant_slopes`). "Helped" trials
are those of any condition but No Assist:

- ``benefit`` b [-]: mean effort of the No Assist trials minus mean effort of the
  helped trials (effort is input time over the No-Assist time, so b is the share
  of working alone the help took off; negative when help cost effort).
- ``first_benefit`` b₁ [-]: the same on first encounters: for every task whose
  first trial was helped, No Assist effort on that task minus the effort of the
  helped trials of that condition on the same model round (the robot had not
  seen the task: did it return control, or get in the way?); 0 with none.
- ``conflict`` c [-]: mean share of input steps spent pushing against the robot
  (``conflict_fraction``) over the helped trials; 0 with none.
- ``slowdown`` w [-]: mean duration of the helped trials minus that of the No
  Assist trials, in units of the task's No-Assist time (waiting for slow help;
  negative when the help was faster).
- ``improvement`` r [-]: for every (phase, condition, task) with helped trials on
  two or more model rounds, minus the least-squares slope of effort over the
  round's rank times (rounds - 1), i.e. the effort the refits took off from the
  first round to the last; the mean over those; 0 with none.

Each scale's latent score, in Likert points from the midpoint, with the
protocol's gains g (``effort_gain``, ``conflict_gain``, ``wait_gain``,
``improve_gain``):

- recognize (it understood what I wanted): ``g_e·b - g_c·c``
- replicate (its help was useful): ``g_e·b - g_w·w``
- return (it gave control back when unsure): ``g_e·b₁ - g_c·c``
- improve (it got better with repetition): ``g_i·r``
- prefer (I would work with it again): ``g_e·b - g_c·c - g_w·w``

With no difference from working alone every feature is 0 and every latent
score is the midpoint. An answer is the ordered-probit draw
``low + #{k : cut_k < mid + latent + bias + e}`` with unit-spaced cut points
halfway between the answers (``low + 0.5, ..., high - 0.5``), a person-level
bias ``bias ~ N(0, bias_sd²)`` shared by all of the participant's items (a
tendency to agree), and item noise ``e ~ N(0, noise_sd²)``. The draws come from
the generator the session passes (seeded from the run seed and the
participant: no global RNG): the bias first, then one noise per item in scale
order, whatever the settings, so an answer is monotone in each feature for a
fixed seed. The gains are illustrative, not calibrated on people: the answers
are flagged synthetic and their verdict is "not evidence"; what they give is a
Likert pipeline with a known truth.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from analysis.metrics import effort, reference_times, trial_metrics
from analysis.schema import BASELINE
from analysis.stats import participant_slopes
from study.errors import StudyError
from study.trial.responder_config import EXPERIENCE_SCALES, ResponderConfig

EXPERIENCE_COLUMNS: tuple[str, ...] = (
    "p",
    "trial",
    "phase",
    "task",
    "condition",
    "model_round",
    "input_time_s",
    "duration_s",
    "conflict_fraction",
    "success",
)
"""Columns of a trial's experience (``p``: the phase's index; ``trial``: its index in the phase)."""


@dataclass(frozen=True)
class Experience:
    """What one participant experienced, as the responder reads it (module docstring) [-]."""

    benefit: float = 0.0
    first_benefit: float = 0.0
    conflict: float = 0.0
    slowdown: float = 0.0
    improvement: float = 0.0

    def latent(self, scale: str, config: ResponderConfig) -> float:
        """The latent score of ``scale`` [Likert points from the midpoint].

        Raises:
            StudyError: For a scale the experience responder does not know.
        """
        effort_part = config.effort_gain * self.benefit
        fights = config.conflict_gain * self.conflict
        waits = config.wait_gain * self.slowdown
        scores = {
            "recognize": effort_part - fights,
            "replicate": effort_part - waits,
            "return": config.effort_gain * self.first_benefit - fights,
            "improve": config.improve_gain * self.improvement,
            "prefer": effort_part - fights - waits,
        }
        if scale not in scores:
            raise StudyError(
                f"the experience responder has no model of scale {scale!r} "
                f"(known: {', '.join(EXPERIENCE_SCALES)})"
            )
        return scores[scale]


def experience_row(
    p: int, row: Mapping[str, Any], metrics: Mapping[str, Any], model_round: int
) -> dict[str, Any]:
    """One trial's experience from its recorded row and its metrics.

    Args:
        p: Index of the trial's phase in the protocol.
        row: The trial's recorded row (``trial``, ``phase``, ``task``, ``condition``).
        metrics: Its :data:`analysis.metrics.METRIC_COLUMNS`.
        model_round: The model's round (-1: no model).
    """
    return {
        "p": p,
        "trial": int(row["trial"]),
        "phase": str(row["phase"]),
        "task": str(row["task"]),
        "condition": str(row["condition"]),
        "model_round": int(model_round),
        **{c: float(metrics[c]) for c in ("input_time_s", "duration_s", "conflict_fraction")},
        "success": bool(metrics["success"]),
    }


def recorded_metrics(row: Mapping[str, Any], steps: pd.DataFrame) -> dict[str, Any]:
    """The metrics of a recorded trial (its row and steps, as a resume reads them)."""
    trials = pd.DataFrame([{**row, "trial": 0}])
    table = trial_metrics(steps.assign(trial=0), trials)
    return {str(k): v for k, v in table.iloc[0].items()}


def _mean(values: pd.Series) -> float:
    finite = pd.to_numeric(values, errors="coerce").astype(float)
    finite = finite[np.isfinite(finite)]
    return float(finite.mean()) if len(finite) else float("nan")


def _or_zero(value: float) -> float:
    return value if np.isfinite(value) else 0.0


def experience_of(trials: Sequence[Mapping[str, Any]] | pd.DataFrame) -> Experience:
    """The experience features of one participant's trials (:data:`EXPERIENCE_COLUMNS`).

    Raises:
        StudyError: If a column is missing.
    """
    table = pd.DataFrame(trials) if not isinstance(trials, pd.DataFrame) else trials.copy()
    if table.empty:
        return Experience()
    missing = [c for c in EXPERIENCE_COLUMNS if c not in table.columns]
    if missing:
        raise StudyError(f"the experience table lacks columns {missing}")
    table = table.sort_values(["p", "trial"], kind="mergesort").reset_index(drop=True)
    table["participant"] = "self"
    reference = reference_times(table, baseline=BASELINE)
    table["effort"] = effort(table["input_time_s"].astype(float), reference)
    # the same ratio to the No-Assist time, of the whole duration
    table["relative_time"] = effort(table["duration_s"].astype(float), reference)
    alone = table["condition"] == BASELINE
    helped = table[~alone]
    if helped.empty:
        return Experience()
    benefit = _mean(table.loc[alone, "effort"]) - _mean(helped["effort"])
    slowdown = _mean(helped["relative_time"]) - _mean(table.loc[alone, "relative_time"])
    return Experience(
        benefit=_or_zero(benefit),
        first_benefit=_first_benefit(table, alone),
        conflict=_or_zero(_mean(helped["conflict_fraction"])),
        slowdown=_or_zero(slowdown),
        improvement=_improvement(helped),
    )


def _first_benefit(table: pd.DataFrame, alone: pd.Series) -> float:
    """Mean over tasks first met with help of No Assist effort minus that first round's effort."""
    gains = []
    for task, rows in table.groupby("task", sort=False):
        first = rows.iloc[0]
        if first["condition"] == BASELINE:
            continue
        same_round = rows["model_round"] == first["model_round"]
        same = rows[(rows["condition"] == first["condition"]) & same_round]
        gain = _mean(table.loc[alone & (table["task"] == task), "effort"]) - _mean(same["effort"])
        if np.isfinite(gain):
            gains.append(gain)
    return float(np.mean(gains)) if gains else 0.0


def _improvement(helped: pd.DataFrame) -> float:
    """Mean effort taken off from the first model round to the last (per phase, condition, task)."""
    learned = helped[helped["model_round"] >= 0]
    if learned.empty:
        return 0.0
    keys = learned[["phase", "condition", "task"]].astype(str).agg("/".join, axis=1)
    ranks = learned.groupby(keys)["model_round"].rank(method="dense") - 1.0
    frame = pd.DataFrame({"effort": learned["effort"], "rank": ranks, "group": keys})
    slopes = participant_slopes(frame, dv="effort", time="rank", subject="group")
    if slopes.empty:
        return 0.0
    spans = frame.groupby("group")["rank"].max().reindex(slopes.index)
    return float(np.mean(-slopes.to_numpy() * spans.to_numpy()))


def ordinal(latent: float, low: int, high: int) -> int:
    """The answer of a latent value on ``low..high``: cut points halfway between answers."""
    cuts = np.arange(low, high) + 0.5
    return int(low + np.searchsorted(cuts, latent, side="left"))


def experience_answers(
    felt: Experience,
    scales: Mapping[str, int],
    low: int,
    high: int,
    config: ResponderConfig,
    rng: np.random.Generator,
) -> list[int]:
    """The experience responder's answer to every item, scale by scale, in order.

    Raises:
        StudyError: For a scale the experience responder does not know.
    """
    mid = 0.5 * (low + high)
    bias = config.bias_sd * rng.standard_normal()
    noise = config.noise_sd * rng.standard_normal(sum(scales.values()))
    latent = [felt.latent(scale, config) for scale, n in scales.items() for _ in range(n)]
    return [ordinal(mid + x + bias + e, low, high) for x, e in zip(latent, noise, strict=True)]


def synthetic_answers(
    scales: Mapping[str, int],
    low: int,
    high: int,
    config: ResponderConfig,
    trials: Sequence[Mapping[str, Any]] | pd.DataFrame,
    rng: np.random.Generator,
) -> pd.DataFrame:
    """One simulated participant's survey answers, flagged synthetic.

    Args:
        scales: Items per scale.
        low: Lowest answer.
        high: Highest answer.
        config: The responder.
        trials: The participant's trials (:data:`EXPERIENCE_COLUMNS`); unused by ``uniform``.
        rng: The participant's survey stream.

    Returns:
        One row per item: ``scale``, ``item`` (``<scale>_<i>``), ``value`` (a float
        holding an integer in ``low..high``), ``synthetic`` (True).

    Raises:
        StudyError: For a scale the experience responder does not know.
    """
    items = [(scale, f"{scale}_{i + 1}") for scale, n in scales.items() for i in range(n)]
    if config.model == "uniform":
        values = [float(rng.integers(low, high + 1)) for _ in items]
    else:
        felt = experience_of(trials)
        values = [float(v) for v in experience_answers(felt, scales, low, high, config, rng)]
    return pd.DataFrame(
        {
            "scale": [s for s, _ in items],
            "item": [i for _, i in items],
            "value": values,
            "synthetic": True,
        }
    )
