"""Pedestrians who react: they never overlap the robot or a rectangle, the rays see them, the
invisible robot's motions are every method's, reactive motions are a function of the robot's
trajectory, ORCA's crowd reaches its goals, and bad settings are refused."""

import csv
import math

import numpy as np
import pytest

from helpers import box_scenario
from navbench.cli import main
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.env.world.crowd import Crowd
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.evaluation.social import SocialTrack, step_without_robot
from navbench.geometry import disc_clearance
from navbench.registry import MethodOptions, make_method
from navbench.scenarios import generate_scenario, generate_suite, get_profile

HARD = get_profile("hard")


def _env(**fields) -> NavigationEnv:
    return NavigationEnv(config={"pedestrians": 8, **fields})


def _actions(env: NavigationEnv, rng: np.random.Generator) -> object:
    if env.config.kind.continuous:
        return rng.uniform((0.0, -0.6), (1.0, 0.6))  # mostly forward: it gets among them
    return int(rng.choice(3, p=(0.6, 0.2, 0.2)))  # mostly forward: it gets among them


@pytest.mark.parametrize(
    "model, engine", [("orca", "auto"), ("social_force", "auto"), ("social_force", "compiled")]
)
@pytest.mark.parametrize("action", ["primitives", "unicycle"])
def test_a_pedestrian_never_overlaps_the_robot_or_a_rectangle(model, engine, action):
    # People who do not see the robot walk into it too: contacts from every side. The ORCA
    # crowd is compiled (auto); the social force model runs in either engine.
    env = _env(pedestrian_model=model, pedestrian_engine=engine, action=action, max_steps=150,
               pedestrians_see_robot=False)  # fmt: skip
    rng = np.random.default_rng(1)
    radius = env.pedestrian_radius
    steps = person_hits = 0
    closest = math.inf
    for seed in range(16):
        env.reset(seed=seed)
        scenario = env.scenario
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(_actions(env, rng))
            done = terminated or truncated
            steps += 1
            x, y, _ = env.pose
            for px, py in env.pedestrians:
                assert disc_clearance((px, py), radius, scenario.boxes, scenario.arena) >= -1e-6
                gap = math.hypot(px - x, py - y) - radius - scenario.robot_radius
                assert gap >= -1e-6
                closest = min(closest, gap)
            person_hits += info["collided_with"] == "pedestrian"
    assert steps > 300
    # The test is about contacts that happen, and end episodes.
    assert closest < 1e-3
    assert person_hits > 0


def test_the_rays_see_a_pedestrian_and_contact_is_a_collision_with_one():
    scenario = box_scenario([], start=(100.0, 288.0), goal=(700.0, 288.0))
    config = EnvConfig(pedestrians=1, pedestrians_see_robot=False, pedestrian_speed=0.0)
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": scenario})
    radius = env.pedestrian_radius
    # Stand it 60 px ahead of the robot (its model told, so that it stays), then read the
    # forward ray.
    env.crowd.moved_to(np.array([[160.0, 288.0]]))
    env._robots.movers.people[0, 0, :2] = (160.0, 288.0)
    env.step(1)
    env.step(2)  # turned back to heading 0
    # (ORCA keeps positions in float32 metres: a micrometre's rounding.)
    assert env.rays[0] == pytest.approx(60.0 - radius, abs=1e-4)
    outcomes = []
    for _ in range(20):
        _, _, terminated, _, info = env.step(0)
        outcomes.append(info["collided_with"])
        if terminated:
            break
    assert outcomes[-1] == "pedestrian"
    x, _, _ = env.pose
    assert 160.0 - x - radius - scenario.robot_radius == pytest.approx(0.0, abs=1e-5)


def _motions(config: EnvConfig, actions: list[int], seed: int) -> list[np.ndarray]:
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": generate_scenario(HARD, seed)})
    motions = [env.pedestrians]
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        motions.append(env.pedestrians)
        if terminated or truncated:
            break
    return motions


@pytest.mark.parametrize("model", ["orca", "social_force"])
def test_the_invisible_robot_meets_the_same_motions_whatever_it_does(model):
    config = EnvConfig(pedestrians=8, pedestrian_model=model, pedestrians_see_robot=False)
    rng = np.random.default_rng(0)
    turning = _motions(config, [1] * 120, 7)
    driving = _motions(config, rng.integers(0, 3, 120).tolist(), 7)
    common = min(len(turning), len(driving)) - 1  # the last step may stop at a contact
    assert common > 10
    for a, b in zip(turning[:common], driving[:common], strict=True):
        np.testing.assert_array_equal(a, b)


