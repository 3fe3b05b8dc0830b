"""Training learned policies with Stable-Baselines3 on the batched navigation VecEnv.

A run folder holds everything about one run: ``config.json`` (the resolved configuration, the
command and the curriculum's stages), ``model.zip`` (the final or interrupted model) and
``model.pt`` (its weights only, safe to share and to evaluate), ``best_model.zip`` and
``best_model.pt`` (best on the held-out evaluation suite), ``checkpoints/`` (SB3 archives, which
``resume`` unpickles: resume only runs you made),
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
import re
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from navbench.agents.weights import export_policy
from navbench.errors import InputError
from navbench.io import atomic_file
from navbench.registry import sb3_class
from navbench.training.algorithms import CONTINUOUS_ONLY, is_recurrent
from navbench.training.config import TrainConfig
from navbench.training.state import RunState
from navbench.training.suites import map_pool, stage_profile, stages, suite_maps

CHECKPOINT = re.compile(r"model_(\d+)_steps\.zip$")
#: The hyperparameters of a recurrent policy that are its network's, not the algorithm's.
RECURRENT_SETTINGS = ("lstm_hidden_size", "n_lstm_layers", "enable_critic_lstm")


def latest_checkpoint(run_dir: Path) -> Path | None:
    found = [
        (int(m.group(1)), p)
        for p in (run_dir / "checkpoints").glob("model_*_steps.zip")
        if (m := CHECKPOINT.search(p.name))
    ]
    return max(found)[1] if found else None


def build_model(config: TrainConfig, venv: Any, run_dir: Path) -> Any:
    """A fresh SB3 model for ``config`` on ``venv``."""
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm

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
    elif params.features == "crowd_attention":
        from navbench.agents.crowd_attention import CrowdAttention

        policy_kwargs["features_extractor_class"] = CrowdAttention
        policy_kwargs["features_extractor_kwargs"] = {
            "slots": config.env.observed_pedestrians,
            "robot_features": len(config.env.kind.features),
        }
    structural = (
        "n_steps_total",
        "policy_layers",
        "value_layers",
        "q_layers",
        "features",
        "lr_schedule",
        *RECURRENT_SETTINGS,
    )
    kwargs = {k: v for k, v in dataclasses.asdict(params).items() if k not in structural}
    kwargs["learning_rate"] = learning_rate(config)
    cls = sb3_class(config.algo)
    if issubclass(cls, OnPolicyAlgorithm):
        policy_kwargs["net_arch"] = {
            "pi": list(params.policy_layers),
            "vf": list(params.value_layers),
        }
        policy = "MlpPolicy"
        if is_recurrent(config.algo):
            policy = "MlpLstmPolicy"
            policy_kwargs.update({k: getattr(params, k) for k in RECURRENT_SETTINGS})
        n_steps = max(1, params.n_steps_total // config.n_envs)
        return cls(policy, venv, n_steps=n_steps, policy_kwargs=policy_kwargs, **kwargs, **common)
    if config.algo_class in CONTINUOUS_ONLY:
        # An actor and its critics; TD3 explores with Gaussian noise on each command.
        policy_kwargs["net_arch"] = {"pi": list(params.policy_layers), "qf": list(params.q_layers)}
        if "action_noise" in kwargs:
            from stable_baselines3.common.noise import NormalActionNoise

            sigma = kwargs.pop("action_noise")
            kwargs["action_noise"] = NormalActionNoise(np.zeros(2), np.full(2, sigma))
        return cls("MlpPolicy", venv, policy_kwargs=policy_kwargs, **kwargs, **common)
    policy_kwargs["net_arch"] = list(params.q_layers)
    return cls("MlpPolicy", venv, policy_kwargs=policy_kwargs, **kwargs, **common)


@dataclasses.dataclass(frozen=True)
class LinearSchedule:
    """Learning rate falling linearly to 0 as SB3's ``progress_remaining`` goes 1 -> 0 (a class,
    not a lambda, so that saved models can be loaded again)."""

    initial: float

    def __call__(self, progress_remaining: float) -> float:
        return self.initial * progress_remaining


def learning_rate(config: TrainConfig) -> float | LinearSchedule:
    """The learning rate SB3 is given: a number, or a schedule over the run."""
    params = config.algo_params()
    if params.lr_schedule == "linear":
        return LinearSchedule(params.learning_rate)
    return params.learning_rate


def make_callbacks(config: TrainConfig, run_dir: Path, state: RunState) -> list[Any]:
    from stable_baselines3.common.callbacks import CheckpointCallback

    from navbench.training.callbacks import SuiteEvalCallback, UpdateThreads

    every = max(1, config.checkpoint_freq // config.n_envs)
    return [
        CheckpointCallback(every, str(run_dir / "checkpoints"), name_prefix="model"),
        SuiteEvalCallback(config, run_dir, state),
        UpdateThreads(config.torch_threads, config.update_threads),
    ]


def train(
    config: TrainConfig,
    run_dir: Path,
    resume: bool = False,
    command: str | None = None,
    progress_bar: bool = True,
) -> Path:
    """Train ``config`` into ``run_dir``; returns the path of the weights-only final model.

    Raises:
        InputError: when ``run_dir`` holds another run (without ``resume``) or nothing to
            resume from.
        KeyboardInterrupt: after saving the model and a checkpoint, on Ctrl-C.
    """
    import torch
    from stable_baselines3.common.vec_env import VecMonitor

    run_dir = Path(run_dir)
    state = _load_state(config, run_dir, resume)
    torch.set_num_threads(config.torch_threads)
    # PyTorch re-checks a distribution's arguments every time one is built, once a step while
    # collecting: a share of every rollout, for logits the networks cannot make invalid.
    torch.distributions.Distribution.set_default_validate_args(False)
    difficulty = state.difficulty
    base = training_envs(config, difficulty)
    base.seed(config.seed + state.resumes * 7919)
    start = state.timesteps
    # VecMonitor adds ".monitor.csv"; one file per (re)start, as SB3 would overwrite it.
    venv = VecMonitor(base, filename=str(run_dir / f"monitor_{start}"))
    if config.frame_stack > 1:
        from stable_baselines3.common.vec_env import VecFrameStack

        venv = VecFrameStack(venv, config.frame_stack)
    if resume:
        model = _load_for_resume(config, run_dir, venv)
    else:
        model = build_model(config, venv, run_dir)
    state.command = command or " ".join(sys.argv)
    state.save(run_dir, config.to_dict())
    remaining = config.total_timesteps - model.num_timesteps
    started = time.perf_counter()
    if config.demonstrations and not resume:
        state.cloned = warm_start(model, config, difficulty)
        state.save(run_dir, config.to_dict())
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
    return run_dir / "model.pt"


def training_envs(config: TrainConfig, difficulty: str) -> Any:
    """The batched training environments of the stage ``difficulty``: one group per domain."""
    from navbench.env.sb3 import MixedVecEnv, NavigationVecEnv

    groups = []
    for k, (domain, env) in enumerate(config.domain_envs()):
        pool = map_pool(config, difficulty, k, domain, env)
        profile = stage_profile(config, difficulty, domain)  # None: a suite's, from its pool
        groups.append(NavigationVecEnv(domain.envs, profile=profile, config=env, pool=pool))
    return groups[0] if not config.domains else MixedVecEnv(groups)


def apportion(total: int, weights: list[int]) -> list[int]:
    """``total`` split in proportion to ``weights``, in whole numbers that add up to it (the
    largest remainders round up)."""
    shares = [total * w / sum(weights) for w in weights]
    counts = [int(share) for share in shares]
    by_remainder = sorted(range(len(weights)), key=lambda i: counts[i] - shares[i])
    for i in by_remainder[: total - sum(counts)]:
        counts[i] += 1
    return counts


def warm_start(model: Any, config: TrainConfig, difficulty: str) -> dict[str, Any]:
    """Collect the teacher's demonstrations on the stage ``difficulty`` (split between the
    domains as their environments are) and clone them into ``model``'s policy; what happened,
    for the run's record."""
    from navbench.training import demonstrations

    parts = []
    domains = config.domain_envs()
    counts = apportion(config.demonstrations, [domain.envs for domain, _ in domains])
    for k, ((domain, env), episodes) in enumerate(zip(domains, counts)):
        if episodes == 0:
            continue
        parts.append(
            demonstrations.collect(
                stage_profile(config, difficulty, domain),
                env,
                episodes,
                seed=config.seed + 7919 * k,
                gamma=config.algo_params().gamma,
                frames=config.frame_stack,
                scenarios=suite_maps(domain),
            )
        )
    demos = demonstrations.Demonstrations.joined(parts)
    started = time.perf_counter()
    history = demonstrations.clone(model, demos, config.clone_epochs, seed=config.seed)
    return {
        "episodes": demos.episodes,
        "teacher_successes": demos.successes,
        "samples": int(demos.actions.shape[0]),
        # The discrete policies' cross-entropy, SAC's and TD3's actors' squared error.
        ("cross_entropy" if hasattr(model.policy, "evaluate_actions") else "imitation_mse"): [
            round(h, 4) for h in history
        ],
        "clone_seconds": round(time.perf_counter() - started, 1),
    }


