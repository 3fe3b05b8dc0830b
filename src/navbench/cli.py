"""The ``navbench`` command line. Thin: it parses arguments and calls the library.

Heavy modules are imported inside the subcommands so that ``navbench --help`` stays fast. Bad
input of any kind ends in one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from navbench import __version__, interrupt
from navbench.config import InputError

EXIT_BAD_INPUT = 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    interrupt.install()
    if not hasattr(args, "run"):
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return args.run(args) or 0
    except InputError as exc:
        print(f"navbench: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("navbench: interrupted", file=sys.stderr)
        return 130


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="navbench",
        description="Benchmark learned navigation policies against classical planners.",
    )
    parser.add_argument("--version", action="version", version=f"navbench {__version__}")
    commands = parser.add_subparsers(title="commands", metavar="COMMAND")

    benchmark = commands.add_parser(
        "benchmark",
        help="run the benchmark (the thesis comparison by default) into results/",
        description="With no file: the hard profile, 100 scenarios from seed 123, the shipped "
        "PPO model against A*, the exact optimum, RRT* and RRT-Connect. A benchmark file "
        "(TOML or YAML) describes a larger grid. Writes episodes.csv, baselines.csv, figures, "
        "the report and a manifest, and prints the summary.",
    )
    benchmark.add_argument("file", type=Path, nargs="?", help="a benchmark file (TOML or YAML)")
    benchmark.add_argument("--out", type=Path, default=Path("results"))
    benchmark.add_argument("--workers", type=int, help="local processes (default: the file's, 2)")
    benchmark.add_argument("--backend", choices=("local", "ray"), default="local")
    benchmark.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    benchmark.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted benchmark into the same --out",
    )
    benchmark.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    benchmark.set_defaults(run=_run_benchmark)

    demo = commands.add_parser(
        "demo",
        help="generate a suite, drive the scripted controller through it, draw one episode",
        description="Generate a scenario suite, drive the scripted gap-following controller "
        "through every scenario, print the outcomes and write a picture of one episode.",
    )
    _add_generation_options(demo, count=20)
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("results/demo"),
        help="folder for suite.json and episode.png (default: results/demo)",
    )
    demo.set_defaults(run=_run_demo)

    scenarios = commands.add_parser("scenarios", help="generate and inspect scenario suites")
    scenario_commands = scenarios.add_subparsers(title="commands", metavar="COMMAND")
    generate = scenario_commands.add_parser(
        "generate",
        help="write a suite of generated scenarios",
        description="Generate COUNT scenarios with seeds SEED, SEED+1, ... into a suite file.",
    )
    _add_generation_options(generate, count=100)
    generate.add_argument("-o", "--output", type=Path, required=True, help="suite file to write")
    generate.set_defaults(run=_run_generate)

    show = scenario_commands.add_parser(
        "show",
        help="describe one scenario of a suite and draw it",
    )
    show.add_argument("suite", type=Path, help="suite file (navbench.scenarios/1)")
    show.add_argument("--index", type=int, default=0, help="scenario index (default: 0)")
    show.add_argument("-o", "--output", type=Path, help="PNG file to draw the map into")
    show.set_defaults(run=_run_show)
    scenarios.set_defaults(run=lambda _args: _help(scenarios))

    evaluate = commands.add_parser(
        "evaluate",
        help="run methods over a suite into episodes.csv and baselines.csv",
        description="Run each algorithm on the same scenarios through one episode loop. "
        "Episode rows go to OUT/episodes.csv, one summary row per algorithm to "
        "OUT/baselines.csv (or --csv).",
    )
    evaluate.add_argument(
        "--algo",
        required=True,
        help="comma-separated: astar, optimal, rrt, rrtconnect, rrtstar, "
        "informed_rrtstar, bitstar, prmstar",
    )
    _add_generation_options(evaluate, count=100, count_flag="--episodes")
    evaluate.add_argument(
        "--scenarios", type=Path, help="a suite file to run instead of generated scenarios"
    )
    evaluate.add_argument(
        "--out", type=Path, default=Path("results"), help="results folder (default: results)"
    )
    evaluate.add_argument("--csv", type=Path, help="send the summary rows here instead")
    evaluate.add_argument(
        "--workers",
        type=int,
        default=1,
        help="processes; the rows are identical for any number (default: 1)",
    )
    evaluate.add_argument("--budget", type=int, help="iteration budget of the sampling planners")
    evaluate.add_argument(
        "--resolution", type=float, default=12.0, help="A* grid cell in px (default: 12)"
    )
    evaluate.add_argument(
        "--inflation",
        choices=("round", "square"),
        default="round",
        help="A* inflation of the rectangles (default: round)",
    )
    evaluate.add_argument(
        "--corner-cutting", action="store_true", help="A*: allow diagonal moves past a blocked cell"
    )
    evaluate.add_argument(
        "--simplify", action="store_true", help="OMPL planners: simplify the path after planning"
    )
    evaluate.add_argument(
        "--model", type=Path, help="ppo, a2c, dqn: the model file (default: the shipped model)"
    )
    evaluate.add_argument(
        "--resume", action="store_true", help="continue an interrupted run of the same command"
    )
    evaluate.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    evaluate.set_defaults(run=_run_evaluate)

    train = commands.add_parser(
        "train",
        help="train a learned policy (Stable-Baselines3) on the batched env",
        description="Train PPO, A2C or DQN with the hyperparameters of "
        "navbench/agents/hyperparams/<algo>.yaml for the difficulty, overridden by --config "
        "and --set. The run folder keeps the model, checkpoints, evaluations and the resolved "
        "configuration; Ctrl-C saves the model first.",
    )
    train.add_argument("--algo", default="ppo", help="ppo, a2c or dqn (default: ppo)")
    train.add_argument("--difficulty", default="hard", help="warmup, medium or hard")
    train.add_argument("--config", type=Path, help="a YAML file in the format of ppo.yaml")
    train.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one setting, e.g. --set hyperparams.learning_rate=1e-4",
    )
    train.add_argument("--timesteps", type=int, help="total environment steps")
    train.add_argument("--n-envs", type=int, help="environments in the batched VecEnv")
    train.add_argument("--seed", type=int, help="training seed")
    train.add_argument(
        "--curriculum",
        action="store_true",
        help="promote warmup -> medium -> difficulty on evaluation success",
    )
    train.add_argument(
        "--randomise", action="store_true", help="randomise the start, goal and heading in bands"
    )
    train.add_argument("--out", type=Path, help="run folder (default: runs/<algo>_<difficulty>)")
    train.add_argument("--resume", action="store_true", help="continue the run in --out")
    train.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    train.set_defaults(run=_run_train)

    plot = commands.add_parser("plot", help="draw figures from results")
    plots = plot.add_subparsers(title="figures", metavar="FIGURE")
    comparison = plots.add_parser("comparison", help="bars per method and metric, with intervals")
    comparison.add_argument("--episodes", type=Path, default=Path("results/episodes.csv"))
    comparison.add_argument("--difficulty", help="only rows of this difficulty")
    comparison.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    comparison.set_defaults(run=_run_plot_comparison)
    training_plot = plots.add_parser("training", help="training curves from TensorBoard logs")
    training_plot.add_argument("--logdir", type=Path, required=True)
    training_plot.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    training_plot.set_defaults(run=_run_plot_training)
    trajectory = plots.add_parser("trajectory", help="methods' paths on scenarios of a suite")
    trajectory.add_argument("--scenarios", type=Path, required=True, help="suite file")
    trajectory.add_argument("--index", default="0", help="scenario indices, e.g. 0 or 0,3,7")
    trajectory.add_argument("--algo", default="astar,optimal", help="comma-separated methods")
    trajectory.add_argument(
        "--failures-of",
        metavar="ALGO",
        help="instead of --index: scenarios where ALGO failed in --episodes",
    )
    trajectory.add_argument("--episodes", type=Path, default=Path("results/episodes.csv"))
    trajectory.add_argument("--max", type=int, default=6, help="at most this many scenarios")
    trajectory.add_argument("--model", type=Path, help="model file of a learned method")
    trajectory.add_argument("-o", "--output", type=Path, required=True, help="PNG file")
    trajectory.set_defaults(run=_run_plot_trajectory)
    plot.set_defaults(run=lambda _args: _help(plot))

    render = commands.add_parser("render", help="animate one episode into a GIF")
    render.add_argument("--algo", required=True, help="the method to run")
    render.add_argument("--scenarios", type=Path, required=True, help="suite file")
    render.add_argument("--index", type=int, default=0)
    render.add_argument("--model", type=Path, help="model file of a learned method")
    render.add_argument("--fps", type=int, default=20)
    render.add_argument("-o", "--output", type=Path, required=True, help="GIF file")
    render.set_defaults(run=_run_render)

    watch = commands.add_parser("watch", help="watch a method drive, live in a window")
    watch.add_argument("--algo", required=True)
    watch.add_argument("--difficulty", default="hard")
    watch.add_argument("--seed", type=int, default=123)
    watch.add_argument("--episodes", type=int, default=1)
    watch.add_argument("--model", type=Path, help="model file of a learned method")
    watch.set_defaults(run=_run_watch)

    play = commands.add_parser("play", help="drive the robot yourself with the arrow keys")
    play.add_argument("--difficulty", default="hard")
    play.add_argument("--seed", type=int, default=123)
    play.set_defaults(run=_run_play)

    report = commands.add_parser("report", help="write a self-contained HTML report")
    report.add_argument("--episodes", type=Path, default=Path("results/episodes.csv"))
    report.add_argument("--scenarios", type=Path, help="the suite file the rows were run on")
    report.add_argument("--model", type=Path, help="model file of a learned method")
    report.add_argument("--max-failures", type=int, default=12)
    report.add_argument("-o", "--output", type=Path, default=Path("results/report.html"))
    report.set_defaults(run=_run_report)

    summary = commands.add_parser("summary", help="print the summary as a Markdown table")
    summary.add_argument("--episodes", type=Path, default=Path("results/episodes.csv"))
    summary.add_argument("--difficulty", help="only rows of this difficulty")
    summary.set_defaults(run=_run_summary)

    sweep = commands.add_parser(
        "sweep", help="train one run per seed and hyperparameter combination (local or Ray)"
    )
    sweep.add_argument("--algo", default="ppo")
    sweep.add_argument("--difficulty", default="hard")
    sweep.add_argument("--seeds", default="0,1,2", help="comma-separated training seeds")
    sweep.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="a hyperparameter axis, e.g. hyperparams.learning_rate=1e-4,3e-4",
    )
    sweep.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a setting shared by every member",
    )
    sweep.add_argument("--out", type=Path, default=Path("runs/sweep"))
    sweep.add_argument("--backend", choices=("local", "ray"), default="local")
    sweep.add_argument("--address", help="Ray cluster address (default: a local Ray)")
    sweep.add_argument("--workers", type=int, default=2, help="local processes")
    sweep.set_defaults(run=_run_sweep)

    movingai = commands.add_parser(
        "movingai",
        help="check grid A* against a MovingAI benchmark file",
        description="Solve every problem of a MovingAI .scen file with corner cutting "
        "forbidden; exit 0 only if every length matches the published optimum within 1e-4.",
    )
    movingai.add_argument("scen", type=Path, help="a MovingAI .scen file")
    movingai.add_argument("--map", type=Path, help="its .map file (default: named in the file)")
    movingai.set_defaults(run=_run_movingai)
    return parser


def _help(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return EXIT_BAD_INPUT


def _add_generation_options(
    parser: argparse.ArgumentParser, count: int, count_flag: str = "--count"
) -> None:
    parser.add_argument(
        "--difficulty", default="hard", help="warmup, medium or hard (default: hard)"
    )
    parser.add_argument(
        "--profile",
        type=Path,
        help="a custom profile, as a TOML or JSON file (overrides --difficulty)",
    )
    parser.add_argument(
        count_flag,
        dest="count",
        type=int,
        default=count,
        help=f"number of generated scenarios (default: {count})",
    )
    parser.add_argument(
        "--seed", type=int, default=123, help="seed of the first scenario (default: 123)"
    )


def _profile(args: argparse.Namespace) -> Any:
    from navbench.scenario import Profile, get_profile

    if args.profile is None:
        return get_profile(args.difficulty)
    return Profile.from_dict(read_config_file(args.profile, section="profile"))


def read_config_file(path: Path, section: str | None = None) -> dict[str, Any]:
    """Read a TOML or JSON mapping; with ``section``, the table of that name if present."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        data = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"{path}: not valid {path.suffix.lstrip('.') or 'TOML'}: {exc}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: must hold a mapping of keys to values")
    if section is not None and isinstance(data.get(section), dict):
        data = data[section]
    return data


