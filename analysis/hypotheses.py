"""The paper's hypotheses H1-H3 and the Likert survey, evaluated on one run (DESIGN §10).

:func:`evaluate` takes the run's trials table (one row per trial, effort already
computed) and optionally its survey table, and returns one
:class:`HypothesisResult` per hypothesis, always in the order H1, H2, H3, Likert.
Every test runs on participant means (n = participants): the effort of a
participant in a phase and condition is the mean over its trials (both tasks
pooled; effort is already normalized per task), and for H2 the mean over the
trials of a retraining round. Trials with a missing effort are dropped first.

Decision rules (Holm correction within each hypothesis' family of tests):

- H1: the learned assistant is non-inferior to Bayes (margin ``spec.margin``)
  and both are below No Assist (one-sided paired tests).
- H2: the assistant's effort falls over the retraining rounds (negative
  mixed-model slope, or last round below the first) and its last round is below
  No Assist; the rm-ANOVA/Friedman omnibus is reported alongside.
- H3: the assistant trained on all data is non-inferior to the one trained on the
  task's data, and both are below No Assist.
- Likert: every scale lies significantly above the neutral point.

A hypothesis whose data are missing from the run is not supported, with a
summary that says what is missing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from analysis.errors import AnalysisError
from analysis.stats import (
    StatsError,
    TestResult,
    cronbach_alpha,
    format_p,
    holm,
    mixed_model_trend,
    non_inferiority,
    one_sample_wilcoxon,
    paired_comparison,
    repeated_measures,
)

TRIAL_COLUMNS: tuple[str, ...] = ("participant", "phase", "condition", "repetition")
SURVEY_COLUMNS: tuple[str, ...] = ("participant", "scale", "item", "value")


class HypothesisError(AnalysisError, ValueError):
    """A trials or survey table lacks the columns the hypotheses need, or a bad spec."""


class _MissingData(Exception):
    """The run lacks the data of one hypothesis (reported, never raised to the caller)."""


@dataclass(frozen=True)
class HypothesisSpec:
    """Names of the protocol's phases and conditions, and the decision parameters.

    Attributes:
        demos_phase: Phase with the No Assist demonstrations of the known tasks.
        known_phase: Phase comparing Bayes with the learned assistant (H1).
        learn_phase: Phase with the new tasks and retraining rounds (H2).
        revisit_phase: Phase revisiting the known tasks with the final models (H3).
        noassist: Condition without assistance.
        bayes: Bayesian goal-inference condition.
        sari: The learned assistant.
        sari_task: The learned assistant trained on the task's own data.
        sari_all: The learned assistant trained on all of the participant's data.
        dv: Column of the dependent variable.
        margin: Non-inferiority margin [effort units, fraction of the No Assist time].
        alpha: Significance level of every family (after Holm correction).
        round_size: Trials per task in one retraining round.
        n_rounds: Number of retraining rounds in the learn phase.
        neutral: Neutral point of the Likert scale.
    """

    demos_phase: str = "known_demos"
    known_phase: str = "known"
    learn_phase: str = "learn"
    revisit_phase: str = "revisit"
    noassist: str = "noassist"
    bayes: str = "bayes"
    sari: str = "sari"
    sari_task: str = "sari_task"
    sari_all: str = "sari_all"
    dv: str = "effort"
    margin: float = 0.10
    alpha: float = 0.05
    round_size: int = 3
    n_rounds: int = 3
    neutral: float = 4.0

    def __post_init__(self) -> None:
        """Check the decision parameters."""
        if not (math.isfinite(self.margin) and self.margin > 0):
            raise HypothesisError(f"HypothesisSpec: margin must be positive, got {self.margin}")
        if not 0.0 < self.alpha < 1.0:
            raise HypothesisError(f"HypothesisSpec: alpha must lie in (0, 1), got {self.alpha}")
        if self.round_size < 1 or self.n_rounds < 2:
            raise HypothesisError(
                "HypothesisSpec: need round_size >= 1 and n_rounds >= 2, got "
                f"{self.round_size} and {self.n_rounds}"
            )


@dataclass(frozen=True)
class HypothesisResult:
    """The verdict on one hypothesis.

    Attributes:
        hypothesis: ``"H1"``, ``"H2"``, ``"H3"`` or ``"Likert"``.
        claim: The claim and its decision rule, in words.
        supported: Whether the decision rule holds on this run.
        tests: The family of tests, Holm-corrected.
        summary: One paragraph with the numbers (or what data are missing).
    """

    hypothesis: str
    claim: str
    supported: bool
    tests: list[TestResult] = field(default_factory=list)
    summary: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON-safe types."""
        return {
            "hypothesis": self.hypothesis,
            "supported": bool(self.supported),
            "claim": self.claim,
            "summary": self.summary,
            "tests": [t.to_dict() for t in self.tests],
        }


