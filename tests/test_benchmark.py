"""The benchmark command: a grid into one results folder, local and Ray rows identical, and bad
input of every kind ending in a message and exit code 2."""

import csv
import io
import json
import string
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from navbench.cli import main
from navbench.scenarios import generate_suite

GRID = """
algorithms = ["astar", "optimal"]
difficulties = ["warmup", "hard"]
seeds = [123]
episodes = 3
workers = 1
[[variations]]
name = "default"
[[variations]]
name = "long-range"
env = { ray_range = 360.0 }
"""


def rows(path):
    with open(path, newline="") as handle:
        out = list(csv.DictReader(handle))
    for r in out:
        r.pop("planning_time_s", None)
        r.pop("decision_time_s", None)
    return out


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench")
    (root / "grid.toml").write_text(GRID)
    assert (
        main(["benchmark", str(root / "grid.toml"), "--out", str(root / "out"), "--no-progress"])
        == 0
    )
    return root


def test_benchmark_writes_rows_summaries_figures_report_and_manifest(local_run, capsys):
    out = local_run / "out"
    episodes = rows(out / "episodes.csv")
    assert len(episodes) == 2 * 2 * 2 * 3  # algorithms x difficulties x variations x episodes
    assert {r["variation"] for r in episodes} == {"default", "long-range"}
    assert len(rows(out / "baselines.csv")) == 2 * 2 * 2
    assert (out / "figures" / "comparison_hard.png").stat().st_size > 10_000
    assert "<table" in (out / "report.html").read_text()
    manifest = json.loads((out / "manifest.json").read_text())
    for key in ("packages", "git_commit", "cpu", "cpu_count", "host", "created", "spec", "runs"):
        assert key in manifest
    assert len(manifest["load_average"]) == 3  # planning times are wall-clock
    # The report carries the benchmark machine's record and its own.
    page = (out / "report.html").read_text()
    for key in ("benchmark_machine", "report_machine", "load_average", "git_commit"):
        assert key in page
    assert manifest["packages"]["numpy"] and len(manifest["runs"]) == 4


def test_resume_of_a_finished_benchmark_runs_nothing_again(local_run, capsys):
    out = local_run / "out"
    before = rows(out / "episodes.csv")
    assert (
        main(
            [
                "benchmark",
                str(local_run / "grid.toml"),
                "--out",
                str(out),
                "--resume",
                "--no-progress",
            ]
        )
        == 0
    )
    assert capsys.readouterr().out.count("already complete") == 4
    assert rows(out / "episodes.csv") == before


