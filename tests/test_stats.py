"""Statistics against values computed by hand and an independent computation with scipy."""

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from navbench.stats import (
    bootstrap,
    failure_breakdown,
    paired_comparison,
    spl,
    success_rate,
    summarise_method,
    wilson_interval,
)


def wilson_by_hand(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize(("k", "n"), [(94, 100), (100, 100), (0, 10), (7, 13)])
def test_wilson_interval_matches_the_formula(k, n):
    assert wilson_interval(k, n) == pytest.approx(wilson_by_hand(k, n), abs=1e-12)


def test_success_rate_of_no_episodes_is_not_applicable():
    assert success_rate([]).value is None and wilson_interval(0, 0) == (None, None)
    est = success_rate([True] * 94 + [False] * 6)
    assert est.value == 0.94 and est.n == 100 and est.low < 0.94 < est.high


def test_bootstrap_matches_an_independent_resampling():
    values = np.random.default_rng(0).normal(750, 30, 80)
    est = bootstrap(values, "mean")
    assert est.value == pytest.approx(values.mean())
    # An independent percentile bootstrap written with numpy alone.
    rng = np.random.default_rng(99)
    means = rng.choice(values, (20000, values.size)).mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    assert est.low == pytest.approx(low, abs=1.5) and est.high == pytest.approx(high, abs=1.5)
    # And the textbook normal interval agrees for a mean of 80 normal values.
    half = scipy_stats.norm.ppf(0.975) * values.std(ddof=1) / math.sqrt(values.size)
    assert est.high - est.low == pytest.approx(2 * half, rel=0.15)
    assert bootstrap(values, "mean") == est  # a fixed random state: the same interval again


def test_bootstrap_edge_cases():
    assert bootstrap([], "mean").value is None
    one = bootstrap([5.0], "median")
    assert (one.value, one.low, one.high, one.n) == (5.0, 5.0, 5.0, 1)
    assert bootstrap([1.0, 2.0, 3.0, None], "median").value == 2.0


def rows(algorithm, outcomes, lengths, optimal=100.0):
    return [
        {
            "algorithm": algorithm,
            "scenario_id": f"s{i}",
            "success": o == "goal",
            "outcome": o,
            "path_length": length,
            "optimal_length": optimal,
            "optimality_ratio": length / optimal if optimal else None,
            "steps": 10,
            "planning_time_s": None,
        }
        for i, (o, length) in enumerate(zip(outcomes, lengths))
    ]


def test_spl_by_hand():
    episodes = rows("m", ["goal", "goal", "timeout", "goal"], [100.0, 125.0, 30.0, 90.0])
    # 1, 100/125, 0 (failed), 1 (a path shorter than the optimum counts as optimal)
    assert spl(episodes) == pytest.approx((1 + 0.8 + 0 + 1) / 4)


def test_summary_excludes_failed_episodes_from_path_length():
    episodes = rows("m", ["goal", "timeout", "goal"], [110.0, 5.0, 130.0])
    summary = summarise_method(episodes)
    assert summary["path_length_mean"].value == pytest.approx(120.0)
    assert summary["path_length_mean"].n == 2
    assert summary["planning_time_s_mean"].value is None  # n/a, never 0
    assert failure_breakdown(episodes) == {"timeout": 1}


def test_paired_comparison_counts_wins_ties_and_losses_over_both_solved():
    a = rows("a", ["goal", "goal", "goal", "collision"], [100.0, 120.0, 130.0, 10.0])
    b = rows("b", ["goal", "goal", "timeout", "goal"], [110.0, 120.0, 90.0, 150.0])
    p = paired_comparison(a + b, "a", "b")
    assert p.scenarios == 2 and (p.wins, p.ties, p.losses) == (1, 1, 0)
    assert p.mean_difference.value == pytest.approx(-5.0)


def test_spl_of_a_start_inside_the_goal_disc_is_one():
    episodes = rows("m", ["goal"], [0.0], optimal=0.0)
    assert spl(episodes) == 1.0


def test_paired_comparison_with_a_loss_names_both_methods():
    a = rows("a", ["goal"] * 4, [100.0, 120.0, 140.0, 90.0])
    b = rows("b", ["goal"] * 4, [110.0, 120.0, 130.0, 80.0])
    p = paired_comparison(a + b, "a", "b")
    assert (p.a, p.b, p.metric) == ("a", "b", "path_length")
    assert (p.wins, p.ties, p.losses) == (1, 1, 2)
    assert p.mean_difference.value == pytest.approx(2.5) and p.mean_difference.n == 4
    # A difference within the tolerance is a tie, one just past it is not.
    c = rows("c", ["goal"] * 4, [100.0 + 1e-12, 120.0 - 1e-6, 140.0, 90.0])
    q = paired_comparison(a + c, "a", "c")
    assert (q.wins, q.ties, q.losses) == (0, 3, 1)


def test_the_paired_tests_at_their_edges():
    from navbench.stats import holm, mcnemar, wilcoxon

    assert wilcoxon([]) is None
    assert wilcoxon([0.0, 0.0, 0.0]) == 1.0  # no difference at all
    ones = [1.0] * 8
    assert wilcoxon(ones) == pytest.approx(scipy_stats.wilcoxon(ones).pvalue)
    with_zeros = [0.0] * 10 + [float(x) for x in np.linspace(-0.5, 2.0, 30)]
    assert wilcoxon(with_zeros) == pytest.approx(
        scipy_stats.wilcoxon(with_zeros, zero_method="pratt").pvalue  # zeros ranked (Pratt)
    )
    dropped = scipy_stats.wilcoxon(with_zeros, zero_method="wilcox").pvalue
    assert wilcoxon(with_zeros) != pytest.approx(dropped)
    assert mcnemar(0, 0) == 1.0
    assert mcnemar(10, 0) == pytest.approx(2 * 0.5**10)
    assert mcnemar(3, 7) == pytest.approx(scipy_stats.binomtest(3, 10, 0.5).pvalue)
    # Holm: the smallest times m, then running maxima, capped at 1; None passes through.
    assert holm([0.01, None, 0.04, 0.03]) == pytest.approx([0.03, None, 0.06, 0.06])
    assert holm([0.6, 0.7]) == [1.0, 1.0]
    # A family larger than its p-values (tests that had nothing to test) is stricter.
    assert holm([0.01, 0.02], family=4) == pytest.approx([0.04, 0.06])


def test_bootstrap_drops_what_is_not_a_number_and_degenerates_only_when_constant():
    empty = bootstrap([], "mean")
    assert (empty.value, empty.low, empty.high, empty.n) == (None, None, None, 0)
    assert bootstrap([1.0, float("nan"), 3.0], "mean").n == 2
    same = bootstrap([2.0, 2.0, 2.0], "mean")
    assert (same.value, same.low, same.high, same.n) == (2.0, 2.0, 2.0, 3)
    two = bootstrap([1, 3], "mean")  # integers count as numbers
    assert two.value == 2.0 and two.low < two.high and two.n == 2
    assert isinstance(two.value, float)


def test_the_bootstrap_is_scipys_percentile_interval_with_the_documented_settings():
    from navbench.stats import BOOTSTRAP_RESAMPLES, RANDOM_STATE

    values = np.random.default_rng(7).normal(50.0, 9.0, 40)
    for statistic, fn in (("mean", np.mean), ("median", np.median)):
        ours = bootstrap(values, statistic)
        theirs = scipy_stats.bootstrap(
            (values,),
            fn,
            confidence_level=0.95,
            n_resamples=BOOTSTRAP_RESAMPLES,
            method="percentile",
            random_state=np.random.default_rng(RANDOM_STATE),
        ).confidence_interval
        assert (ours.low, ours.high) == pytest.approx((theirs.low, theirs.high), rel=1e-12)
        assert ours.value == pytest.approx(fn(values))
    wide, narrower = bootstrap(values, "mean"), bootstrap(values, "mean", confidence=0.5)
    assert narrower.high - narrower.low < wide.high - wide.low


def test_the_summary_gives_medians_of_the_solved_too():
    episodes = rows("m", ["goal", "goal", "timeout", "goal"], [110.0, 130.0, 5.0, 200.0])
    summary = summarise_method(episodes)
    assert summary["path_length_median"].value == 130.0
    assert summary["path_length_mean"].value == pytest.approx(440.0 / 3)


def test_a_declaration_without_a_map_part_is_shown_whole():
    from navbench.schema import short_knowledge

    assert short_knowledge("map: sensed; pose: exact") == "map sensed"
    assert short_knowledge("undeclared") == "undeclared"