def _run_generate(args: argparse.Namespace) -> int:
    from navbench.scenario import generate_suite, save_suite

    suite = generate_suite(_profile(args), args.count, args.seed)
    save_suite(suite, args.output)
    counts = sorted({len(s.obstacles) for s in suite.scenarios})
    print(
        f"wrote {len(suite)} scenarios ({suite.name}, {'/'.join(map(str, counts))} "
        f"obstacles each, all proven solvable) to {args.output}"
    )
    return 0


def _run_show(args: argparse.Namespace) -> int:
    from navbench.scenario import load_suite

    suite = load_suite(args.suite)
    scenario = _scenario_at(suite, args.index, args.suite)
    print(f"scenario {args.index}: {scenario.id}  hash {scenario.content_hash}")
    print(
        f"  arena {scenario.arena_width:g} x {scenario.arena_height:g} px, robot radius "
        f"{scenario.robot_radius:g}, goal radius {scenario.goal_radius:g}"
    )
    print(
        f"  start ({scenario.start[0]:g}, {scenario.start[1]:g}) heading "
        f"{scenario.start_heading:.3f} rad, goal ({scenario.goal[0]:g}, {scenario.goal[1]:g})"
    )
    print(f"  {len(scenario.obstacles)} obstacles [x, y, width, height]:")
    for rect in scenario.obstacles:
        print("    " + ", ".join(f"{v:g}" for v in rect))
    if args.output is not None:
        frame = _draw(scenario)
        _save_png(frame, args.output)
        print(f"drew the map to {args.output}")
    return 0


