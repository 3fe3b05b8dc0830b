"""``navbench train`` and ``navbench sweep``: learned policies with Stable-Baselines3."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from navbench.cli.common import env_parent
from navbench.errors import InputError
from navbench.io import check_output_folder


def add_commands(commands: Any) -> None:
    train = commands.add_parser(
        "train",
        parents=[env_parent()],
        help="train a learned policy (Stable-Baselines3) on the batched env",
        description="Train PPO, RecurrentPPO, A2C, DQN, SAC or TD3 with the hyperparameters of "
        "navbench/training/hyperparams/<algo>.yaml for the difficulty, overridden by --config "
        "and --set. The run folder keeps the model, checkpoints, evaluations and the resolved "
        "configuration; Ctrl-C saves the model first. --env FIELD=VALUE is --set "
        "env.FIELD=VALUE: --env action=unicycle trains the unicycle robot, whose recipes are "
        "the files' <difficulty>-unicycle sections.",
    )
    train.add_argument(
        "--algo",
        default="ppo",
        help="ppo, recurrent_ppo, a2c, dqn, the crowd recipes ppo_crowd, ppo_crowd_states and "
        "ppo_crowd_attention, "
        "or on the unicycle sac and td3 (default: ppo)",
    )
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
    train.add_argument("--seed", type=int, help="training seed (default: the recipe's)")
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
    train.set_defaults(run=run_train)
    add_sweep_command(commands)


def add_sweep_command(commands: Any) -> None:
    """``navbench sweep``: one run per seed and hyperparameter combination."""
    sweep = commands.add_parser(
        "sweep",
        help="train one run per seed and hyperparameter combination (local or Ray)",
        description="Train the recipe of --algo and --difficulty once per training seed and "
        "per combination of the --grid axes, each run in a folder of its own under --out, and "
        "gather each run's best development evaluation into a table.",
    )
    sweep.add_argument("--algo", default="ppo", help="the learner (default: ppo)")
    sweep.add_argument("--difficulty", default="hard", help="the recipe's section (default: hard)")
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
    sweep.add_argument(
        "--out", type=Path, default=Path("runs/sweep"), help="the folder of the runs"
    )
    sweep.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="local processes, or Ray tasks (default: local)",
    )
    sweep.add_argument("--address", help="Ray cluster address (default: a local Ray)")
    sweep.add_argument("--workers", type=int, default=2, help="local processes")
    sweep.set_defaults(run=run_sweep)


def run_train(args: argparse.Namespace) -> int:
    from navbench.training.config import load_train_config
    from navbench.training.loop import train

    overrides = [f"env.{assignment}" for assignment in args.env] + list(args.set)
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
    run_dir = args.out or Path("runs") / f"{args.algo}_{args.difficulty}"
    check_output_folder(run_dir, "--out")
    config = load_train_config(args.algo, args.difficulty, args.config, overrides)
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


def run_sweep(args: argparse.Namespace) -> int:
    from navbench.training.sweep import members, run_sweep

    check_output_folder(args.out, "--out")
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
