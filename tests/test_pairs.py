"""Paired tests beside every pair of methods, and sampling planners over several planner seeds."""

import csv

import numpy as np
import pytest

from navbench.cli import main
from navbench.evaluation.runner import Evaluation, evaluate, planner_seed
from navbench.report.pairs import pair_rows, pairwise
from navbench.scenarios import Suite, generate_suite
from navbench.stats import baseline_row as summarise
from navbench.stats.differences import newcombe_interval


def _row(method, scenario, success, length, steps, variation="default"):
    return {
        "algorithm": method,
        "difficulty": "hard",
        "variation": variation,
        "scenario_hash": f"s{scenario}",
        "seed": scenario,
        "success": success,
        "path_length": length if success else None,
        "steps": steps if success else None,
    }


def test_every_pair_gets_its_tests_with_holm_across_the_report():
    rows = []
    for s in range(12):
        rows.append(_row("a", s, True, 100.0 + s, 50 + s))
        rows.append(_row("b", s, s < 4, 100.0 + s, 50 + s))  # fails 8 that a solves
        rows.append(_row("c", s, True, 110.0 + s + 0.1 * s, 53 + s))  # longer, more steps
    pairs = pairwise(rows)
    assert [(p.a, p.b) for p in pairs] == [("a", "b"), ("a", "c"), ("b", "c")]
    ab, ac, _ = pairs
    assert ab.discordant == (8, 0) and ab.episodes == 12 and ab.solved == 4
    # One family of 12 verdict tests (success, mean SPL and their TOSTs, three pairs); the
    # rows have no optimum, so only success and its TOST test anything. Exact McNemar:
    # 2 * 0.5**8 for 8 against 0; Holm: the least of the family times its 12 tests.
    assert ab.family.tests == 12
    assert ab.differences["success"].p == pytest.approx(12 * 2 * 0.5**8)
    assert ab.differences["success"].estimate.value == pytest.approx(8 / 12)
    assert ac.differences["success"].p == 1.0 and ac.discordant == (0, 0)
    assert ab.differences["spl"].p is None
    # a is 10 + 0.1 s px shorter than c on all 12 both solved: Hodges-Lehmann is the median
    # of the Walsh averages, -10.55; the exact signed-rank p of 12 differences of one sign is
    # 2 / 2**12, Holm-adjusted in the descriptive family of 15 (efficiency and four metrics).
    assert ac.descriptive.tests == 15
    assert ac.differences["path_length"].estimate.value == pytest.approx(-10.55)
    assert ac.differences["steps"].estimate.value == pytest.approx(-3.0)
    assert 2 / 2**12 < ac.differences["path_length"].p <= 15 * 2 / 2**12 + 1e-12
    assert ac.differences["path_length"].direction == -1
    assert ac.differences["efficiency"].direction == -1  # a's paths are the shorter
    assert ac.differences["efficiency"].estimate.value < 1
    assert ab.differences["path_length"].p == 1.0  # no difference where both solved
    # The verdict's interval is Newcombe's at the family's simultaneous level.
    low, high = newcombe_interval(4, 8, 0, 0, 1 - 0.05 / 12)
    cells = pair_rows(pairs)
    assert cells[0][:7] == [
        "hard / default",
        "a vs b",
        "12",
        "8 / 0",
        f"+0.67 [{low:+.2f}, {high:+.2f}]",
        "McNemar",
        "0.094",
    ]


def test_pairs_stay_within_their_condition_and_meet_on_the_same_episodes():
    rows = [_row("a", s, True, 100.0, 50) for s in range(5)]
    rows += [_row("b", s, True, 90.0, 48, variation="noisy") for s in range(5)]
    rows += [_row("a", s, True, 95.0, 49, variation="noisy") for s in range(3)]
    pairs = pairwise(rows)
    assert len(pairs) == 1
    (pair,) = pairs
    assert pair.condition == "hard / noisy" and pair.episodes == 3