def test_reacting_pedestrians_move_as_the_robots_trajectory_has_them():
    config = EnvConfig(pedestrians=8)
    rng = np.random.default_rng(3)
    actions = rng.integers(0, 3, 120).tolist()
    first, again = _motions(config, actions, 11), _motions(config, actions, 11)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a, b)
    # And they do react: a robot that turns in place meets other motions.
    turning = _motions(config, [1] * 120, 11)
    assert any(not np.array_equal(a, b) for a, b in zip(first, turning, strict=False))


class _ToldRobot:
    """Stands in for a crowd's engine, keeping the robot velocity each step tells it."""

    def __init__(self, engine: object) -> None:
        self.engine, self.told = engine, []
        if hasattr(engine, "displace"):
            self.displace = lambda robot, velocity: self._tell(engine.displace, robot, velocity)
        else:
            self.step = lambda preferred, robot, velocity: self._tell(
                lambda r, v: engine.step(preferred, r, v), robot, velocity
            )

    def _tell(self, call, robot, velocity):
        self.told.append(np.array(velocity))
        return call(robot, velocity)

    def __getattr__(self, name):
        return getattr(self.engine, name)


@pytest.mark.parametrize(
    "model, engine",
    [("orca", "compiled"), ("orca", "pyrvo"), ("social_force", "compiled"),
     ("social_force", "pysocialforce")],
)  # fmt: skip
def test_the_crowd_is_told_the_robots_last_step_as_its_velocity(model, engine):
    # The robot's pose is a row the step writes in place: a crowd that kept a view of it as
    # the previous position was told, at every step, a robot standing still.
    env = NavigationEnv(
        difficulty="open",
        config={"pedestrians": 3, "pedestrian_model": model, "pedestrian_engine": engine,
                "pedestrian_layout": "circle"},
    )  # fmt: skip
    env.reset(seed=4)
    crowd = env._robots.crowds[0]
    spy = crowd.model = _ToldRobot(crowd.model)
    poses = [np.array(env.pose[:2])]
    for action in (0, 0, 1, 0, 0):
        env.step(action)
        poses.append(np.array(env.pose[:2]))
    steps = np.diff(poses, axis=0)
    assert np.abs(steps).max() > 0  # it moved
    # Each step tells the step before it: none before the first.
    np.testing.assert_array_equal(spy.told[0], 0.0)
    np.testing.assert_allclose(spy.told[1:], steps[:-1], atol=1e-12)


@pytest.mark.parametrize("layout", ["circle", "square"])
def test_an_orca_crowd_reaches_its_goals_in_an_empty_arena(layout):
    scenario = box_scenario([])
    config = EnvConfig(pedestrians=10, pedestrian_layout=layout, pedestrians_see_robot=False)
    crowd = Crowd(scenario, config)
    ways = crowd.ways
    robot = np.asarray(scenario.start)
    for _ in range(400):
        crowd.moved_to(crowd.positions + crowd.displacements(robot))
        if all(step is not None for step in ways.arrived):
            break
    assert all(step is not None for step in ways.arrived)
    # Each crossing took at least its straight line at full stride.
    for (start, goal), step in zip(ways.ends, ways.arrived, strict=True):
        assert step >= (math.dist(start, goal) - crowd.arrival) / crowd.stride - 1


def test_the_layouts_put_pedestrians_where_crowdnav_does():
    scenario = box_scenario([])
    width, height = scenario.arena
    circle = Crowd(scenario, EnvConfig(pedestrians=10, pedestrian_layout="circle"))
    centre = np.array([width / 2, height / 2])
    ring = 0.5 * min(width, height) - 2 * circle.radius
    for start, goal in circle.ways.ends:
        assert abs(np.linalg.norm(start - centre) - ring) <= 2 * circle.radius
        # The goal lies across the centre from the start.
        assert np.linalg.norm(start + goal - 2 * centre) <= 4 * circle.radius
    square = Crowd(scenario, EnvConfig(pedestrians=10, pedestrian_layout="square"))
    quarter = width / 4
    for (x0, _), (x1, _) in square.ways.ends:
        assert (x0 <= quarter and x1 >= width - quarter) or (
            x0 >= width - quarter and x1 <= quarter
        )