def _run_demo(args: argparse.Namespace) -> int:
    from collections import Counter

    from navbench.agents.scripted import GapFollower
    from navbench.env.config import EnvConfig
    from navbench.evaluation.episode import run_episode
    from navbench.scenario import generate_suite, save_suite

    suite = generate_suite(_profile(args), args.count, args.seed)
    suite_path = save_suite(suite, args.out / "suite.json")
    config = EnvConfig()
    controller = GapFollower(config)
    outcomes: Counter[str] = Counter()
    shown = None
    print(f"{'scenario':<14} {'outcome':<10} {'steps':>5} {'reward':>8} {'driven px':>9}")
    for scenario in suite.scenarios:
        result = run_episode(controller, scenario, scenario.seed or 0, config)
        outcomes[result.outcome] += 1
        print(
            f"{scenario.id:<14} {result.outcome:<10} {result.steps:>5} "
            f"{result.reward:>8.2f} {result.path_length:>9.1f}"
        )
        if shown is None or (result.success and not shown[1].success):
            shown = (scenario, result)
    print(
        f"scripted gap follower on {suite.name}: {outcomes['goal']}/{len(suite)} reached the "
        f"goal ({', '.join(f'{k} {v}' for k, v in sorted(outcomes.items()))})"
    )
    assert shown is not None
    scenario, result = shown
    picture = args.out / "episode.png"
    _save_png(_draw(scenario, pose=result.final_pose, trail=result.trail), picture)
    print(f"wrote {suite_path} and a picture of {scenario.id} to {picture}")
    return 0


