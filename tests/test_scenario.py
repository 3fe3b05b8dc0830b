"""Profiles, the generator, solvability, content hashes and suite files."""

import dataclasses
import hashlib
import itertools
import json
import math

import numpy as np
import pytest

from helpers import box_scenario
from navbench.env.config import EnvConfig
from navbench.errors import InputError
from navbench.scenarios import (
    PROFILES,
    Arena,
    Profile,
    Scenario,
    dumps_suite,
    generate_scenario,
    generate_suite,
    load_suite,
    save_suite,
)
from navbench.scenarios.solvability import proven_solvable


def test_profiles_hold_the_thesis_values():
    expected = {
        "warmup": (4, (36, 84), (60, 144), 44),
        "medium": (6, (42, 108), (72, 192), 48),
        "hard": (8, (48, 132), (84, 220), 56),
    }
    for name, (count, widths, heights, margin) in expected.items():
        p = PROFILES[name]
        assert (p.obstacle_count, p.width_range, p.height_range, p.min_margin) == (
            count,
            widths,
            heights,
            margin,
        )


def gap(a, b):
    """Least axis separation of two (x, y, w, h) rectangles (the generator's margin rule)."""
    ax, ay, aw, ah = a
    bx, by, bw, bh = b
    return max(bx - (ax + aw), ax - (bx + bw), by - (ay + ah), ay - (by + bh))


@pytest.mark.parametrize("difficulty", list(PROFILES))
def test_generated_maps_meet_their_profile_and_are_solvable(difficulty):
    profile = PROFILES[difficulty]
    suite = generate_suite(difficulty, 40, 123)
    for s in suite.scenarios:
        assert len(s.obstacles) == profile.obstacle_count
        for x, y, w, h in s.obstacles:
            assert profile.width_range[0] <= w <= profile.width_range[1]
            assert profile.height_range[0] <= h <= profile.height_range[1]
            assert min(x, y, 768 - x - w, 576 - y - h) >= profile.min_margin
            assert all(float(v).is_integer() for v in (x, y, w, h))
        for a, b in itertools.combinations(s.obstacles, 2):
            assert gap(a, b) >= profile.min_margin
        assert s.start == (22.0, 288.0) and s.goal == (740.0, 288.0)
        assert proven_solvable(s.boxes, s.arena, 12, s.start, s.goal, 18)


def test_generation_is_deterministic_per_seed():
    assert generate_scenario("hard", 9) == generate_scenario("hard", 9)
    assert generate_scenario("hard", 9).obstacles != generate_scenario("hard", 10).obstacles
    assert generate_scenario("hard", 9).id == "hard-9"


def test_start_goal_and_heading_bands_randomise_within_bounds():
    profile = dataclasses.replace(
        PROFILES["medium"], start_band=(5.0, 150.0), goal_band=(10.0, 150.0), heading_band=math.pi
    )
    scenarios = [generate_scenario(profile, s) for s in range(30)]
    starts = np.array([s.start for s in scenarios])
    goals = np.array([s.goal for s in scenarios])
    assert np.all(np.abs(starts[:, 0] - 22) <= 5) and np.all(np.abs(starts[:, 1] - 288) <= 150)
    assert np.all(np.abs(goals[:, 0] - 740) <= 10) and np.all(np.abs(goals[:, 1] - 288) <= 150)
    assert starts[:, 1].std() > 30 and goals[:, 1].std() > 30
    headings = np.array([s.start_heading for s in scenarios])
    assert np.all(np.abs(headings) <= math.pi) and headings.std() > 0.5


def test_custom_profile_from_a_mapping_refuses_unknown_keys():
    profile = Profile.from_dict(
        {
            "name": "sparse",
            "obstacle_count": 2,
            "width_range": [40, 60],
            "height_range": [40, 60],
            "min_margin": 30,
        }
    )
    assert len(generate_scenario(profile, 0).obstacles) == 2
    with pytest.raises(InputError, match="obstacle_cuont"):
        Profile.from_dict({"name": "x", "obstacle_cuont": 2})
    with pytest.raises(InputError, match="width_range"):
        Profile.from_dict(
            {
                "name": "x",
                "obstacle_count": 2,
                "width_range": "wide",
                "height_range": [1, 2],
                "min_margin": 1,
            }
        )


def test_an_arena_too_small_is_refused_naming_the_constraint():
    crowded = dataclasses.replace(PROFILES["hard"], obstacle_count=40)
    with pytest.raises(InputError, match="too small for obstacle_count 40"):
        generate_scenario(crowded, 0)
    with pytest.raises(InputError, match="too small for one"):
        generate_scenario("hard", 0, Arena(width=150, height=576))


def test_unmeetable_placement_stops_with_an_error_naming_the_margin():
    tight = dataclasses.replace(PROFILES["hard"], obstacle_count=14, max_restarts=20)
    with pytest.raises(InputError, match="min_margin 56.*max_restarts 20"):
        generate_scenario(tight, 0)


