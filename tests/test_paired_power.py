"""Paired proportions across a sweep's points: Tango's interval, McNemar's test, the table."""

from __future__ import annotations

import math
from itertools import product

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats
from statsmodels.stats.contingency_tables import mcnemar

from analysis.power.paired import PAIRED_COLUMNS, paired_table
from analysis.power.simulated import SimulatedPowerError
from analysis.stats.binomial import BinomialError
from analysis.stats.paired_binomial import PairedCounts, mcnemar_exact, paired_interval

counts = st.tuples(*[st.integers(0, 30)] * 4).filter(lambda c: sum(c) > 0)


@given(counts)
def test_the_interval_holds_the_difference_and_mirrors_when_the_settings_swap(c) -> None:
    a, b, cc, d = c
    low, high = paired_interval(PairedCounts(a, b, cc, d))
    diff = (b - cc) / sum(c)
    assert -1.0 <= low <= diff <= high <= 1.0
    mirrored = paired_interval(PairedCounts(a, cc, b, d))
    assert mirrored == pytest.approx((-high, -low), abs=1e-12)


def test_every_pair_concordant_still_gives_an_interval_around_zero() -> None:
    for table in ((6, 0, 0, 4), (1, 0, 0, 1)):
        low, high = paired_interval(PairedCounts(*table))
        assert low < -0.2 and high > 0.2  # a Wald interval would be the point [0, 0]


def test_the_published_example_of_airway_hyper_responsiveness() -> None:
    # Bentur et al.'s 21 children (1 both, 1 before only, 7 after only, 12 neither), whose
    # Tango score interval Fagerland, Lydersen and Laake give as -0.517 to -0.026
    low, high = paired_interval(PairedCounts(1, 1, 7, 12))
    assert (round(low, 3), round(high, 3)) == (-0.517, -0.026)


@given(counts)
def test_zero_is_outside_exactly_when_mcnemars_asymptotic_test_rejects(c) -> None:
    a, b, cc, d = c
    low, high = paired_interval(PairedCounts(a, b, cc, d))
    z = stats.norm.ppf(0.975)
    statistic = abs(b - cc) / math.sqrt(b + cc) if b + cc else 0.0
    if abs(statistic - z) > 1e-9:  # not on the boundary
        assert (low <= 0.0 <= high) == (statistic < z)


def test_at_large_n_it_meets_the_wald_interval() -> None:
    c = PairedCounts(40_000, 9_000, 6_000, 45_000)
    n, diff = c.n, c.difference
    se = math.sqrt(((c.first + c.second) / n - diff**2) / n)
    z = stats.norm.ppf(0.975)
    assert paired_interval(c) == pytest.approx((diff - z * se, diff + z * se), abs=2e-4)


def _coverage(p: tuple[float, float, float, float], n: int) -> float:
    """Exact coverage of the true difference: every table of n pairs, by its probability."""
    truth = p[1] - p[2]
    covered = 0.0
    for a, b, c in product(range(n + 1), repeat=3):
        d = n - a - b - c
        if d < 0:
            continue
        prob = stats.multinomial.pmf([a, b, c, d], n, p)
        low, high = paired_interval(PairedCounts(a, b, c, d))
        covered += prob * (low <= truth <= high)
    return covered


def test_its_exact_coverage_is_near_nominal_for_sweep_sized_studies() -> None:
    # true tables: (both, first only, second only, neither) for power near 0.2, 0.5, 0.8
    truths = [(0.4, 0.1, 0.1, 0.4), (0.7, 0.1, 0.05, 0.15), (0.1, 0.15, 0.05, 0.7)]
    cover = np.array([_coverage(p, n) for p in truths for n in (10, 20)])
    assert cover.mean() >= 0.93
    assert cover.min() >= 0.88


@pytest.mark.parametrize(("b", "c"), [(0, 0), (3, 0), (2, 7), (10, 10), (1, 12)])
def test_mcnemar_matches_statsmodels_exact_test(b, c) -> None:
    table = [[5, b], [c, 4]]
    expected = mcnemar(table, exact=True).pvalue if b + c else 1.0
    assert mcnemar_exact(PairedCounts(5, b, c, 4)) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("bad", [(0, 0, 0, 0), (-1, 2, 3, 4), (1.5, 2, 3, 4)])
def test_counts_that_are_no_table_are_refused(bad) -> None:
    with pytest.raises(BinomialError):
        PairedCounts(*bad)


def _record(point: int, study: int, h1: bool, h2: bool, n: int = 8) -> dict:
    word = {True: "supported", False: "not supported"}
    return {"point": point, "study": study, "n": n, "seed": study,
            "verdicts": {"H1": word[h1], "H2": word[h2]}}  # fmt: skip


def test_the_table_pairs_studies_by_their_seed_and_compares_with_the_reference() -> None:
    ref = [_record(1, s, h1, True) for s, h1 in enumerate([1, 1, 0, 0, 1, 0])]
    other = [_record(0, s, h1, s < 2) for s, h1 in enumerate([1, 0, 1, 1, 1, 0, 1])]
    table = paired_table([*other, *ref], reference=1)
    assert list(table.columns) == list(PAIRED_COLUMNS)
    h1 = table[table["hypothesis"] == "H1"].iloc[0]
    # study 6 has no partner at the reference, so six pairs count
    assert (h1["studies"], h1["both"], h1["only_point"], h1["only_reference"], h1["neither"]) == (
        6, 2, 2, 1, 1,
    )  # fmt: skip
    assert h1["difference"] == pytest.approx(1 / 6)
    h2 = table[table["hypothesis"] == "H2"].iloc[0]
    assert h2["difference"] == pytest.approx(-4 / 6) and h2["p"] == pytest.approx(0.125)
    holm = [min(1.0, 2 * min(table["p"])), max(table["p"])]
    assert sorted(table["p_holm"]) == pytest.approx(sorted(max(holm[0], p) for p in holm))


def test_a_reference_without_records_is_named() -> None:
    with pytest.raises(SimulatedPowerError, match="reference point 3"):
        paired_table([_record(0, 0, True, True)], reference=3)


def test_the_figure_draws_one_row_per_setting_and_refuses_an_empty_table() -> None:
    from analysis.figures import FigureError, paired_power_figure

    ref = [_record(1, s, h1, True) for s, h1 in enumerate([1, 1, 0, 0, 1, 0])]
    others = [_record(p, s, h1, s < 2) for p in (0, 2) for s, h1 in enumerate([1, 0, 1, 1, 1, 0])]
    table = paired_table([*others, *ref], reference=1)
    fig = paired_power_figure(table, {0: "fixed", 1: "varied", 2: "doubled"})
    first = fig.axes[0]
    assert [t.get_text() for t in first.get_yticklabels()] == ["fixed", "doubled"]
    assert "varied" in first.get_xlabel()
    with pytest.raises(FigureError, match="empty"):
        paired_power_figure(table.iloc[0:0])
