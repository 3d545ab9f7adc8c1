"""Profile-likelihood intervals, the motor nuisances of the rule, and the coverage statistics.

Oracles: a Gaussian likelihood's profile interval is the textbook one, a likelihood
flat on one side gives an open (one-sided) profile, and the exact binomial numbers
match their closed forms.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from study.calibrate.coverage import coverage_test
from study.calibrate.estimate import Estimate
from study.calibrate.nuisance import widen
from study.calibrate.profile import CHI2_HALF, profile_interval
from study.calibrate.recovery import summarize
from study.calibrate.rule import RANGES
from study.calibrate.streams import TrialStream
from study.people.config import SimulatedConfig
from study.trial.teleop import InterfaceConfig

BOUNDS = [(-10.0, 10.0), (-10.0, 10.0)]


def test_a_gaussian_profile_interval_is_the_mean_plus_minus_1_96_se() -> None:
    rng = np.random.default_rng(3)
    data = rng.normal(1.3, 2.0, 400)

    # unknown mean and log sd: the mean's profile interval is mean +- sqrt(chi2) * sd_mle / sqrt(n)
    def nll(x: np.ndarray) -> float:
        sd = np.exp(x[1])
        return float(np.sum(0.5 * ((data - x[0]) / sd) ** 2) + len(data) * x[1])

    mle = np.array([np.mean(data), np.log(np.std(data))])
    prof = profile_interval(nll, mle, 0, BOUNDS)
    se = np.std(data) / np.sqrt(len(data))
    half = np.sqrt(2 * CHI2_HALF) * se  # profile of a normal mean with the sd profiled out
    exact = np.sqrt(np.exp(2 * CHI2_HALF / len(data)) - 1) * np.std(data)
    assert prof.best == pytest.approx(np.mean(data), abs=1e-3)
    assert prof.low == pytest.approx(np.mean(data) - exact, abs=1e-3)
    assert prof.high == pytest.approx(np.mean(data) + exact, abs=1e-3)
    assert exact == pytest.approx(half, rel=0.01)
    assert not (prof.open_low or prof.open_high)


def test_a_likelihood_flat_above_a_bound_gives_an_open_profile() -> None:
    # like the gain with no step near the goal: every value above 2 explains the data
    def nll(x: np.ndarray) -> float:
        return float(50.0 * max(0.0, 2.0 - x[0]) ** 2 + 0.5 * x[1] ** 2)

    prof = profile_interval(nll, np.array([5.0, 0.3]), 0, BOUNDS)
    assert prof.open_high and not prof.open_low
    assert prof.high == 10.0
    assert prof.low == pytest.approx(2.0 - np.sqrt(CHI2_HALF / 50.0), abs=1e-3)


@pytest.mark.parametrize(("covered", "n"), [(20, 20), (17, 20), (12, 20), (0, 5)])
def test_the_coverage_test_is_the_exact_binomial(covered: int, n: int) -> None:
    from scipy import stats

    out = coverage_test(covered, n)
    assert out["p_below"] == pytest.approx(stats.binom.cdf(covered, n, 0.95))
    if 0 < covered < n:  # Clopper-Pearson ends are beta quantiles
        assert out["ci_low"] == pytest.approx(stats.beta.ppf(0.025, covered, n - covered + 1))
        assert out["ci_high"] == pytest.approx(stats.beta.ppf(0.975, covered + 1, n - covered))
    assert out["verdict"] == ("below nominal" if out["p_below"] < 0.05 else "consistent")


def test_impossible_coverage_counts_are_refused() -> None:
    with pytest.raises(ValueError, match="covered <= n"):
        coverage_test(5, 3)


def test_the_summary_tests_each_parameter_and_all_identified_ones() -> None:
    rows = [
        {
            "participant": f"S{i}",
            "parameter": p,
            "truth": 1.0,
            "estimate": 1.0,
            "low": 0.0,
            "high": 2.0,
            "identifiable": ident,
            "covered": cov,
        }
        for i in range(10)
        for p, ident, cov in (("a", True, i < 9), ("b", i < 4, i < 2))
    ]
    out = summarize(pd.DataFrame(rows)).set_index("parameter")
    assert out.loc["a", "covered"] == 9 and out.loc["a", "identified"] == 10
    assert out.loc["b", "identified"] == 4 and out.loc["b", "covered"] == 2
    assert out.loc["all", "identified"] == 14 and out.loc["all", "covered"] == 11
    assert out.loc["all", "p_below"] == pytest.approx(coverage_test(11, 14)["p_below"])


def _stream() -> TrialStream:
    n = 5
    ee = np.tile([0.4, 0.0, 0.3], (n, 1))
    return TrialStream(
        "t1",
        "notepad",
        "bayes",
        True,
        True,
        0.02,
        ee,
        np.zeros((n, 3)),
        np.zeros(n, bool),
        np.zeros(n),
        np.tile([0.6, 0.1, 0.1], (n, 1)),
        np.zeros((n, 3)),
    )


def test_the_rule_intervals_widen_by_the_motor_intervals_they_are_told_through() -> None:
    cfg = SimulatedConfig(speed=0.8, delay=0.2, impatience=2.0, agree_speed=0.5)
    rule = {
        "impatience": Estimate("impatience", 2.0, 1.9, 2.1, "replay-bootstrap", True),
        "agree_speed": Estimate("agree_speed", 0.5, 0.45, 0.55, "replay-bootstrap", True),
        "patience": Estimate("patience", 0.1, 0.08, 0.12, "replay-bootstrap", True),
    }
    motor = {
        "speed": Estimate("speed", 0.8, 0.7, 0.9, "profile", True),
        "delay": Estimate("delay", 0.2, 0.18, 0.22, "profile", True),
    }
    out = widen(rule, motor, [_stream()], cfg, InterfaceConfig(), RANGES)
    assert out["patience"] == rule["patience"]
    assert out["agree_speed"].low == pytest.approx(0.45 * 0.8 / 0.9)
    assert out["agree_speed"].high == pytest.approx(0.55 * 0.8 / 0.7)
    imp = out["impatience"]
    assert imp.value == 2.0 and imp.low < 1.9 and imp.high > 2.1
    exact = {
        k: widen(
            rule,
            {
                **motor,
                "speed": Estimate("speed", 0.8, 0.8, 0.8, "p", True),
                "delay": Estimate("delay", 0.2, 0.2, 0.2, "p", True),
            },
            [_stream()],
            cfg,
            InterfaceConfig(),
            RANGES,
        )[k]
        for k in rule
    }
    assert (exact["impatience"].low, exact["impatience"].high) == (1.9, 2.1)