@pytest.mark.slow
def test_ray_backend_writes_the_rows_of_the_local_backend(local_run, tmp_path, local_ray):
    assert (
        main(
            [
                "benchmark",
                str(local_run / "grid.toml"),
                "--out",
                str(tmp_path),
                "--backend",
                "ray",
                "--no-progress",
            ]
        )
        == 0
    )
    assert rows(tmp_path / "episodes.csv") == rows(local_run / "out" / "episodes.csv")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('algorithms = ["astar", "dijkstra"]', "unknown algorithm 'dijkstra'"),
        ("episodes = 0", "episodes must be from 1 to"),
        ("epsiodes = 3", "unknown key 'epsiodes'"),
        ("episodes = 'many'", "episodes must be an integer"),
        ("[[variations]]\nname = 'x'\nenv = { ray_rang = 1.0 }", "unknown key 'ray_rang'"),
        ("algorithms = [", "not a valid benchmark file"),
    ],
)
def test_bad_benchmark_files_exit_2_with_a_message(tmp_path, capsys, text, message):
    (tmp_path / "b.toml").write_text(text)
    assert (
        main(
            ["benchmark", str(tmp_path / "b.toml"), "--out", str(tmp_path / "out"), "--no-progress"]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out" / "episodes.csv").exists()


VALID = json.loads(json.dumps(generate_suite("hard", 2, 123).to_dict()))


def mutate(data, path, value):
    """A copy of ``data`` with the item at ``path`` replaced by ``value`` (or deleted)."""
    data = json.loads(json.dumps(data))
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


DELETE = object()
PATHS = [
    ("format",),
    ("name",),
    ("arena",),
    ("arena", "width"),
    ("robot_radius",),
    ("goal_radius",),
    ("scenarios",),
    ("scenarios", 0),
    ("scenarios", 1, "id"),
    ("scenarios", 0, "start"),
    ("scenarios", 0, "start", 1),
    ("scenarios", 1, "goal"),
    ("scenarios", 0, "obstacles"),
    ("scenarios", 0, "obstacles", 2),
    ("scenarios", 1, "obstacles", 0, 3),
    ("scenarios", 0, "seed"),
    ("scenarios", 0, "start_heading"),
]
VALUES = st.one_of(
    st.just(DELETE),
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(string.printable, max_size=8),
    st.lists(st.integers(-5, 900), max_size=5),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


@settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(path=st.sampled_from(PATHS), value=VALUES)
def test_malformed_suites_never_crash_the_cli(capsys, path, value):
    data = mutate(VALID, path, value)
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        suite = root / "suite.json"
        suite.write_text(json.dumps(data, allow_nan=True))
        out = root / "out"
        code = main(
            [
                "evaluate",
                "--algo",
                "astar",
                "--scenarios",
                str(suite),
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        err = capsys.readouterr().err
        assert code in (0, 2), err
        assert "Traceback" not in err
        if code == 2:
            assert err.startswith("navbench: error: ")
            assert not out.exists() or not any(out.iterdir()), list(out.iterdir())


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    argv=st.lists(
        st.sampled_from(
            [
                "--episodes",
                "-3",
                "x",
                "--workers",
                "0",
                "--algo",
                "astar",
                "ppo",
                "--budget",
                "--seed",
                "nan",
                "--out",
                "--difficulty",
                "insane",
                "--resolution",
                "-1",
            ]
        ),
        max_size=6,
    )
)
def test_random_evaluate_arguments_end_in_a_message_not_a_traceback(
    tmp_path, monkeypatch, capsys, argv
):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(["evaluate", *argv, "--episodes", "1", "--no-progress"])
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    err = capsys.readouterr().err
    assert code in (0, 2) and "Traceback" not in err


def test_a_sweep_runs_every_level_and_draws_robustness_curves(tmp_path, capsys):
    grid = tmp_path / "sweep.toml"
    grid.write_text(
        'algorithms = ["astar"]\nepisodes = 3\nworkers = 1\n'
        '[sweep]\nfield = "motion_noise_step"\nlevels = [0.0, 3.0]\n'
    )
    out = tmp_path / "out"
    assert main(["benchmark", str(grid), "--out", str(out), "--no-progress"]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert {r["variation"] for r in rows} == {"motion_noise_step=0", "motion_noise_step=3"}
    by_level = {
        v: [r["path_length"] for r in rows if r["variation"] == v]
        for v in ("motion_noise_step=0", "motion_noise_step=3")
    }
    assert by_level["motion_noise_step=0"] != by_level["motion_noise_step=3"]  # the noise acted
    page = (out / "report.html").read_text()
    assert "<h2>Robustness</h2>" in page and "Robustness against motion_noise_step" in page
    figure = tmp_path / "rob.png"
    argv = ["plot", "robustness", "--rows", str(out / "episodes.csv"), "-o", str(figure)]
    assert main([*argv, "--x", "motion_noise_step"]) == 0
    assert figure.stat().st_size > 10_000
    assert main([*argv, "--x", "ray_range"]) == 0  # one level: a curve of one point
    capsys.readouterr()
    assert main([*argv, "--x", "reward.nope"]) == 2
    assert "sets the environment field 'reward.nope'" in capsys.readouterr().err
    grid.write_text('algorithms = ["astar"]\n[sweep]\nfield = "ray_noise"\nlevels = []\n')
    assert main(["benchmark", str(grid), "--out", str(tmp_path / "x")]) == 2
    assert "sweep.levels" in capsys.readouterr().err


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_progress_bar_is_drawn_on_a_terminal_and_not_into_a_log(tmp_path, monkeypatch, capsys):
    argv = ["evaluate", "--algo", "astar", "--episodes", "2", "--out"]
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert main([*argv, str(tmp_path / "shown")]) == 0
    assert "2/2" in terminal.getvalue() and "scenario" in terminal.getvalue()
    monkeypatch.undo()
    assert main([*argv, str(tmp_path / "logged")]) == 0  # capsys's stderr is no terminal
    assert "scenario/s" not in capsys.readouterr().err
