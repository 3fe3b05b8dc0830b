"""Typed training configuration, read from the per-algorithm YAML files (rl-zoo3 style).

``training/hyperparams/<algo>.yaml`` holds one section per difficulty profile. A section sets the
fields of :class:`TrainConfig` and, under ``hyperparams``, those of the algorithm's
hyperparameter dataclass. Anything can be overridden from the command line with
``--set key=value`` (``hyperparams.learning_rate=1e-4``). An unknown key or a value of the
wrong type is an error that names the key.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from navbench.env.config import EVALUATION_KEYS, EnvConfig, env_config
from navbench.env.records import condition_record
from navbench.env.robot.robots import expand_presets, preset_action
from navbench.errors import InputError
from navbench.hashing import plain
from navbench.io import read_mapping
from navbench.overrides import assignments, get_dotted
from navbench.registry import get_method
from navbench.training.algorithms import (
    CONTINUOUS_ONLY,
    DISCRETE_ONLY,
    has_policy_network,
    hyperparams_class,
    trainable,
)
from navbench.validation import from_mapping

#: The most maps a training pool holds per domain (each is kept in memory).
MAX_MAP_POOL = 1_000_000


#: Fields of :class:`Domain` added after models shipped, each ``None`` by default.
DOMAIN_LATER_FIELDS = ("suite", "eval_suite")
#: Environment fields added since models shipped: a training run's record leaves them out at
#: their defaults, so that a shipped card's configuration is still the recipe's.
ENV_LATER_FIELDS = ("pedestrian_engine", "pedestrians_occluded")


@dataclass(frozen=True)
class Domain:
    """Some of the training environments, with a task and conditions of their own: domain
    randomisation over the conditions a policy is to meet (random tasks, noise, moving
    obstacles), each sub-environment always in its domain."""

    name: str
    """Names the domain's held-out evaluation (``evaluations.csv``'s ``domains``)."""
    envs: int
    """How many of the ``n_envs`` sub-environments; the domains' counts add up to it."""
    task: Literal["fixed", "random"] = "fixed"
    """The thesis's fixed start and goal, or drawn over the whole arena (``task=random``)."""
    env: dict[str, Any] = field(default_factory=dict)
    """Fields of the run's ``env`` to override in this domain (``ray_noise``,
    ``moving_obstacles``, ...); the observation must keep its shape."""
    difficulty: str | None = None
    """The profile of this domain's maps (``open``, ``medium``, ...), in place of the run's
    ``difficulty``: a policy for crowds meets them in open space and among rectangles."""
    suite: str | None = None
    """A suite file whose scenarios are this domain's training maps (each reset draws one of
    them), in place of maps drawn from a profile: BARN's training worlds
    (``data/barn/barn-training.json``). A path relative to the working directory."""
    eval_suite: str | None = None
    """The suite file of this domain's held-out evaluations (its first ``eval_episodes``
    scenarios), given with ``suite``: the development worlds of the same split."""