# ---------------------------------------------------------------------------------------------
# Tables


def _check_trials(trials: pd.DataFrame, dv: str) -> pd.DataFrame:
    missing = [c for c in (*TRIAL_COLUMNS, dv) if c not in trials.columns]
    if missing:
        raise HypothesisError(
            f"trials table: missing column(s) {', '.join(missing)} "
            f"(columns: {', '.join(map(str, trials.columns))})"
        )
    out = trials.copy()
    out["participant"] = out["participant"].astype(str)
    out[dv] = pd.to_numeric(out[dv], errors="coerce").astype(float)
    return out


def effort_table(trials: pd.DataFrame) -> pd.DataFrame:
    """Effort per phase and condition, over participant means (a table for the report).

    Args:
        trials: The trials table (columns ``participant, phase, condition, effort``;
            ``success`` optional).

    Returns:
        One row per (phase, condition) in order of appearance, columns ``phase,
        condition, n`` (participants with an effort), ``n_trials, n_missing`` (trials
        without an effort), ``mean, sd, median`` (of the participant means) and
        ``success_rate`` (over the trials; NaN without a ``success`` column).

    Raises:
        HypothesisError: If a column is missing.
    """
    missing = [c for c in ("participant", "phase", "condition", "effort") if c not in trials]
    if missing:
        raise HypothesisError(f"effort_table: missing column(s) {', '.join(missing)}")
    data = trials.assign(effort=pd.to_numeric(trials["effort"], errors="coerce").astype(float))
    rows = []
    for (phase, condition), group in data.groupby(["phase", "condition"], sort=False):
        means = group.groupby("participant", sort=False)["effort"].mean().dropna()
        success = (
            float(pd.to_numeric(group["success"], errors="coerce").mean())
            if "success" in group
            else math.nan
        )
        rows.append(
            {
                "phase": str(phase),
                "condition": str(condition),
                "n": len(means),
                "n_trials": len(group),
                "n_missing": int(group["effort"].isna().sum()),
                "mean": float(means.mean()) if len(means) else math.nan,
                "sd": float(means.std(ddof=1)) if len(means) > 1 else math.nan,
                "median": float(means.median()) if len(means) else math.nan,
                "success_rate": success,
            }
        )
    columns = ["phase", "condition", "n", "n_trials", "n_missing", "mean", "sd", "median"]
    return pd.DataFrame(rows, columns=[*columns, "success_rate"])


def _rows(trials: pd.DataFrame, phase: str, condition: str, dv: str) -> pd.DataFrame:
    in_phase = trials[trials["phase"] == phase]
    if in_phase.empty:
        known = ", ".join(map(str, pd.unique(trials["phase"]))) or "none"
        raise _MissingData(f"no phase {phase!r} in this run (phases: {known})")
    rows = in_phase[in_phase["condition"] == condition]
    if rows.empty:
        known = ", ".join(map(str, pd.unique(in_phase["condition"])))
        raise _MissingData(f"no condition {condition!r} in phase {phase!r} (conditions: {known})")
    if rows[dv].isna().all():
        raise _MissingData(f"no {dv} recorded for {condition!r} in phase {phase!r}")
    return rows


def _means(trials: pd.DataFrame, phase: str, condition: str, dv: str) -> pd.Series:
    """Participant means of ``dv`` over the trials of (phase, condition)."""
    return _rows(trials, phase, condition, dv).groupby("participant")[dv].mean()


