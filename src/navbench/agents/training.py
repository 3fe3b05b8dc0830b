"""Training learned policies with Stable-Baselines3 on the batched navigation VecEnv.

A run folder holds everything about one run: ``config.json`` (the resolved configuration, the
command and the curriculum's stages), ``model.zip`` (the final or interrupted model),
``best_model.zip`` (best on the held-out evaluation suite), ``checkpoints/``,
``evaluations.csv`` (one row per evaluation: the training curve), ``monitor_*.csv`` (episode
returns) and ``tb/`` (TensorBoard). ``resume`` continues from the newest checkpoint with the
step count intact; Ctrl-C saves the model and a checkpoint before it stops.

Evaluation runs the model deterministically through the one episode loop on a fixed held-out
suite whose seeds (from :data:`EVAL_SEED`) no test suite uses; training maps are drawn with
seeds of at least :data:`navbench.env.navigation.TRAIN_SEED_MIN`.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import re
import sys
import time
from pathlib import Path
from typing import Any

from navbench import __version__
from navbench.agents.config import TrainConfig
from navbench.config import InputError
from navbench.scenario import Profile, Suite, generate_suite, get_profile, write_atomic

#: Seeds of the held-out evaluation suites: disjoint from test suites (small seeds, like 123)
#: and from training maps (seeds of at least a million).
EVAL_SEED = 900_000
CHECKPOINT = re.compile(r"model_(\d+)_steps\.zip$")


def stages(config: TrainConfig) -> list[str]:
    """Difficulties trained in order: the curriculum's warmup -> medium -> target, or just the
    target."""
    if not config.curriculum:
        return [config.difficulty]
    order = ["warmup", "medium", "hard"]
    if config.difficulty in order:
        return order[: order.index(config.difficulty) + 1]
    return [*order, config.difficulty]


def stage_profile(config: TrainConfig, difficulty: str) -> Profile:
    """The training profile of one stage, with the domain randomisation bands if asked."""
    profile = get_profile(difficulty)
    if config.randomise:
        profile = dataclasses.replace(
            profile,
            start_band=config.start_band,
            goal_band=config.goal_band,
            heading_band=config.heading_band,
        )
    return profile


def eval_suite(config: TrainConfig, difficulty: str) -> Suite:
    """The fixed held-out suite of one stage (the fixed start and goal, no randomisation)."""
    return generate_suite(difficulty, config.eval_episodes, EVAL_SEED)


def latest_checkpoint(run_dir: Path) -> Path | None:
    found = [
        (int(m.group(1)), p)
        for p in (run_dir / "checkpoints").glob("model_*_steps.zip")
        if (m := CHECKPOINT.search(p.name))
    ]
    return max(found)[1] if found else None


def build_model(config: TrainConfig, venv: Any, run_dir: Path) -> Any:
    """A fresh SB3 model for ``config`` on ``venv``."""
    import stable_baselines3 as sb3

    params = config.algo_params()
    common = {
        "seed": config.seed,
        "device": "cpu",
        "verbose": 0,
        "tensorboard_log": str(run_dir / "tb"),
    }
    policy_kwargs: dict[str, Any] = {}
    if params.features == "goal_frame":
        from navbench.agents.features import GoalFrameFeatures

        policy_kwargs["features_extractor_class"] = GoalFrameFeatures
        policy_kwargs["features_extractor_kwargs"] = {"frame_size": config.env.observation_size}
    structural = (
        "n_steps_total",
        "policy_layers",
        "value_layers",
        "q_layers",
        "features",
        "lr_schedule",
    )
    kwargs = {k: v for k, v in dataclasses.asdict(params).items() if k not in structural}
    if params.lr_schedule == "linear":
        kwargs["learning_rate"] = LinearSchedule(params.learning_rate)
    if config.algo in ("ppo", "a2c"):
        policy_kwargs["net_arch"] = {
            "pi": list(params.policy_layers),
            "vf": list(params.value_layers),
        }
        cls = sb3.PPO if config.algo == "ppo" else sb3.A2C
        n_steps = max(1, params.n_steps_total // config.n_envs)
        return cls(
            "MlpPolicy", venv, n_steps=n_steps, policy_kwargs=policy_kwargs, **kwargs, **common
        )
    policy_kwargs["net_arch"] = list(params.q_layers)
    return sb3.DQN("MlpPolicy", venv, policy_kwargs=policy_kwargs, **kwargs, **common)


@dataclasses.dataclass(frozen=True)
class LinearSchedule:
    """Learning rate falling linearly to 0 as SB3's ``progress_remaining`` goes 1 -> 0 (a class,
    not a lambda, so that saved models can be loaded again)."""

    initial: float

    def __call__(self, progress_remaining: float) -> float:
        return self.initial * progress_remaining


def make_callbacks(config: TrainConfig, run_dir: Path, state: dict[str, Any]) -> list[Any]:
    from stable_baselines3.common.callbacks import CheckpointCallback

    from navbench.agents.callbacks import SuiteEvalCallback

    every = max(1, config.checkpoint_freq // config.n_envs)
    return [
        CheckpointCallback(every, str(run_dir / "checkpoints"), name_prefix="model"),
        SuiteEvalCallback(config, run_dir, state),
    ]


def train(
    config: TrainConfig,
    run_dir: Path,
    resume: bool = False,
    command: str | None = None,
    progress_bar: bool = True,
) -> Path:
    """Train ``config`` into ``run_dir``; returns the path of the saved model.

    Raises:
        InputError: when ``run_dir`` holds another run (without ``resume``) or nothing to
            resume from.
        KeyboardInterrupt: after saving the model and a checkpoint, on Ctrl-C.
    """
    import torch
    from stable_baselines3.common.vec_env import VecMonitor

    from navbench.env.sb3 import NavigationVecEnv

    run_dir = Path(run_dir)
    state = _load_state(config, run_dir, resume)
    torch.set_num_threads(config.torch_threads)
    difficulty = state["stages"][state["stage"]]
    base = NavigationVecEnv(
        config.n_envs, profile=stage_profile(config, difficulty), config=config.env
    )
    base.seed(config.seed + state["resumes"] * 7919)
    start = state["timesteps"]
    # VecMonitor adds ".monitor.csv"; one file per (re)start, as SB3 would overwrite it.
    venv = VecMonitor(base, filename=str(run_dir / f"monitor_{start}"))
    if config.frame_stack > 1:
        from stable_baselines3.common.vec_env import VecFrameStack

        venv = VecFrameStack(venv, config.frame_stack)
    if resume:
        model = _load_for_resume(config, run_dir, venv)
    else:
        model = build_model(config, venv, run_dir)
    state["command"] = command or " ".join(sys.argv)
    _save_state(config, run_dir, state)
    remaining = config.total_timesteps - model.num_timesteps
    model_path = run_dir / "model.zip"
    started = time.perf_counter()
    if config.demonstrations and not resume:
        state["cloned"] = warm_start(model, config, difficulty)
        _save_state(config, run_dir, state)
    try:
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=make_callbacks(config, run_dir, state),
                reset_num_timesteps=not resume,
                tb_log_name=config.algo,
                progress_bar=progress_bar,
            )
    except KeyboardInterrupt:
        _finish(model, run_dir, state, config, time.perf_counter() - started, interrupted=True)
        raise
    _finish(model, run_dir, state, config, time.perf_counter() - started, interrupted=False)
    return model_path


def warm_start(model: Any, config: TrainConfig, difficulty: str) -> dict[str, Any]:
    """Collect the teacher's demonstrations on the stage ``difficulty`` and clone them into
    ``model``'s policy; what happened, for the run's record."""
    from navbench.agents import demonstrations

    demos = demonstrations.collect(
        stage_profile(config, difficulty),
        config.env,
        config.demonstrations,
        seed=config.seed,
        gamma=config.algo_params().gamma,
        frames=config.frame_stack,
    )
    started = time.perf_counter()
    history = demonstrations.clone(model, demos, config.clone_epochs, seed=config.seed)
    return {
        "episodes": demos.episodes,
        "teacher_successes": demos.successes,
        "samples": int(demos.actions.shape[0]),
        "cross_entropy": [round(h, 4) for h in history],
        "clone_seconds": round(time.perf_counter() - started, 1),
    }


def _finish(
    model: Any,
    run_dir: Path,
    state: dict[str, Any],
    config: TrainConfig,
    seconds: float,
    interrupted: bool,
) -> None:
    model.save(run_dir / "model.zip")
    model.save(run_dir / "checkpoints" / f"model_{model.num_timesteps}_steps.zip")
    state["timesteps"] = int(model.num_timesteps)
    state["wall_clock_s"] = state.get("wall_clock_s", 0.0) + seconds
    state["interrupted"] = interrupted
    _save_state(config, run_dir, state)


def _load_state(config: TrainConfig, run_dir: Path, resume: bool) -> dict[str, Any]:
    path = run_dir / "config.json"
    if resume:
        if not path.exists() or latest_checkpoint(run_dir) is None:
            raise InputError(f"{run_dir}: nothing to resume (no config.json or checkpoint)")
        state = json.loads(path.read_text())["state"]
        checkpoint = latest_checkpoint(run_dir)
        state["timesteps"] = int(CHECKPOINT.search(checkpoint.name).group(1))
        state["resumes"] = state.get("resumes", 0) + 1
        return state
    if path.exists():
        raise InputError(
            f"{run_dir} already holds a run; pass --resume to continue it or choose another --out"
        )
    run_dir.mkdir(parents=True, exist_ok=True)
    return {"stages": stages(config), "stage": 0, "promotions": [], "timesteps": 0, "resumes": 0}


def _save_state(config: TrainConfig, run_dir: Path, state: dict[str, Any]) -> None:
    blob = {"navbench_version": __version__, "config": config.to_dict(), "state": state}
    write_atomic(run_dir / "config.json", json.dumps(blob, indent=2) + "\n")


def _load_for_resume(config: TrainConfig, run_dir: Path, venv: Any) -> Any:
    import stable_baselines3 as sb3

    cls = {"ppo": sb3.PPO, "a2c": sb3.A2C, "dqn": sb3.DQN}[config.algo]
    checkpoint = latest_checkpoint(run_dir)
    model = cls.load(checkpoint, env=venv, device="cpu", tensorboard_log=str(run_dir / "tb"))
    return model


def read_evaluations(run_dir: Path) -> list[dict[str, str]]:
    path = Path(run_dir) / "evaluations.csv"
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))
