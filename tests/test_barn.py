"""BARN's worlds as suites: the SDF read with a real parser, run.py's frame, protocol and
reference path, the cylinders as their lattice squares, and the bad inputs refused."""

import gzip
import itertools
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from navbench.cli import main
from navbench.converters.barn import (
    LATTICE_M,
    PATH_X0_M,
    PATH_Y0_M,
    BarnFrame,
    read_cylinders,
    reference_length,
    suite_from_barn,
)
from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.evaluation.measures import BARN_REFERENCE_KEY, barn_formula
from navbench.evaluation.runner import Evaluation, evaluate
from navbench.planners.optimal import shortest_path
from navbench.scenarios import load_suite

DATA = Path(__file__).resolve().parents[1] / "data" / "barn"
WORLDS = [DATA / f"world_{n}.world.gz" for n in (0, 1, 100)]


def test_the_worlds_become_scenarios_in_barns_frame_and_protocol():
    suite = suite_from_barn(WORLDS)
    assert [s.id for s in suite] == ["barn-0", "barn-1", "barn-100"]
    frame = BarnFrame()
    for scenario, world in zip(suite, WORLDS):
        assert frame.to_barn(*scenario.start) == pytest.approx((-2.25, 3.0))
        assert frame.to_barn(*scenario.goal) == pytest.approx((-2.25, 13.0))
        assert scenario.start_heading == pytest.approx(-1.57)  # BARN's y up, the arena's down
        assert scenario.goal_radius == pytest.approx(100.0)  # 1 m at 1 px a cm
        assert scenario.arena == pytest.approx((450.0, 1410.0))
        # Every cylinder lies inside a rectangle, and every rectangle is made of cylinders'
        # lattice squares: its cells' centres are cylinders'.
        centres = read_cylinders(world)
        cells = {(round(x / LATTICE_M - 0.5), round(y / LATTICE_M - 0.5)) for x, y in centres}
        covered = set()
        for x, y, w, h in scenario.obstacles:
            for col in range(round(w / 15)):
                for row in range(round(h / 15)):
                    bx, by = frame.to_barn(x + 15 * col + 7.5, y + 15 * row + 7.5)
                    covered.add((round(bx / LATTICE_M - 0.5), round(by / LATTICE_M - 0.5)))
        assert covered == cells and len(cells) == len(centres)
        # The reference length, run.py's sum, is kept beside the exact optimum.
        assert scenario.extras[BARN_REFERENCE_KEY] > 10.0
        optimum = shortest_path(scenario)
        assert (
            optimum.feasible and 8.9 < optimum.length * 0.01 < scenario.extras[BARN_REFERENCE_KEY]
        )
    assert suite.extras["source"]["frame"] == "barn"


def test_the_reference_path_is_summed_as_run_py_sums_it():
    # Two cells straight up from (0.15 * 15 - 4.575, 5.075): the start, both cells, the goal.
    cells = np.array([[15, 0], [15, 1]])
    x = 15 * LATTICE_M + PATH_X0_M
    points = [(-2.25, 3.0), (x, PATH_Y0_M), (x, PATH_Y0_M + LATTICE_M), (-2.25, 13.0)]
    expected = sum(math.dist(a, b) for a, b in itertools.pairwise(points))
    assert reference_length(cells) == pytest.approx(expected)


def test_barn_score_in_the_rows_is_run_py_s_formula(tmp_path):
    suite = suite_from_barn(WORLDS[:1])
    rows = evaluate(Evaluation(("astar",), suite, config=EnvConfig(action="unicycle")))
    (row,) = rows
    reference = suite[0].extras[BARN_REFERENCE_KEY]
    assert row["barn_score"] == pytest.approx(
        barn_formula(row["success"], reference, row["time_s"])
    )
    assert row["success"] and 0 < row["barn_score"] <= 0.5
    # World 0 is a development world of navbench's split, and its rows say so (its seed, the
    # world's number, would call it a test map).
    assert row["seed_family"] == "development"


