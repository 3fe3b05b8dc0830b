"""The geodesic progress option: the distance field against the exact solver, and the reward."""

import math

import numpy as np
import pytest

from helpers import box_scenario
from navbench.env.config import EnvConfig, RewardWeights, resolve_config
from navbench.env.navigation import NavigationEnv
from navbench.env.world.geodesic import field_distance, goal_field
from navbench.errors import InputError
from navbench.planners.optimal import shortest_path
from navbench.scenarios import generate_suite

GEODESIC = EnvConfig(reward=RewardWeights(progress_distance="geodesic"))

# A cup open toward the start: the goal lies beyond its back wall.
CUP = [(200, 180, 200, 20), (200, 376, 200, 20), (400, 180, 20, 216)]


def field_of(scenario, cell=8.0):
    return goal_field(scenario, cell)


@pytest.mark.parametrize("cell", [4.0, 8.0])
def test_field_matches_the_exact_shortest_path_on_hard_maps(cell):
    for scenario in generate_suite("hard", 20, 500).scenarios:
        exact = shortest_path(scenario)
        # The exact length ends on the goal disc; the field measures to the goal point.
        estimate = field_distance(field_of(scenario, cell), cell, *scenario.start)
        estimate -= scenario.goal_radius
        assert exact.lower_bound - cell <= estimate <= 1.05 * exact.length, scenario.id


def test_field_is_blocked_inside_obstacles_and_zero_at_the_goal():
    scenario = box_scenario(obstacles=CUP)
    field = field_of(scenario)
    assert field_distance(field, 8.0, 410.0, 288.0) == math.inf  # inside the back wall
    assert field_distance(field, 8.0, *scenario.goal) <= 8.0  # within a cell
    # Around the cup, not through it: from inside, the way out and around is much longer.
    inside = field_distance(field, 8.0, 380.0, 288.0)
    assert inside > 1.5 * math.dist((380.0, 288.0), scenario.goal)


def test_driving_into_a_dead_end_earns_progress_only_in_a_straight_line():
    scenario = box_scenario(obstacles=CUP, start=(300.0, 288.0))
    progress = {}
    for metric, config in (("euclidean", EnvConfig()), ("geodesic", GEODESIC)):
        env = NavigationEnv(config=config)
        env.reset(options={"scenario": scenario})
        _, _, _, _, info = env.step(0)  # forward, deeper into the cup
        progress[metric] = info["reward_terms"]["progress"]
    assert progress["euclidean"] == pytest.approx(0.25 * 6)
    # The way out runs back past the cup's rim, at about 45 degrees to the step: a loss.
    assert -0.25 * 6 <= progress["geodesic"] < -0.25 * 6 * 0.6


def test_geodesic_progress_telescopes_and_leaves_the_observation_alone():
    scenario = generate_suite("hard", 1, 77).scenarios[0]
    plain, geodesic = NavigationEnv(), NavigationEnv(config=GEODESIC)
    obs_a, _ = plain.reset(options={"scenario": scenario})
    obs_b, _ = geodesic.reset(options={"scenario": scenario})
    field = field_of(scenario)
    before = field_distance(field, 8.0, *scenario.start)
    total = 0.0
    rng = np.random.default_rng(0)
    for _ in range(150):
        action = int(rng.choice(3, p=[0.6, 0.2, 0.2]))
        obs_a, _, done, truncated, _ = plain.step(action)
        obs_b, _, done_b, _, info = geodesic.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert done == done_b
        total += info["reward_terms"]["progress"]
        if done or truncated:
            break
    after = field_distance(field, 8.0, *geodesic.unwrapped.pose[:2])
    assert total == pytest.approx(0.25 * (before - after))


def test_bad_geodesic_settings_are_refused_by_name():
    with pytest.raises(InputError, match="progress_distance"):
        resolve_config({"reward": {"progress_distance": "manhattan"}})
    with pytest.raises(InputError, match="geodesic_cell"):
        RewardWeights(geodesic_cell=0.0)


def test_geodesic_heading_pays_for_turning_toward_the_shortest_path():
    # A wall straight ahead with a gap below: the shortest path leaves down and to the right
    # (+y), so a left turn (+angle) turns toward it and a right turn away.
    scenario = box_scenario(obstacles=[(200, 60, 40, 300)], start=(100.0, 288.0))
    weights = RewardWeights(progress_distance="geodesic", geodesic_heading=1.0, alignment=0.0)
    env = NavigationEnv(config=EnvConfig(reward=weights))
    env.reset(options={"scenario": scenario})
    terms = [env.step(action)[4]["reward_terms"]["alignment"] for action in (1, 1, 2, 2)]
    assert terms[0] > 0.01 and terms[1] > 0.01
    assert terms[2] < -0.01 and terms[3] < -0.01
    assert sum(terms) == pytest.approx(0.0, abs=1e-9)  # potential-based: back where it began
    plain = NavigationEnv(
        config=EnvConfig(reward=RewardWeights(alignment=0.0, geodesic_heading=1.0))
    )
    plain.reset(options={"scenario": scenario})
    assert plain.step(1)[4]["reward_terms"]["alignment"] == 0.0  # off unless geodesic