def test_a_sampling_planner_runs_each_scenario_with_each_planner_seed():
    suite = generate_suite("hard", 3, 123)
    run = Evaluation(("astar", "rrtconnect"), suite, planner_seeds=3)
    rows = evaluate(run)
    astar = [r for r in rows if r["algorithm"] == "astar"]
    rrt = [r for r in rows if r["algorithm"] == "rrtconnect"]
    assert [r["seed"] for r in astar] == [123, 124, 125]
    seeds = [planner_seed(s, j) for s in (123, 124, 125) for j in range(3)]
    assert [r["seed"] for r in rrt] == seeds
    assert planner_seed(123, 0) == 123  # one planner seed is what a run always was
    lengths = {r["path_length"] for r in rrt}
    assert len(lengths) > 3  # the seeds give different trees
    spread = summarise(rrt)
    assert spread["planner_seeds"] == 3 and spread["episodes"] == 9
    # Each scenario's spread over its three seeds, then the mean over the scenarios.
    groups = [[r for r in rrt if r["scenario_id"] == s.id] for s in suite]
    solved = [[r["path_length"] for r in g if r["success"]] for g in groups]
    expected_success = np.mean([np.std([float(r["success"]) for r in g]) for g in groups])
    expected_length = np.mean([np.std(g, ddof=1) for g in solved if len(g) > 1])
    assert spread["seed_sd_success"] == pytest.approx(expected_success)
    assert spread["seed_sd_path_length"] == pytest.approx(expected_length)
    assert spread["seed_sd_path_length"] > 0
    assert summarise(astar)["seed_sd_path_length"] is None
    # The first seed's rows are the rows of a run with one seed, on another worker count too.
    single = evaluate(Evaluation(("rrtconnect",), suite), workers=2)
    firsts = [r for r in rrt if r["seed"] in (123, 124, 125)]
    drop = ("run_id", "planning_time_s", "decision_time_s", "config_hash")
    strip = [{k: v for k, v in r.items() if k not in drop} for r in firsts]
    assert strip == [{k: v for k, v in r.items() if k not in drop} for r in single]
    assert run.run_id() != Evaluation(("astar", "rrtconnect"), suite).run_id()


def test_planner_seeds_on_the_command_line_and_their_bad_values(tmp_path, capsys):
    out = tmp_path / "out"
    base = ["evaluate", "--algo", "rrt,astar", "--episodes", "2", "--no-progress", "--out"]
    assert main([*base, str(out), "--planner-seeds", "0"]) == 2
    assert "planner_seeds" in capsys.readouterr().err and not out.exists()
    assert main([*base, str(out), "--planner-seeds", "101"]) == 2
    assert main([*base, str(out), "--planner-seeds", "2"]) == 0
    with (out / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert sorted(r["algorithm"] for r in rows) == ["astar"] * 2 + ["rrt"] * 4
    with (out / "baselines.csv").open() as handle:
        baselines = {r["algorithm"]: r for r in csv.DictReader(handle)}
    assert baselines["rrt"]["planner_seeds"] == "2" and baselines["astar"]["planner_seeds"] == "1"
    assert baselines["astar"]["seed_sd_success"] == ""


def test_a_resumed_run_with_planner_seeds_reads_its_journal(tmp_path):
    from navbench.evaluation.journal import read_journal

    suite = Suite("two", tuple(generate_suite("hard", 2, 123)))
    run = Evaluation(("rrtconnect", "astar"), suite, planner_seeds=2)
    journal = tmp_path / "journal.jsonl"
    rows = evaluate(run, journal=journal)
    finished = read_journal(journal, run.run_id(), 2, 3)
    assert sorted(finished) == [0, 1] and all(len(entry[3]) == 3 for entry in finished.values())
    again = evaluate(run, journal=journal)  # nothing runs again, the same rows
    drop = ("planning_time_s", "decision_time_s")
    assert [{k: v for k, v in r.items() if k not in drop} for r in again] == [
        {k: v for k, v in r.items() if k not in drop} for r in rows
    ]