def test_non_positive_sizes_and_unknown_difficulties_are_refused():
    with pytest.raises(InputError, match="unknown difficulty 'extreme'"):
        generate_scenario("extreme", 0)
    with pytest.raises(InputError, match="robot_radius"):
        EnvConfig(robot_radius=0)
    with pytest.raises(InputError, match="arena_width"):
        EnvConfig(arena_width=-5)
    with pytest.raises(InputError, match="width_range"):
        dataclasses.replace(PROFILES["hard"], width_range=(0, 10))
    with pytest.raises(InputError, match="arena_height"):
        box_scenario(arena_height=0)


def test_bad_start_and_goal_are_refused():
    with pytest.raises(InputError, match="start .* outside the arena"):
        box_scenario(start=(5.0, 288.0))
    with pytest.raises(InputError, match="goal .* outside"):
        box_scenario(goal=(800.0, 288.0))
    with pytest.raises(InputError, match=r"obstacles\[0\].*covers the robot at start"):
        box_scenario(obstacles=[(90, 280, 40, 40)])
    with pytest.raises(InputError, match=r"obstacles\[1\].*covers the goal"):
        box_scenario(obstacles=[(300, 0, 10, 10), (690, 270, 30, 30)])
    with pytest.raises(InputError, match=r"obstacles\[0\].*outside the 768.0 x 576.0 arena"):
        box_scenario(obstacles=[(760, 10, 20, 20)])
    with pytest.raises(InputError, match=r"obstacles\[0\].*four finite numbers"):
        box_scenario(obstacles=[(1, 2, 3)])


def test_solvability_proof_sees_a_closed_wall_and_a_passable_gap():
    def wall_with_gap(width):
        top = (300.0, 0.0, 40.0, 288.0 - width / 2)
        bottom = (300.0, 288.0 + width / 2, 40.0, 288.0 - width / 2)
        return box_scenario(obstacles=[top, bottom])

    for gap_px, solvable in ((20.0, False), (23.9, False), (40.0, True), (60.0, True)):
        s = wall_with_gap(gap_px)
        assert proven_solvable(s.boxes, s.arena, 12, s.start, s.goal, 18) is solvable


def test_content_hash_is_stable_and_depends_only_on_the_problem():
    s = box_scenario(obstacles=[(200, 100, 50, 80)])
    # A literal: the hash must not change across runs, machines or Python versions. It is the
    # documented canonical JSON, hashed independently here.
    canonical = (
        '{"arena":[768.0,576.0],"goal":[700.0,288.0],"goal_radius":18.0,'
        '"obstacles":[[200.0,100.0,50.0,80.0]],"robot_radius":12.0,"start":[100.0,288.0],'
        '"start_heading":0.0}'
    )
    assert hashlib.sha256(canonical.encode()).hexdigest()[:16] == HAND_HASH
    assert s.content_hash == HAND_HASH
    assert dataclasses.replace(s, id="other", seed=4).content_hash == s.content_hash
    moved = box_scenario(obstacles=[(201, 100, 50, 80)])
    assert moved.content_hash != s.content_hash
    as_ints = Scenario(
        id="hand", start=(100, 288), goal=(700, 288), obstacles=((200, 100, 50, 80),)
    )
    assert as_ints.content_hash == s.content_hash


HAND_HASH = "ccac519653c9c1fe"


def test_suite_round_trips_exactly(tmp_path, hard_suite):
    path = save_suite(hard_suite, tmp_path / "suite.json")
    loaded = load_suite(path)
    assert loaded == hard_suite
    assert [s.content_hash for s in loaded] == [s.content_hash for s in hard_suite]
    assert dumps_suite(loaded) == path.read_text()
    data = json.loads(path.read_text())
    assert data["format"] == "navbench.scenarios/1" and data["name"] == "hard-seed123"
    assert data["arena"] == {"width": 768.0, "height": 576.0}
    assert data["scenarios"][0]["id"] == "hard-123" and data["scenarios"][0]["seed"] == 123


def test_suite_keeps_extra_keys_and_defaults_the_heading(tmp_path):
    text = json.dumps(
        {
            "format": "navbench.scenarios/1",
            "name": "x",
            "arena": {"width": 768, "height": 576},
            "robot_radius": 12,
            "goal_radius": 18,
            "note": "kept",
            "scenarios": [
                {
                    "id": "a",
                    "start": [22, 288],
                    "goal": [740, 288],
                    "obstacles": [[180, 120, 72, 180]],
                    "tag": [1, 2],
                }
            ],
        }
    )
    (tmp_path / "s.json").write_text(text)
    suite = load_suite(tmp_path / "s.json")
    assert suite.extras == {"note": "kept"}
    assert suite[0].extras == {"tag": [1, 2]} and suite[0].start_heading == 0.0
    save_suite(suite, tmp_path / "t.json")
    again = json.loads((tmp_path / "t.json").read_text())
    assert again["note"] == "kept" and again["scenarios"][0]["tag"] == [1, 2]


