"""``navbench plot`` (comparison, training, trajectory) and ``navbench render``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from navbench.cli.common import (
    add_model_options,
    add_rows_option,
    algorithm_help,
    env_parent,
    environment,
    print_help,
    robot_options,
    say_deprecated,
    scenario_at,
)
from navbench.errors import InputError
from navbench.io import atomic_file, check_output_file, figure_suffixes


def add_commands(commands: Any) -> None:
    plot = commands.add_parser("plot", help="draw figures from results")
    plots = plot.add_subparsers(title="figures", metavar="FIGURE")
    comparison = plots.add_parser(
        "comparison",
        help="bars per method and metric, with intervals",
        description="One panel per metric (success, path, steps, time, planning time, SPL), a bar "
        "per method with its 95 % interval and the episodes behind it; n/a where a metric does "
        "not apply, never 0.",
    )
    add_rows_option(comparison, "the rows to draw")
    comparison.add_argument("--difficulty", help="only rows of this difficulty")
    comparison.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    comparison.set_defaults(run=run_plot_comparison)
    training_plot = plots.add_parser(
        "training",
        help="training curves from TensorBoard logs",
        description="Success and reward against the training steps, one line per run found "
        "under --logdir (or, with --aggregate, their mean and band).",
    )
    training_plot.add_argument(
        "--logdir", type=Path, required=True, help="a folder of TensorBoard event files"
    )
    training_plot.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    training_plot.add_argument(
        "--aggregate",
        action="store_true",
        help="the runs are seeds of one recipe (a navbench sweep): draw their mean and a 95 %% "
        "confidence band instead of one line per run",
    )
    training_plot.set_defaults(run=run_plot_training)
    trajectory = plots.add_parser(
        "trajectory",
        parents=[env_parent()],
        help="methods' paths on scenarios of a suite",
        description="Each method run on each chosen scenario and drawn on its map: the driven "
        "path, the plan dashed, a failure crossed out.",
    )
    trajectory.add_argument("--scenarios", type=Path, required=True, help="suite file")
    trajectory.add_argument(
        "--index",
        action="append",
        type=_indices,
        metavar="N",
        help="a scenario's index, as in every command; repeat it for more (default: 0)",
    )
    trajectory.add_argument("--algo", default="astar,optimal", help=algorithm_help())
    trajectory.add_argument(
        "--failures-of",
        metavar="ALGO",
        help="instead of --index: scenarios where ALGO failed in --rows",
    )
    add_rows_option(trajectory, "the rows --failures-of reads")
    trajectory.add_argument("--max", type=int, default=6, help="at most this many scenarios")
    add_model_options(trajectory, "model file of a learned method")
    trajectory.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    trajectory.set_defaults(run=run_plot_trajectory)
    robustness = plots.add_parser(
        "robustness",
        help="success and SPL against the level of one swept condition",
        description="Success (Wilson 95 %) and SPL (bootstrap 95 %) against the levels of one "
        "swept field (a benchmark file's [[sweeps]]), one line per method.",
    )
    add_rows_option(robustness, "the sweep's rows")
    robustness.add_argument(
        "--x", required=True, metavar="FIELD", help="the environment field, e.g. ray_noise"
    )
    robustness.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    robustness.set_defaults(run=run_plot_robustness)
    plot.set_defaults(run=lambda _args: print_help(plot))
    add_render_command(commands)


def add_render_command(commands: Any) -> None:
    """``navbench render``: one episode as a GIF."""
    render = commands.add_parser(
        "render",
        parents=[env_parent()],
        help="animate one episode into a GIF",
        description="Run one method on one scenario of a suite and write every step as a frame "
        "of a GIF: the map, the rays, the trail and the plan.",
    )
    render.add_argument("--algo", required=True, help=f"the method to run, {algorithm_help(1)}")
    render.add_argument("--scenarios", type=Path, required=True, help="suite file")
    render.add_argument("--index", type=int, default=0, help="the scenario's index (default: 0)")
    add_model_options(render, "model file of a learned method")
    render.add_argument("--fps", type=int, default=20, help="frames a second (default: 20)")
    render.add_argument("-o", "--output", type=Path, required=True, help="GIF file")
    render.set_defaults(run=run_render)


def run_plot_comparison(args: argparse.Namespace) -> int:
    from navbench.io import load_episodes, save_figure
    from navbench.plots.comparison import comparison_figure

    check_output_file(args.output, "-o", figure_suffixes())
    rows = load_episodes(str(args.rows), args.difficulty)
    title = f"navbench comparison — {args.difficulty or 'all difficulties'}"
    fig, _ = comparison_figure(rows, title)
    save_figure(fig, args.output)
    print(f"drew {len(rows)} episode rows to {args.output}")
    return 0


def run_plot_robustness(args: argparse.Namespace) -> int:
    from navbench.io import load_episodes, run_configurations, save_figure
    from navbench.report.figures import robustness_figure_of

    check_output_file(args.output, "-o", figure_suffixes())
    rows = load_episodes(str(args.rows))
    fig = robustness_figure_of(rows, run_configurations(args.rows.parent), args.x)
    save_figure(fig, args.output)
    print(f"drew success and SPL against {args.x} to {args.output}")
    return 0


def run_plot_training(args: argparse.Namespace) -> int:
    from navbench.io import save_figure
    from navbench.plots.training import aggregated_training_figure, find_runs, training_figure

    check_output_file(args.output, "-o", figure_suffixes())
    draw = aggregated_training_figure if args.aggregate else training_figure
    fig, _ = draw(args.logdir)
    save_figure(fig, args.output)
    print(f"drew {len(find_runs(args.logdir))} runs to {args.output}")
    return 0


def _indices(text: str) -> list[int]:
    """One ``--index``: a number, or (the old spelling, for one release) a comma list."""
    try:
        indices = [int(i) for i in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"a scenario's index is a number, got {text!r}") from None
    if len(indices) > 1:
        spelled = " ".join(f"--index {i}" for i in indices)
        say_deprecated(f"--index {text} is deprecated", spelled)
    return indices


def _chosen_scenarios(args: argparse.Namespace, suite: Any) -> list[Any]:
    """The scenarios ``plot trajectory`` draws: by ``--index``, or ``--failures-of``'s."""
    from navbench.io import load_episodes

    if not args.failures_of:
        indices = [i for given in args.index or [[0]] for i in given]
        return [scenario_at(suite, i, args.scenarios) for i in indices][: args.max]
    rows = load_episodes(str(args.rows))
    failed = {
        r["scenario_id"] for r in rows if r["algorithm"] == args.failures_of and not r["success"]
    }
    chosen = [s for s in suite if s.id in failed][: args.max]
    if not chosen:
        raise InputError(
            f"{args.rows}: {args.failures_of} failed on no scenario of {args.scenarios}"
        )
    return chosen


