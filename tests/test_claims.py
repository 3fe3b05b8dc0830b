"""The statistics behind who wins: paired differences of success (Newcombe), Hodges-Lehmann
with Wilcoxon-Pratt, equivalence (TOST), the smallest detectable difference, the scenario as
the unit (clusters). The decision rule and the mean's tests: tests/test_verdicts.py."""

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from navbench.stats import Estimate, success_rate, summarise_method, wilson_interval
from navbench.stats.differences import (
    Difference,
    _exp,
    detectable_shift,
    detectable_success,
    fewest_discordant,
    hodges_lehmann,
    mean_difference,
    newcombe_interval,
    shift_difference,
    signed_rank_null,
    success_difference,
    tost_mean,
    tost_success,
)
from navbench.stats.intervals import _cluster_bootstrap, bootstrap, wilson_bounds
from navbench.stats.paired import mcnemar, paired_comparison

Z = scipy_stats.norm.ppf(0.975)


def test_wilson_with_a_fractional_count_is_scipys_on_whole_ones():
    for k, n in ((0, 7), (3, 7), (7, 7), (41, 50)):
        assert wilson_bounds(k, n) == pytest.approx(wilson_interval(k, n))


def test_mcnemar_is_statsmodels_exact_test():
    contingency = pytest.importorskip("statsmodels.stats.contingency_tables")
    for b, c in ((8, 0), (7, 1), (5, 5), (12, 3)):
        theirs = contingency.mcnemar([[20, b], [c, 9]], exact=True).pvalue
        assert mcnemar(b, c) == pytest.approx(theirs)


def test_newcombe_by_hand_when_every_pair_is_discordant_one_way():
    # p1 = 1, p2 = 0, no correlation (margins empty): each Wilson bound is z^2 / (n + z^2)
    # from its rate, so the lower limit is 1 - sqrt(2) z^2 / (n + z^2).
    n = 10
    low, high = newcombe_interval(0, n, 0, 0)
    assert low == pytest.approx(1 - math.sqrt(2) * Z**2 / (n + Z**2)) and high == 1.0
    assert newcombe_interval(0, 0, n, 0) == pytest.approx((-1.0, -low))


def test_newcombe_by_hand_with_an_empty_margin():
    # Wilson 12/12 is [0.7575, 1], 4/12 is [0.1381, 0.6094], no correlation (a margin is
    # empty): 2/3 - sqrt(0.2425^2 + 0.2761^2), 2/3 + (1/3 - 0.1381).
    low, high = newcombe_interval(4, 8, 0, 0)
    assert low == pytest.approx(2 / 3 - math.hypot(0.2425, 0.2761), abs=2e-4)
    assert high == pytest.approx(2 / 3 + (1 / 3 - 0.1381), abs=2e-4)


def test_newcombe_covers_the_true_paired_difference_95_percent_of_the_time():
    rng = np.random.default_rng(7)
    # Correlated paired successes: p1 = 0.8, p2 = 0.7.
    cells = np.array([0.65, 0.15, 0.05, 0.15])
    covered = 0
    trials = 2000
    for _ in range(trials):
        table = rng.multinomial(60, cells)
        low, high = newcombe_interval(*map(int, table))
        covered += low <= 0.1 <= high
    assert 0.93 <= covered / trials <= 0.975


def test_hodges_lehmann_is_the_median_of_walsh_averages_and_inverts_the_exact_test():
    assert hodges_lehmann([1, 2, 3]).value == 2.0  # Walsh: 1, 1.5, 2, 2, 2.5, 3
    d = np.random.default_rng(3).normal(0.4, 1.0, 16)
    estimate = hodges_lehmann(d)
    assert estimate.low < estimate.value < estimate.high
    # A shift inside the interval is not rejected by scipy's exact signed-rank test at 5 %;
    # one just outside it is.
    for theta, rejected in (
        (estimate.low + 1e-6, False),
        (estimate.high - 1e-6, False),
        (estimate.low - 1e-3, True),
        (estimate.high + 1e-3, True),
    ):
        p = scipy_stats.wilcoxon(d - theta, method="exact").pvalue
        assert bool(p < 0.05) == rejected, (theta, p)


