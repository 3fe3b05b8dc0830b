"""One recipe over several training seeds: rliable's interquartile mean and stratified bootstrap,
the spread across seeds, the performance profile, and training curves aggregated over seeds."""

import csv

import numpy as np
import pytest

from navbench.cli import main
from navbench.errors import InputError
from navbench.plots.training import aggregated_training_figure, mean_band
from navbench.report.seeds import aggregate_markdown, performance_profile_figure
from navbench.schema import EPISODE_COLUMNS
from navbench.stats.seeds import aggregate


def _rows(label, successes, scenarios=20, length=110.0):
    """Rows of one seed: the first ``successes`` scenarios solved at ``length`` px (the
    optimum 100), the others failed."""
    return [
        {
            "algorithm": label,
            "scenario_hash": f"h{s:02d}",
            "success": s < successes,
            "path_length": length if s < successes else 30.0,
            "optimal_length": 100.0,
            "difficulty": "hard",
            "variation": "default",
        }
        for s in range(scenarios)
    ]


def test_iqm_mean_and_the_spread_across_seeds():
    rows = _rows("p-s0", 20) + _rows("p-s1", 10) + _rows("p-s2", 4)
    (agg,) = aggregate(rows, {"p": ["p-s0", "p-s1", "p-s2"]}, reps=500)
    assert agg.scenarios == 20 and agg.labels == ("p-s0", "p-s1", "p-s2")
    assert agg.per_seed["success"] == (1.0, 0.5, 0.2)
    assert agg.mean["success"][0] == pytest.approx(34 / 60)
    # The IQM of the 60 successes (0 or 1) is the mean of the middle 30 once sorted: of the 26
    # zeros, 15 fall in the lowest quarter, so the middle half holds 11 zeros and 19 ones.
    assert agg.iqm["success"][0] == pytest.approx(19 / 30)
    point, low, high = agg.mean["success"]
    assert low < point < high <= 1.0
    assert agg.per_seed["spl"][0] == pytest.approx(100 / 110)
    assert agg.mean["spl"][0] == pytest.approx(34 / 60 * 100 / 110)
    again = aggregate(rows, {"p": ["p-s0", "p-s1", "p-s2"]}, reps=500)
    assert again[0].mean == agg.mean  # a fixed random state: the same intervals every time
    table = aggregate_markdown([agg])
    assert "| p | 3 | 20 |" in table and "1.00, 0.50, 0.20 (0.20 to 1.00)" in table


def test_only_the_scenarios_every_seed_ran_count_and_bad_groups_are_refused():
    rows = _rows("a", 20) + _rows("b", 20, scenarios=12)
    (agg,) = aggregate(rows, {"r": ["a", "b"]}, reps=200)
    assert agg.scenarios == 12
    with pytest.raises(InputError, match="at least two seeds"):
        aggregate(rows, {"r": ["a"]})
    with pytest.raises(InputError, match="no rows carry the label 'c'"):
        aggregate(rows, {"r": ["a", "c"]})
    apart = _rows("a", 20) + [
        {**r, "scenario_hash": "x" + r["scenario_hash"]} for r in _rows("d", 5)
    ]
    with pytest.raises(InputError, match="the labels a, d share no scenario"):
        aggregate(apart, {"r": ["a", "d"]})


def test_the_performance_profile_falls_from_one_and_has_a_band():
    rows = _rows("a0", 20) + _rows("a1", 15) + _rows("b0", 10, length=150) + _rows("b1", 8)
    fig = performance_profile_figure(rows, {"a": ["a0", "a1"], "b": ["b0", "b1"]}, reps=200)
    ax = fig.axes[0]
    a, b = ax.get_lines()
    assert a.get_ydata()[0] == pytest.approx(35 / 40)  # SPL > 0: the solved episodes
    assert b.get_ydata()[0] == pytest.approx(18 / 40)
    assert np.all(np.diff(a.get_ydata()) <= 1e-12)
    assert len(ax.collections) == 2  # the bands
    assert ax.get_xlabel() == "SPL threshold τ"
    assert np.array_equal(a.get_xdata(), np.linspace(0.0, 1.0, 101))  # thresholds 0.00 to 1.00


