"""The decision rule: each metric tested as the quantity it names (mean SPL by the sign-flip
test of its mean), one Holm family behind every verdict with simultaneous intervals, SPL
deciding only between methods equivalent in success, learned recipes judged over their seeds
with the scenario as the unit, and a condition too small to decide saying so.

The review cases are the shipped rows (``tests/data/review_cases.csv.gz``, README beside it)
of the four conditions where the earlier rule, Wilcoxon's test of per-episode SPL between
methods not shown different in success, named winners whose success and mean SPL were lower."""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as scipy_stats

from navbench.io import load_episodes
from navbench.report.pairs import (
    ALPHA,
    VERDICT_TESTS,
    Family,
    episodes_by_condition,
    pairwise,
    scenario_values,
)
from navbench.report.wins import decision_statement, leading_rows, sentences, where_each_wins
from navbench.stats import holm
from navbench.stats.differences import (
    EXACT_SIGN_FLIPS,
    SEQUENTIAL_HITS,
    SIGN_FLIPS,
    mean_difference,
    newcombe_interval,
    ratio_difference,
    sign_flip_p,
    success_difference,
    tost_mean,
    tost_success,
)
from navbench.stats.paired import mcnemar

REVIEW_CASES = Path(__file__).parent / "data" / "review_cases.csv.gz"


@pytest.fixture(scope="module")
def review():
    rows = load_episodes(str(REVIEW_CASES))
    pairs = pairwise(rows)
    return rows, pairs, {(s.condition, s.method): s for s in where_each_wins(rows, pairs=pairs)}


def _mean(rows, condition, method, metric):
    episodes = episodes_by_condition(rows)[condition][method]
    values = scenario_values(episodes, list(episodes), metric)
    return float(np.mean([v for v in values if v is not None]))


def test_the_review_cases_are_judged_as_their_means_say(review):
    rows, _, standings = review
    unknown, noisy = "hard-random / random-unknown", "hard-random / random-noisy"
    moving, unicycle = "hard-random / random-moving", "hard-random / unicycle-moving"
    # The map unknown and under noise: ppo, lower than astar_replan in success and in mean
    # SPL, is not the one best, and astar_replan is best.
    for condition in (unknown, noisy):
        assert _mean(rows, condition, "ppo", "spl") < _mean(rows, condition, "astar_replan", "spl")
        assert standings[(condition, "astar_replan")].best
        assert standings[(condition, "ppo")].reference != "ppo"
    # Among movers dwa has the highest success and a mean SPL equal to dstar_lite's: it is
    # best and beaten by nobody.
    assert standings[(moving, "dwa")].best and standings[(moving, "dwa")].beaten_by == ()
    # The unicycle among movers: sac, higher than dwa in success and mean SPL, is not left out.
    assert _mean(rows, unicycle, "sac", "spl") > _mean(rows, unicycle, "dwa", "spl")
    assert standings[(unicycle, "sac")].best


def test_every_beats_verdict_agrees_in_sign_with_the_mean_it_names(review):
    rows, _, standings = review
    checked = 0
    for (condition, method), s in standings.items():
        for winner, how in zip(s.beaten_by, s.beaten_on):
            metric = "success" if how == "success" else "spl"
            assert _mean(rows, condition, winner, metric) > _mean(rows, condition, method, metric)
            checked += 1
    assert checked > 5


