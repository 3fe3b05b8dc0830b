"""Results beyond one folder: the Parquet beside every run's CSV, OMPL's Planner Arena database
(read by Planner Arena's own loader, served by its app), the store of many runs, the regression
comparison of two versions, and navbench's version."""

import csv
import json
import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

import navbench
from conftest import CHROMEDRIVER, CHROMIUM, headless_chromium, wait_for
from navbench.cli import main
from navbench.schema import OUTCOMES

SPEC = """
algorithms = ["astar", "optimal"]
difficulties = ["hard"]
seeds = [123]
episodes = 40
workers = 1
[[variations]]
name = "default"
[[variations]]
name = "short-rays"
env = { ray_range = 120.0 }
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A fresh results folder of navbench benchmark: two methods, two variations, 40 maps."""
    root = tmp_path_factory.mktemp("store")
    (root / "spec.toml").write_text(SPEC)
    out = root / "out"
    assert main(["benchmark", str(root / "spec.toml"), "--out", str(out), "--no-progress"]) == 0
    return out


def csv_rows(folder):
    with open(folder / "episodes.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def as_other_version(folder, target, version, commit, worsen=None):
    """A copy of ``folder`` as if another commit had written it; ``worsen`` names a method whose
    first 30 goals become collisions (a regression the comparison must find)."""
    shutil.copytree(folder, target)
    (target / "episodes.parquet").unlink()
    manifest = json.loads((target / "manifest.json").read_text())
    manifest["navbench_version"], manifest["git_commit"] = version, commit
    (target / "manifest.json").write_text(json.dumps(manifest))
    rows = csv_rows(target)
    changed = 0
    for r in rows:
        r["navbench_version"] = version
        if r["algorithm"] == worsen and r["outcome"] == "goal" and changed < 30:
            r["outcome"], r["success"], changed = "collision", "false", changed + 1
    with open(target / "episodes.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return target


def test_every_run_writes_its_rows_as_typed_parquet_with_its_manifest(folder):
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pq.read_table(folder / "episodes.parquet")
    assert table.schema.field("success").type == pa.bool_()
    assert pa.types.is_dictionary(table.schema.field("algorithm").type)
    assert table.schema.field("steps").type == pa.int64()
    assert table.schema.field("path_length").type == pa.float64()
    manifest = json.loads(table.schema.metadata[b"navbench.manifest"])
    assert manifest == json.loads((folder / "manifest.json").read_text())
    parquet = table.to_pylist()
    text = csv_rows(folder)
    assert len(parquet) == len(text) == 160
    for ours, theirs in zip(parquet, text):
        assert ours["success"] is (theirs["success"] == "true")
        assert ours["scenario_hash"] == theirs["scenario_hash"]
        assert ours["steps"] == (int(theirs["steps"]) if theirs["steps"] else None)
        assert ours["protocol_version"] == int(theirs["protocol_version"])


def test_the_version_is_the_repositorys_and_the_rows_carry_it(folder, capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    printed = capsys.readouterr().out.split()[-1]
    assert printed == navbench.__version__ != "0.1.0"
    assert {r["navbench_version"] for r in csv_rows(folder)} == {navbench.__version__}


def test_the_planner_arena_database_is_read_by_planner_arenas_own_loader(folder, tmp_path):
    from plannerarena.database import load_database

    database = tmp_path / "bench.db"
    assert main(["export", "plannerarena", str(folder), "-o", str(database)]) == 0
    data = load_database(database)
    experiments = data["experiments"]
    assert len(experiments) == 2  # one per condition
    assert set(experiments["variation"].to_list()) == {"default", "short-rays"}
    # The environment field that differs between the conditions is a problem parameter.
    assert "ray range" in data["parameters"]
    manifest = json.loads((folder / "manifest.json").read_text())
    commit = manifest["git_commit"][:9]
    assert all(commit in str(v) or "+g" in str(v) for v in experiments["version"].to_list())
    runs = data["runs"]
    assert len(runs) == len(csv_rows(folder))
    assert set(runs["planner"].cast(str).to_list()) == {"astar", "optimal"}
    enums = data["enums"].filter(data["enums"]["name"].cast(str) == "status")
    assert len(enums) == len(OUTCOMES)
    goal = OUTCOMES.index("goal")
    successes = sum(r["success"] == "true" for r in csv_rows(folder))
    assert (runs["status"] == goal).sum() == successes == runs["solved"].sum()
    # Every numeric column of the schema is an attribute (Planner Arena shows _ as a space).
    assert {"status", "solved", "path length", "spl", "time s", "min clearance"} <= set(
        data["attributes"]
    )


def _free(port):
    with socket.socket() as probe:
        return probe.connect_ex(("127.0.0.1", port)) != 0


@pytest.mark.skipif(not (CHROMIUM and CHROMEDRIVER), reason="Debian's chromium is not installed")
@pytest.mark.skipif(not _free(8888), reason="port 8888, Planner Arena's, is taken")
def test_planner_arena_shows_a_navbench_method_on_its_performance_page(folder, tmp_path):
    from selenium.webdriver.support.ui import WebDriverWait

    database = tmp_path / "bench.db"
    assert main(["export", "plannerarena", str(folder), "-o", str(database)]) == 0
    app = shutil.which("plannerarena", path=str(Path(sys.executable).parent))
    server = subprocess.Popen(
        [app],
        env={**os.environ, "DATABASE": str(database)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    driver = None
    try:
        wait_for(lambda: not _free(8888), "Planner Arena to listen on port 8888", timeout=60)
        driver = headless_chromium(tmp_path / "chromium")
        driver.get("http://127.0.0.1:8888/")
        # The performance page lists the database's planners once the server has read it.
        WebDriverWait(driver, 60).until(
            lambda d: "optimal" in d.find_element("tag name", "body").text
        )
        assert "astar" in driver.find_element("tag name", "body").text
    finally:
        if driver is not None:
            driver.quit()
        os.kill(server.pid, 15)
        server.wait(timeout=20)


@pytest.mark.parametrize("name", ["runs.duckdb", "runs"])
def test_a_store_adds_a_folder_once_and_keeps_each_rows_identity(folder, tmp_path, name):
    from navbench.store.database import rows

    store = tmp_path / name
    assert main(["store", "add", str(folder), "--store", str(store)]) == 0
    first = rows(store)
    assert len(first) == len(csv_rows(folder))
    assert main(["store", "add", str(folder), "--store", str(store)]) == 0
    assert len(rows(store)) == len(first)
    other = as_other_version(folder, tmp_path / "other", "9.9.9", "f" * 40)
    assert main(["store", "add", str(other), "--store", str(store)]) == 0
    held = rows(store)
    assert len(held) == 2 * len(first)
    assert {r["git_commit"] for r in held} == {
        json.loads((folder / "manifest.json").read_text())["git_commit"],
        "f" * 40,
    }
    assert all(isinstance(r["success"], bool) for r in held)


def test_compare_finds_the_regression_and_only_it(folder, tmp_path, capsys):
    store = tmp_path / "runs.duckdb"
    worse = as_other_version(folder, tmp_path / "worse", "9.9.9", "e" * 40, worsen="astar")
    assert main(["store", "add", str(folder), str(worse), "--store", str(store)]) == 0
    commit = json.loads((folder / "manifest.json").read_text())["git_commit"]
    report = tmp_path / "regression.md"
    code = main(
        [
            "compare",
            "--store",
            str(store),
            "--baseline",
            commit[:10],
            "--candidate",
            "v9.9.9",
            "--format",
            "markdown",
            "-o",
            str(report),
        ]
    )
    assert code == 0
    lines = [ln for ln in report.read_text().splitlines() if ln.startswith("| hard")]
    verdicts = {(ln.split("|")[1].strip(), ln.split("|")[2].strip()): ln for ln in lines}
    assert len(verdicts) == 4  # two methods in two conditions
    # 30 of 40 goals became collisions in astar's default condition only.
    assert verdicts[("hard / default", "astar")].rstrip(" |").endswith("regressed")
    for key, line in verdicts.items():
        if key != ("hard / default", "astar"):
            assert "regressed" not in line and "improved" not in line


def _snapshot(path):
    if path.is_dir():
        return sorted((p.name, p.read_bytes()) for p in path.iterdir())
    return path.read_bytes()


def test_bad_store_input_exits_2_and_changes_nothing(folder, tmp_path, capsys):
    import pyarrow as pa
    import pyarrow.parquet as pq

    store = tmp_path / "runs.duckdb"
    assert main(["store", "add", str(folder), "--store", str(store)]) == 0
    before = _snapshot(store)

    bare = tmp_path / "bare"
    shutil.copytree(folder, bare)
    (bare / "manifest.json").unlink()
    assert main(["store", "add", str(bare), "--store", str(store)]) == 2
    assert "no manifest.json" in capsys.readouterr().err

    foreign = tmp_path / "foreign"
    shutil.copytree(folder, foreign)
    pq.write_table(pa.table({"x": [1, 2]}), foreign / "episodes.parquet")
    assert main(["store", "add", str(foreign), "--store", str(store)]) == 2
    assert "not a navbench episodes file" in capsys.readouterr().err

    conflicting = tmp_path / "conflicting"
    shutil.copytree(folder, conflicting)
    (conflicting / "episodes.parquet").unlink()
    rows = csv_rows(conflicting)
    rows[0]["path_length"] = "1.0"
    with open(conflicting / "episodes.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    assert main(["store", "add", str(conflicting), "--store", str(store)]) == 2
    assert "differ in path_length" in capsys.readouterr().err

    assert (
        main(["compare", "--store", str(store), "--baseline", "v0.0.1", "--candidate", "HEAD"]) == 2
    )
    assert "holds no rows of version 'v0.0.1'" in capsys.readouterr().err
    assert _snapshot(store) == before

    not_a_store = tmp_path / "text.duckdb"
    not_a_store.write_text("rows, but not a database\n")
    assert main(["store", "add", str(folder), "--store", str(not_a_store)]) == 2
    assert "not a store" in capsys.readouterr().err
    assert not_a_store.read_text() == "rows, but not a database\n"

    someone_elses = tmp_path / "photos"
    someone_elses.mkdir()
    (someone_elses / "cat.jpg").write_bytes(b"\xff\xd8")
    assert main(["store", "add", str(folder), "--store", str(someone_elses)]) == 2
    assert "not a navbench store" in capsys.readouterr().err
    assert [p.name for p in someone_elses.iterdir()] == ["cat.jpg"]


def test_export_refuses_a_folder_without_a_manifest(folder, tmp_path, capsys):
    bare = tmp_path / "bare"
    shutil.copytree(folder, bare)
    (bare / "manifest.json").unlink()
    database = tmp_path / "bench.db"
    assert main(["export", "plannerarena", str(bare), "-o", str(database)]) == 2
    assert "no manifest.json" in capsys.readouterr().err
    assert not database.exists()