def test_from_barn_writes_a_suite_and_reads_plain_world_files(tmp_path, capsys):
    plain = tmp_path / "world_0.world"
    plain.write_bytes(gzip.decompress(WORLDS[0].read_bytes()))
    shutil.copy(DATA / "path_0.npy", tmp_path / "path_0.npy")
    out = tmp_path / "barn.json"
    assert main(["scenarios", "from-barn", str(plain), str(WORLDS[1]), "-o", str(out)]) == 0
    suite = load_suite(out)
    assert [s.id for s in suite] == ["barn-0", "barn-1"]
    assert suite[0].extras[BARN_REFERENCE_KEY] == pytest.approx(
        suite_from_barn(WORLDS[:1])[0].extras[BARN_REFERENCE_KEY]
    )


def _world(tmp_path, body: str, name: str = "world_7.world") -> Path:
    path = tmp_path / name
    path.write_text(f"<sdf version='1.6'><world name='default'>{body}</world></sdf>")
    return path


def _cylinder(name: str, pose: str) -> str:
    return (
        f"<model name='{name}'><static>1</static><pose frame=''>{pose}</pose><link name='link'>"
        "<collision name='collision'><geometry><cylinder><radius>0.075000</radius>"
        "<length>1</length></cylinder></geometry></collision></link></model>"
    )


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda d: _text(d, "not.world", "just text"), "not an SDF world file"),
        (lambda d: _text(d, "html.world", "<html></html>"), "its root is <html>"),
        (lambda d: _world(d, "<model name='ground_plane'/>"), "has no cylinder"),
        (lambda d: _world(d, _cylinder("unit_cylinder_1", "nan 0 0 0 0 0")), "not six finite"),
        (lambda d: _world(d, _cylinder("unit_cylinder_1", "-2.25 3.0 0 0 0 0")), "start"),
        (lambda d: _with_path(d, np.zeros((3, 3), dtype=np.int64)), "shape (K, 2)"),
        (lambda d: _with_path(d, np.zeros((3, 2), dtype=np.float64)), "integer cells"),
    ],
)
def test_bad_worlds_exit_2_naming_the_file_and_write_nothing(tmp_path, capsys, make, message):
    world = make(tmp_path)
    out = tmp_path / "out" / "barn.json"
    assert main(["scenarios", "from-barn", str(world), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.parent.exists()


def _text(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def _with_path(folder: Path, cells: np.ndarray) -> Path:
    world = _world(folder, _cylinder("unit_cylinder_1", "-0.075 0.075 0 0 0 0"))
    np.save(folder / "path_7.npy", cells)
    return world


def test_a_robot_radius_that_is_no_radius_is_refused():
    with pytest.raises(InputError, match="--robot-radius"):
        suite_from_barn(WORLDS[:1], robot_radius_m=0.0)


def test_the_split_is_fixed_disjoint_and_its_suites_are_the_shipped_worlds():
    from navbench.converters.barn import barn_family, barn_split, worlds_of_split

    parts = {name: set(barn_split(name)) for name in ("training", "development", "test")}
    assert [len(p) for p in parts.values()] == [150, 50, 50]
    assert set.union(*parts.values()) == set(range(250))
    assert parts["test"] & parts["development"] == set()
    assert barn_split("test")[:5] == (6, 9, 10, 13, 21)  # the permutation never moves
    # The shipped development suite holds world 0 exactly as from-barn converts it.
    development = load_suite(DATA / "barn-development.json")
    assert [s.id for s in development] == [f"barn-{n}" for n in barn_split("development")]
    assert development[0] == suite_from_barn(WORLDS[:1])[0]
    assert len(load_suite(DATA / "barn-test.json")) == 50
    for name in ("training", "development", "test"):
        suite = load_suite(DATA / f"barn-{name}.json")
        assert {barn_family(s) for s in suite} == {name}
        assert [s.id for s in suite] == [f"barn-{n}" for n in barn_split(name)]
    with pytest.raises(InputError, match="50 of 50 missing"):
        worlds_of_split(WORLDS, "test")
    with pytest.raises(InputError, match="a BARN split is one of"):
        barn_split("validation")
