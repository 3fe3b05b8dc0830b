"""Figures checked for content: titles, axis labels and units, n/a handling, a line per run."""

import numpy as np
import pytest

from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.evaluation.replay import replay
from navbench.plots.comparison import comparison_figure
from navbench.plots.training import find_runs, training_figure
from navbench.plots.trajectory import trajectory_figure


def test_import_does_not_select_a_backend_or_import_pyplot():
    import subprocess
    import sys

    code = (
        "import sys, navbench.plots.comparison, navbench.plots.trajectory, "
        "navbench.plots.training; print('matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def episode_rows():
    rows = []
    for algorithm, planning in (("astar", 0.001), ("ppo", None)):
        for i in range(6):
            success = not (algorithm == "ppo" and i == 0)
            rows.append(
                {
                    "algorithm": algorithm,
                    "difficulty": "hard",
                    "scenario_id": f"s{i}",
                    "success": success,
                    "outcome": "goal" if success else "timeout",
                    "path_length": 750.0 + i,
                    "optimal_length": 730.0,
                    "optimality_ratio": (750.0 + i) / 730 if success else None,
                    "steps": 150,
                    "planning_time_s": planning,
                    "decision_time_s": None if planning else 2e-4 + 1e-5 * i,
                }
            )
    return rows


def test_comparison_chart_has_titled_labelled_panels_and_marks_not_applicable():
    fig, axes = comparison_figure(episode_rows(), "navbench comparison — hard")
    titles = [ax.get_title() for ax in axes.flat]
    assert titles == [
        "Success rate",
        "Path length (solved)",
        "Optimality ratio (solved)",
        "Steps (solved)",
        "Planning or decision time",
        "SPL",
    ]
    assert "px" in axes.flat[1].get_ylabel() and "log scale" in axes.flat[4].get_ylabel()
    assert fig.get_suptitle() == "navbench comparison — hard"
    timing = axes.flat[4]
    assert timing.get_yscale() == "log"
    # A*'s planning time and PPO's time per decision (hatched), never PPO's planning as 0.
    assert len(timing.patches) == 2 and timing.patches[1].get_hatch() == "//"
    assert "n=5, per step" in [t.get_text() for t in timing.texts]
    # The ratio is a point with whiskers on an axis that starts at the optimum.
    ratio = axes.flat[2]
    assert not ratio.patches and ratio.get_ylim()[0] == pytest.approx(0.99)
    # Every method has its own colour, the same in every figure.
    from navbench.plots.colours import method_colour

    assert axes.flat[0].patches[0].get_facecolor()[:3] == pytest.approx(
        tuple(int(method_colour("astar")[k : k + 2], 16) / 255 for k in (1, 3, 5))
    )
    # A metric that does not apply is written n/a, never drawn as 0.
    rows = [dict(r, decision_time_s=None) for r in episode_rows()]
    _, axes = comparison_figure(rows, "no decision times")
    assert len(axes.flat[4].patches) == 1 and "n/a" in [t.get_text() for t in axes.flat[4].texts]
    assert method_colour("my-plugin") == method_colour("my-plugin") != method_colour("ppo")
    counts = [t.get_text() for t in axes.flat[1].texts]
    assert counts == ["n=6", "n=5"]  # PPO's failed episode is not in its path length
    assert axes.flat[0].patches[1].get_height() == pytest.approx(5 / 6)


def test_trajectory_figure_draws_paths_plans_and_failures(hard_suite):
    scenario = hard_suite[0]
    runs = replay(scenario, ["astar", "optimal"], config=EnvConfig())
    _, axes = trajectory_figure([scenario], [runs], "trajectories")
    ax = axes[0]
    assert ax.get_title() == scenario.id
    labels = ax.get_legend_handles_labels()[1]
    assert labels == ["astar", "optimal"]
    dashed = [line for line in ax.lines if line.get_linestyle() == "--"]
    assert len(dashed) == 2  # both planners' plans
    assert ax.get_ylim()[0] > ax.get_ylim()[1]  # y down, as in the environment
    assert len(ax.patches) >= 2 * len(scenario.obstacles)  # obstacles and their margins


def test_training_curve_draws_one_line_per_run_and_marks_stage_changes(tmp_path):
    from torch.utils.tensorboard import SummaryWriter

    for run, offset in (("run_a", 0.0), ("run_b", 5.0)):
        writer = SummaryWriter(str(tmp_path / run))
        for step in range(0, 1000, 100):
            writer.add_scalar("rollout/ep_rew_mean", step / 10 + offset, step)
            writer.add_scalar("eval/success_rate", step / 1000, step)
            writer.add_scalar("curriculum/stage", 0 if step < 500 else 1, step)
        writer.close()
    assert [p.name for p in find_runs(tmp_path)] == ["run_a", "run_b"]
    _, (reward_ax, success_ax) = training_figure(tmp_path)
    assert success_ax.get_legend_handles_labels()[1] == ["run_a", "run_b"]
    assert reward_ax.get_legend_handles_labels()[1] == ["run_a", "run_b"]
    assert len(reward_ax.lines) == 2 * 2 + 2  # raw and smoothed per run, plus stage marks
    assert success_ax.get_xlabel() == "environment steps"
    assert [t.get_text() for t in success_ax.texts] == ["stage up", "stage up"]
    line = success_ax.get_lines()[0]
    assert np.allclose(line.get_ydata(), np.arange(0, 1000, 100) / 1000)
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="holds no TensorBoard event files"):
        find_runs(tmp_path / "empty")
    with pytest.raises(InputError, match="no such log folder"):
        find_runs(tmp_path / "missing")