def test_a_shift_reads_the_signed_ranks_and_a_mean_difference_the_mean():
    # B is higher on 27 of 30 episodes, by a little; A is higher on 3, by a lot.
    differences = [0.05 + 0.001 * i for i in range(27)] + [-0.9, -0.95, -1.0]
    assert np.mean(differences) < 0
    shift = shift_difference(differences)
    assert shift.direction == 1 and shift.estimate.value > 0 and shift.p < 0.05
    one_sided = scipy_stats.wilcoxon(differences, alternative="greater").pvalue
    assert one_sided < 0.01
    # The quantity a mean claim names: its direction, estimate and test are the mean's.
    mean = mean_difference(differences, 0.05)
    assert mean.direction == -1 and mean.estimate.value == pytest.approx(np.mean(differences))
    assert mean.test == "sign-flip" and mean.p > 0.05  # three large losses against 27 gains


def test_tost_claims_equivalence_only_with_enough_episodes():
    assert tost_success((300, 0, 0, 0), 0.05) < 0.05
    assert tost_success((10, 0, 0, 0), 0.05) > 0.05  # ten agreeing episodes prove little
    # Its p-value is the alpha at which the (1 - 2 alpha) interval touches the margin.
    p = tost_success((100, 0, 0, 0), 0.05)
    assert newcombe_interval(100, 0, 0, 0, 1 - 2 * p)[1] == pytest.approx(0.05, abs=1e-6)
    close = mean_difference(list(np.linspace(-0.01, 0.01, 40)), 0.05)
    far = mean_difference(list(np.linspace(0.08, 0.12, 40)), 0.05)
    assert close.tost_p < 0.05 and far.tost_p > 0.5
    # A different but small success rate is not called equivalent with a wide interval.
    wide = success_difference([True] * 20, [True] * 18 + [False] * 2, 0.05)
    assert wide.tost_p > 0.05 and wide.p > 0.05


def test_the_smallest_detectable_difference_needs_all_discordant_episodes_one_way():
    # 16 comparisons: the most extreme needs 10 against 0 (2 / 2^10 < 0.05 / 16 < 2 / 2^9).
    assert detectable_success(50, 0.05, 16) == pytest.approx(10 / 50)
    assert detectable_success(300, 0.05, 1) == pytest.approx(6 / 300)
    assert detectable_success(5, 0.05, 16) is None  # five episodes can never show it


def test_the_scenario_is_the_unit_when_planner_seeds_repeat_it():
    # 5 scenarios x 3 seeds, all solved: 15 episodes would give Wilson [0.80, 1.00]; the
    # scenarios give [0.57, 1.00].
    successes = [True] * 15
    scenarios = [f"s{i // 3}" for i in range(15)]
    pooled = success_rate(successes)
    clustered = success_rate(successes, clusters=scenarios)
    assert pooled.low == pytest.approx(0.796, abs=1e-3) and pooled.n == 15
    assert clustered.low == pytest.approx(wilson_interval(5, 5)[0]) and clustered.n == 5
    assert clustered.low == pytest.approx(0.566, abs=1e-3)
    assert clustered.value == 1.0 and clustered.high == 1.0
    rows = [
        {"success": True, "outcome": "goal", "path_length": 100.0 + i, "scenario_hash": s}
        for i, s in enumerate(scenarios)
    ]
    assert summarise_method(rows)["success"] == clustered
    assert summarise_method(rows)["path_length_mean"].n == 5
    # The median's interval resamples the scenarios too.
    clusters = [f"{s}" for s in scenarios]
    median = summarise_method(rows)["path_length_median"]
    assert median.n == 5
    assert median == bootstrap([r["path_length"] for r in rows], "median", clusters=clusters)
    assert median != bootstrap([r["path_length"] for r in rows], "median")


