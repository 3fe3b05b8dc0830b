"""The README's promise: it opens with two commands, and CI runs the second verbatim."""

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def opening_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```bash\n(.*?)\n```", text, flags=re.S)
    return [b.strip() for b in blocks[:2]]


def test_readme_opens_with_an_install_and_run_and_an_install_and_test_command():
    main_job, tests = opening_commands()
    assert "pip install" in main_job and "navbench " in main_job
    assert "pip install" in tests and "pytest" in tests


def test_ci_runs_the_readme_test_command_verbatim():
    _, tests = opening_commands()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert tests in ci.splitlines()


def readme_commands() -> list[str]:
    """Every ``navbench ...`` line of the README's shell blocks, comments stripped."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    lines = []
    for block in re.findall(r"```bash\n(.*?)\n```", text, flags=re.S):
        lines += [line.split("  #")[0].strip() for line in block.splitlines()]
    return [line for line in lines if line.startswith("navbench ")]


#: README commands that are not run here, and the test that runs what they do on a small scale.
NOT_RUN = {
    "navbench train": "test_training.py trains every algorithm briefly, resumes and sets keys",
    "navbench sweep": "test_training.py runs sweeps on a pool and on Ray",
    "navbench play": "test_report.py drives play with scripted keys",
    "--backend ray": "test_benchmark.py runs a benchmark on Ray",
    "--resume": "test_resume.py interrupts and resumes benchmarks and evaluations",
    "runs/ppo_hard": "reads the output of navbench train (see above)",
    "runs/memory": "reads the memory comparison's models; test_training.py trains and loads one",
    "runs/sweep": "reads the output of navbench sweep; test_seeds.py aggregates runs' curves",
    "results/seeds": "reads the seeds' evaluations; test_seeds.py runs navbench seeds",
}


def test_every_readme_command_is_accepted_by_the_parser():
    from navbench.cli import build_parser

    commands = readme_commands()
    assert len(commands) > 15
    parser = build_parser()
    for command in commands:
        try:
            parser.parse_args(shlex.split(command)[1:])
        except SystemExit:
            pytest.fail(f"the README's command is refused: {command}")


@pytest.mark.slow
def test_every_readme_command_runs(tmp_path, plugin_path):
    from conftest import run_navbench

    for shipped in ("examples", "data"):
        (tmp_path / shipped).symlink_to(ROOT / shipped)
    commands = [c for c in readme_commands() if not any(key in c for key in NOT_RUN)]
    # Commands that write a suite run first: later sections read what earlier ones list.
    commands.sort(key=lambda c: not c.startswith("navbench scenarios"))
    for command in commands:
        result = run_navbench(
            [*shlex.split(command)[1:], *progress_off(command)], tmp_path, plugin_path
        )
        assert result.returncode == 0, f"{command}\n{result.stderr[-2000:]}"
        assert "Traceback" not in result.stderr, command
    for written in ("suite.json", "room.json", "map.png", "episode.gif", "results/report.html"):
        assert (tmp_path / written).stat().st_size > 0, written


def progress_off(command: str) -> list[str]:
    runs = command.startswith(("navbench evaluate", "navbench benchmark"))
    return ["--no-progress"] if runs else []