def test_one_holm_family_holds_every_verdict_test(review):
    _, pairs, _ = review
    family = pairs[0].family
    assert family.tests == VERDICT_TESTS * len(pairs) == 4 * len(pairs)
    assert all(p.family == family for p in pairs)
    assert family.confidence == pytest.approx(1 - 0.05 / family.tests)
    # Recomputed unadjusted, then corrected together: the p-values the pairs carry.
    rows = load_episodes(str(REVIEW_CASES))
    tests, tosts = [], []
    for p in pairs:
        episodes = episodes_by_condition(rows)[p.condition]
        common = sorted(set(episodes[p.a]) & set(episodes[p.b]))
        a = scenario_values(episodes[p.a], common, "success")
        b = scenario_values(episodes[p.b], common, "success")
        table = _table(a, b)
        d = np.subtract(
            scenario_values(episodes[p.a], common, "spl"),
            scenario_values(episodes[p.b], common, "spl"),
        )
        tests += [mcnemar(table[1], table[2]), sign_flip_p(d)]
        tosts += [tost_success(table, 0.05), tost_mean(d, 0.05)]
    adjusted = holm(tests + tosts, family.tests)
    carried = [p.differences[m].p for p in pairs for m in ("success", "spl")]
    carried += [p.differences[m].tost_p for p in pairs for m in ("success", "spl")]
    assert carried == pytest.approx(adjusted)
    # Every verdict interval is simultaneous: Newcombe's at the family's level.
    p = pairs[0]
    d = p.differences["success"]
    episodes = episodes_by_condition(rows)[p.condition]
    common = sorted(set(episodes[p.a]) & set(episodes[p.b]))
    a = scenario_values(episodes[p.a], common, "success")
    b = scenario_values(episodes[p.b], common, "success")
    assert (d.estimate.low, d.estimate.high) == pytest.approx(
        newcombe_interval(*_table(a, b), family.confidence)
    )
    assert str(family.tests) in decision_statement(pairs)


def _table(a, b):
    """The 2 x 2 table of paired successes: both, the first only, the second only, neither."""
    return (
        sum(bool(x and y) for x, y in zip(a, b)),
        sum(bool(x and not y) for x, y in zip(a, b)),
        sum(bool(y and not x) for x, y in zip(a, b)),
        sum(bool(not x and not y) for x, y in zip(a, b)),
    )


def _rows(method, successes, lengths, seed=None, variation="default"):
    out = []
    for i, (success, length) in enumerate(zip(successes, lengths)):
        out.append(
            {
                "algorithm": method,
                "difficulty": "hard",
                "variation": variation,
                "suite": "s",
                "scenario_id": f"x{i}",
                "scenario_hash": f"h{i}",
                "seed": i,
                "success": bool(success),
                "path_length": float(length),
                "optimal_length": 100.0,
                "training_seed": seed,
            }
        )
    return out


def test_spl_decides_nothing_without_equivalence_in_success():
    # a solves 90 of 100 on the optimal path; b 95 on paths twice as long. a's mean SPL is far
    # higher (0.90 against 0.475), but the success gap is neither shown nor ruled out.
    a = _rows("a", [True] * 90 + [False] * 10, [100.0] * 100)
    b = _rows("b", [True] * 95 + [False] * 5, [200.0] * 100)
    (pair,) = pairwise(a + b)
    assert pair.significant("spl") == 1 and pair.significant("success") == 0
    assert not pair.equivalent("success")
    standings = {s.method: s for s in where_each_wins(a + b)}
    assert standings["a"].best and standings["b"].best


def test_equivalent_in_success_the_higher_mean_spl_beats_whatever_the_ranks_say():
    # Both solve all 300. b is optimal on 270 and four times too long on 30; a is 2 % too
    # long on the 270 and optimal on the 30: b wins most episodes, a the mean.
    n = 300
    a = _rows("a", [True] * n, [102.0] * 270 + [100.0] * 30)
    b = _rows("b", [True] * n, [100.0] * 270 + [400.0] * 30)
    (pair,) = pairwise(a + b)
    assert pair.equivalent("success")
    d = np.asarray([100 / 102 - 1] * 270 + [1 - 0.25] * 30)
    assert d.mean() > 0 and np.median(d) < 0  # the typical episode favours b, the mean a
    assert pair.differences["spl"].direction == 1 and pair.significant("spl") == 1
    standings = {s.method: s for s in where_each_wins(a + b)}
    assert standings["a"].best and not standings["b"].best
    assert standings["b"].beaten_on == ("spl",)
    assert standings["b"].verdict.startswith("below a in mean SPL")
    (sentence,) = sentences(list(standings.values())).values()
    assert "best a (1.00)" in sentence and "b in mean SPL by" in sentence


