"""MovingAI maps as suites: blocked cells merged into rectangles, solvable problems kept with
their exact optima, and the environment's near sets on maps of hundreds of rectangles."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from navbench.cli import main
from navbench.controllers.tracker import PathTracker
from navbench.converters.movingai import blocked_rectangles, load_map, suite_from_movingai
from navbench.env.config import EnvConfig
from navbench.env.layout import OBS_RAYS
from navbench.env.robot.dynamics import RobotBatch
from navbench.env.robot.outcome import COLLISION, GOAL
from navbench.env.world.culling import CULL_ABOVE
from navbench.errors import InputError
from navbench.geometry import clearance, disc_travel, ray_distance
from navbench.planners.optimal import shortest_path
from navbench.scenarios import load_suite

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"


@settings(max_examples=200, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 12), st.integers(1, 12))))
def test_rectangles_cover_exactly_the_blocked_cells_without_overlap(passable):
    count = np.zeros(passable.shape, dtype=int)
    for col, row, width, height in blocked_rectangles(passable):
        assert width > 0 and height > 0
        count[row : row + height, col : col + width] += 1
    assert np.array_equal(count, (~passable).astype(int))


def test_merging_makes_far_fewer_rectangles_than_blocked_cells():
    for name, fewer in (("arena", 5), ("maze-32-32-2", 5), ("room-32-32-4", 2)):
        grid = load_map(DATA / f"{name}.map")
        assert len(blocked_rectangles(grid)) < (~grid).sum() / fewer
    # A blocked row is one rectangle, a blocked block one rectangle.
    solid = np.ones((4, 6), dtype=bool)
    solid[1:3, 1:5] = False
    assert blocked_rectangles(solid) == [(1, 1, 4, 2)]


def test_from_movingai_keeps_solvable_problems_with_their_exact_optimum(tmp_path, capsys):
    out = tmp_path / "room.json"
    argv = ["scenarios", "from-movingai", str(DATA / "room-32-32-4.map")]
    scen = str(DATA / "room-32-32-4-even-10.scen")
    assert (
        main([*argv, scen, "--cell", "32", "--count", "5", "--buckets", "0-999", "-o", str(out)])
        == 0
    )
    assert "wrote 5 solvable scenarios" in capsys.readouterr().out
    suite = load_suite(out)
    assert [s.extras["movingai_problem"] for s in suite] == [0, 1, 2, 3, 4]  # file order
    first = suite[0]
    assert (first.arena_width, first.arena_height) == (1024.0, 1024.0)
    assert suite.extras["source"]["cell_px"] == 32.0
    problem = (DATA / "room-32-32-4-even-10.scen").read_text().splitlines()[1].split("\t")
    assert first.start == ((int(problem[4]) + 0.5) * 32, (int(problem[5]) + 0.5) * 32)
    for scenario in suite:
        optimum = shortest_path(scenario)
        assert optimum.feasible
        assert scenario.extras["optimal_length"] == pytest.approx(optimum.length)


def test_the_first_problems_are_taken_across_the_buckets_and_trivial_ones_dropped():
    from navbench.converters.movingai import load_scen, spread_order

    # Every prefix spans the buckets: 4 of 8 buckets reach the first and the last half.
    assert spread_order([0, 0, 1, 1, 2, 2, 3, 3]) == [0, 4, 2, 6, 1, 5, 3, 7]
    scen = DATA / "room-32-32-4-even-10.scen"
    buckets = [p.bucket for p in load_scen(scen)]
    suite, _ = suite_from_movingai(DATA / "room-32-32-4.map", scen, count=6)
    taken = [buckets[s.extras["movingai_problem"]] for s in suite]
    assert len(set(taken)) == 6 and max(taken) >= 0.75 * max(buckets)
    assert "across its buckets" in suite.extras["source"]["problems"]
    # At a cell of 2 px the shortest problems start inside the 18 px goal disc: dropped, counted.
    tiny, _ = suite_from_movingai(
        DATA / "room-32-32-4.map", scen, cell=8.0, count=5, robot_radius=2.0, buckets=(0, 1)
    )
    assert tiny.extras["source"]["dropped_start_in_goal"] > 0
    assert all(math.dist(s.start, s.goal) > s.goal_radius for s in tiny)
    with pytest.raises(InputError, match="no problem lies in the buckets 900 to 901"):
        suite_from_movingai(DATA / "room-32-32-4.map", scen, count=5, buckets=(900, 901))


def test_without_a_scen_file_pairs_are_drawn_from_the_seed_and_a_tiny_cell_is_refused(tmp_path):
    drawn = [suite_from_movingai(DATA / "maze-32-32-2.map", count=3, seed=7)[0] for _ in range(2)]
    assert drawn[0] == drawn[1]
    assert len(drawn[0]) == 3
    # 8 px corridors are narrower than the robot: nothing is solvable, and the message says why.
    with pytest.raises(InputError, match="use a larger --cell"):
        suite_from_movingai(DATA / "maze-32-32-2.map", count=3, cell=8.0)


def test_from_movingai_refuses_bad_input_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "flat.map").write_text("type octile\nheight 0\nwidth 4\nmap\n")
    out = tmp_path / "x.json"
    for args in (
        [str(tmp_path / "flat.map")],
        [str(DATA / "arena.map"), "--cell", "0"],
        [str(tmp_path / "missing.map")],
    ):
        assert main(["scenarios", "from-movingai", *args, "-o", str(out)]) == 2
        assert "navbench: error:" in capsys.readouterr().err
    assert not out.exists()


def test_a_problem_file_without_problems_is_bad_input_not_a_failed_check(tmp_path, capsys):
    empty = tmp_path / "none.scen"
    empty.write_text("version 1\n")
    assert main(["scenarios", "check-movingai", str(empty), "--map", str(DATA / "arena.map")]) == 2
    assert "none.scen: the problem file holds no problems" in capsys.readouterr().err
    assert (
        main(["scenarios", "check-movingai", str(DATA / "arena.map.scen")]) == 0
    )  # a real file still passes


def test_near_sets_give_the_same_rays_collisions_and_clearance_as_every_rectangle():
    suite, _ = suite_from_movingai(DATA / "room-32-32-4.map", count=1, seed=3)
    scenario = suite[0]
    boxes = np.ascontiguousarray(scenario.boxes)
    assert boxes.shape[0] > CULL_ABOVE
    config = EnvConfig(max_steps=100_000)
    robots = RobotBatch(1, config)
    robots.load(0, scenario)
    width, height = scenario.arena
    # Follow the shortest path with a random action now and then, across many near sets.
    tracker = PathTracker(shortest_path(scenario).path, scenario, config)
    rng = np.random.default_rng(0)
    rebuilt, goals = set(), 0
    for _ in range(1500):
        action = tracker.act(tuple(robots.state.pose[0])) if rng.random() < 0.9 else rng.integers(3)
        x, y, heading = robots.state.pose[0]
        dx, dy = np.cos(heading), np.sin(heading)
        free = disc_travel(x, y, dx, dy, 12.0, boxes, len(boxes), width, height)
        robots.step(np.array([action]))
        rebuilt.add(tuple(robots.world.anchor[0]))
        assert robots.world.n_boxes[0] < len(boxes)
        if action == 0:
            assert (robots.result.outcome[0] == COLLISION) == (free <= config.forward_step)
        x, y, heading = robots.state.pose[0]
        for k in range(config.n_rays):
            angle = heading + k * 2 * np.pi / config.n_rays
            expected = ray_distance(
                x, y, np.cos(angle), np.sin(angle), boxes, len(boxes), width, height, 240.0
            )
            assert robots.sensing.obs[0, OBS_RAYS + k] == np.float32(min(expected / 240.0, 1.0))
        assert robots.state.clearance[0] == clearance(x, y, 12.0, boxes, len(boxes), width, height)
        if robots.result.terminated[0]:
            goals += robots.result.outcome[0] == GOAL
            robots.load(0, scenario)
            tracker = PathTracker(shortest_path(scenario).path, scenario, config)
    assert len(rebuilt) > 10  # the near set moved with the robot
    assert goals > 0


def test_example_suites_are_the_converter_output():
    for name in ("room-32-32-4", "maze-32-32-2"):
        path = Path(__file__).resolve().parents[1] / "examples" / "suites" / f"{name}.json"
        scen = DATA / f"{name}-even-10.scen"
        made, _ = suite_from_movingai(DATA / f"{name}.map", scen, count=8, buckets=(0, 999))
        assert [s.content_hash for s in made] == [s.content_hash for s in load_suite(path)]