def test_an_orca_crowd_among_rectangles_walks_round_them_to_its_goals():
    scenario = generate_scenario(HARD, 5)
    crowd = Crowd(scenario, EnvConfig(pedestrians=6, pedestrians_see_robot=False))
    ways = crowd.ways
    starts = ways.ends[:, 0].copy()
    for _ in range(400):
        step_without_robot(crowd, scenario)
        for x, y in crowd.positions:
            assert disc_clearance((x, y), crowd.radius, scenario.boxes, scenario.arena) >= -1e-6
        if all(step is not None for step in ways.arrived):
            break
    assert all(step is not None for step in ways.arrived)
    # Some walked round a rectangle: their way was longer than the straight line.
    straight = np.hypot(*(ways.ends[:, 1] - starts).T) / crowd.stride
    assert any(step > 1.2 * line for step, line in zip(ways.arrived, straight, strict=True))


@pytest.mark.parametrize(
    ("field", "value", "says"),
    [
        ("pedestrians", -1, "pedestrians must be an integer >= 0"),
        ("pedestrians", 2.5, "pedestrians must be an integer >= 0"),
        ("pedestrian_speed", -0.1, "pedestrian_speed must be a non-negative finite number"),
        ("pedestrian_speed", math.inf, "pedestrian_speed must be a non-negative finite number"),
        ("pedestrian_model", "boids", "pedestrian_model must be one of orca, social_force"),
        ("pedestrian_layout", "spiral", "pedestrian_layout must be one of free, circle, square"),
        ("pedestrians", 60, "pedestrians=60 do not fit"),
    ],
)
def test_bad_pedestrian_settings_are_refused_naming_the_field(field, value, says):
    fields = {"pedestrian_radius": 0.5} if field == "pedestrians" and value == 60 else {}
    with pytest.raises(InputError, match=says.replace(".", r"\.")):
        EnvConfig(**{field: value, **fields})


