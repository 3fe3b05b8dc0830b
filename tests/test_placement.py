"""The pedestrians' placement compiled (navbench.env.world.placement) against the draws in
Python that it replaced: the same starts and goals, to the bit, on every layout, with and
without the reachable goal's test, and the same refusal of a map too full."""

import math

import numpy as np
import pytest

from navbench.env.config import EnvConfig
from navbench.env.navigation import new_scenario
from navbench.env.sensing.noise import PEDESTRIANS, noise_streams
from navbench.env.world.walking import PLACE_ATTEMPTS, PLACE_GAP, Ways, place
from navbench.errors import InputError
from navbench.geometry import disc_clearance
from navbench.scenarios import get_profile, with_task

FREE_GOAL_DRAWS = 16


# The reference: navbench's placement before it was compiled (commit d2c09d5), in Python.
def reference_place(scenario, config, reachable=None):
    (rng,) = noise_streams(scenario, 1, tag=PEDESTRIANS)
    radius = config.pedestrian_radius_px
    stride = config.pedestrian_speed * config.dt / config.metres_per_px
    keep_off = scenario.robot_radius + 2 * radius + 2 * stride
    starts, goals = [], []
    draw = {"circle": _circle, "square": _square, "free": _free}[config.pedestrian_layout]
    for _ in range(config.pedestrians):
        for _attempt in range(PLACE_ATTEMPTS):
            start, goal = draw(rng, scenario, radius)
            if (
                _clear(scenario, start, radius, PLACE_GAP)
                and _clear(scenario, goal, radius, radius)
                and math.dist(start, scenario.start) >= keep_off
                and all(math.dist(start, s) >= 2 * radius + PLACE_GAP for s in starts)
                and (reachable is None or reachable(start, goal))
            ):
                starts.append(start)
                goals.append(goal)
                break
        else:
            raise InputError(f"only {len(starts)} fit")
    return starts, goals


def _circle(rng, scenario, radius):
    width, height = scenario.arena
    ring = 0.5 * min(width, height) - 2 * radius
    angle = rng.uniform(0, 2 * math.pi)
    jitter = rng.uniform(-radius, radius, 4)
    cx, cy = width / 2, height / 2
    start = (cx + ring * math.cos(angle) + jitter[0], cy + ring * math.sin(angle) + jitter[1])
    goal = (cx - ring * math.cos(angle) + jitter[2], cy - ring * math.sin(angle) + jitter[3])
    return start, goal


def _square(rng, scenario, radius):
    width, height = scenario.arena
    side = 1 if rng.random() < 0.5 else -1
    quarter = width / 4
    x0 = rng.uniform(0, quarter)
    x1 = rng.uniform(0, quarter)
    y0, y1 = rng.uniform(radius, height - radius, 2)
    start = (x0 if side > 0 else width - x0, y0)
    goal = (width - x1 if side > 0 else x1, y1)
    return start, goal


def _free(rng, scenario, radius):
    width, height = scenario.arena
    apart = math.hypot(width, height) / 3
    low, high = (radius, radius), (width - radius, height - radius)
    start = tuple(rng.uniform(low, high).tolist())
    goals = rng.uniform(low, high, (FREE_GOAL_DRAWS, 2))
    far = np.flatnonzero(np.hypot(*(goals - start).T) >= apart)
    goal = tuple(goals[far[0]].tolist()) if len(far) else start
    return start, goal


def _clear(scenario, point, radius, gap):
    return disc_clearance(point, radius, scenario.boxes, scenario.arena) > gap


def _scenarios(difficulty, count, seed=0):
    profile = with_task(get_profile(difficulty), "random")
    rng = np.random.default_rng(seed)
    return [new_scenario(profile, EnvConfig(), rng) for _ in range(count)]


@pytest.mark.parametrize(
    ("difficulty", "layout", "count"),
    [("open", "circle", 10), ("open", "square", 20), ("hard", "free", 10), ("medium", "free", 20),
     ("hard", "circle", 5), ("hard", "square", 5)],
)  # fmt: skip
def test_the_compiled_placement_draws_what_python_drew(difficulty, layout, count):
    config = EnvConfig(pedestrians=count, pedestrian_layout=layout)
    for scenario in _scenarios(difficulty, 25):
        try:
            expected = reference_place(scenario, config)
        except InputError:
            with pytest.raises(InputError, match=f"pedestrians={count}: only"):
                place(scenario, config)
            continue
        assert place(scenario, config) == expected


def test_with_the_reachable_goals_test_the_same_pairs_and_the_same_fields():
    config = EnvConfig(pedestrians=10)
    asked = {"compiled": 0, "python": 0}
    for scenario in _scenarios("hard", 15, seed=3):
        ways = Ways(scenario, config)

        def reachable(start, goal, who="python", ways=ways):
            asked[who] += 1
            return ways._reachable(start, goal)

        expected = reference_place(scenario, config, reachable)
        got = place(scenario, config, lambda s, g: reachable(s, g, "compiled"))
        assert got == expected
        assert np.array_equal(ways.ends, np.array(expected).transpose(1, 0, 2))
    # The goal's test is asked of the same attempts, and some goals fail it on these maps.
    assert asked["compiled"] == asked["python"] > 15 * 10


def test_a_map_too_full_is_refused_as_before():
    config = EnvConfig(pedestrians=20, pedestrian_radius=0.6)
    for scenario in _scenarios("hard", 3, seed=9):
        with pytest.raises(InputError, match="only") as python:
            reference_place(scenario, config)
        placed = str(python.value).split()[1]  # as many placed before the attempts ran out
        with pytest.raises(InputError, match=f"pedestrians=20: only {placed} of .* fit in"):
            place(scenario, config)


def test_distances_near_their_threshold_are_decided_as_python_decides(monkeypatch):
    """With a band this wide, most attempts' distances are handed back to math.dist."""
    from navbench.env.world import placement

    monkeypatch.setattr(placement, "UNSURE_BAND", 0.3)
    config = EnvConfig(pedestrians=12, pedestrian_layout="circle")
    for scenario in _scenarios("open", 10, seed=4):
        assert place(scenario, config) == reference_place(scenario, config)
    config = EnvConfig(pedestrians=10)
    for scenario in _scenarios("hard", 10, seed=5):
        assert place(scenario, config) == reference_place(scenario, config)
