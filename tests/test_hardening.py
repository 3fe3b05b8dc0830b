"""Bad input of every class: exit code 2 with a message naming the problem, before any work,
and nothing that already existed changed."""

import csv
import dataclasses
import hashlib
import json
import re
import subprocess
import threading
from pathlib import Path

import pytest

from navbench.cli import main
from navbench.errors import InputError
from navbench.scenarios import generate_suite, save_suite

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"


def digest(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` and its content hash."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def refused(argv, capsys, *expected):
    """Run ``argv``; it must end in exit code 2 with each of ``expected`` in the message."""
    assert main(argv) == 2, argv
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for text in expected:
        assert text in err, (argv, err)
    return err


@pytest.fixture
def suite_file(tmp_path):
    path = tmp_path / "suite.json"
    save_suite(generate_suite("hard", 2, 123), path)
    return path


EVALUATE = ["evaluate", "--algo", "astar", "--episodes", "2", "--no-progress"]


@pytest.mark.parametrize(
    ("kind", "expected"),
    [
        ("out is a file", "not a folder"),
        ("out under a file", "a file"),
        ("csv is a folder", "is a folder"),
    ],
)
def test_output_paths_that_cannot_be_written_are_refused_before_work(
    tmp_path, capsys, kind, expected
):
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    args = {
        "out is a file": ["--out", str(tmp_path / "afile")],
        "out under a file": ["--out", str(tmp_path / "afile" / "sub")],
        "csv is a folder": ["--out", str(tmp_path / "o"), "--csv", str(tmp_path / "adir")],
    }[kind]
    before = digest(tmp_path)
    refused([*EVALUATE, *args], capsys, expected)
    assert digest(tmp_path) == before
    assert not (tmp_path / "o").exists()


def test_every_command_checks_its_output_first(tmp_path, capsys, suite_file):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    under = str(blocker / "x")
    commands = [
        ["benchmark", "--out", under],
        ["demo", "--count", "1", "--out", under],
        ["scenarios", "generate", "--count", "1", "-o", under],
        ["scenarios", "show", str(suite_file), "-o", under + ".png"],
        ["scenarios", "from-movingai", str(DATA / "empty-8-8.map"), "-o", under],
        ["train", "--out", under],
        ["sweep", "--out", under],
        ["report", "--rows", str(tmp_path / "none.csv"), "-o", under],
        ["plot", "comparison", "--rows", str(tmp_path / "none.csv"), "-o", under + ".png"],
        ["plot", "trajectory", "--scenarios", str(suite_file), "-o", under + ".png"],
        ["render", "--algo", "astar", "--scenarios", str(suite_file), "-o", under + ".gif"],
    ]
    for argv in commands:
        refused(argv, capsys, "a file")
    assert blocker.read_text() == "x"


def test_a_folder_nothing_can_be_written_in_is_refused(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    if subprocess.run(["chattr", "+i", str(locked)], capture_output=True).returncode != 0:
        pytest.skip("chattr +i is not available here")
    try:
        refused([*EVALUATE, "--out", str(locked / "results")], capsys, "cannot write in")
        refused(["scenarios", "generate", "-o", str(locked / "s.json")], capsys, "cannot write")
    finally:
        subprocess.run(["chattr", "-i", str(locked)], check=True)
    assert list(locked.iterdir()) == []


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"\xff\xfe\x00binary\x00\x80", "not a CSV results file"),
        ("ragged", "fields, the header"),
        ("folder", "is not a file"),
    ],
)
def test_damaged_results_are_refused_up_front_and_left_untouched(
    tmp_path, capsys, content, expected
):
    from navbench.schema import EPISODE_COLUMNS

    out = tmp_path / "out"
    out.mkdir()
    episodes = out / "episodes.csv"
    if content == "ragged":
        episodes.write_text(",".join(EPISODE_COLUMNS) + "\n1,2,3\n")
    elif content == "folder":
        episodes.mkdir()
    else:
        episodes.write_bytes(content)
    before = digest(out)
    refused([*EVALUATE, "--out", str(out)], capsys, expected)
    assert digest(out) == before
    assert not list(out.glob(".journal-*"))  # nothing left to block the next run


@pytest.mark.parametrize(
    ("journal", "expected"),
    [
        ('{"index": 0}\n', "line 1 is not a journal's header"),
        ("HEADER\n" + '{"index": 0, "optimal": 1.0, "lower": 1.0}\n', "line 2 is not a finished"),
        ("HEADER\n" + "not json\n" + "{}\n", "line 2 is corrupt"),
    ],
)
def test_a_damaged_journal_is_refused_with_its_line(tmp_path, capsys, journal, expected):
    out = tmp_path / "out"
    assert main([*EVALUATE, "--out", str(out)]) == 0
    run_id = json.loads(next(out.glob("run-*.json")).read_text())["run_id"]
    path = out / f".journal-{run_id}.jsonl"
    path.write_text(journal.replace("HEADER", json.dumps({"run_id": run_id})))
    before = digest(out)
    refused([*EVALUATE, "--out", str(out), "--resume"], capsys, expected)
    assert digest(out) == before


def test_suites_with_huge_numbers_or_deep_nesting_are_refused(tmp_path, capsys, suite_file):
    data = json.loads(suite_file.read_text())
    data["scenarios"][0]["obstacles"][0][0] = 10**400
    huge = tmp_path / "huge.json"
    huge.write_text(json.dumps(data))
    refused(["scenarios", "show", str(huge)], capsys, "obstacles[0] must be at most")
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    refused(["scenarios", "show", str(deep)], capsys, "nested too deeply")
    profile = tmp_path / "deep.json"
    refused(["scenarios", "generate", "--profile", str(profile), "-o", "x.json"], capsys, "valid")


def benchmark_file(tmp_path, text):
    path = tmp_path / "grid.toml"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('algorithms = ["astar"]\nepisodes = 1000000000\n', "episodes must be from 1 to 100,000"),
        ('algorithms = ["astar"]\nseeds = []\n', "seeds must hold at least one seed"),
        ('algorithms = ["astar"]\nseeds = []\nsuites = ["s.json"]\n', "seeds must hold"),
        ('algorithms = ["astar"]\nbudget = 0\n', "budget must be a positive number"),
        ('algorithms = ["astar"]\nbudget = -5\n', "budget must be a positive number"),
        ('algorithms = ["nope"]\n', "unknown algorithm 'nope'"),
    ],
)
def test_benchmark_files_out_of_range_are_refused(tmp_path, capsys, text, expected):
    out = tmp_path / "out"
    refused(["benchmark", benchmark_file(tmp_path, text), "--out", str(out)], capsys, expected)
    assert not out.exists()


def test_counts_and_settings_out_of_range_are_refused_before_an_episode(
    tmp_path, capsys, suite_file
):
    suite = str(suite_file)
    cases = [
        ([*EVALUATE[:3], "--episodes", "1000000000", "--out", str(tmp_path / "o")], "at most"),
        ([*EVALUATE, "--resolution", "0.001", "--out", str(tmp_path / "o")], "768,000 x 576,000"),
        (["plot", "trajectory", "--scenarios", suite, "--max", "0", "-o", "t.png"], "--max"),
        (["render", "--algo", "astar", "--scenarios", suite, "--fps", "0", "-o", "e.gif"], "fps"),
        (["render", "--algo", "astar", "--scenarios", suite, "--fps", "-5", "-o", "e.gif"], "fps"),
        (["plot", "trajectory", "--scenarios", suite, "-o", str(tmp_path / "out.xyz")], "'.xyz'"),
    ]
    for argv, expected in cases:
        refused(argv, capsys, expected)
    assert not (tmp_path / "o").exists()


def test_movingai_optima_must_be_finite_and_not_negative(tmp_path, capsys):
    (tmp_path / "tiny.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n...\n")
    for optimum in ("-1", "nan", "inf"):
        scen = tmp_path / f"bad{optimum}.scen"
        scen.write_text(f"version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t0\t{optimum}\n")
        refused(
            ["scenarios", "check-movingai", str(scen)],
            capsys,
            "optimal length must be a finite number",
        )


@pytest.fixture
def episodes_file(tmp_path):
    out = tmp_path / "results"
    assert main([*EVALUATE, "--out", str(out)]) == 0
    return out / "episodes.csv"


@pytest.mark.parametrize(("column", "value"), [("path_length", "long"), ("success", "maybe")])
def test_analysis_names_the_row_and_column_of_a_bad_cell(
    tmp_path, capsys, episodes_file, column, value
):
    rows = list(csv.DictReader(episodes_file.open()))
    rows[1][column] = value
    with episodes_file.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    expected = f"line 3, column {column}: '{value}'"
    refused(["summary", "--rows", str(episodes_file)], capsys, expected)
    refused(
        ["report", "--rows", str(episodes_file), "-o", str(tmp_path / "r.html")],
        capsys,
        expected,
    )
    assert not (tmp_path / "r.html").exists()


def test_two_concurrent_commands_into_one_folder_keep_every_row(tmp_path, episodes_file):
    """Two evaluations with different options finish at the same time into a folder whose
    episodes file is large; the lock around read-merge-write keeps both."""
    from conftest import run_navbench

    out = episodes_file.parent
    rows = list(csv.DictReader(episodes_file.open()))
    filler = [dict(rows[0], run_id=f"old{i:06d}", scenario_hash=f"old{i}") for i in range(60_000)]
    with episodes_file.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(filler)
    results = {}

    def evaluate(resolution):
        args = [*EVALUATE[:3], "--episodes", "3", "--resolution", resolution, "--out", str(out)]
        args += ["--label", f"astar-{resolution}px"]  # two configurations: two labels
        results[resolution] = run_navbench([*args, "--no-progress"], tmp_path)

    threads = [threading.Thread(target=evaluate, args=(r,)) for r in ("12", "10")]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(r.returncode == 0 for r in results.values()), results
    merged = list(csv.DictReader(episodes_file.open()))
    assert len(merged) == 60_000 + 6
    assert len({r["run_id"] for r in merged if not r["run_id"].startswith("old")}) == 2


def test_a_refused_benchmark_leaves_the_manifest_alone(tmp_path, capsys):
    grid = benchmark_file(tmp_path, 'algorithms = ["astar"]\nepisodes = 2\nworkers = 1\n')
    out = tmp_path / "out"
    assert main(["benchmark", grid, "--out", str(out), "--no-progress"]) == 0
    run_id = json.loads(next(out.glob("run-*.json")).read_text())["run_id"]
    (out / f".journal-{run_id}.jsonl").write_text(json.dumps({"run_id": run_id}) + "\n")
    before = digest(out)
    refused(["benchmark", grid, "--out", str(out), "--no-progress"], capsys, "--resume")
    assert digest(out) == before


def test_names_from_inputs_stay_inside_the_output_and_cells_cannot_run(tmp_path, capsys):
    suite = generate_suite("hard", 2, 123)
    data = suite.to_dict()
    data["difficulty"] = "x/../../../../ESCAPED"
    data["scenarios"][0]["id"] = '=HYPERLINK("http://x")'
    path = tmp_path / "suite.json"
    path.write_text(json.dumps(data))
    grid = benchmark_file(
        tmp_path, 'algorithms = ["astar"]\ndifficulties = []\nsuites = ["suite.json"]\n'
    )
    out = tmp_path / "deep" / "out"
    assert main(["benchmark", grid, "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    written = {p.resolve() for p in tmp_path.rglob("*.png")}
    assert written and all(p.is_relative_to((out / "figures").resolve()) for p in written)
    assert not list(tmp_path.rglob("ESCAPED*"))
    text = (out / "episodes.csv").read_text()
    assert "'=HYPERLINK" in text and ",=HYPERLINK" not in text
    assert main(["summary", "--rows", str(out / "episodes.csv")]) == 0


def test_run_ids_cover_the_scenarios_seeds():
    from navbench.evaluation.runner import Evaluation

    suite = generate_suite("hard", 2, 123)
    reseeded = dataclasses.replace(
        suite, scenarios=tuple(dataclasses.replace(s, seed=s.seed + 1000) for s in suite)
    )
    runs = [Evaluation(("astar",), s) for s in (suite, reseeded)]
    assert runs[0].run_id() != runs[1].run_id()


def test_one_reader_of_run_files_keeps_the_unreadable_ones_apart(tmp_path):
    import json

    from navbench.io import run_configurations, run_files

    (tmp_path / "run-aaa.json").write_text(json.dumps({"run_id": "aaa", "env": {}}))
    (tmp_path / "run-bbb.json").write_text("[1, 2")  # cut short
    (tmp_path / "run-ccc.json").write_text("[1, 2]")  # JSON, but no run
    (tmp_path / "run-ddd.json").write_bytes(b"\xff\xfe\x00")  # not text
    found = run_files(tmp_path)
    assert [p.name for p in found] == [
        "run-aaa.json",
        "run-bbb.json",
        "run-ccc.json",
        "run-ddd.json",
    ]
    assert found[tmp_path / "run-aaa.json"] == {"run_id": "aaa", "env": {}}
    assert [found[tmp_path / f"run-{n}.json"] for n in ("bbb", "ccc", "ddd")] == [None] * 3
    assert run_configurations(tmp_path) == {"aaa": {"run_id": "aaa", "env": {}}}


def test_one_reader_of_mapping_files_reads_each_format_and_names_each_fault(tmp_path):
    from navbench.io import read_mapping

    for name, text in (
        ("a.toml", "episodes = 3\n[env]\nray_range = 2.5\n"),
        ("a.yaml", "episodes: 3\nenv: {ray_range: 2.5}\n"),
        ("a.json", '{"episodes": 3, "env": {"ray_range": 2.5}}'),
        ("a", "episodes = 3\nenv = { ray_range = 2.5 }\n"),  # no suffix: TOML
    ):
        (tmp_path / name).write_text(text)
        assert read_mapping(tmp_path / name) == {"episodes": 3, "env": {"ray_range": 2.5}}
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    (tmp_path / "bad.json").write_text("{")
    (tmp_path / "latin.toml").write_bytes(b"name = '\xe9'\n")
    for name, message in (
        ("list.yaml", "list.yaml: recipe holds a mapping of keys to values, got YAML list"),
        ("bad.json", "bad.json: not a valid recipe (not valid JSON: "),
        ("latin.toml", "latin.toml: recipe is UTF-8 text"),
        ("absent.toml", "absent.toml: cannot read recipe: No such file or directory"),
    ):
        with pytest.raises(InputError, match=re.escape(message)):
            read_mapping(tmp_path / name, "recipe")
    # A ROS map file is YAML whatever its name, and says what it should have held.
    (tmp_path / "map.txt").write_text("image: map.pgm\nresolution: 0.05\n")
    assert read_mapping(tmp_path / "map.txt", form="YAML")["resolution"] == 0.05
    with pytest.raises(InputError, match="a map file lists its keys, got YAML list"):
        read_mapping(tmp_path / "list.yaml", form="YAML", shape="a map file lists its keys")