def test_too_few_scenarios_say_so_rather_than_name_a_best_set():
    a = _rows("ppo", [False] * 8, [100.0] * 8)
    b = _rows("astar", [True] * 8, [100.0] * 8)
    c = _rows("optimal", [True] * 8, [100.0] * 8)
    standings = where_each_wins(a + b + c)
    assert all(not s.decidable for s in standings)
    (sentence,) = sentences(standings).values()
    assert "too few scenarios" in sentence and "best" not in sentence.split(":")[1]
    assert leading_rows(standings) == [
        ["the thesis's hard maps, the map known", "8", "too few scenarios to decide", "none"]
    ]


def test_a_recipe_is_judged_over_its_seeds_with_the_scenario_as_the_unit():
    n = 200
    planner = _rows("astar", [True] * n, [100.0] * n)
    # Three seeds: one fails the first 30 scenarios, the others none.
    recipe = _rows("ppo", [False] * 30 + [True] * 170, [100.0] * n, seed=3)
    recipe += _rows("ppo", [True] * n, [100.0] * n, seed=4)
    recipe += _rows("ppo", [True] * n, [100.0] * n, seed=5)
    (pair,) = pairwise(planner + recipe)
    assert pair.episodes == n  # scenarios, not seed x scenario
    success = pair.differences["success"]
    assert success.test == "sign-flip"
    assert success.estimate.value == pytest.approx(30 / 3 / n)  # each failure costs a third
    standings = {s.method: s for s in where_each_wins(planner + recipe)}
    assert standings["ppo"].seeds == 3 and standings["ppo"].name == "ppo (3 seeds)"
    assert standings["ppo"].success.n == n
    (sentence,) = sentences(list(standings.values())).values()
    assert "ppo (3 seeds)" in sentence


def test_the_sign_flip_test_exactly_and_by_monte_carlo():
    # Exact: the share of all 2^k sign assignments whose |sum| reaches the observed.
    d = [0.3, -0.1, 0.25, 0.4, 0.05, -0.2, 0.15, 0.35]
    assignments = itertools.product((-1, 1), repeat=8)
    sums = [abs(sum(s * x for s, x in zip(signs, d))) for signs in assignments]
    assert sign_flip_p(d) == pytest.approx(np.mean(np.asarray(sums) >= abs(sum(d)) - 1e-12))
    # On differences of -1, 0 and 1 it is McNemar's exact test; zeros change nothing.
    binary = [1.0] * 9 + [-1.0] * 2 + [0.0] * 30
    assert sign_flip_p(binary) == pytest.approx(mcnemar(9, 2))
    # Its order does not matter.
    rng = np.random.default_rng(5)
    values = rng.normal(0.05, 0.3, 60)
    assert sign_flip_p(values) == sign_flip_p(values[::-1])
    # Monte Carlo against the t test it approaches for many small differences.
    mc = sign_flip_p(values)
    assert mc == pytest.approx(scipy_stats.ttest_1samp(values, 0).pvalue, abs=0.03)
    assert 1 / (1 + SIGN_FLIPS) <= mc <= 1
    # Far in the tail Hoeffding's bound is the p-value, below what resampling could resolve.
    shifted = rng.normal(0.5, 0.1, 100)
    bound = 2 * math.exp(-(shifted.sum() ** 2) / (2 * np.sum(shifted**2)))
    assert sign_flip_p(shifted) == pytest.approx(bound, rel=1e-9, abs=0)
    assert bound < 1 / (1 + SIGN_FLIPS)
    assert sign_flip_p([0.0, 0.0]) == 1.0


