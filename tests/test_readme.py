"""The README's promise: it opens with two commands within its first 40 lines, CI runs the
second verbatim, every command of it and of the docs is one the parser takes, its tables are
the shipped results', and it stays short enough to read in ten minutes."""

import itertools
import re
import shlex
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def opening_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```bash\n(.*?)\n```", text, flags=re.S)
    return [b.strip() for b in blocks[:2]]


def test_the_readme_is_a_doorway():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 250
    assert lines[0] == "# navbench" and lines[2].startswith("navbench is ")
    fences = [i for i, line in enumerate(lines) if line == "```bash"]
    assert fences[1] < 40  # both set-up commands within the first 40 lines
    # The commands after the first two are bare ``navbench``: the README says to activate.
    assert "source .venv/bin/activate" in "\n".join(lines[: fences[2]])


def test_the_readme_tables_are_the_shipped_results():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "readme_tables", ROOT / "scripts" / "readme_tables.py"
    )
    tables = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tables)
    # The README and the conditions page each hold what their results render to.
    assert tables.main(["--check"]) == 0
    assert "| ppo_crowd_states |" in tables.CONDITIONS_PAGE.read_text(encoding="utf-8")
    # The check can fail: a README with another figure in a table is not the results'. (One
    # table is rendered, not the page: every table is, above, and each costs seconds.)
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    from navbench.io import load_episodes

    rows = load_episodes(str(tables.RESULTS / "episodes.csv.gz"))
    thesis = tables.thesis_table(rows)
    altered = readme.replace("| rrtstar | 1.00 [0.99, 1.00] |", "| rrtstar | 0.99 [0.99, 1.00] |")
    assert thesis in readme and altered != readme and thesis not in altered
    # Only test maps: a row of a development map stops the script.
    with pytest.raises(SystemExit, match="development"):
        tables.test_rows([*rows[:3], dict(rows[0], seed_family="development")])


def test_readme_opens_with_an_install_and_run_and_an_install_and_test_command():
    main_job, tests = opening_commands()
    assert "pip install" in main_job and "navbench " in main_job
    assert "pip install" in tests and "pytest" in tests


def test_ci_runs_the_readme_test_command_verbatim():
    _, tests = opening_commands()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert tests in ci.splitlines()


def readme_commands(path: Path = ROOT / "README.md") -> list[str]:
    """Every ``navbench ...`` line of a page's shell blocks, comments stripped."""
    text = path.read_text(encoding="utf-8")
    lines = []
    for block in re.findall(r"```bash\n(.*?)\n```", text, flags=re.S):
        lines += [line.split("  #")[0].strip() for line in block.splitlines()]
    return [line for line in lines if line.startswith("navbench ")]


def docs_commands() -> list[str]:
    """Every ``navbench ...`` line of the docs site's pages."""
    return [c for page in sorted((ROOT / "docs").rglob("*.md")) for c in readme_commands(page)]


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
    "runs/a2c": "reads the output of navbench train (see above)",
    "runs/dqn": "reads the output of navbench train (see above)",
    "runs/ppo_unicycle": "reads the output of navbench train (see above)",
    "runs/sac_unicycle": "reads the output of navbench train (see above)",
    "runs/td3_unicycle": "reads the output of navbench train (see above)",
}


def test_every_command_of_the_readme_and_the_docs_is_accepted_by_the_parser():
    from navbench.cli import build_parser

    commands = readme_commands() + docs_commands()
    assert len(readme_commands()) >= 4 and len(commands) > 40
    parser = build_parser()
    for command in commands:
        try:
            parser.parse_args(shlex.split(command)[1:])
        except SystemExit:
            pytest.fail(f"the README's command is refused: {command}")


def one_process_per_suite(commands: list[str]) -> list[str]:
    """``commands``, with the method pages' ``navbench evaluate --algo A REST`` lines that
    share their REST (the same scenarios, into the default results folder) joined into one
    ``--algo A,B,...``, where the first of them stood: the same rows, without a fresh
    interpreter, PyTorch and the compiled kernels' loading for each of twenty methods."""
    joined: dict[str, list[str]] = {}
    out: list[str] = []
    for command in commands:
        words = shlex.split(command)
        if words[:3] != ["navbench", "evaluate", "--algo"] or "--out" in words:
            out.append(command)
            continue
        rest = shlex.join(words[4:])
        if rest not in joined:
            joined[rest] = []
            out.append(rest)  # a placeholder, replaced below
        joined[rest] += [a for a in words[3].split(",") if a not in joined[rest]]
    return [
        f"navbench evaluate --algo {','.join(joined[c])} {c}" if c in joined else c for c in out
    ]