def _run_train(args: argparse.Namespace) -> int:
    from navbench.agents.config import load_train_config
    from navbench.agents.training import train

    overrides = list(args.set)
    for flag, key in (
        (args.timesteps, "total_timesteps"),
        (args.n_envs, "n_envs"),
        (args.seed, "seed"),
    ):
        if flag is not None:
            overrides.append(f"{key}={flag}")
    if args.curriculum:
        overrides.append("curriculum=true")
    if args.randomise:
        overrides.append("randomise=true")
    config = load_train_config(args.algo, args.difficulty, args.config, overrides)
    run_dir = args.out or Path("runs") / f"{args.algo}_{args.difficulty}"
    command = "navbench " + " ".join(sys.argv[1:]) if sys.argv[1:2] == ["train"] else None
    try:
        path = train(
            config, run_dir, resume=args.resume, command=command, progress_bar=not args.no_progress
        )
    except KeyboardInterrupt:
        print(
            f"navbench: interrupted; the model and a checkpoint are saved in {run_dir}",
            file=sys.stderr,
        )
        return 130
    print(f"trained {config.algo} for {config.total_timesteps} steps; model saved to {path}")
    return 0


def _save_figure(fig: Any, path: Path) -> None:
    """Write a figure atomically; the format follows the file name."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=120)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def _run_plot_comparison(args: argparse.Namespace) -> int:
    from navbench.plots.comparison import comparison_figure
    from navbench.stats import load_episodes

    rows = load_episodes(str(args.episodes), args.difficulty)
    title = f"navbench comparison — {args.difficulty or 'all difficulties'}"
    fig, _ = comparison_figure(rows, title)
    _save_figure(fig, args.output)
    print(f"drew {len(rows)} episode rows to {args.output}")
    return 0


def _run_plot_training(args: argparse.Namespace) -> int:
    from navbench.plots.training import find_runs, training_figure

    fig, _ = training_figure(args.logdir)
    _save_figure(fig, args.output)
    print(f"drew {len(find_runs(args.logdir))} runs to {args.output}")
    return 0


def _scenario_at(suite: Any, index: int, path: Path) -> Any:
    """Scenario ``index`` of ``suite`` (read from ``path``), or an error naming the range."""
    if not 0 <= index < len(suite):
        raise InputError(
            f"--index {index} is out of range: {path} holds {len(suite)} "
            f"scenarios (0 to {len(suite) - 1})"
        )
    return suite[index]


def _method_options(args: argparse.Namespace) -> Any:
    from navbench.evaluation.methods import MethodOptions

    model = getattr(args, "model", None)
    return MethodOptions(model=str(model) if model is not None else None)


def _run_plot_trajectory(args: argparse.Namespace) -> int:
    from navbench.evaluation.methods import parse_algorithms
    from navbench.evaluation.replay import replay
    from navbench.plots.trajectory import trajectory_figure
    from navbench.scenario import load_suite
    from navbench.stats import load_episodes

    algorithms = parse_algorithms(args.algo)
    suite = load_suite(args.scenarios)
    if args.failures_of:
        rows = load_episodes(str(args.episodes))
        failed = {
            r["scenario_id"]
            for r in rows
            if r["algorithm"] == args.failures_of and not r["success"]
        }
        chosen = [s for s in suite if s.id in failed][: args.max]
        if not chosen:
            raise InputError(
                f"{args.episodes}: {args.failures_of} failed on no scenario of {args.scenarios}"
            )
    else:
        try:
            indices = [int(i) for i in args.index.split(",")]
        except ValueError:
            raise InputError(f"--index takes numbers like 0 or 0,3,7, got {args.index!r}") from None
        chosen = [_scenario_at(suite, i, args.scenarios) for i in indices][: args.max]
    runs = [replay(s, algorithms, _method_options(args)) for s in chosen]
    fig, _ = trajectory_figure(chosen, runs)
    _save_figure(fig, args.output)
    print(f"drew {len(chosen)} scenarios with {', '.join(algorithms)} to {args.output}")
    return 0


def _run_render(args: argparse.Namespace) -> int:
    from PIL import Image

    from navbench.env.config import EnvConfig
    from navbench.evaluation.episode import run_episode
    from navbench.evaluation.methods import make_method, parse_algorithms
    from navbench.scenario import load_suite

    (algorithm,) = parse_algorithms(args.algo)[:1]
    suite = load_suite(args.scenarios)
    scenario = _scenario_at(suite, args.index, args.scenarios)
    if args.output.suffix.lower() != ".gif":
        raise InputError(f"{args.output}: the animation is written as GIF; name it *.gif")
    frames: list[Any] = []
    result = run_episode(
        make_method(algorithm, _method_options(args)),
        scenario,
        scenario.seed or 0,
        EnvConfig(),
        render_mode="rgb_array",
        on_frame=frames.append,
    )
    images = [Image.fromarray(f) for f in frames]
    args.output.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.output.with_name(f".{args.output.stem}.tmp.gif")
    images[0].save(tmp, save_all=True, append_images=images[1:], duration=1000 // args.fps, loop=0)
    tmp.replace(args.output)
    print(
        f"{algorithm} on {scenario.id}: {result.outcome} after {result.steps} steps; "
        f"{len(frames)} frames written to {args.output}"
    )
    return 0


def _run_watch(args: argparse.Namespace) -> int:
    from navbench.env.config import EnvConfig
    from navbench.evaluation.episode import run_episode
    from navbench.evaluation.methods import make_method, parse_algorithms
    from navbench.scenario import generate_suite

    (algorithm,) = parse_algorithms(args.algo)[:1]
    method = make_method(algorithm, _method_options(args))
    for scenario in generate_suite(_profile_of(args.difficulty), args.episodes, args.seed):
        result = run_episode(method, scenario, scenario.seed or 0, EnvConfig(), render_mode="human")
        print(f"{algorithm} on {scenario.id}: {result.outcome} after {result.steps} steps")
    return 0


def _profile_of(difficulty: str) -> Any:
    from navbench.scenario import get_profile

    return get_profile(difficulty)


def _run_play(args: argparse.Namespace) -> int:
    from navbench.env.play import play

    outcome = play(_profile_of(args.difficulty), args.seed)
    print(f"you finished with: {outcome}")
    return 0


def _run_report(args: argparse.Namespace) -> int:
    from navbench.report.html import build_report, provenance
    from navbench.scenario import load_suite
    from navbench.stats import load_episodes

    rows = load_episodes(str(args.episodes))
    suite = load_suite(args.scenarios).scenarios if args.scenarios else None
    figures = comparison_figures(rows)
    gallery = failure_gallery(rows, suite, _method_options(args), args.max_failures)
    page = build_report(rows, figures, gallery, provenance(args.episodes))
    from navbench.scenario import write_atomic

    write_atomic(args.output, page)
    print(
        f"wrote the report of {len(rows)} episodes ({len(gallery)} failures drawn) to {args.output}"
    )
    return 0


def comparison_figures(rows: list[dict[str, Any]], folder: Path | None = None) -> dict[str, str]:
    """One comparison chart per (difficulty, variation), as embedded pictures; also saved as
    ``comparison_<difficulty>[_<variation>].png`` in ``folder`` when given."""
    from navbench.plots.comparison import comparison_figure
    from navbench.report.html import figure_data_uri

    figures = {}
    keys = dict.fromkeys((str(r["difficulty"]), str(r.get("variation") or "default")) for r in rows)
    for difficulty, variation in keys:
        subset = [
            r
            for r in rows
            if (str(r["difficulty"]), str(r.get("variation") or "default"))
            == (difficulty, variation)
        ]
        label = difficulty if variation == "default" else f"{difficulty}, {variation}"
        fig, _ = comparison_figure(subset, f"navbench comparison — {label}")
        if folder is not None:
            name = label.replace(", ", "_").replace(" ", "-")
            _save_figure(fig, folder / f"comparison_{name}.png")
        figures[f"Comparison of methods, {label}"] = figure_data_uri(fig)
    return figures


def failure_gallery(
    rows: list[dict[str, Any]], suite: Any, options: Any, limit: int
) -> list[tuple[str, str]]:
    """``(caption, picture)`` of up to ``limit`` failed episodes, every method re-run on each
    scenario (the runs are deterministic, so the pictures show what the rows record)."""
    from navbench.evaluation.replay import replay, scenario_of_row
    from navbench.plots.trajectory import trajectory_figure
    from navbench.report.html import figure_data_uri

    methods = list(dict.fromkeys(r["algorithm"] for r in rows))
    gallery = []
    # Re-runs use the default environment, so only rows of the default variation are drawn.
    failed = [r for r in rows if not r["success"] and r.get("variation", "default") == "default"]
    for row in failed[:limit]:
        try:
            scenario = scenario_of_row(row, suite)
        except InputError:
            continue  # a scenario that cannot be recovered is left out of the gallery
        fig, _ = trajectory_figure([scenario], [replay(scenario, methods, options)])
        gallery.append(
            (f"{row['algorithm']}: {row['outcome']} on {scenario.id}", figure_data_uri(fig))
        )
    return gallery


def _run_summary(args: argparse.Namespace) -> int:
    from navbench.report.summary import markdown_table
    from navbench.stats import load_episodes

    print(markdown_table(load_episodes(str(args.episodes), args.difficulty)))
    return 0


def _run_sweep(args: argparse.Namespace) -> int:
    from navbench.agents.sweep import members, run_sweep

    try:
        seeds = [int(v) for v in args.seeds.split(",")]
    except ValueError:
        raise InputError(f"--seeds takes integers like 0,1,2, got {args.seeds!r}") from None
    if args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    plan = members(seeds, args.grid)
    results = run_sweep(
        args.algo,
        args.difficulty,
        plan,
        args.out,
        args.backend,
        args.workers,
        args.address,
        common=args.set,
    )
    for r in results:
        print(
            f"{r['run']}: {r['timesteps']} steps, best held-out success "
            f"{r['best_success_rate']} at {r['best_at']}"
        )
    print(f"wrote {len(results)} runs and sweep.csv to {args.out}")
    return 0


def _run_movingai(args: argparse.Namespace) -> int:
    from navbench.planners.movingai import check_scen

    result = check_scen(args.scen, args.map)
    print(f"{args.scen.name}: {result.summary()}")
    return 0 if result.passed else 1


def _run_evaluate(args: argparse.Namespace) -> int:

    from navbench.evaluation.methods import MethodOptions, parse_algorithms
    from navbench.evaluation.records import (
        BASELINE_COLUMNS,
        EPISODE_COLUMNS,
        read_rows,
    )
    from navbench.evaluation.runner import Evaluation
    from navbench.scenario import generate_suite, load_suite

    algorithms = parse_algorithms(args.algo)
    if args.workers < 1:
        raise InputError(f"--workers must be at least 1, got {args.workers}")
    if args.budget is not None and args.budget < 1:
        raise InputError(f"--budget must be a positive number of iterations, got {args.budget}")
    options = MethodOptions(
        resolution=args.resolution,
        inflation=args.inflation,
        corner_cutting=args.corner_cutting,
        simplify=args.simplify,
        model=str(args.model) if args.model is not None else None,
    )
    episodes_path = args.out / "episodes.csv"
    summary_path = args.csv or args.out / "baselines.csv"
    # Refuse a results file of another schema before any work is done.
    read_rows(episodes_path, EPISODE_COLUMNS)
    read_rows(summary_path, BASELINE_COLUMNS)
    if args.scenarios is not None:
        suite = load_suite(args.scenarios)
    else:
        if args.count < 1:
            raise InputError(f"--episodes must be at least 1, got {args.count}")
        suite = generate_suite(_profile(args), args.count, args.seed)
    run = Evaluation(algorithms, suite, seed=args.seed, budget=args.budget, options=options)
    rows, summaries = run_into(
        run, args.out, summary_path, args.workers, args.resume, not args.no_progress
    )
    print(_summary_table(summaries))
    print(
        f"wrote {len(rows)} episode rows to {episodes_path} and {len(summaries)} summary "
        f"rows to {summary_path}"
    )
    return 0


def run_into(
    run: Any,
    out: Path,
    summary_path: Path,
    workers: int,
    resume: bool,
    progress: bool,
    backend: str = "local",
    address: str | None = None,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Evaluate ``run`` into the results folder ``out``, journalled so that it can resume.

    Each finished scenario goes to ``out/.journal-<run_id>.jsonl`` at once; the episode and
    summary files are written (atomically) only when every scenario is done, then the journal
    is removed. An interrupted run leaves its journal, and ``resume`` continues from it.
    """
    from tqdm import tqdm

    from navbench.evaluation.records import (
        BASELINE_COLUMNS,
        BASELINE_KEY,
        EPISODE_COLUMNS,
        EPISODE_KEY,
        merge_rows,
        summarise,
    )
    from navbench.evaluation.runner import evaluate
    from navbench.scenario import write_atomic

    journal = out / f".journal-{run.run_id()}.jsonl"
    if journal.exists() and not resume:
        raise InputError(
            f"{out} holds an interrupted run of this command ({journal.name}); "
            "pass --resume to continue it, or delete the journal to start again"
        )
    if resume and not journal.exists():
        raise InputError(f"{out}: no interrupted run of this command to resume")
    with tqdm(
        total=len(run.suite),
        desc=f"{','.join(run.algorithms)} on {run.suite.name}",
        unit="scenario",
        disable=not progress,
        file=sys.stderr,
    ) as bar:

        def advance(done: int) -> None:
            bar.n = done
            bar.refresh()

        rows = evaluate(
            run,
            workers=workers,
            on_scenario=advance,
            journal=journal,
            backend=backend,
            address=address,
        )
    summaries = [summarise([r for r in rows if r["algorithm"] == a]) for a in run.algorithms]
    merge_rows(out / "episodes.csv", EPISODE_COLUMNS, rows, EPISODE_KEY)
    merge_rows(summary_path, BASELINE_COLUMNS, summaries, BASELINE_KEY)
    write_atomic(out / f"run-{run.run_id()}.json", json.dumps(run.resolved(), indent=2) + "\n")
    journal.unlink()
    return rows, summaries


