"""H2: the assistant's effort falls over the retraining rounds of the learn phase."""

from __future__ import annotations

from dataclasses import replace

import pandas as pd

from analysis.hypotheses.spec import (
    HypothesisResult,
    HypothesisSpec,
    MissingData,
    guard,
    significant,
)
from analysis.hypotheses.tables import means, pair, rows_of
from analysis.hypotheses.wording import decision, mean_text, verdicts
from analysis.stats import holm, mixed_model_trend, paired_comparison, repeated_measures


def h2(trials: pd.DataFrame, spec: HypothesisSpec, note: str) -> HypothesisResult:
    """H2 on one run: falling effort over the rounds, last round below No Assist."""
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
        rows = rows_of(trials, spec.learn_phase, spec.sari, dv).dropna(subset=[dv])
        rows = rows.assign(round=rows["repetition"].astype(int) // spec.round_size + 1)
        rows = rows[rows["round"] <= spec.n_rounds]
        present = sorted(int(r) for r in rows["round"].unique())
        if present != list(range(1, spec.n_rounds + 1)):
            reps = spec.n_rounds * spec.round_size
            raise MissingData(
                f"{spec.sari} in {spec.learn_phase!r} covers round(s) {present}, "
                f"expected 1..{spec.n_rounds} (repetitions 0..{reps - 1})"
            )
        by_round = rows.groupby(["participant", "round"])[dv].mean().reset_index()
        wide = by_round.pivot(index="participant", columns="round", values=dv)
        s_na = means(trials, spec.learn_phase, spec.noassist, dv)
        label = f"{spec.sari} round {last}"
        omnibus = replace(
            repeated_measures(
                by_round,
                dv,
                "round",
                "participant",
                comparison=f"{dv} of {spec.sari} over rounds 1-{last} ({spec.learn_phase})",
                alpha=spec.alpha,
            ),
            phase=spec.learn_phase,
        )
        trend = replace(
            mixed_model_trend(
                rows,
                dv,
                "repetition",
                "participant",
                comparison=f"{dv} of {spec.sari} over repetitions ({spec.learn_phase})",
                alpha=spec.alpha,
                alternative="less",
            ),
            phase=spec.learn_phase,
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
            *pair(wide[last], s_na),
            comparison=f"{dv}: {label} vs {spec.noassist} ({spec.learn_phase})",
            labels=(label, spec.noassist),
            alpha=spec.alpha,
            alternative="less",
            measure=dv,
        )
        tests = holm([omnibus, trend, first_last, final])
        _, trend, first_last, final = tests
        falls = significant(trend, spec.alpha) or significant(first_last, spec.alpha)
        supported = falls and significant(final, spec.alpha)
        round_means = ", ".join(mean_text(f"round {r}", wide[r]) for r in wide.columns)
        summary = (
            f"H2 {decision(supported)} (n = {final.n} participants). Mean {dv} of {spec.sari} "
            f"by round: {round_means}; {mean_text(spec.noassist, s_na)}. "
            f"{verdicts(tests)}.{note}"
        )
        return HypothesisResult("H2", claim, supported, tests, summary)

    return guard("H2", claim, run)