def test_a_mean_difference_and_its_simultaneous_interval():
    d = np.random.default_rng(2).normal(0.1, 0.2, 50)
    family = Family(40)
    m = mean_difference(d, 0.05, family.confidence, family.tests)
    half = scipy_stats.t.ppf(1 - ALPHA / 40 / 2, 49) * np.std(d, ddof=1) / math.sqrt(50)
    assert (m.estimate.low, m.estimate.high) == pytest.approx((d.mean() - half, d.mean() + half))
    assert m.direction == 1 and m.p == sign_flip_p(d)
    # Recipes' fractional success goes the same way; whole ones keep McNemar and Newcombe.
    fractional = success_difference([1.0, 2 / 3, 1.0], [1.0, 1.0, 1 / 3], 0.05)
    assert fractional.test == "sign-flip" and fractional.estimate.value == pytest.approx(1 / 9)
    assert success_difference([True, False], [False, False], 0.05).test == "McNemar"
    # A difference of rates stays within [-1, 1], though a t interval of few pairs does not.
    wide = success_difference([1.0, 1.0, 2 / 3, 1.0], [0.0, 0.0, 0.0, 1 / 3], 0.05, 0.999)
    unbounded = mean_difference(np.array([1.0, 1.0, 2 / 3, 2 / 3]), 0.05, 0.999)
    assert unbounded.estimate.high > 1 and wide.estimate.high == 1.0
    assert wide.estimate.low == unbounded.estimate.low


def test_efficiency_is_the_geometric_mean_ratio_on_episodes_both_solved():
    a, b = [110.0, 120.0, 100.0, 130.0], [100.0, 100.0, 100.0, 100.0]
    r = ratio_difference(a, b)
    assert r.estimate.value == pytest.approx(math.exp(np.mean(np.log(np.asarray(a) / b))))
    assert r.direction == 1 and r.estimate.low < r.estimate.value < r.estimate.high
    # In a pair: path lengths on the primitives, over the scenarios both solved only.
    first = _rows("a", [True, True, False, True], [110.0, 120.0, 50.0, 130.0])
    second = _rows("b", [True, True, True, False], [100.0] * 4)
    (pair,) = pairwise(first + second)
    assert pair.solved == 2
    assert pair.differences["efficiency"].estimate.value == pytest.approx(math.sqrt(1.1 * 1.2))


def test_the_efficiency_ratio_is_its_formulas_on_the_pairs_it_keeps():
    """Only pairs with both values positive and finite enter; the estimate is exp of the mean
    log ratio, the interval exp of Student's t interval of the logs, the p-value the exact
    sign flip over the kept pairs, the direction the sign of the mean log."""
    import itertools

    from scipy import stats as scipy_stats

    a = [90.0, 80.0, 95.0, 0.0, math.inf, 70.0, -5.0, 85.0]
    b = [100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0, math.nan]
    logs = np.log(np.array([0.9, 0.8, 0.95, 0.7]))
    r = ratio_difference(a, b, confidence=0.9)
    assert r.estimate.n == 4 and r.test == "sign-flip" and r.direction == -1
    assert r.estimate.value == pytest.approx(math.exp(logs.mean()))
    half = scipy_stats.t.ppf(0.95, 3) * logs.std(ddof=1) / 2
    assert r.estimate.low == pytest.approx(math.exp(logs.mean() - half))
    assert r.estimate.high == pytest.approx(math.exp(logs.mean() + half))
    sums = [abs(np.dot(s, logs)) for s in itertools.product((1, -1), repeat=4)]
    assert r.p == pytest.approx(np.mean([s >= abs(logs.sum()) - 1e-12 for s in sums]))
    assert (r.tost_p, r.margin, r.detectable) == (None, None, None)
    # Larger first values point up; no pair to keep is no estimate at all.
    assert ratio_difference([2.0, 3.0], [1.0, 1.0]).direction == 1
    empty = ratio_difference([0.0, math.inf, 3.0], [1.0, 1.0, 0.0])  # b = 0 is no ratio
    assert (empty.estimate.value, empty.estimate.n, empty.p, empty.direction) == (None, 0, None, 0)
    assert (empty.tost_p, empty.margin, empty.detectable, empty.test) == (
        None, None, None, "sign-flip",
    )  # fmt: skip
    # A value under 1 is kept as any positive one; ratios that cancel point nowhere.
    assert ratio_difference([0.5, 2.0], [1.0, 1.0]).estimate.n == 2
    assert ratio_difference([0.5, 2.0], [1.0, 1.0]).direction == 0