def run_plot_trajectory(args: argparse.Namespace) -> int:
    from navbench.evaluation.replay import replay
    from navbench.io import save_figure
    from navbench.plots.trajectory import trajectory_figure
    from navbench.registry import parse_algorithms
    from navbench.scenarios import load_suite

    check_output_file(args.output, "-o", figure_suffixes())
    if args.max < 1:
        raise InputError(f"--max must be at least 1, got {args.max}")
    algorithms = parse_algorithms(args.algo)
    suite = load_suite(args.scenarios)
    chosen = _chosen_scenarios(args, suite)
    condition = environment(args.env)
    options = robot_options(args, condition)
    runs = [replay(s, algorithms, options, condition.config) for s in chosen]
    fig, _ = trajectory_figure(chosen, runs)
    save_figure(fig, args.output)
    print(f"drew {len(chosen)} scenarios with {', '.join(algorithms)} to {args.output}")
    return 0


def run_render(args: argparse.Namespace) -> int:
    from PIL import Image

    from navbench.evaluation.episode import run_episode
    from navbench.registry import make_method, parse_algorithms
    from navbench.scenarios import load_suite

    check_output_file(args.output, "-o", (".gif",))
    if args.fps < 1:
        raise InputError(f"--fps must be a positive number of frames per second, got {args.fps}")
    (algorithm,) = parse_algorithms(args.algo)[:1]
    suite = load_suite(args.scenarios)
    scenario = scenario_at(suite, args.index, args.scenarios)
    frames: list[Any] = []
    condition = environment(args.env)
    result = run_episode(
        make_method(algorithm, robot_options(args, condition)),
        scenario,
        scenario.seed or 0,
        condition.config,
        render_mode="rgb_array",
        on_frame=frames.append,
    )
    images = [Image.fromarray(f) for f in frames]
    with atomic_file(args.output) as tmp:
        frame_ms = 1000 // args.fps
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=frame_ms, loop=0)
    print(
        f"{algorithm} on {scenario.id}: {result.outcome} after {result.steps} steps; "
        f"{len(frames)} frames written to {args.output}"
    )
    return 0
