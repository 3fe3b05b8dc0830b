"""The unicycle robot: arcs swept exactly, acceleration limits, its observation and spaces."""

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import navbench
from navbench.arcs import arc_end, arc_travel
from navbench.env.batched import BatchedNavigationEnv
from navbench.env.config import EnvConfig
from navbench.env.layout import UNI_RAYS, UNI_SPEED, UNI_TURN_RATE
from navbench.env.navigation import NavigationEnv
from navbench.env.sensing.observation import ray_angles
from navbench.errors import InputError
from navbench.geometry import clearance
from navbench.scenarios import Scenario, generate_suite

UNICYCLE = EnvConfig(action="unicycle")


def _reference_contact(ox, oy, heading, kappa, length, radius, boxes, width, height, n=4000):
    """The first arc length at which the disc overlaps something, by sub-stepping the arc
    written about its centre of rotation (another formula than the module's)."""
    s = np.linspace(0.0, length, n + 1)[1:]
    if kappa == 0.0:
        x = ox + s * math.cos(heading)
        y = oy + s * math.sin(heading)
    else:
        x = ox + (np.sin(heading + kappa * s) - math.sin(heading)) / kappa
        y = oy - (np.cos(heading + kappa * s) - math.cos(heading)) / kappa
    gap = np.minimum.reduce([x, y, width - x, height - y])
    for x0, y0, x1, y1 in boxes:
        gx = np.maximum.reduce([x0 - x, np.zeros_like(x), x - x1])
        gy = np.maximum.reduce([y0 - y, np.zeros_like(y), y - y1])
        gap = np.minimum(gap, np.hypot(gx, gy))
    hit = np.flatnonzero(gap < radius)
    return (s[hit[0]] if hit.size else math.inf), length / n


def test_the_arc_time_of_impact_agrees_with_a_sub_stepped_reference():
    rng = np.random.default_rng(7)
    width, height = 200.0, 150.0
    checked = hits = 0
    for _ in range(400):
        k = int(rng.integers(1, 6))
        corner = rng.uniform(0, [width, height], (k, 2))
        boxes = np.column_stack([corner, corner + rng.uniform(5, 50, (k, 2))])
        radius = float(rng.uniform(3, 15))
        ox, oy = rng.uniform(radius, [width - radius, height - radius])
        if clearance(ox, oy, radius, boxes, k, width, height) <= 0:
            continue
        heading = float(rng.uniform(-math.pi, math.pi))
        # Straight, gentle, tight and nearly straight arcs, up to several turns long.
        kappa = float(
            [0.0, rng.normal(0, 0.05), rng.normal(0, 1), 10 ** rng.uniform(-9, -3)][checked % 4]
        )
        length = float(rng.uniform(0, 300))
        got = arc_travel(
            ox, oy, math.cos(heading), math.sin(heading), kappa, length, radius, boxes, k,
            width, height,
        )  # fmt: skip
        ref, step = _reference_contact(ox, oy, heading, kappa, length, radius, boxes, width, height)
        checked += 1
        if math.isinf(ref):
            # No overlap anywhere: at most a touch the sampling missed.
            if not math.isinf(got):
                x, y, _, _ = arc_end(ox, oy, math.cos(heading), math.sin(heading), kappa, got)
                assert abs(clearance(x, y, radius, boxes, k, width, height)) < 1e-6
            continue
        hits += 1
        assert ref - step - 1e-7 <= got <= ref + 1e-9, (kappa, length, got, ref)
        # Where it stops, the disc touches and does not overlap.
        x, y, _, _ = arc_end(ox, oy, math.cos(heading), math.sin(heading), kappa, got)
        assert clearance(x, y, radius, boxes, k, width, height) == pytest.approx(0.0, abs=1e-6)
    assert checked > 300 and hits > 100


def test_a_zero_turn_arc_is_the_straight_step_to_the_bit():
    # 0.24 m/s for 0.25 s at 1 cm/px is the primitives' 6 px, granted at once.
    fast = dataclasses.replace(UNICYCLE, v_max=0.24, a_max=10.0)
    suite = generate_suite("hard", 3, 11)
    for scenario in suite.scenarios:
        primitives, unicycle = NavigationEnv(), NavigationEnv(config=fast)
        primitives.reset(options={"scenario": scenario})
        unicycle.reset(options={"scenario": scenario})
        for _ in range(30):
            _, _, done_p, _, _ = primitives.step(0)
            _, _, done_u, _, _ = unicycle.step([1.0, 0.0])
            assert primitives.pose == unicycle.pose
            assert done_p == done_u
            if done_p:
                break


def _random_episode(config, scenario, seed, steps=250):
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": scenario})
    rng = np.random.default_rng(seed)
    # Commands held for a few steps, so the robot builds speed and turns for real.
    command = rng.uniform(-1, 1, 2)
    for step in range(steps):
        if step % 5 == 0:
            command = rng.uniform(-1, 1, 2)
        before = env.velocity
        obs, _, terminated, truncated, info = env.step(command)
        yield env, before, obs, info
        if terminated or truncated:
            return