def _run_benchmark(args: argparse.Namespace) -> int:
    from navbench.evaluation.benchmark import evaluations, load_spec, manifest
    from navbench.evaluation.records import BASELINE_COLUMNS, EPISODE_COLUMNS, read_rows
    from navbench.report.html import build_report, provenance
    from navbench.report.summary import markdown_table
    from navbench.scenario import write_atomic
    from navbench.stats import load_episodes

    spec, base = load_spec(args.file)
    workers = args.workers if args.workers is not None else spec.workers
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    read_rows(args.out / "episodes.csv", EPISODE_COLUMNS)
    read_rows(args.out / "baselines.csv", BASELINE_COLUMNS)
    runs = evaluations(spec, base)
    write_atomic(args.out / "manifest.json", json.dumps(manifest(spec, runs), indent=2) + "\n")
    for label, run in runs:
        done = (args.out / f"run-{run.run_id()}.json").exists()
        journal = args.out / f".journal-{run.run_id()}.jsonl"
        if args.resume and done and not journal.exists():
            print(f"{label}: already complete")
            continue
        run_into(
            run,
            args.out,
            args.out / "baselines.csv",
            workers,
            resume=args.resume and journal.exists(),
            progress=not args.no_progress,
            backend=args.backend,
            address=args.address,
        )
    rows = load_episodes(str(args.out / "episodes.csv"))
    run_ids = {run.run_id() for _, run in runs}
    rows = [r for r in rows if r["run_id"] in run_ids]
    figures = comparison_figures(rows, args.out / "figures")
    from navbench.evaluation.methods import MethodOptions

    gallery = failure_gallery(rows, None, MethodOptions(model=spec.model), 12)
    page = build_report(
        rows, figures, gallery, provenance(args.out / "episodes.csv"), title="navbench benchmark"
    )
    write_atomic(args.out / "report.html", page)
    print(markdown_table(rows))
    print(
        f"wrote {len(rows)} episode rows, the figures, report.html and manifest.json to {args.out}"
    )
    return 0