def _pair(s1: pd.Series, s2: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """Two participant series aligned on the union of participants (NaN where absent)."""
    index = s1.index.union(s2.index)
    return (
        s1.reindex(index).to_numpy(dtype=float),
        s2.reindex(index).to_numpy(dtype=float),
    )


# ---------------------------------------------------------------------------------------------
# Wording


def _decision(supported: bool) -> str:
    return "supported" if supported else "not supported"


def _verdicts(tests: Sequence[TestResult]) -> str:
    return "; ".join(f"{t.verdict} [Holm p {_holm_text(t)}]" for t in tests)


def _holm_text(test: TestResult) -> str:
    text = format_p(test.p_corrected if test.p_corrected is not None else test.p)
    return text if text[0] in "<>" else f"= {text}"


def _mean_text(label: str, values: pd.Series | np.ndarray) -> str:
    array = np.asarray(values, dtype=float)
    return f"{label} {np.nanmean(array):.2f}" if np.isfinite(array).any() else f"{label} n/a"


def _coefficient(x: float) -> str:
    """A coefficient bounded by 1 as APA prints it (two decimals, no leading zero)."""
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.2f}".replace("0.", ".", 1)


def _dropped_note(n_nan: int, dv: str) -> str:
    return f" {n_nan} trial(s) without a recorded {dv} were dropped." if n_nan else ""


def _significant(test: TestResult, alpha: float) -> bool:
    return test.p_corrected is not None and bool(test.p_corrected < alpha)


# ---------------------------------------------------------------------------------------------
# H1 and H3: non-inferiority plus two comparisons with No Assist


def _noninferior_family(
    trials: pd.DataFrame,
    spec: HypothesisSpec,
    *,
    new: tuple[str, str],
    reference: tuple[str, str],
    noassist_phase: str,
) -> tuple[list[TestResult], pd.Series, pd.Series, pd.Series]:
    """NI of ``new`` vs ``reference`` and both below No Assist; (phase, condition) pairs."""
    dv = spec.dv
    s_new = _means(trials, *new, dv)
    s_ref = _means(trials, *reference, dv)
    s_na = _means(trials, noassist_phase, spec.noassist, dv)
    phase = new[0]
    ni = non_inferiority(
        *_pair(s_new, s_ref),
        margin=spec.margin,
        comparison=f"{dv}: {new[1]} vs {reference[1]} ({phase}), margin {spec.margin:g}",
        labels=(new[1], reference[1]),
        alpha=spec.alpha,
        measure=dv,
    )
    vs_na = [
        paired_comparison(
            *_pair(series, s_na),
            comparison=f"{dv}: {cond} ({phase}) vs {spec.noassist} ({noassist_phase})",
            labels=(cond, spec.noassist),
            alpha=spec.alpha,
            alternative="less",
            measure=dv,
        )
        for cond, series in ((new[1], s_new), (reference[1], s_ref))
    ]
    return holm([ni, *vs_na]), s_new, s_ref, s_na


def _h1(trials: pd.DataFrame, spec: HypothesisSpec, note: str) -> HypothesisResult:
    claim = (
        f"On the known goals ({spec.known_phase}), {spec.sari} needs no more {spec.dv} than "
        f"{spec.bayes} (non-inferiority, margin {spec.margin:g}) and both need less than "
        f"{spec.noassist} ({spec.demos_phase}); supported iff all three one-sided tests are "
        f"significant at {spec.alpha:g} after Holm correction."
    )
    return _noninferior_hypothesis(
        "H1",
        claim,
        trials,
        spec,
        note,
        new=(spec.known_phase, spec.sari),
        reference=(spec.known_phase, spec.bayes),
        noassist_phase=spec.demos_phase,
    )


def _h3(trials: pd.DataFrame, spec: HypothesisSpec, note: str) -> HypothesisResult:
    claim = (
        f"On the revisited tasks ({spec.revisit_phase}), {spec.sari_all} needs no more "
        f"{spec.dv} than {spec.sari_task} (non-inferiority, margin {spec.margin:g}) and both "
        f"need less than {spec.noassist}; supported iff all three one-sided tests are "
        f"significant at {spec.alpha:g} after Holm correction."
    )
    return _noninferior_hypothesis(
        "H3",
        claim,
        trials,
        spec,
        note,
        new=(spec.revisit_phase, spec.sari_all),
        reference=(spec.revisit_phase, spec.sari_task),
        noassist_phase=spec.revisit_phase,
    )