def write_suite(tmp_path, scenarios, **top):
    data = {
        "format": "navbench.scenarios/1",
        "name": "bad",
        "arena": {"width": 768, "height": 576},
        "robot_radius": 12,
        "goal_radius": 18,
        "scenarios": scenarios,
    }
    data.update(top)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


GOOD = {"id": "ok", "start": [22, 288], "goal": [740, 288], "obstacles": []}


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"id": "b", "start": [22, 288], "goal": [740, 288]}, "missing field 'obstacles'"),
        ({**GOOD, "id": "b", "start": "left"}, "start must be"),
        ({**GOOD, "id": "b", "obstacles": [[1, 2, "3", 4]]}, r"obstacles\[0\] must be a number"),
        ({**GOOD, "id": "b", "obstacles": [[1, 2, 3]]}, r"obstacles\[0\] must be \[x, y"),
        ({**GOOD, "id": "b", "seed": 1.5}, "seed must be an integer"),
        ({**GOOD, "id": "b", "start_heading": True}, "start_heading must be a number"),
        ({**GOOD, "id": "b", "goal": [740, 1000]}, "goal .* outside"),
    ],
)
def test_malformed_suites_name_the_scenario_index_and_field(tmp_path, entry, message):
    path = write_suite(tmp_path, [GOOD, entry])
    with pytest.raises(InputError, match=f"scenario 1 \\(b\\): {message}"):
        load_suite(path)


def test_non_finite_numbers_and_broken_files_are_refused(tmp_path):
    path = tmp_path / "nan.json"
    path.write_text(
        json.dumps(
            {
                "format": "navbench.scenarios/1",
                "name": "x",
                "arena": {"width": 768, "height": 576},
                "robot_radius": 12,
                "goal_radius": 18,
                "scenarios": [{**GOOD, "start": [22, "NaN"]}],
            }
        ).replace('"NaN"', "NaN")
    )
    with pytest.raises(InputError, match="non-finite number NaN"):
        load_suite(path)
    path.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        load_suite(path)
    with pytest.raises(InputError, match="no such suite file"):
        load_suite(tmp_path / "missing.json")
    with pytest.raises(InputError, match="missing field 'robot_radius'"):
        bad = write_suite(tmp_path, [GOOD])
        data = json.loads(bad.read_text())
        del data["robot_radius"]
        bad.write_text(json.dumps(data))
        load_suite(bad)
    with pytest.raises(InputError, match="robot_radius must be a positive"):
        load_suite(write_suite(tmp_path, [GOOD], robot_radius=-1))
    with pytest.raises(InputError, match="repeats the id"):
        load_suite(write_suite(tmp_path, [GOOD, GOOD]))


def test_save_is_atomic_and_leaves_no_temporary_files(tmp_path, hard_suite):
    target = tmp_path / "suite.json"
    target.write_text("old")
    save_suite(hard_suite, target)
    assert [p.name for p in tmp_path.iterdir()] == ["suite.json"]
    assert load_suite(target) == hard_suite


def test_random_task_draws_start_goal_and_heading_over_the_whole_arena():
    from navbench.planners.optimal import shortest_path

    suite = generate_suite("hard-random", 40, 4242)
    assert suite.name == "hard-random-seed4242" and suite.extras["difficulty"] == "hard-random"
    diagonal = math.hypot(768, 576)
    starts = np.array([s.start for s in suite])
    assert all(math.dist(s.start, s.goal) >= 0.4 * diagonal for s in suite)
    assert all(len(s.obstacles) == 8 for s in suite)
    # Spread over the arena and over headings, not in the thesis's bands.
    assert np.ptp(starts[:, 0]) > 400 and np.ptp(starts[:, 1]) > 300
    assert np.ptp([s.start_heading for s in suite]) > 5
    assert all(proven_solvable(s.boxes, s.arena, 12, s.start, s.goal, 18) for s in suite)
    assert all(shortest_path(s).feasible for s in suite)
    # The same seed gives the same map; the fixed task is untouched by the option.
    assert generate_scenario("hard-random", 4242) == suite[0]
    assert generate_scenario("hard", 123).start == (22.0, 288.0)


def test_the_task_option_reaches_generation_and_the_environment(tmp_path):
    import gymnasium as gym

    import navbench
    from navbench.cli import main

    out = tmp_path / "random.json"
    argv = ["scenarios", "generate", "--task", "random", "--count", "3", "--seed", "9"]
    assert main([*argv, "-o", str(out)]) == 0
    assert [s.id for s in load_suite(out)] == ["hard-random-9", "hard-random-10", "hard-random-11"]
    env = gym.make(navbench.ENV_ID, difficulty="medium", task="random")
    env.reset(seed=3)
    assert env.unwrapped.scenario.id.startswith("medium-random-")
    with pytest.raises(InputError, match="task must be 'fixed' or 'random'"):
        gym.make(navbench.ENV_ID, task="maze")