def test_the_robot_never_overlaps_and_the_acceleration_limits_hold_at_every_step():
    # A quick, twitchy robot at a long period, so arcs are long and tight.
    config = dataclasses.replace(
        UNICYCLE, v_min=-0.3, v_max=0.9, omega_max=4.0, a_max=1.5, alpha_max=6.0, dt=0.5
    )
    scale, dt = config.metres_per_px, config.dt
    collisions = 0
    for k, scenario in enumerate(generate_suite("hard", 8, 21).scenarios):
        for env, (v0, w0), obs, info in _random_episode(config, scenario, k):
            v, w = env.velocity
            if info["outcome"] != "collision":  # a crash stops the robot dead
                assert abs(v - v0) * scale <= config.a_max * dt + 1e-9
                assert abs(w - w0) <= config.alpha_max * dt + 1e-9
            assert config.v_min - 1e-12 <= v * scale <= config.v_max + 1e-12
            assert abs(w) <= config.omega_max + 1e-12
            x, y, _ = env.pose
            room = clearance(x, y, scenario.robot_radius, scenario.boxes,
                             len(scenario.boxes), *scenario.arena)  # fmt: skip
            assert room >= 0.0
            assert info["clearance"] == pytest.approx(room)
            # The observation carries the velocity the base granted.
            assert obs[UNI_SPEED] == pytest.approx(v * scale / config.v_max, abs=1e-6)
            assert obs[UNI_TURN_RATE] == pytest.approx(w / config.omega_max, abs=1e-6)
            if info["outcome"] == "collision":
                collisions += 1
                assert room < 1e-5 and env.velocity == (0.0, 0.0)
    assert collisions >= 3  # the random commands do crash, and stop at the contact


def test_moving_obstacles_never_overlap_a_turning_robot():
    config = dataclasses.replace(
        UNICYCLE, v_max=0.6, omega_max=3.0, moving_obstacles=6, obstacle_speed=5.0
    )
    contacts = 0
    for k, scenario in enumerate(generate_suite("hard", 10, 31).scenarios):
        for env, _, _, info in _random_episode(config, scenario, k):
            x, y, _ = env.pose
            for x0, y0, x1, y1 in env.moving_obstacles:
                gap = math.hypot(max(x0 - x, 0, x - x1), max(y0 - y, 0, y - y1))
                assert gap - scenario.robot_radius >= -1e-9
            if info["outcome"] == "collision" and info["clearance"] < 1e-5:
                contacts += 1
    assert contacts >= 1


def test_single_and_batched_unicycles_are_bit_identical():
    config = dataclasses.replace(
        UNICYCLE, moving_obstacles=2, ray_noise=1.0, motion_noise_step=0.3, motion_noise_turn=0.02
    )
    scenarios = generate_suite("hard", 4, 41).scenarios
    batch = BatchedNavigationEnv(4, config=config)
    obs_b, _ = batch.reset(options={"scenarios": list(scenarios)})
    singles = [NavigationEnv(config=config) for _ in scenarios]
    obs_s = [env.reset(options={"scenario": s})[0] for env, s in zip(singles, scenarios)]
    assert np.array_equal(obs_b, np.stack(obs_s))
    rng = np.random.default_rng(3)
    for _ in range(60):
        actions = rng.uniform(-1.2, 1.2, (4, 2))
        obs_b, rewards, *_ = batch.step(actions)
        for i, env in enumerate(singles):
            obs, reward, term, trunc, _ = env.step(actions[i])
            if term or trunc:
                env.reset(options={"scenario": batch.scenarios[i]})
                continue
            assert np.array_equal(obs, obs_b[i]) and reward == rewards[i]


def test_make_vec_builds_the_batched_unicycle():
    envs = gym.make_vec(
        navbench.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point",
        config={"action": "unicycle"},
    )  # fmt: skip
    assert envs.single_action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    obs, _ = envs.reset(seed=5)
    assert obs.shape == (3, UNI_RAYS + 24)
    obs, *_ = envs.step(np.ones((3, 2)))
    assert (obs[:, UNI_SPEED] > 0).all()


def test_commands_out_of_range_are_clipped_and_nan_is_refused():
    scenario = generate_suite("hard", 1, 51).scenarios[0]
    a, b = NavigationEnv(config=UNICYCLE), NavigationEnv(config=UNICYCLE)
    a.reset(options={"scenario": scenario})
    b.reset(options={"scenario": scenario})
    for _ in range(5):
        assert np.array_equal(a.step([1.0, -1.0])[0], b.step([7.0, -3.0])[0])
    with pytest.raises(InputError, match="NaN"):
        a.step([math.nan, 0.0])
    with pytest.raises(InputError, match="two numbers"):
        a.step([1.0, 0.0, 0.0])
    batch = BatchedNavigationEnv(2, config=UNICYCLE)
    batch.reset(seed=0)
    with pytest.raises(InputError, match="NaN"):
        batch.step(np.array([[0.0, 0.0], [math.nan, 0.0]]))


