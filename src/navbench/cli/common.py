"""What several commands share: generation options, reading option files, choosing a scenario,
the methods' options, pictures and the progress bar."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from navbench.errors import InputError

EXIT_BAD_INPUT = 2


def print_help(parser: argparse.ArgumentParser) -> int:
    """Print a command group's help (run with no command) and end as bad input."""
    parser.print_help()
    return EXIT_BAD_INPUT


#: The seed a command draws from when it is given none and no file gives one: the first
#: scenario of a generated suite, the maps of ``watch`` and ``play``, the tasks a converter
#: draws. (``benchmark`` and ``train`` default to their file's seeds.)
DEFAULT_SEED = 123


def add_seed_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--seed SEED``: the one spelling and default of a command's seed."""
    parser.add_argument(
        "--seed", type=int, default=DEFAULT_SEED, help=f"{what} (default: {DEFAULT_SEED})"
    )


def add_generation_options(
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
        metavar="COUNT",
        help=f"number of generated scenarios (default: {count})",
    )
    add_seed_option(parser, "seed of the first scenario")
    parser.add_argument(
        "--task",
        choices=("fixed", "random"),
        default="fixed",
        help="fixed: the thesis's start and goal; random: start, goal and heading drawn over "
        "the whole arena, at least 40 %% of its diagonal apart (default: fixed)",
    )


def profile_of(args: argparse.Namespace) -> Any:
    """The profile the generation options name: ``--profile``'s file, else ``--difficulty``."""
    from navbench.scenarios import Profile, get_profile, with_task

    if getattr(args, "profile", None) is None:
        profile = get_profile(args.difficulty)
    else:
        profile = Profile.from_dict(read_config_file(args.profile, section="profile"))
    task = getattr(args, "task", "fixed")
    return with_task(profile, task) if task != "fixed" else profile


def read_config_file(path: Path, section: str | None = None) -> dict[str, Any]:
    """Read a TOML, YAML or JSON mapping (:func:`navbench.io.read_mapping`); with
    ``section``, the table of that name if present."""
    from navbench.io import read_mapping

    data = read_mapping(path, "settings file")
    if section is not None and isinstance(data.get(section), dict):
        data = data[section]
    return data


def scenario_at(suite: Any, index: int, path: Path) -> Any:
    """Scenario ``index`` of ``suite`` (read from ``path``), or an error naming the range."""
    if not 0 <= index < len(suite):
        raise InputError(
            f"--index {index} is out of range: {path} holds {len(suite)} "
            f"scenarios (0 to {len(suite) - 1})"
        )
    return suite[index]


def add_model_options(parser: argparse.ArgumentParser, help_text: str) -> None:
    """``--model`` and ``--trust-model``, for commands that run learned methods."""
    parser.add_argument("--model", type=Path, help=help_text)
    parser.add_argument(
        "--trust-model",
        action="store_true",
        help="also load Stable-Baselines3 .zip archives, which are unpickled and so can run "
        "any code: only for files you made or trust",
    )


def trust_model(args: argparse.Namespace) -> bool:
    """The user's ``--trust-model``, with the warning it deserves."""
    trusted = bool(getattr(args, "trust_model", False))
    if trusted:
        print(
            "navbench: warning: --trust-model: Stable-Baselines3 archives will be unpickled, "
            "which runs any code they hold",
            file=sys.stderr,
        )
    return trusted


def method_options(args: argparse.Namespace) -> Any:
    """The methods' options of a command that takes only ``--model`` and ``--trust-model``."""
    from navbench.registry import MethodOptions

    model = getattr(args, "model", None)
    return MethodOptions(
        model=str(model) if model is not None else None, trust_model=trust_model(args)
    )


def env_parent() -> argparse.ArgumentParser:
    """The parent parser of ``--env FIELD=VALUE`` (repeatable), which every command that builds
    an environment shares: one spelling, one meaning, one help."""
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument(
        "--env",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="set a field of the environment's configuration (repeatable), e.g. --env "
        "ray_range=360 --env lidar.range_px=360 --env reward.goal=10 (docs/environment.md)",
    )
    return parent


def option_parent() -> argparse.ArgumentParser:
    """The parent parser of ``--option METHOD.FIELD=VALUE`` (repeatable), a method's own
    settings checked by its settings class, which every command that runs methods shares."""
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="METHOD.FIELD=VALUE",
        help="set a field of one method's settings (repeatable), e.g. --option "
        "mppi.samples=512 --option astar.inflation=square; the fields are each method's "
        "settings class (docs/methods), and the rows record them",
    )
    return parent