def _finish(
    model: Any,
    run_dir: Path,
    state: RunState,
    config: TrainConfig,
    seconds: float,
    interrupted: bool,
) -> None:
    for path in (
        run_dir / "model.zip",
        run_dir / "checkpoints" / f"model_{model.num_timesteps}_steps.zip",
    ):
        with atomic_file(path) as tmp:  # an interrupted save leaves the last whole model
            model.save(tmp)
    export_policy(
        model,
        config.algo,
        run_dir / "model.pt",
        config.env.observed_pedestrians,
        config.env.pedestrians_occluded,
    )
    state.timesteps = int(model.num_timesteps)
    state.wall_clock_s += seconds
    state.interrupted = interrupted
    state.save(run_dir, config.to_dict())


def _load_state(config: TrainConfig, run_dir: Path, resume: bool) -> RunState:
    path = run_dir / "config.json"
    if resume:
        if not path.exists() or latest_checkpoint(run_dir) is None:
            raise InputError(f"{run_dir}: nothing to resume (no config.json or checkpoint)")
        state = RunState.load(run_dir)
        checkpoint = latest_checkpoint(run_dir)
        state.timesteps = int(CHECKPOINT.search(checkpoint.name).group(1))
        state.resumes += 1
        return state
    if path.exists():
        raise InputError(
            f"{run_dir} already holds a run; pass --resume to continue it or choose another --out"
        )
    run_dir.mkdir(parents=True, exist_ok=True)
    return RunState(stages=stages(config))


def _load_for_resume(config: TrainConfig, run_dir: Path, venv: Any) -> Any:
    checkpoint = latest_checkpoint(run_dir)
    # The schedule is rebuilt from the configuration rather than unpickled: a checkpoint's
    # pickled schedule names the module that defined it, which a later release may move.
    model = sb3_class(config.algo).load(
        checkpoint,
        env=venv,
        device="cpu",
        tensorboard_log=str(run_dir / "tb"),
        # SB3 rebuilds lr_schedule from learning_rate while loading.
        custom_objects={"learning_rate": learning_rate(config), "lr_schedule": None},
    )
    return model


def read_evaluations(run_dir: Path) -> list[dict[str, str]]:
    path = Path(run_dir) / "evaluations.csv"
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))
