"""The ``navbench`` command line. Thin: each command group's module owns its parser and calls
the library; nothing here decides anything a library function could.

Heavy modules are imported inside the commands so that ``navbench --help`` stays fast. Bad
input of any kind, or a worker that died, ends in one line on stderr and exit code 2, never a
traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from navbench import __version__, interrupt
from navbench.cli import (
    analysis,
    benchmark,
    evaluate,
    figures,
    live,
    results,
    scenarios,
    training,
)
from navbench.cli.common import EXIT_BAD_INPUT
from navbench.errors import InputError, WorkerCrashedError

#: The modules that add the commands, each its own.
COMMAND_GROUPS = (benchmark, live, scenarios, evaluate, training, figures, analysis, results)

#: The commands by what they are for, as ``navbench --help`` lists them. Every command is in
#: exactly one (tests/test_cli.py checks it); ``movingai`` is the old spelling of ``scenarios
#: check-movingai``.
COMMAND_ROLES: dict[str, tuple[str, ...]] = {
    "run": ("benchmark", "evaluate", "demo"),
    "scenarios": ("scenarios",),
    "train": ("train", "sweep"),
    "analyse": ("summary", "seeds", "report", "export", "store", "compare"),
    "view": ("watch", "play", "plot", "render"),
}
DEPRECATED_COMMANDS = ("movingai",)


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
    except WorkerCrashedError as exc:
        print(f"navbench: stopped: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return _interrupted(args)
    except Exception:
        # Ctrl-C raises wherever the main thread is. Inside an extension's call back into
        # Python (Numba boxing a compiled search's result, say) the extension may report it as
        # an error of its own, a SystemError; the handler's flag says that it was Ctrl-C.
        if interrupt.REQUESTED.is_set():
            return _interrupted(args)
        raise


def _interrupted(args: argparse.Namespace) -> int:
    hint = ""
    if hasattr(args, "resume"):
        hint = (
            "; every scenario finished so far is kept: run the same command with --resume "
            "to continue"
        )
    print(f"navbench: interrupted{hint}", file=sys.stderr)
    return 130


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="navbench",
        usage="navbench [-h] [--version] COMMAND ...",
        description="Benchmark learned navigation policies against classical planners.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"navbench {__version__}")
    commands = parser.add_subparsers(metavar="COMMAND", help=argparse.SUPPRESS)
    for group in COMMAND_GROUPS:
        group.add_commands(commands)
    parser.epilog = _command_list(commands)
    return parser


def _command_list(commands: argparse._SubParsersAction) -> str:
    """The commands by role, each with its one line of help (``navbench COMMAND --help``
    for its own)."""
    helps = {action.dest: action.help or "" for action in commands._choices_actions}
    lines = []
    for role, names in COMMAND_ROLES.items():
        lines.append(f"{role}:")
        lines += [f"  {name:<11} {helps.get(name, '')}" for name in names]
    lines.append("\nnavbench COMMAND --help describes one.")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