def test_a_second_range_says_which_verdicts_replicate(review):
    from navbench.report.replication import counts, replicate, replication_sentence

    rows, _, standings = review
    beats = sum(len(s.beaten_by) for s in standings.values())
    same = replicate(rows, rows)
    assert len(same) == beats and counts(same)["held"] == beats
    # On a second range where astar and dwa swapped their rows among movers, the verdict
    # that dwa beats astar there reverses; one where astar_replan's rows are gone is absent.
    moving = "random-moving"
    swapped = []
    for r in rows:
        if r["variation"] == moving and r["algorithm"] in ("astar", "dwa"):
            r = dict(r, algorithm="dwa" if r["algorithm"] == "astar" else "astar")
        if not (r["variation"] == "random-noisy" and r["algorithm"] == "astar_replan"):
            swapped.append(r)
    again = {
        (x.verdict.winner, x.verdict.loser, x.verdict.condition): x.outcome
        for x in replicate(rows, swapped)
    }
    assert again[("dwa", "astar", "hard-random / random-moving")] == "reversed"
    assert again[("astar_replan", "astar", "hard-random / random-noisy")] == "absent"
    sentence = replication_sentence(replicate(rows, swapped))
    assert "reversed" in sentence and "held on the second, independent range" in sentence
    # A reversal says on what ground the second range reversed it.
    said = "on success: reversed, astar higher in success there)"
    assert f"dwa over astar (random tasks, moving obstacles, {said}" in sentence


def _besag_clifford(d):
    """The sequential Monte Carlo p-value of the sign-flip test, drawn all at once: the
    SEQUENTIAL_HITS-th sum at least as extreme, after l resamples, gives h / l."""
    from navbench.stats.intervals import RANDOM_STATE

    d = np.sort(np.asarray(d))
    threshold = abs(d.sum()) - 1e-9 * max(1.0, np.abs(d).sum())
    rng = np.random.default_rng(RANDOM_STATE)
    signs = 2.0 * rng.integers(0, 2, size=(SIGN_FLIPS, d.size), dtype=np.int8) - 1
    extreme = np.flatnonzero(np.abs(signs @ d) >= threshold)
    if extreme.size >= SEQUENTIAL_HITS:
        return SEQUENTIAL_HITS / (extreme[SEQUENTIAL_HITS - 1] + 1)
    return (1 + extreme.size) / (1 + SIGN_FLIPS)


def test_the_sign_flip_tests_branches_at_their_boundaries():
    # As many differences as are enumerated: the exact p, every one of 2^16 assignments.
    d = np.random.default_rng(3).normal(0.1, 0.3, EXACT_SIGN_FLIPS)
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=EXACT_SIGN_FLIPS)))
    threshold = abs(d.sum()) - 1e-9 * max(1.0, np.abs(d).sum())
    assert sign_flip_p(d) == np.mean(np.abs(signs @ np.sort(d)) >= threshold)
    # More: the sequential Monte Carlo, stopped at its hundredth extreme sum.
    values = np.random.default_rng(5).normal(0.05, 0.3, 60)
    assert sign_flip_p(values) == _besag_clifford(values) > 0.01
    # Hoeffding's bound above what resampling resolves (2.6e-5 here): resampled, not bound.
    tail = [1.0] * 28 + [-1.0] * 2
    bound = 2 * math.exp(-(26**2) / (2 * 30))
    assert 1 / (1 + SIGN_FLIPS) < bound < 2 / (1 + SIGN_FLIPS)
    assert sign_flip_p(tail) == _besag_clifford(tail) < bound
    # Between: p about 3e-4, fewer extreme sums than the sequential stop in all 50,000
    # resamples, so (1 + hits) / (1 + resamples), with hits.
    middle = [1.0] * 25 + [-1.0] * 5
    assert 2 / (1 + SIGN_FLIPS) < sign_flip_p(middle) == _besag_clifford(middle) < 0.002
    # Sums equal to the observed one but for rounding count as extreme: the tolerance is a
    # billionth of the differences' total, and of 1 when that is smaller.
    assert sign_flip_p([1000.0, 2e-7]) == 1.0  # 1000 - 2e-7 ties 1000 + 2e-7
    assert sign_flip_p([0.5, 0.8e-9]) == 0.5  # 1.6e-9 apart, over a tolerance of 1e-9