def test_more_pedestrians_than_a_map_holds_is_refused_before_any_row(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(
        [
            "evaluate",
            "--algo",
            "astar",
            "--episodes",
            "2",
            "--env",
            "pedestrians=40",
            "--env",
            "pedestrian_radius=0.45",
            "--no-progress",
            "--out",
            str(out),
        ]
    )
    assert code == 2
    assert "pedestrians=40" in capsys.readouterr().err
    assert not (out / "episodes.csv").exists()


# Not the primitives among pedestrians who see the robot: told its velocity, the pedestrian
# takes half the avoidance and leaves the robot the other half, which, stood turning in place
# as they meet, it does not take (they touch). Until the crowd was told the robot's velocity
# (it had been told a robot standing still) that case passed too.
@pytest.mark.parametrize(
    "action, seen", [("unicycle", True), ("unicycle", False), ("primitives", False)]
)
def test_the_orca_robot_avoids_a_pedestrian_walking_head_on(action, seen):
    # Open space: the robot drives from the left to the right, a pedestrian walks the other way
    # on the same line (the square layout's draw is replaced by hand), a little slower than
    # the robot, so that it does not catch the robot up on its way back.
    scenario = box_scenario([], start=(100.0, 288.0), goal=(700.0, 288.0))
    config = EnvConfig(
        pedestrians=1, pedestrian_layout="square", pedestrian_speed=0.2, max_steps=400,
        action=action, pedestrians_see_robot=seen,
    )  # fmt: skip
    method = make_method("orca_robot", MethodOptions())
    env = NavigationEnv(config=config)
    env.reset(options={"scenario": scenario})
    crowd = env.crowd
    crowd.ways.ends[0] = ((500.0, 296.0), (60.0, 296.0))
    crowd.moved_to(np.array([[500.0, 296.0]]))
    env._robots.movers.people[0, 0, :2] = (500.0, 296.0)
    obs = env._robots.sensing.obs[0].copy()
    method.begin(scenario, config)
    gaps, info = [], {}
    for _ in range(config.max_steps):
        method.see_people(env.pedestrians, env.pedestrian_velocities, env.pedestrian_radius)
        obs, _, terminated, truncated, info = env.step(method.act(env.pose, obs))
        x, y, _ = env.pose
        ((px, py),) = env.pedestrians
        gaps.append(math.hypot(px - x, py - y) - env.pedestrian_radius - scenario.robot_radius)
        if terminated or truncated:
            break
    assert info["outcome"] == "goal"
    # They passed each other: the pedestrian ended behind the robot, never touched.
    assert min(gaps) > 0
    assert env.pedestrians[0][0] < env.pose[0]


@pytest.mark.parametrize("action", ["primitives", "unicycle"])
def test_the_social_force_robot_gets_through_the_passages_and_never_into_the_map(action):
    # Its model has no obstacles (their summed push stalled it at every passage); the map is
    # its navigation function's and its shield's.
    method = make_method("social_force_robot", MethodOptions())
    suite = generate_suite(get_profile("hard-random"), 6, 900200)
    outcomes = [run_episode(method, s, 0, EnvConfig(action=action)).outcome for s in suite]
    assert "collision" not in outcomes and outcomes.count("goal") >= 5


def test_the_social_metrics_of_a_hand_made_trajectory():
    # The robot (radius 12) steps along y = 0 from x = 10 while one pedestrian (radius 20)
    # stands at (100, 60): the surface gap is least, 60 - 32 = 28 px, at x = 100, which no
    # step ends at: the closest approach within the step from 85 to 115 finds it.
    class Stub:
        pass

    crowd = Stub()
    crowd.ways = Stub()
    crowd.ways.arrived = [30, None, 12]
    alone = Stub()
    alone.ways = Stub()
    alone.ways.arrived = [20, 15, None]
    person = np.array([[100.0, 60.0]])
    # A personal space of 40 px (0.4 m at 0.01 m/px); no run without the robot while it steps.
    track = SocialTrack(12.0, 20.0, 40.0, crowd, None, (10.0, 0.0, 0.0), person)
    env = Stub()
    env.scenario = box_scenario([])
    env.pedestrians = person
    robot_xs = [40.0, 85.0, 115.0, 200.0]
    for x in robot_xs:
        env.pose = (x, 0.0, 0.0)
        track.add(env)
    track.alone = alone
    metrics = track.metrics(steps=4, outcome="goal", collided_with=None, dt=0.25)
    ends = [math.hypot(100.0 - x, 60.0) - 32.0 for x in robot_xs]
    assert min(ends) > 29.0 and metrics["min_pedestrian_distance"] == pytest.approx(28.0)
    assert metrics["personal_space_steps"] == sum(g < 40.0 for g in ends) == 2
    # Inside the personal space while |x - 100| < sqrt(72^2 - 60^2): of the step 40 -> 85
    # from 60.2 on, all of 85 -> 115, and of 115 -> 200 up to 139.8; entered once in 1 s.
    edge = math.sqrt(72.0**2 - 60.0**2)
    inside = (85 - (100 - edge)) / 45 + 1.0 + ((100 + edge) - 115) / 85
    assert metrics["personal_space_share"] == pytest.approx(inside / 4)
    assert metrics["personal_space_entries_per_s"] == pytest.approx(1 / (4 * 0.25))
    assert metrics["pedestrian_collisions"] == 0
    assert metrics["time_to_goal"] == pytest.approx(1.0)
    # Arrivals censored at the episode's end (40 steps): pedestrian 0 arrives 30 - 20 steps
    # late; 1 not by the end with the robot, 40 - 15; 2 not by the end without it, 12 - 40.
    later = track.metrics(steps=40, outcome="goal", collided_with=None, dt=0.25)
    assert later["pedestrian_delay_s"] == pytest.approx((10 + 25 - 28) * 0.25 / 3)
    collided = track.metrics(steps=7, outcome="collision", collided_with="pedestrian", dt=0.25)
    assert collided["pedestrian_collisions"] == 1
    assert collided["time_to_goal"] is None
    # Pedestrians who do not see the robot walk the same motions: no delay, on every episode.
    track.alone = None
    assert (
        track.metrics(steps=40, outcome="goal", collided_with=None, dt=0.25)["pedestrian_delay_s"]
        == 0.0
    )


def test_the_closest_approach_over_an_arc_step():
    from navbench.evaluation.social import robot_positions, step_distances

    # A quarter circle of radius 100 about (0, 100), from (0, 0) heading 0 to (100, 100).
    start, end = (0.0, 0.0, 0.0), (100.0, 100.0, math.pi / 2)
    middle = robot_positions(start, end, np.array([0.5]))[0]
    assert middle == pytest.approx([100 * math.sin(math.pi / 4), 100 - 100 * math.cos(math.pi / 4)])
    # A pedestrian 10 px outside the arc's middle: 10 px at closest, though 65+ at both ends.
    outside = middle + 0.1 * (middle - np.array([0.0, 100.0]))
    closest, _ = step_distances(start, end, outside[None], outside[None])
    assert closest == pytest.approx(10.0, abs=1e-9)
    centre = np.array([[0.0, 100.0]])
    assert step_distances(start, end, centre, centre)[0] == pytest.approx(100.0)


def test_rows_among_pedestrians_carry_the_social_metrics(tmp_path):
    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "orca_robot,dwa", "--episodes", "3", "--no-progress"]
    assert main([*argv, "--env", "pedestrians=6", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert len(rows) == 6
    for row in rows:
        assert row["personal_space_steps"] != ""
        assert row["min_pedestrian_distance"] != ""
        assert row["pedestrian_collisions"] in ("0", "1")
        assert (row["time_to_goal"] != "") == (row["outcome"] == "goal")
        assert (row["pedestrian_collisions"] == "1") <= (row["outcome"] == "collision")
    orca = [r for r in rows if r["algorithm"] == "orca_robot"]
    shared = "crowd model: the pedestrians' own (orca, their parameters), and they answer it"
    assert all(
        "pedestrians: every pedestrian's exact position and velocity" in r["knowledge"]
        for r in orca
    )
    assert all(shared in r["knowledge"] for r in orca)


def test_the_report_says_that_pairs_among_reacting_pedestrians_pair_scenarios():
    from navbench.report.html import _crowd_note

    reacting = [{"pedestrian_delay_s": 0.5}, {"pedestrian_delay_s": float("nan")}]
    assert "pair pairs scenarios, not motions" in _crowd_note(reacting)[0]
    # Without pedestrians, or where they do not see the robot (no delay at all), nothing.
    assert _crowd_note([{"pedestrian_delay_s": None}, {"pedestrian_delay_s": float("nan")}]) == []
    assert _crowd_note([{"pedestrian_delay_s": 0.0}, {"pedestrian_delay_s": 0.0}]) == []


@pytest.mark.parametrize(
    ("model", "engine"),
    [("orca", "compiled"), ("orca", "pyrvo"), ("social_force", "compiled"),
     ("social_force", "pysocialforce")],
)  # fmt: skip
def test_a_batch_among_pedestrians_pickles_and_steps_on_as_the_original(model, engine):
    """A pool of workers takes a RobotBatch by pickling it: the copy, stepped with the same
    actions, moves robots and pedestrians exactly as the original does."""
    import pickle

    from navbench.env.batched import BatchedNavigationEnv

    config = {"pedestrians": 5, "pedestrian_model": model, "pedestrian_engine": engine}
    env = BatchedNavigationEnv(4, "medium", config=config)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(15):
        env.robots.step(rng.integers(3, size=4))
    copy = pickle.loads(pickle.dumps(env.robots))
    for _ in range(40):
        actions = rng.integers(3, size=4)
        env.robots.step(actions)
        copy.step(actions)
        assert np.array_equal(copy.movers.people, env.robots.movers.people)
        assert np.array_equal(copy.sensing.obs, env.robots.sensing.obs)
        assert np.array_equal(copy.state.pose, env.robots.state.pose)
    assert np.abs(env.robots.movers.people[:, :, 2:4]).sum() > 0  # they walked


@pytest.mark.parametrize(
    ("engine", "said"),
    [("bogus", "pedestrian_engine must be one of"),
     ("pysocialforce", "pedestrian_engine for pedestrian_model=orca must be one of")],
)  # fmt: skip
def test_an_unknown_pedestrian_engine_exits_2_naming_it_and_writes_nothing(
    engine, said, tmp_path, capsys
):
    out = tmp_path / "results"
    argv = ["evaluate", "--algo", "astar", "--episodes", "1", "--out", str(out)]
    assert main([*argv, "--env", "pedestrians=2", "--env", f"pedestrian_engine={engine}"]) == 2
    assert said in capsys.readouterr().err and not out.exists()