@dataclass(frozen=True)
class TrainConfig:
    """Everything that defines a training run."""

    algo: str = "ppo"
    """``ppo``, ``recurrent_ppo``, ``a2c`` or ``dqn``."""
    difficulty: str = "hard"
    """Profile of the training maps (the last stage, with a curriculum)."""
    total_timesteps: int = 1_000_000
    n_envs: int = 16
    """Environments in the batched VecEnv."""
    seed: int = 0
    torch_threads: int = 1
    """PyTorch threads while collecting a rollout: one observation batch at a time through
    small networks, where a second thread only costs."""
    update_threads: int = 2
    """PyTorch threads while updating the policy, which then runs alone: on 2 cores the
    update, most of a run's time, is faster on two (``benchmarks/train_throughput.py``
    measures by how much)."""
    map_pool: int = 10_000
    """Maps per domain made and proven before training (seeds drawn as a reset draws them),
    which resets then draw from; 0 makes a fresh map on every reset. Making and proving a map
    is a real share of a rollout early in training, when episodes are short, and a reset from a
    pool costs next to nothing (``benchmarks/env_throughput.py`` measures both)."""
    eval_freq: int = 50_000
    """Evaluate every this many environment steps (summed over envs)."""
    eval_episodes: int = 50
    """Size of the held-out evaluation suite (seeds from EVAL_SEED)."""
    checkpoint_freq: int = 100_000
    curriculum: bool = False
    """Train warmup -> medium -> difficulty, promoting when evaluation success passes the
    threshold."""
    curriculum_threshold: float = 0.9
    randomise: bool = False
    """Domain randomisation: draw start, goal and heading from bands."""
    start_band: tuple[float, float] = (8.0, 200.0)
    goal_band: tuple[float, float] = (8.0, 200.0)
    heading_band: float = 3.141592653589793
    demonstrations: int = 0
    """Before PPO or A2C, clone this many episodes of the exact solver's driven path into the
    policy (:mod:`navbench.training.demonstrations`); 0 starts from random weights."""
    clone_epochs: int = 20
    """Passes over the demonstrations when cloning."""
    frame_stack: int = 1
    """The policy sees the last this many observations (SB3's ``VecFrameStack``). With 2 a
    memoryless policy can tell which way it just turned, and so learn not to undo it: the
    left-right dithering a policy of one observation falls into where two ways look alike."""
    env: EnvConfig = field(default_factory=EnvConfig)
    domains: tuple[Domain, ...] = ()
    """Domain randomisation: the sub-environments split between tasks and conditions (none:
    every one on the profile's task under ``env``). Training maps, demonstrations and the
    held-out evaluations follow the split; the best model is chosen by the mean success over
    the domains' evaluations."""
    hyperparams: dict[str, Any] = field(default_factory=dict)
    """Fields of the algorithm's hyperparameter dataclass (validated against it)."""

    def __post_init__(self) -> None:
        if self.algo not in trainable():
            raise InputError(f"algo must be one of {', '.join(trainable())}, got {self.algo!r}")
        for name in (
            "total_timesteps",
            "n_envs",
            "eval_freq",
            "eval_episodes",
            "checkpoint_freq",
            "torch_threads",
            "update_threads",
            "clone_epochs",
            "frame_stack",
        ):
            if getattr(self, name) < 1:
                raise InputError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not 0 <= self.map_pool <= MAX_MAP_POOL:
            raise InputError(f"map_pool must be in [0, {MAX_MAP_POOL}], got {self.map_pool}")
        if self.demonstrations < 0:
            raise InputError(f"demonstrations must be at least 0, got {self.demonstrations}")
        with_policy = [n for n in trainable() if has_policy_network(n)]
        if self.demonstrations and self.algo not in with_policy:
            raise InputError(
                f"demonstrations warm-start a policy network: {' or '.join(with_policy)}, "
                f"not {self.algo}"
            )
        if not 0 <= self.curriculum_threshold <= 1:
            raise InputError(
                f"curriculum_threshold must be in [0, 1], got {self.curriculum_threshold}"
            )
        self.algo_params()  # validates hyperparams
        self.domain_envs()  # validates the domains
        self._check_action_mode()
        if self.algo_params().features == "crowd_attention":
            self._check_set()

    def _check_set(self) -> None:
        """Refuse attention over pedestrians without their set in one frame, or a domain with
        more pedestrians than the set holds (it is meant to hold everyone in range)."""
        if self.frame_stack != 1 or self.env.observed_pedestrians < 1:
            raise InputError(
                "features crowd_attention needs pedestrians' slots (env.observed_pedestrians) "
                "and one frame (frame_stack: 1)"
            )
        for domain, env in self.domain_envs():
            if env.pedestrians > env.observed_pedestrians:
                raise InputError(
                    f"domains[{domain.name}].env: pedestrians={env.pedestrians} is more than "
                    f"the attention's set holds (observed_pedestrians={env.observed_pedestrians})"
                )

    def _check_action_mode(self) -> None:
        """Refuse an algorithm of the other kind of actions than the robot's."""
        if self.algo_class in CONTINUOUS_ONLY and not self.env.kind.continuous:
            raise InputError(
                f"{self.algo} learns continuous actions: train it on the unicycle robot "
                "(--env action=unicycle)"
            )
        if self.algo_class in DISCRETE_ONLY and self.env.kind.continuous:
            raise InputError(
                f"{self.algo} learns discrete actions: train it on the primitives, not "
                "action=unicycle"
            )
        if self.env.kind.robot_frame and self.algo_params().features == "goal_frame":
            raise InputError(
                "hyperparams.features=goal_frame rotates the primitives' observation; the "
                "unicycle's is in the robot's frame already: use features=observation"
            )

    def domain_envs(self) -> list[tuple[Domain, EnvConfig]]:
        """Each domain with its environment configuration (one domain of every sub-environment
        under ``env`` when there are none)."""
        if not self.domains:
            return [(Domain("default", self.n_envs), self.env)]
        if self.curriculum:
            raise InputError(
                "curriculum and domains do not combine: a curriculum changes one profile, the "
                "domains hold one each"
            )
        names = [d.name for d in self.domains]
        if len(set(names)) != len(names):
            raise InputError(f"domains must have different names, got {names}")
        if sum(d.envs for d in self.domains) != self.n_envs:
            raise InputError(
                f"the domains' envs ({' + '.join(str(d.envs) for d in self.domains)}) must add "
                f"up to n_envs ({self.n_envs})"
            )
        out = []
        base = self.env.flat()
        for domain in self.domains:
            if domain.envs < 1:
                raise InputError(f"domains[{domain.name}].envs must be at least 1")
            _check_suites(domain)
            merged = {**base, **domain.env}
            if isinstance(domain.env.get("reward"), dict):  # a reward override keeps the rest
                merged["reward"] = {**base["reward"], **domain.env["reward"]}
            env = env_config(merged, f"domains[{domain.name}].env")
            if env.observation_size != self.env.observation_size:
                raise InputError(
                    f"domains[{domain.name}].env changes the observation's size (n_rays or "
                    "observed_pedestrians): every domain's must have the policy's shape"
                )
            out.append((domain, env))
        return out

    @property
    def algo_class(self) -> str:
        """The Stable-Baselines3 class that trains ``algo``."""
        return str(get_method(self.algo).sb3_class)

    def algo_params(self) -> Any:
        """The hyperparameters as the algorithm's typed dataclass."""
        return from_mapping(hyperparams_class(self.algo), self.hyperparams, "hyperparams")

    def to_dict(self) -> dict[str, Any]:
        data = dataclasses.asdict(self)
        # The flat names its files and cards have always had, with the evaluation's keys at
        # their defaults where the records held them (training reads neither), so that a
        # shipped card's configuration is still the recipe's.
        data["env"] = condition_record(self.env, EVALUATION_KEYS)
        defaults = EnvConfig().flat()
        for name in ENV_LATER_FIELDS:
            if data["env"][name] == defaults[name]:
                del data["env"][name]
        data["hyperparams"] = dataclasses.asdict(self.algo_params())
        # A domain's fields added since models shipped are left out at their defaults, so
        # that a shipped card's configuration is still the recipe's.
        for domain in data["domains"]:
            for name in DOMAIN_LATER_FIELDS:
                if domain[name] is None:
                    del domain[name]
        return plain(data)