def test_the_seeds_command_prints_the_table_and_draws_the_profile(tmp_path, capsys):
    episodes = tmp_path / "episodes.csv"
    rows = _rows("p-s0", 20) + _rows("p-s1", 16)
    with episodes.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=EPISODE_COLUMNS, restval="")
        writer.writeheader()
        for r in rows:
            writer.writerow(
                {
                    **r,
                    "run_id": "r",
                    "suite": "s",
                    "scenario_id": r["scenario_hash"],
                    "seed": 1,
                    "outcome": "goal" if r["success"] else "collision",
                    "steps": 10,
                    "config_hash": "c",
                    "navbench_version": "0",
                    "knowledge": "k",
                    "method": "ppo",
                }
            )
    out = tmp_path / "profile.png"
    argv = ["seeds", "--rows", str(episodes), "--method", "p=p-s0,p-s1", "-o", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "| p | 2 | 20 |" in printed and out.stat().st_size > 0
    assert main(["seeds", "--rows", str(episodes), "--method", "p"]) == 2
    assert "NAME=LABEL" in capsys.readouterr().err


def test_training_curves_aggregate_over_seeds_with_a_band(tmp_path):
    from torch.utils.tensorboard import SummaryWriter

    for run, offset in (("seed0", 0.0), ("seed1", 0.2), ("seed2", 0.4)):
        writer = SummaryWriter(str(tmp_path / run))
        for step in range(0, 1000, 100):
            writer.add_scalar("eval/success_rate", min(step / 1000 + offset, 1.0), step)
            writer.add_scalar("rollout/ep_rew_mean", step / 10, step)
        writer.close()
    _, (_, success_ax) = aggregated_training_figure(tmp_path)
    mean_line = success_ax.get_lines()[0]
    steps = np.arange(0, 1000, 100) / 1000
    expected = np.mean([np.minimum(steps + o, 1) for o in (0, 0.2, 0.4)], axis=0)
    assert np.allclose(mean_line.get_ydata(), expected)
    assert len(success_ax.collections) == 1  # the band
    _, mean, low, high = mean_band([(np.array([0, 10]), np.array([0.0, 1.0]))] * 3)
    assert np.allclose(low, mean) and np.allclose(high, mean)  # no spread, no band
    (tmp_path / "one" / "only").mkdir(parents=True)
    writer = SummaryWriter(str(tmp_path / "one" / "only"))
    writer.add_scalar("eval/success_rate", 0.5, 0)
    writer.close()
    with pytest.raises(InputError, match="at least two runs"):
        aggregated_training_figure(tmp_path / "one")


@pytest.mark.filterwarnings("ignore:random_state is deprecated:FutureWarning")  # arch's, as ours
def test_the_intervals_are_rliables_stratified_bootstrap_over_seeds_and_scenarios():
    from rliable import library, metrics

    from navbench.stats import CONFIDENCE, RANDOM_STATE
    from navbench.stats.seeds import score_matrix

    rows = _rows("p-s0", 18) + _rows("p-s1", 11) + _rows("p-s2", 5)
    labels = ["p-s0", "p-s1", "p-s2"]
    (agg,) = aggregate(rows, {"p": labels}, reps=300)
    matrix, _ = score_matrix(rows, labels, "success")
    np.random.seed(RANDOM_STATE)  # rliable's resampling draws from the global generator
    points, intervals = library.get_interval_estimates(
        {"success": matrix},
        lambda s: np.array([metrics.aggregate_iqm(s), metrics.aggregate_mean(s)]),
        reps=300,
        confidence_interval_size=CONFIDENCE,
        task_bootstrap=True,
        random_state=np.random.RandomState(RANDOM_STATE),
    )
    ci = intervals["success"]
    assert agg.iqm["success"] == pytest.approx((points["success"][0], ci[0, 0], ci[1, 0]))
    assert agg.mean["success"] == pytest.approx((points["success"][1], ci[0, 1], ci[1, 1]))
    for point, low, high in (agg.iqm["success"], agg.mean["success"]):
        assert low < point < high


def test_scenarios_that_share_a_map_but_not_a_seed_are_told_apart():
    # The shipped crowd sweep's circle crossings: every map of the open profile is one empty
    # arena with one start and goal, and its 50 scenarios differ in the pedestrians their seeds
    # draw. Told apart by content hash alone they were one scenario: an interval that
    # resamples one cluster spans nearly all of [0, 1], and seeds were matched on one episode.
    from pathlib import Path

    from navbench.io import load_episodes
    from navbench.stats import summarise_method

    shipped = Path(__file__).parents[1] / "docs" / "results" / "crowds" / "episodes.csv.gz"
    rows = [r for r in load_episodes(str(shipped)) if r["variation"] == "circle/pedestrians=10"]
    assert len({r["scenario_hash"] for r in rows}) == 1
    success = summarise_method([r for r in rows if r["algorithm"] == "orca_robot"])["success"]
    assert success.n == 50 and success.high - success.low < 0.35
    (agg,) = aggregate(rows, {"crowd": ["ppo_crowd", "ppo_crowd_states"]}, reps=200)
    assert agg.scenarios == 50