def test_the_observation_has_no_absolute_position():
    # Two robots at the same offset from their goals, in different places, see the same.
    open_map = dict(obstacles=(), arena_width=400.0, arena_height=300.0)
    first = Scenario("a", (60.0, 60.0), (160.0, 110.0), **open_map)
    second = Scenario("b", (200.0, 150.0), (300.0, 200.0), **open_map)
    config = dataclasses.replace(UNICYCLE, ray_range=30.0)
    seen = [NavigationEnv(config=config).reset(options={"scenario": s})[0] for s in (first, second)]
    assert np.array_equal(seen[0], seen[1])


def test_a_lidar_spans_its_field_of_view():
    assert np.allclose(ray_angles(24), 2 * math.pi * np.arange(24) / 24)
    narrow = ray_angles(5, math.radians(270))
    assert narrow[0] == pytest.approx(-math.radians(135)) and narrow[-1] == pytest.approx(
        math.radians(135)
    )
    assert narrow[2] == 0.0
    # A half-turn lidar facing along an open arena sees the side walls, and none behind.
    scenario = Scenario("open", (100.0, 100.0), (300.0, 100.0), (), arena_width=400.0,
                        arena_height=200.0)  # fmt: skip
    env = NavigationEnv(config={"lidar_fov": math.pi, "n_rays": 3, "ray_range": 400.0})
    env.reset(options={"scenario": scenario})
    assert env.rays == pytest.approx([100.0, 300.0, 100.0])


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        ({"v_max": 0.0}, "v_max"),
        ({"omega_max": -1.0}, "omega_max"),
        ({"a_max": math.nan}, "a_max"),
        ({"alpha_max": math.inf}, "alpha_max"),
        ({"v_min": 0.5, "v_max": 0.2}, "v_min"),
        ({"dt": 0.0}, "dt"),
        ({"dt": 1.5}, "dt"),
        ({"metres_per_px": 0.0}, "metres_per_px"),
        ({"n_rays": 0}, "n_rays"),
        ({"lidar_fov": 0.0}, "lidar_fov"),
        ({"lidar_fov": 7.0}, "lidar_fov"),
        ({"action": "tank"}, "action"),
    ],
)
def test_impossible_robots_are_refused_by_name(settings, field):
    with pytest.raises(InputError, match=field):
        EnvConfig(**settings)


def test_a_square_moving_into_a_turning_robot_is_met_where_a_sub_stepped_reference_meets_it():
    from navbench.env.robot.unicycle import _mover_contact

    rng = np.random.default_rng(11)
    met = 0
    for _ in range(800):
        half, radius = float(rng.uniform(5, 15)), float(rng.uniform(5, 15))
        centre = rng.uniform(-60, 60, 2)
        if max(abs(centre[0]) - half, 0) ** 2 + max(abs(centre[1]) - half, 0) ** 2 <= radius**2:
            continue  # it starts in contact
        heading = float(rng.uniform(-math.pi, math.pi))
        kappa, length = float(rng.normal(0, 0.1)), float(rng.uniform(0, 40))
        speed = rng.uniform(-30, 30, 2)
        seg = np.zeros((1, 5))
        seg[0, 1:3], seg[0, 3:5] = centre, speed
        mx, my = math.cos(heading), math.sin(heading)
        got, _ = _mover_contact(0.0, 0.0, mx, my, kappa, length, radius, half, seg, 1)
        times = np.linspace(0, 1, 2001)[1:]
        first = math.inf
        for s in times:
            x, y, _, _ = arc_end(0.0, 0.0, mx, my, kappa, length * s)
            cx, cy = centre + speed * s
            gap = math.hypot(max(abs(x - cx) - half, 0), max(abs(y - cy) - half, 0))
            if gap < radius:
                first = s
                break
        if math.isinf(first):
            assert math.isinf(got) or got > 1 - 1e-3
            continue
        met += 1
        # Never past the contact; at most one reference step short of it.
        assert first - 1 / 2000 - 1e-6 <= got <= first + 1e-9
    assert met > 50  # the square meets the robot in about a tenth of the draws


def test_a_crawl_with_a_turn_is_a_tiny_circle_tested_once_round():
    # Almost no speed and a full turn rate: a curvature of 1e12 per px, millions of turns in a
    # step. One revolution is tested (the rest repeats it), in no time.
    boxes = np.array([[50.0, 0.0, 60.0, 10.0]])
    free = arc_travel(20.0, 20.0, 1.0, 0.0, 1e12, 0.5, 12.0, boxes, 1, 100.0, 100.0)
    assert math.isinf(free)
    x, y, mx, my = arc_end(20.0, 20.0, 1.0, 0.0, 1e12, 0.5)
    assert math.hypot(x - 20.0, y - 20.0) <= 2e-12 and math.hypot(mx, my) == pytest.approx(1.0)
    # And the robot told to creep and turn does so, step after step.
    scenario = generate_suite("hard", 1, 61).scenarios[0]
    env = NavigationEnv(config=UNICYCLE)
    env.reset(options={"scenario": scenario})
    for _ in range(20):
        env.step([-1.0 + 1e-12, 1.0])
    assert env.velocity[0] < 1e-9 and env.velocity[1] > 0
