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

from navbench import __version__
from navbench.config import InputError

EXIT_BAD_INPUT = 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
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
    if not 0 <= args.index < len(suite):
        raise InputError(
            f"--index {args.index} is out of range: {args.suite} holds "
            f"{len(suite)} scenarios (0 to {len(suite) - 1})"
        )
    scenario = suite[args.index]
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


def _run_movingai(args: argparse.Namespace) -> int:
    from navbench.planners.movingai import check_scen

    result = check_scen(args.scen, args.map)
    print(f"{args.scen.name}: {result.summary()}")
    return 0 if result.passed else 1


def _run_evaluate(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from navbench.evaluation.methods import MethodOptions, parse_algorithms
    from navbench.evaluation.records import (
        BASELINE_COLUMNS,
        BASELINE_KEY,
        EPISODE_COLUMNS,
        EPISODE_KEY,
        merge_rows,
        read_rows,
        summarise,
    )
    from navbench.evaluation.runner import Evaluation, evaluate
    from navbench.scenario import generate_suite, load_suite, write_atomic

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
    with tqdm(
        total=len(suite),
        desc=f"{','.join(algorithms)} on {suite.name}",
        unit="scenario",
        disable=args.no_progress,
        file=sys.stderr,
    ) as bar:
        rows = evaluate(run, workers=args.workers, on_scenario=lambda done: bar.update(1))
    summaries = [summarise([r for r in rows if r["algorithm"] == a]) for a in algorithms]
    merge_rows(episodes_path, EPISODE_COLUMNS, rows, EPISODE_KEY)
    merge_rows(summary_path, BASELINE_COLUMNS, summaries, BASELINE_KEY)
    write_atomic(args.out / f"run-{run.run_id()}.json", json.dumps(run.resolved(), indent=2) + "\n")
    print(_summary_table(summaries))
    print(
        f"wrote {len(rows)} episode rows to {episodes_path} and {len(summaries)} summary "
        f"rows to {summary_path}"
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