def test_a_cluster_bootstrap_of_single_values_is_the_ordinary_bootstrap():
    values = np.random.default_rng(0).normal(size=20)
    for statistic, fn in (("mean", np.mean), ("median", np.median)):
        ordinary = bootstrap(list(values), statistic)
        clustered = _cluster_bootstrap(values, list(range(20)), fn, float(fn(values)), 0.95, 12345)
        assert clustered == ordinary
    # Whole clusters are drawn: identical values within a scenario widen nothing, and the
    # interval is that of the scenarios' values.
    repeated = np.repeat(values[:6], 3)
    clusters = [i // 3 for i in range(18)]
    assert bootstrap(list(repeated), clusters=clusters).n == 6
    whole, scenarios = bootstrap(list(repeated), clusters=clusters), bootstrap(list(values[:6]))
    assert (whole.value, whole.low, whole.high) == pytest.approx(
        (scenarios.value, scenarios.low, scenarios.high)
    )


def test_a_success_difference_carries_every_part_of_its_verdict():
    first = [True] * 12 + [False] * 8
    second = [True] * 5 + [False] * 15  # 7 solved by the first only, none by the second only
    d = success_difference(first, second, 0.05, family=3)
    assert d.estimate.value == pytest.approx(7 / 20) and d.estimate.n == 20
    assert (d.estimate.low, d.estimate.high) == pytest.approx(newcombe_interval(5, 7, 0, 8))
    assert d.p == mcnemar(7, 0) and d.direction == 1 and d.margin == 0.05
    assert d.tost_p == tost_success((5, 7, 0, 8), 0.05)
    assert d.detectable == pytest.approx(7 / 20)  # 2 / 2^7 < 0.05 / 3 < 2 / 2^6
    assert success_difference(second, first, 0.05).direction == -1
    assert success_difference(first, first, 0.05).direction == 0
    empty = success_difference([], [], 0.05)
    assert (empty.estimate, empty.p, empty.direction, empty.tost_p) == (
        Estimate(None, None, None, 0),
        None,
        0,
        None,
    )
    assert empty.margin == 0.05 and empty.detectable is None
    with pytest.raises(ValueError, match="differ in length: 2 and 1"):
        success_difference([True, False], [True], 0.05)


def test_a_shift_difference_keeps_its_zero_differences_as_pratt_does():
    differences = [0.0, 0.0, 1.0, 2.0, 3.5, -0.5, 1.5]
    d = shift_difference(differences)
    assert d.estimate == hodges_lehmann(differences) and d.estimate.n == 7
    assert d.p == pytest.approx(scipy_stats.wilcoxon(differences, zero_method="pratt").pvalue)
    assert d.test == "Wilcoxon-Pratt" and d.direction == 1 and d.tost_p is None
    # Dropping the zeros, as Wilcoxon did, shifts the estimate away from 0.
    assert hodges_lehmann([x for x in differences if x]).value > d.estimate.value
    assert shift_difference([-x for x in differences]).direction == -1
    zeros = shift_difference([0.0, 0.0, 0.0])
    assert zeros.p == 1.0 and zeros.direction == 0 and zeros.estimate.value == 0.0
    empty = shift_difference([])
    assert (empty.estimate, empty.p, empty.tost_p, empty.detectable) == (
        Estimate(None, None, None, 0),
        None,
        None,
        None,
    )
    # The detectable shift: (z(1 - a / 2m) + z(0.8)) sd / sqrt(n), the sample sd.
    z = scipy_stats.norm.ppf(1 - 0.05 / 4) + scipy_stats.norm.ppf(0.8)
    sd = np.std(differences, ddof=1)
    assert detectable_shift(np.asarray(differences), 0.05, 2) == pytest.approx(
        z * sd / math.sqrt(7)
    )
    assert detectable_shift(np.asarray([1.0]), 0.05) is None
    assert mean_difference(differences, 0.25, family=2).detectable == pytest.approx(
        detectable_shift(np.asarray(differences), 0.05, 2)
    )


def _values(estimate):
    return estimate.value, estimate.low, estimate.high


def test_the_smallest_detectable_difference_at_the_boundary():
    # 2 x 0.5^5 is exactly 0.0625: at that alpha five discordant episodes are not enough.
    assert detectable_success(100, 0.0625) == pytest.approx(6 / 100)
    assert detectable_success(6, 0.0625) == 1.0 and detectable_success(5, 0.0625) is None
    assert detectable_success(0, 0.05) is None
    # Just above the boundary five suffice.
    assert detectable_success(100, 0.0626) == pytest.approx(5 / 100)


def test_tost_of_a_table_that_is_nowhere_near_equivalent_is_one():
    assert tost_success((0, 10, 0, 0), 0.05) == 1.0
    assert 0 < tost_success((200, 2, 1, 0), 0.05) < 0.05
    # TOST of a mean: the larger of the two one-sided t tests against the margins.
    d = np.asarray([0.3, 0.4, 0.5])
    lower = scipy_stats.ttest_1samp(d, -0.05, alternative="greater").pvalue
    upper = scipy_stats.ttest_1samp(d, 0.05, alternative="less").pvalue
    assert tost_mean(d, 0.05) == pytest.approx(max(lower, upper))
    assert tost_mean(np.asarray([0.01, 0.01]), 0.05) == 0.0  # no spread, inside the margin
    assert tost_mean(np.asarray([0.1]), 0.05) == 1.0


def test_the_summary_gives_success_at_twice_the_cap_and_the_all_episode_metrics():
    rows = [
        {"success": True, "outcome": "goal", "extended_success": True, "barn_score": 0.4},
        {"success": False, "outcome": "timeout", "extended_success": True, "barn_score": 0.0},
        {"success": False, "outcome": "timeout", "extended_success": False, "barn_score": 0.0},
        {"success": False, "outcome": "no_path", "extended_success": None, "barn_score": None},
    ]
    for i, r in enumerate(rows):
        r.update(scenario_hash=f"s{i // 2}", path_length=100.0, near_miss_steps=i)
    s = summarise_method(rows)
    # Two scenarios: (1 + 1) / 2 and (0 + 0) / 2 at twice the cap; 1/2 and 0/2 at the cap.
    assert s["extended_success"].value == pytest.approx(0.5) and s["extended_success"].n == 2
    assert s["success"].value == pytest.approx(0.25) and s["success"].n == 2
    assert s["barn_score_mean"].value == pytest.approx(0.4 / 3) and s["barn_score_mean"].n == 2
    assert s["near_miss_steps_mean"].value == pytest.approx(1.5)
    assert s["mean_clearance_mean"].value is None


def test_a_cluster_bootstrap_of_one_scenario_has_no_interval():
    assert bootstrap([1.0, 2.0, 3.0], clusters=["a", "a", "a"]) == Estimate(2.0, None, None, 1)
    two = bootstrap([1.0, 2.0, 3.0, 5.0], clusters=["a", "a", "b", "b"])
    assert two.n == 2 and two.low < two.value < two.high
    with pytest.raises(ValueError, match="3 values but 2 clusters"):
        from navbench.stats.intervals import _grouped

        _grouped([1, 2, 3], ["a", "b"])


def test_newcombe_with_correlated_pairs_and_the_exact_signed_rank_null():
    # The correlation of the 2 x 2 table narrows or widens the interval: golden values of the
    # formula (Newcombe 1998, method 10) for a negative and a positive correlation.
    assert newcombe_interval(36, 12, 2, 0) == pytest.approx((0.05693, 0.34043), abs=1e-5)
    assert newcombe_interval(40, 5, 3, 12) == pytest.approx((-0.05997, 0.12706), abs=1e-5)
    with pytest.raises(ValueError, match="at least one pair"):
        newcombe_interval(0, 0, 0, 0)
    # The null of the signed-rank sum, against every one of the 2^8 sign patterns.
    import itertools

    from navbench.stats.differences import signed_rank_null

    counts = np.zeros(37)
    for signs in itertools.product((0, 1), repeat=8):
        counts[sum(rank for rank, plus in zip(range(1, 9), signs) if plus)] += 1
    assert signed_rank_null(8) == pytest.approx(counts / 256)
    assert signed_rank_null(1) == pytest.approx([0.5, 0.5])
    # Hodges-Lehmann counts what it was given; one difference has no interval.
    assert hodges_lehmann([0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5]).n == 7
    assert hodges_lehmann([2.0]) == Estimate(2.0, None, None, 1)
    assert hodges_lehmann([]) == Estimate(None, None, None, 0)
    empty = mean_difference([], 0.25)
    assert empty.direction == 0 and empty.margin == 0.25 and empty.p is None


def test_a_success_difference_counts_both_kinds_of_discordant_episode():
    first = [True, True, True, False, False]
    second = [True, False, False, True, False]  # both 1, first only 2, second only 1, neither 1
    d = success_difference(first, second, 0.05)
    assert d.estimate.value == pytest.approx(1 / 5)
    assert (d.estimate.low, d.estimate.high) == pytest.approx(newcombe_interval(1, 2, 1, 1))
    assert d.tost_p == tost_success((1, 2, 1, 1), 0.05) and d.p == mcnemar(2, 1)
    many = [True] * 30 + [False] * 30
    assert success_difference(many, many[::-1], 0.05).detectable == detectable_success(60, 0.05)
    values = list(np.linspace(-1.0, 2.0, 12))
    assert mean_difference(values, 0.1).detectable == detectable_shift(np.asarray(values), 0.05)


def test_wilson_holds_the_rate_itself_even_at_one_with_fractional_counts():
    # Three seeds solving ten scenarios each: a rate of exactly 1 whose interval's rounding
    # once ended at 1 - 1e-16, so a figure's whisker came out negative.
    for successes, n in ((10.0, 10), (30.0 / 3, 10), (0.0, 7), (7.0, 7)):
        low, high = wilson_bounds(successes, n)
        assert low <= successes / n <= high
    estimate = success_rate([True] * 30, clusters=[f"s{i // 3}" for i in range(30)])
    assert estimate.value == 1.0 and estimate.high == 1.0


def test_a_shift_difference_is_its_tests_at_each_boundary():
    """The empty shift's every field; the interval at the confidence asked; any non-zero
    difference is tested (all of them 1 too); Pratt's p, not Wilcoxon's; zeros count in
    neither rank sum; equal sums have no direction."""
    assert shift_difference([]) == Difference(
        Estimate(None, None, None, 0), None, 0, None, None, None, "Wilcoxon-Pratt"
    )
    differences = [0.0, 0.0, 1.0, 2.0, 3.5, -0.5, 1.5]
    assert shift_difference(differences, 0.8).estimate == hodges_lehmann(differences, 0.8)
    assert shift_difference(differences, 0.8).estimate != shift_difference(differences).estimate
    ones = shift_difference([1.0] * 6)
    assert ones.direction == 1 and ones.p == pytest.approx(
        scipy_stats.wilcoxon([1.0] * 6, zero_method="pratt").pvalue
    )
    zeros = [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.5, -0.5, 1.5, -1.0, 2.5, 0.75]
    pratt = scipy_stats.wilcoxon(zeros, zero_method="pratt").pvalue
    assert shift_difference(zeros).p == pytest.approx(pratt) != 0.0625  # Wilcoxon's own
    # |d| ranks: the three zeros share 2; then 2 has 4 and 3 has 5. Were the zeros' ranks
    # counted with either sign, the smaller sum would be the larger.
    assert shift_difference([0.0, 0.0, 0.0, 2.0, -3.0]).direction == -1
    assert shift_difference([0.0, 0.0, 0.0, 3.0, -2.0]).direction == 1
    assert shift_difference([1.0, -1.0]).direction == 0
    assert shift_difference([-1.0, 1.0, 0.0]).direction == 0


def test_the_detectable_differences_at_their_smallest_samples():
    # Two differences have a sample standard deviation: their detectable shift is defined.
    z = scipy_stats.norm.ppf(0.975) + scipy_stats.norm.ppf(0.8)
    two = np.asarray([1.0, 3.0])
    assert detectable_shift(two, 0.05) == pytest.approx(z * np.std(two, ddof=1) / math.sqrt(2))
    # Exact McNemar at 0.05: 2 x 0.5^6 = 0.031 passes, 2 x 0.5^5 = 0.0625 does not; a family
    # of two halves alpha, which takes one more.
    assert fewest_discordant(0.05) == 6 and fewest_discordant(0.05, 2) == 7
    assert detectable_success(1, 0.05) is None and detectable_success(6, 0.05) == 1.0
    # Where e^x overflows, a simultaneous interval is unbounded rather than an error.
    assert _exp(709.0) == math.exp(709.0) and _exp(710.0) == math.inf


def test_a_method_of_another_confidence_gets_that_interval():
    assert wilson_interval(7, 10, 0.8) != wilson_interval(7, 10)
    lo, hi = scipy_stats.binomtest(7, 10).proportion_ci(0.8, method="wilson")
    assert wilson_interval(7, 10, 0.8) == (pytest.approx(lo), pytest.approx(hi))
    outcomes = [True, True, False, True, False, True, True, False, True, True]
    assert success_rate(outcomes, 0.8) == Estimate(0.7, *wilson_interval(7, 10, 0.8), 10)
    scenarios = [f"s{i // 2}" for i in range(10)]
    means = [1.0, 0.5, 0.5, 1.0, 0.5]
    clustered = success_rate(outcomes, 0.8, clusters=scenarios)
    assert (clustered.low, clustered.high) == wilson_bounds(sum(means), 5, 0.8)
    assert (clustered.low, clustered.high) != wilson_bounds(sum(means), 5)


def test_a_paired_comparison_counts_a_difference_at_the_tolerance_as_a_tie():
    rows = [
        {"algorithm": name, "success": True, "scenario_id": f"s{i}", "path_length": length}
        for i, (a_length, b_length) in enumerate(((10.0, 10.5), (11.0, 10.5), (9.0, 12.0)))
        for name, length in (("a", a_length), ("b", b_length))
    ]
    paired = paired_comparison(rows, "a", "b", tie_tolerance=0.5)
    assert (paired.wins, paired.ties, paired.losses) == (1, 2, 0)


def test_the_empty_differences_say_their_test_and_margin():
    nothing = Estimate(None, None, None, 0)
    assert success_difference([], [], 0.05) == Difference(
        nothing, None, 0, None, 0.05, None, "McNemar"
    )
    assert mean_difference([], 0.1) == Difference(nothing, None, 0, None, 0.1, None, "sign-flip")


def test_a_recipes_fractional_success_is_a_mean_difference_bounded_to_rates():
    # Three scenarios, seeds' means: the t interval of so few spans far past [-1, 1].
    first, second = [1.0, 0.0, 2 / 3], [0.0, 1.0, 2 / 3]
    d = np.subtract(first, second)
    found = success_difference(first, second, 0.05, 0.8, 3)
    mean = mean_difference(d, 0.05, 0.8, 3)
    assert mean.estimate.low < -1 and mean.estimate.high > 1
    assert (found.estimate.low, found.estimate.high) == (-1.0, 1.0)
    assert found.estimate.value == mean.estimate.value and found.margin == 0.05
    assert (found.p, found.tost_p, found.detectable) == (mean.p, mean.tost_p, mean.detectable)
    assert mean.detectable == detectable_shift(d, 0.05, 3) != detectable_shift(d, 0.05)


def test_a_mean_difference_of_no_mean_has_no_direction_and_no_margin_no_tost():
    even = mean_difference([1.0, -1.0, 0.5, -0.5], None)
    assert even.direction == 0 and even.tost_p is None and even.estimate.n == 4
    assert mean_difference([0.2, 0.1], 0.5).margin == 0.5
    # Two differences have a spread: TOST is the two one-sided t tests, not the fallback.
    d = np.array([0.01, 0.03])
    se = np.std(d, ddof=1) / math.sqrt(2)
    lower = scipy_stats.t.sf((d.mean() + 0.1) / se, 1)
    upper = scipy_stats.t.cdf((d.mean() - 0.1) / se, 1)
    assert tost_mean(d, 0.1) == pytest.approx(max(lower, upper)) and 0 < tost_mean(d, 0.1) < 1


def test_the_signed_rank_quantile_exactly_and_by_the_normal_approximation():
    """Up to 50 differences the exact null; beyond, the normal approximation with continuity
    correction, within one rank of the exact (whose distribution is there to check it)."""
    from navbench.stats.differences import EXACT_SIGNED_RANKS, _signed_rank_quantile

    def exact(n, tail):
        return int(np.searchsorted(np.cumsum(signed_rank_null(n)), tail, side="right"))

    # n = 3: P[W+ <= 0] is exactly 1/8, so k = 1 has P[W+ <= k - 1] <= 1/8.
    assert _signed_rank_quantile(3, 0.125) == 1
    assert _signed_rank_quantile(EXACT_SIGNED_RANKS, 0.025) == exact(EXACT_SIGNED_RANKS, 0.025)
    assert _signed_rank_quantile(EXACT_SIGNED_RANKS, 0.025) != _normal_quantile(50, 0.025)
    for n in (51, 60, 80, 100):
        for tail in (0.025, 0.05, 0.1):
            assert _signed_rank_quantile(n, tail) == _normal_quantile(n, tail)
            assert abs(_signed_rank_quantile(n, tail) - exact(n, tail)) <= 1


def _normal_quantile(n, tail):
    """The largest k with Phi((k - 1 + 0.5 - n(n+1)/4) / sd) <= tail."""
    mean, sd = n * (n + 1) / 4, math.sqrt(n * (n + 1) * (2 * n + 1) / 24)
    k = math.floor(mean + sd * scipy_stats.norm.ppf(tail) + 0.5)
    assert scipy_stats.norm.cdf((k - 0.5 - mean) / sd) <= tail
    assert scipy_stats.norm.cdf((k + 0.5 - mean) / sd) > tail
    return k


def test_students_interval_from_two_differences_on():
    from navbench.stats.differences import t_interval

    two = np.array([1.0, 3.0])
    half = scipy_stats.t.ppf(0.975, 1) * np.std(two, ddof=1) / math.sqrt(2)
    assert t_interval(two, 0.95) == pytest.approx((2.0 - half, 2.0 + half))
    assert t_interval(np.array([4.0]), 0.95) == (4.0, 4.0)


def test_newcombe_at_another_confidence_and_with_no_pairs():
    assert newcombe_interval(20, 6, 2, 12, 0.8) != newcombe_interval(20, 6, 2, 12)
    low, high = newcombe_interval(20, 6, 2, 12, 0.8)
    wide_low, wide_high = newcombe_interval(20, 6, 2, 12)
    assert wide_low < low < 0.1 < high < wide_high  # the difference is 4 / 40
    with pytest.raises(ValueError, match="a paired difference needs at least one pair"):
        newcombe_interval(0, 0, 0, 0)


def test_tost_of_one_difference_at_the_margin_is_not_inside():
    assert tost_mean(np.array([0.1]), 0.1) == 1.0
    assert tost_mean(np.array([0.09]), 0.1) == 0.0