def progress_off(command: str) -> list[str]:
    runs = command.startswith(("navbench evaluate", "navbench benchmark"))
    return ["--no-progress"] if runs else []


def commands_run() -> list[str]:
    """The README's and the docs' commands that the tests run, each once, in order (the
    experiments' records are not re-run: their commands take hours; they parse, above)."""
    pages = [p for p in sorted((ROOT / "docs").rglob("*.md")) if "experiments" not in p.parts]
    listed = readme_commands() + [c for page in pages for c in readme_commands(page)]
    commands = list(dict.fromkeys(c for c in listed if not any(key in c for key in NOT_RUN)))
    return one_process_per_suite(commands)


def results_folder(command: str) -> str:
    """The results folder a command writes (``--out``, or the default of ``evaluate`` and
    ``benchmark``) or reads (``--rows``); for any other command, the command itself."""
    words = shlex.split(command)
    value = dict(itertools.pairwise(words))
    if "--out" in value:
        return value["--out"]
    if value.get("--rows", "").endswith(".csv"):  # a reader of rows
        return str(Path(value["--rows"]).parent)
    defaults = {"evaluate": "results/evaluate", "benchmark": "results"}
    return defaults.get(words[1], command)


def chains(commands: list[str]) -> dict[str, list[str]]:
    """The commands after the suites are written, in runs that share a results folder: a run
    reads only what its own commands wrote (and the suites), so runs go in any order, each on
    any test worker."""
    out: dict[str, list[str]] = {}
    for command in commands:
        if not command.startswith("navbench scenarios"):
            out.setdefault(results_folder(command), []).append(command)
    return out


def run_commands(commands: list[str], folder: Path, plugin: Path) -> None:
    """Run each command in ``folder``; each must succeed without a traceback and write every
    file or folder it names with ``-o``."""
    from conftest import run_navbench

    for command in commands:
        words = shlex.split(command)
        result = run_navbench([*words[1:], *progress_off(command)], folder, plugin)
        assert result.returncode == 0, f"{command}\n{result.stderr[-2000:]}"
        assert "Traceback" not in result.stderr, command
        if "-o" in words:
            written = folder / words[words.index("-o") + 1]
            wrote = written.is_dir() or (written.is_file() and written.stat().st_size > 0)
            assert wrote, f"{command} wrote no {written.name}"


@pytest.fixture(scope="session")
def suites_folder(tmp_path_factory, plugin_path):
    """A folder with the data, the example files and every suite the commands read, written by
    the pages' own ``navbench scenarios`` commands. The example benchmark files run there at a
    few scenarios a cell, not their own 20 or 50: the same grids through the same code, in a
    fifth of the time (their full runs are the experiments' records)."""
    folder = tmp_path_factory.mktemp("readme")
    (folder / "data").symlink_to(ROOT / "data")
    shutil.copytree(ROOT / "examples", folder / "examples", symlinks=True)
    for example in (folder / "examples").glob("*.toml"):
        text = example.read_text(encoding="utf-8")
        example.write_text(re.sub(r"(?m)^episodes = \d+$", "episodes = 4", text), "utf-8")
    writers = [c for c in commands_run() if c.startswith("navbench scenarios")]
    run_commands(writers, folder, plugin_path)
    return folder


def test_the_pages_suite_commands_write_their_suites(suites_folder):
    for name in ("suite.json", "random.json", "room.json", "depot.json", "map.png"):
        assert (suites_folder / name).stat().st_size > 0, name


RUNS = chains(commands_run())


@pytest.mark.slow
@pytest.mark.parametrize("folder", list(RUNS))
def test_every_command_of_the_readme_and_the_docs_runs(folder, suites_folder, plugin_path):
    # Each results folder's commands in a copy of the suites' folder of their own, so that
    # separate runs (on separate test workers, in any order) never meet.
    workspace = suites_folder.parent / f"run-{list(RUNS).index(folder)}"
    shutil.copytree(suites_folder, workspace, symlinks=True, dirs_exist_ok=True)
    run_commands(RUNS[folder], workspace, plugin_path)
    expected = {
        "results/quick": "results/quick/report.html",
        "results/evaluate": "results/evaluate/report.html",
        "results/robustness": "results/robustness/ray_noise.png",
    }
    if folder in expected:
        assert (workspace / expected[folder]).stat().st_size > 0


def test_the_runs_cover_the_results_folders_the_readers_read():
    # A command that reads a folder runs after the command that writes it, in the same run.
    runs = chains(commands_run())
    for commands in runs.values():
        readers = [c for c in commands if "episodes.csv" in c]
        assert not readers or shlex.split(commands[0])[1] in ("evaluate", "benchmark"), commands
    assert {"results/quick", "results/evaluate", "results/robustness"} <= set(runs)