def _noninferior_hypothesis(
    name: str,
    claim: str,
    trials: pd.DataFrame,
    spec: HypothesisSpec,
    note: str,
    *,
    new: tuple[str, str],
    reference: tuple[str, str],
    noassist_phase: str,
) -> HypothesisResult:
    """H1 and H3: ``new`` no worse than ``reference``, and both below No Assist."""

    def run() -> HypothesisResult:
        tests, s_new, s_ref, s_na = _noninferior_family(
            trials, spec, new=new, reference=reference, noassist_phase=noassist_phase
        )
        supported = all(_significant(t, spec.alpha) for t in tests)
        summary = (
            f"{name} {_decision(supported)} (n = {tests[0].n} participants). Mean {spec.dv}: "
            f"{_mean_text(new[1], s_new)}, {_mean_text(reference[1], s_ref)}, "
            f"{_mean_text(spec.noassist, s_na)}. {_verdicts(tests)}.{note}"
        )
        return HypothesisResult(name, claim, supported, tests, summary)

    return _guard(name, claim, run)


# ---------------------------------------------------------------------------------------------
# H2: learning over retraining rounds


def _h2(trials: pd.DataFrame, spec: HypothesisSpec, note: str) -> HypothesisResult:
    dv, last = spec.dv, spec.n_rounds
    claim = (
        f"On the new tasks ({spec.learn_phase}), the {dv} of {spec.sari} falls over the "
        f"{spec.n_rounds} retraining rounds (rounds of {spec.round_size} repetitions per task) "
        f"and its round {last} is below {spec.noassist}; supported iff the mixed-model slope "
        f"over repetitions is significantly negative or round {last} is significantly below "
        f"round 1, and round {last} is significantly below {spec.noassist} (one-sided, "
        f"{spec.alpha:g}, Holm over the family including the omnibus rm-ANOVA/Friedman test)."
    )

    def run() -> HypothesisResult:
        rows = _rows(trials, spec.learn_phase, spec.sari, dv).dropna(subset=[dv])
        rows = rows.assign(round=rows["repetition"].astype(int) // spec.round_size + 1)
        rows = rows[rows["round"] <= spec.n_rounds]
        present = sorted(int(r) for r in rows["round"].unique())
        if present != list(range(1, spec.n_rounds + 1)):
            reps = spec.n_rounds * spec.round_size
            raise _MissingData(
                f"{spec.sari} in {spec.learn_phase!r} covers round(s) {present}, "
                f"expected 1..{spec.n_rounds} (repetitions 0..{reps - 1})"
            )
        by_round = rows.groupby(["participant", "round"])[dv].mean().reset_index()
        wide = by_round.pivot(index="participant", columns="round", values=dv)
        s_na = _means(trials, spec.learn_phase, spec.noassist, dv)
        label = f"{spec.sari} round {last}"
        omnibus = repeated_measures(
            by_round,
            dv,
            "round",
            "participant",
            comparison=f"{dv} of {spec.sari} over rounds 1-{last} ({spec.learn_phase})",
            alpha=spec.alpha,
        )
        trend = mixed_model_trend(
            rows,
            dv,
            "repetition",
            "participant",
            comparison=f"{dv} of {spec.sari} over repetitions ({spec.learn_phase})",
            alpha=spec.alpha,
            alternative="less",
        )
        first_last = paired_comparison(
            wide[last].to_numpy(),
            wide[1].to_numpy(),
            comparison=f"{dv}: {label} vs {spec.sari} round 1 ({spec.learn_phase})",
            labels=(label, f"{spec.sari} round 1"),
            alpha=spec.alpha,
            alternative="less",
            measure=dv,
        )
        final = paired_comparison(
            *_pair(wide[last], s_na),
            comparison=f"{dv}: {label} vs {spec.noassist} ({spec.learn_phase})",
            labels=(label, spec.noassist),
            alpha=spec.alpha,
            alternative="less",
            measure=dv,
        )
        tests = holm([omnibus, trend, first_last, final])
        _, trend, first_last, final = tests
        falls = _significant(trend, spec.alpha) or _significant(first_last, spec.alpha)
        supported = falls and _significant(final, spec.alpha)
        round_means = ", ".join(_mean_text(f"round {r}", wide[r]) for r in wide.columns)
        summary = (
            f"H2 {_decision(supported)} (n = {final.n} participants). Mean {dv} of {spec.sari} "
            f"by round: {round_means}; {_mean_text(spec.noassist, s_na)}. "
            f"{_verdicts(tests)}.{note}"
        )
        return HypothesisResult("H2", claim, supported, tests, summary)

    return _guard("H2", claim, run)


# ---------------------------------------------------------------------------------------------
# Likert survey


def _likert(survey: pd.DataFrame | None, spec: HypothesisSpec) -> HypothesisResult:
    claim = (
        f"Every survey scale (participant mean of its items) lies above the neutral "
        f"{spec.neutral:g}; supported iff each scale's two-sided one-sample Wilcoxon test is "
        f"significant at {spec.alpha:g} after Holm correction across scales, in the "
        "positive direction."
    )
    if survey is None or survey.empty:
        return HypothesisResult("Likert", claim, False, [], "Not tested: no survey in this run.")
    missing = [c for c in SURVEY_COLUMNS if c not in survey.columns]
    if missing:
        raise HypothesisError(f"survey table: missing column(s) {', '.join(missing)}")
    data = survey.assign(
        participant=survey["participant"].astype(str),
        value=pd.to_numeric(survey["value"], errors="coerce").astype(float),
    )
    synthetic = "synthetic" in data and bool(
        data["synthetic"].astype("boolean").fillna(False).any()
    )
    tests, untested = [], []
    for scale, items in data.groupby("scale", sort=False):
        scores = items.groupby("participant")["value"].mean()
        try:
            test = one_sample_wilcoxon(
                scores.to_numpy(),
                mu=spec.neutral,
                comparison=f"Likert {scale} vs neutral {spec.neutral:g}",
                alpha=spec.alpha,
                label=f"{scale} ratings",
            )
        except StatsError as err:
            untested.append(f"{scale} ({err})")
            continue
        wide = items.pivot_table(index="participant", columns="item", values="value")
        try:
            alpha, (low, high) = cronbach_alpha(wide)
        except StatsError:
            alpha, low, high = math.nan, math.nan, math.nan
        extra = {**test.extra, "cronbach_alpha": alpha, "alpha_ci_low": low}
        extra.update({"alpha_ci_high": high, "n_items": float(wide.shape[1])})
        extra["synthetic"] = synthetic
        if synthetic:
            extra["note"] = "synthetic answers: not evidence"
        tests.append(replace(test, extra=extra))
    tests = holm(tests)
    supported = bool(tests) and not untested
    supported = supported and all(
        _significant(t, spec.alpha) and float(t.extra["median"]) > spec.neutral for t in tests
    )
    parts = [
        f"{t.comparison.split(' vs ')[0].removeprefix('Likert ')}: median "
        f"{float(t.extra['median']):.2f}, {t.report}, "
        f"Cronbach's α = {_coefficient(float(t.extra['cronbach_alpha']))}"
        for t in tests
    ]
    summary = (
        ("Synthetic answers: not evidence. " if synthetic else "")
        + f"Likert {_decision(supported)} ({len(tests)} scale(s)). "
        + "; ".join(parts)
        + "."
        + (f" Not tested: {'; '.join(untested)}." if untested else "")
    )
    return HypothesisResult("Likert", claim, supported, tests, summary)


# ---------------------------------------------------------------------------------------------
# Entry point


def _guard(name: str, claim: str, run: Callable[[], HypothesisResult]) -> HypothesisResult:
    """Run one hypothesis; missing or untestable data give an unsupported result."""
    try:
        return run()
    except (_MissingData, StatsError) as err:
        return HypothesisResult(name, claim, False, [], f"Not tested: {err}.")


def evaluate(
    trials: pd.DataFrame,
    survey: pd.DataFrame | None = None,
    *,
    spec: HypothesisSpec = HypothesisSpec(),  # noqa: B008 - frozen, so a safe default
) -> list[HypothesisResult]:
    """Evaluate H1, H2, H3 and the Likert survey on one run.

    Args:
        trials: One row per trial with at least ``participant, phase, condition,
            repetition`` and ``spec.dv``.
        survey: One row per answer (``participant, scale, item, value``, optionally
            ``synthetic``), or None.
        spec: Phase and condition names and decision parameters.

    Returns:
        ``[H1, H2, H3, Likert]``; a hypothesis whose data are missing is not supported
        and its summary says what is missing.

    Raises:
        HypothesisError: If a table lacks a required column.
    """
    data = _check_trials(trials, spec.dv)
    n_nan = data.groupby("phase", sort=False)[spec.dv].apply(lambda s: int(s.isna().sum()))

    def note(*phases: str) -> str:
        return _dropped_note(sum(int(n_nan.get(p, 0)) for p in phases), spec.dv)

    return [
        _h1(data, spec, note(spec.demos_phase, spec.known_phase)),
        _h2(data, spec, note(spec.learn_phase)),
        _h3(data, spec, note(spec.revisit_phase)),
        _likert(survey, spec),
    ]