def results_parent(default: Path) -> argparse.ArgumentParser:
    """The parent parser of ``--out DIR``, the results folder of a command that writes rows
    (``episodes.csv``, the summary, the manifest), defaulting to ``default``."""
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument(
        "--out",
        type=Path,
        default=default,
        metavar="DIR",
        help=f"the results folder: episodes.csv, the summary and the run's records "
        f"(default: {default})",
    )
    return parent


class OldMethodOption(argparse.Action):
    """A method's setting that once had its own flag (``--mppi-samples 512``), still accepted
    for one release: it becomes the ``--option`` it names, with a note on stderr."""

    def __init__(self, option_strings: list[str], dest: str, field: str, **kwargs: Any) -> None:
        self.field = field
        super().__init__(option_strings, "option", help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        value = "true" if values is None or values == [] else values
        written = f"--option {self.field}={value}"
        say_deprecated(f"{option} is deprecated", written)
        namespace.option = [*getattr(namespace, "option", []), f"{self.field}={value}"]


def method_settings_of(texts: list[str], algorithms: Any, options: Any) -> Any:
    """``options`` with the settings ``--option`` gives (``texts``), each checked by its
    method's settings class. A name among ``algorithms`` only; ``*.FIELD`` (the old family
    flags) sets it on each of them that has the field.

    Raises:
        InputError: naming the option, for a method not run, a field it lacks or a bad value.
    """
    import dataclasses

    from navbench.overrides import parse_assignment
    from navbench.registry import get_method, method_settings, settings_class, with_settings

    for text in texts:
        keys, value = parse_assignment(text, "--option")
        if len(keys) != 2:
            raise InputError(f"--option takes METHOD.FIELD=VALUE, got {text!r}")
        name, field = keys
        if name == "*":
            for each in algorithms:
                fields = [f.name for f in dataclasses.fields(settings_class(get_method(each)))]
                if field in fields:
                    options = with_settings(options, each, **{field: value})
            continue
        if name not in algorithms:
            raise InputError(
                f"--option {text}: {name!r} is not among the methods this run runs "
                f"({', '.join(algorithms)})"
            )
        options = with_settings(options, name, **{field: value})
    for name in algorithms:
        method_settings(name, options)  # refuse a bad field or value before any work
    return options


@dataclass(frozen=True)
class Condition:
    """What ``--env`` sets: the environment, and beside it what is the evaluation's (the map
    the methods are given, the social metrics' personal space), which ``--env`` still takes
    among the environment's fields (:data:`navbench.env.settings.EVALUATION_KEYS`)."""

    config: Any
    """The :class:`~navbench.env.config.EnvConfig`."""
    name: str
    """The variation's name: the assignments themselves, or ``default`` with none."""
    map_knowledge: str
    personal_space_m: float


def environment(assignments: list[str]) -> Condition:
    """The condition that ``--env`` sets."""
    from navbench.env.records import condition_settings
    from navbench.overrides import assignments as parse

    config, extras = condition_settings(parse(assignments or [], "--env"), "--env")
    name = ",".join(a.strip() for a in assignments) if assignments else "default"
    return Condition(config, name, extras["map_knowledge"], extras["personal_space"])


def robot_options(args: argparse.Namespace, condition: Condition) -> Any:
    """:func:`method_options` for the condition's robot and map: a learned method then loads
    the model of that robot (the unicycle's, or the primitives')."""
    import dataclasses

    return dataclasses.replace(
        method_options(args), action=condition.config.action, map_knowledge=condition.map_knowledge
    )


def algorithm_help(count: int | None = None) -> str:
    """``--algo``'s help: every registered method, plug-ins included (``count=1``: one)."""
    from navbench.registry import method_names

    lead = "one of" if count == 1 else "comma-separated, of"
    return f"{lead}: {', '.join(method_names())}"


def draw(scenario: Any, pose: Any = None, trail: Any = ()) -> Any:
    """A frame of ``scenario`` with the robot at ``pose`` (default: its start)."""
    from navbench.env.rendering import Renderer

    renderer = Renderer(Renderer.size_of(scenario), "rgb_array")
    return renderer.draw(scenario, pose, None, trail)


def save_png(frame: Any, path: Path) -> None:
    from navbench.env.rendering import save_png as write_png

    if path.suffix.lower() != ".png":
        raise InputError(f"{path}: the picture is written as PNG; give a name ending in .png")
    write_png(frame, path)


def progress_bar(enabled: bool) -> Callable[[Any], contextlib.AbstractContextManager[Any]]:
    """A progress display for :func:`navbench.evaluation.orchestration.run_into`: a tqdm bar
    on stderr per run, counting scenarios, when stderr is a terminal. (Redrawn into a log, a
    bar is one line of every redraw, a scenario's each, joined by carriage returns.)"""

    @contextlib.contextmanager
    def bar(run: Any) -> Iterator[Callable[[int], None]]:
        from tqdm import tqdm

        with tqdm(
            total=len(run.suite),
            desc=f"{','.join(run.algorithms)} on {run.suite.name}",
            unit="scenario",
            disable=None if enabled else True,  # None: only on a terminal
            file=sys.stderr,
        ) as display:

            def advance(done: int) -> None:
                display.n = done
                display.refresh()

            yield advance

    return bar


def add_cap_option(parser: argparse.ArgumentParser, default: float | None = 2.0) -> None:
    """``--cap-multiplier``: how far past the step cap an unfinished episode drives on (a
    benchmark's default, ``None``, is its file's)."""
    parser.add_argument(
        "--cap-multiplier",
        type=float,
        default=default,
        metavar="M",
        help="an episode still running at the step cap is a timeout, then drives on to M times "
        "the cap for the rows' extended_success: slow, or lost? (default: 2; 1 stops at the cap)",
    )
    parser.add_argument(
        "--cap-per-optimum",
        type=float,
        default=None,
        metavar="K",
        help="the step cap: K times the scenario's exact optimum in steps at top speed, at "
        "least max_steps (default: 4 on maps converted from grids, max_steps alone on "
        "generated maps; the rows' step_cap says which applied)",
    )


def add_margin_options(parser: argparse.ArgumentParser) -> None:
    """The equivalence margins of the paired tests (TOST)."""
    parser.add_argument(
        "--success-margin",
        type=float,
        default=0.05,
        help="equivalence margin of success, in proportion (default: 0.05, 5 points)",
    )
    parser.add_argument(
        "--spl-margin", type=float, default=0.05, help="equivalence margin of SPL (default: 0.05)"
    )


def add_family_option(parser: argparse.ArgumentParser) -> None:
    """``--seed-family``: keep only the rows of maps of one seed family."""
    parser.add_argument(
        "--seed-family",
        choices=("test", "development", "training"),
        help="only the rows of maps of this seed family (default: every row; rows of "
        "development or training maps are flagged)",
    )


def add_training_seeds_option(parser: argparse.ArgumentParser, default: str | None) -> None:
    """``--training-seeds``: the shipped model of each learned method, or its recipe's seeds."""
    parser.add_argument(
        "--training-seeds",
        choices=("shipped", "all"),
        default=default,
        help="learned methods without --model: the one model navbench ships (shipped), or "
        "every training seed of its recipe, one row each (all: a recipe judged over its "
        "seeds)" + ("" if default else "; default: the file's, shipped"),
    )


#: The release that drops the spellings :class:`Deprecated` still accepts.
DROPPED_IN = "0.3.0"


class Deprecated(argparse.Action):
    """An old spelling of an option, still accepted for one release: it stores into the new
    option's ``dest`` and says on stderr what to write instead."""

    def __init__(self, option_strings: list[str], dest: str, new: str, **kwargs: Any) -> None:
        self.new = new
        super().__init__(option_strings, dest, help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        say_deprecated(f"{option} is deprecated here", self.new)
        setattr(namespace, self.dest, values)


def say_deprecated(what: str, new: str) -> None:
    """Tell stderr that an old spelling (``what``) still works, and what to write instead."""
    print(f"navbench: {what}: write {new} (the old spelling goes in {DROPPED_IN})", file=sys.stderr)


def add_rows_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--rows CSV``: the results file a command reads (``--episodes`` counts scenarios
    elsewhere, so here it is a deprecated alias)."""
    default = Path("results/episodes.csv")
    parser.add_argument(
        "--rows", type=Path, default=default, metavar="CSV", help=f"{what} (default: {default})"
    )
    parser.add_argument("--episodes", type=Path, dest="rows", action=Deprecated, new="--rows")