def _summary_table(summaries: list[dict[str, Any]]) -> str:
    columns = [
        ("algorithm", "algorithm", "{}"),
        ("episodes", "episodes", "{}"),
        ("success", "success_rate", "{:.2f}"),
        ("mean px", "mean_path_length", "{:.1f}"),
        ("median px", "median_path_length", "{:.1f}"),
        ("ratio", "mean_optimality_ratio", "{:.3f}"),
        ("steps", "mean_steps", "{:.1f}"),
        ("reward", "mean_reward", "{:.1f}"),
        ("nodes", "mean_nodes_expanded", "{:.1f}"),
        ("plan ms", "mean_planning_time_s", "{:.1f}"),
    ]
    header = [c[0] for c in columns]
    body = []
    for s in summaries:
        cells = []
        for _, key, fmt in columns:
            value = s.get(key)
            if key == "mean_planning_time_s" and value is not None:
                value *= 1000
            cells.append("—" if value is None else fmt.format(value))
        body.append(cells)
    widths = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(header)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(header, widths))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in body]
    return "\n".join(lines)


def _draw(scenario: Any, pose: Any = None, trail: Any = ()) -> Any:
    """A frame of ``scenario`` with the robot at ``pose`` (default: its start)."""
    from navbench.env.rendering import Renderer

    renderer = Renderer(Renderer.size_of(scenario), "rgb_array")
    return renderer.draw(scenario, pose, None, trail)


def _save_png(frame: Any, path: Path) -> None:
    from navbench.env.rendering import save_png

    if path.suffix.lower() != ".png":
        raise InputError(f"{path}: the picture is written as PNG; give a name ending in .png")
    save_png(frame, path)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