def _check_suites(domain: Domain) -> None:
    """A domain of a suite's maps is evaluated on a suite, and draws nothing from a profile."""
    where = f"domains[{domain.name}]"
    if bool(domain.suite) != bool(domain.eval_suite):
        raise InputError(
            f"{where}: suite and eval_suite go together (training maps from one suite file, "
            "held-out evaluations on another)"
        )
    if domain.suite and (domain.difficulty or domain.task != "fixed"):
        raise InputError(
            f"{where}: a suite's scenarios carry their own maps and tasks; drop difficulty and task"
        )
    if domain.suite and domain.suite == domain.eval_suite:
        raise InputError(f"{where}: eval_suite must be held out, not the training suite")


def default_file(algo: str) -> Path:
    """The YAML file shipped for ``algo``."""
    return Path(str(resources.files("navbench.training") / "hyperparams" / f"{algo}.yaml"))


def read_yaml(path: Path) -> dict[str, Any]:
    """A recipe file's mapping (YAML, or TOML or JSON by its suffix)."""
    return read_mapping(path, "recipe")


def load_train_config(
    algo: str, difficulty: str, path: Path | None = None, overrides: list[str] = ()
) -> TrainConfig:
    """The configuration for ``algo`` on ``difficulty``: the section of the YAML file, then the
    overrides. Raises :class:`InputError` naming any unknown key or ill-typed value."""
    hyperparams_class(algo)  # refuses an algorithm that cannot be trained
    path = path or default_file(algo)
    data = read_yaml(path)
    # Each robot kind but the primitives has recipes of its own (``<difficulty>-unicycle``),
    # picked when the command line asks for that kind or a robot of it (``robot=jackal``).
    settings = assignments(overrides, "--set")
    action = get_dotted(settings, "env.action") or preset_action(get_dotted(settings, "env.robot"))
    if action == EnvConfig().action:
        action = None
    key = difficulty if action is None else f"{difficulty}-{action}"
    section = _section(path, data, key, difficulty, action)
    merged = assignments(overrides, "--set", {"algo": algo, "difficulty": difficulty, **section})
    hyper = merged.pop("hyperparams", {}) or {}
    if not isinstance(hyper, dict):
        raise InputError(f"{path}: hyperparams must be a mapping")
    where = f"{path.name}[{key}]"
    if isinstance(merged.get("env"), dict):  # robot= and lidar= name their fields
        merged["env"] = expand_presets(merged["env"], f"{where}.env")
    config = from_mapping(TrainConfig, merged, where)
    from_mapping(hyperparams_class(algo), hyper, f"{where}.hyperparams")
    return dataclasses.replace(config, hyperparams=hyper)


def _section(
    path: Path, data: dict[str, Any], key: str, difficulty: str, action: Any, depth: int = 0
) -> dict[str, Any]:
    """The recipe section ``key`` of the file ``path`` (read into ``data``), over the same
    section of the file its ``base`` names (beside it), if any: a recipe that differs from
    another in a few settings says only those."""
    section = data.get(key, data.get(difficulty, {}) if action is None else {})
    if not isinstance(section, dict):
        raise InputError(f"{path}: section {difficulty!r} must be a mapping")
    if "base" not in section:
        return section
    base_path = path.parent / str(section["base"])
    if depth > 4 or base_path.resolve() == path.resolve():
        raise InputError(f"{path}: section {key!r} has a base that comes back to itself")
    base = _section(base_path, read_yaml(base_path), key, difficulty, action, depth + 1)
    return _merged(base, {k: v for k, v in section.items() if k != "base"})


def _merged(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``, mapping into mapping (a list or a value replaces)."""
    out = dict(base)
    for name, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(name), dict):
            out[name] = _merged(out[name], value)
        else:
            out[name] = value
    return out
