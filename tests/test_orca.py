"""The compiled ORCA (navbench.env.world.orca) against pyrvo, the RVO2 library it follows: the
same crowd, stepped by both for 200 steps, in open space and among a hard map's rectangles,
with a robot that the pedestrians see and without."""

import numpy as np
import pytest

from navbench.env.world.crowd import (
    ORCA_MAX_NEIGHBOURS,
    ORCA_NEIGHBOUR_DIST,
    ORCA_TIME_HORIZON,
    ORCA_TIME_HORIZON_OBST,
    obstacle_polygons,
)
from navbench.env.world.orca import advance, orca_velocities
from navbench.env.world.orca_obstacles import rvo2_vertices
from navbench.scenarios import generate_scenario

pyrvo = pytest.importorskip("pyrvo")

F = np.float32
SCALE, DT = 0.01, 0.25
RADIUS, SPEED = 0.2, 0.25
ROBOT_RADIUS, ROBOT_SPEED = 0.12, 0.24


def _ends(scenario, count, rng):
    """Starts clear of the rectangles and of each other, and goals anywhere (m)."""
    width, height = scenario.arena_width * SCALE, scenario.arena_height * SCALE
    boxes = scenario.boxes * SCALE
    starts: list[np.ndarray] = []
    while len(starts) < count:
        p = rng.uniform([0.3, 0.3], [width - 0.3, height - 0.3])
        inside = (p[0] > boxes[:, 0] - 0.25) & (p[0] < boxes[:, 2] + 0.25)
        inside &= (p[1] > boxes[:, 1] - 0.25) & (p[1] < boxes[:, 3] + 0.25)
        if not inside.any() and all(np.hypot(*(p - q)) > 0.45 for q in starts):
            starts.append(p)
    goals = rng.uniform([0.3, 0.3], [width - 0.3, height - 0.3], size=(count, 2))
    return np.array(starts), goals


class Twin:
    """One crowd in pyrvo and in the compiled kernel, told the same preferred velocities and
    the same robot, and stepped together."""

    def __init__(self, scenario, count, robot, seed):
        self.count = count
        self.robot = robot
        polygons = obstacle_polygons(scenario, SCALE)
        sim = pyrvo.RVOSimulator()
        sim.set_time_step(DT)
        for polygon in polygons:
            sim.add_obstacle(polygon)
        sim.process_obstacles()
        settings = (ORCA_NEIGHBOUR_DIST, ORCA_MAX_NEIGHBOURS, ORCA_TIME_HORIZON)
        sim.set_agent_defaults(*settings, ORCA_TIME_HORIZON_OBST, RADIUS, SPEED)
        starts, self.goals = _ends(scenario, count, np.random.default_rng(seed))
        for start in starts:
            sim.add_agent(tuple(start))
        width, height = scenario.arena_width * SCALE, scenario.arena_height * SCALE
        self.size = np.array([width, height])
        self.robot_at, self.robot_velocity = self.size / 2, np.array([0.2, 0.05])
        agents = count + int(robot)
        if robot:
            sim.add_agent(tuple(self.robot_at), *settings, ORCA_TIME_HORIZON_OBST,
                          ROBOT_RADIUS, ROBOT_SPEED)  # fmt: skip
        self.sim = sim
        self.vertices = rvo2_vertices(polygons)
        self.position = np.array([sim.get_agent_position(k).to_tuple() for k in range(agents)], F)
        self.velocity = np.zeros((agents, 2), F)
        self.new = np.zeros((agents, 2), F)
        self.radius = np.array([RADIUS] * count + [ROBOT_RADIUS] * robot, F)
        self.speed = np.array([SPEED] * count + [ROBOT_SPEED] * robot, F)
        self.chooses = np.array([True] * count + [False] * robot)
        room = len(self.vertices[0]) + agents
        self.scratch = (np.zeros((room, 4), F), np.zeros((room, 4), F), np.zeros(room, np.int64),
                        np.zeros(room, F), np.zeros(2 * len(self.vertices[5]) + 2, np.int64),
                        np.zeros(2, F))  # fmt: skip

    def step(self):
        n = self.count
        preferred = self.goals - self.position[:n].astype(np.float64)
        distance = np.hypot(preferred[:, 0], preferred[:, 1])[:, None]
        preferred = np.where(distance > SPEED, preferred / np.maximum(distance, 1e-9) * SPEED,
                             preferred / DT)  # fmt: skip
        for k in range(n):
            self.sim.set_agent_pref_velocity(k, tuple(preferred[k]))
        if self.robot:  # driven, bouncing off the arena's walls; its state set as navbench sets it
            self.robot_at = self.robot_at + self.robot_velocity * DT
            out = (self.robot_at < 0.3) | (self.robot_at > self.size - 0.3)
            self.robot_velocity = np.where(out, -self.robot_velocity, self.robot_velocity)
            at, velocity = tuple(self.robot_at), tuple(self.robot_velocity)
            self.sim.set_agent_position(n, at)
            self.sim.set_agent_velocity(n, velocity)
            self.sim.set_agent_pref_velocity(n, velocity)
            self.position[n], self.velocity[n] = at, velocity
            preferred = np.vstack([preferred, self.robot_velocity])
        agents = len(self.position)
        orca_velocities(self.position, self.velocity, preferred.astype(F), self.radius,
                        self.speed, self.chooses, agents, *self.vertices, F(ORCA_NEIGHBOUR_DIST),
                        ORCA_MAX_NEIGHBOURS, F(ORCA_TIME_HORIZON), F(ORCA_TIME_HORIZON_OBST),
                        F(DT), self.new, *self.scratch)  # fmt: skip
        advance(self.position, self.velocity, self.new, self.chooses, agents, F(DT))
        self.sim.do_step()

    def gaps(self):
        """The largest differences of the pedestrians' positions and velocities."""
        sim, n = self.sim, self.count
        theirs = np.array([sim.get_agent_position(k).to_tuple() for k in range(n)])
        their_velocity = np.array([sim.get_agent_velocity(k).to_tuple() for k in range(n)])
        return (
            np.abs(self.position[:n] - theirs).max(),
            np.abs(self.velocity[:n] - their_velocity).max(),
        )


@pytest.mark.parametrize("robot", [False, True], ids=["unseen", "seen"])
@pytest.mark.parametrize("difficulty", ["open", "hard"])
def test_the_compiled_orca_steps_as_pyrvo_does(difficulty, robot):
    """Bit for bit, over 200 steps and several maps: every float is RVO2's float32, every
    operation in its order, every obstacle edge split where its tree splits it."""
    for seed in range(4):
        twin = Twin(generate_scenario(difficulty, 3 + seed), 10, robot, seed)
        moved = 0.0
        for _ in range(200):
            start = twin.position[: twin.count].copy()
            twin.step()
            moved = max(moved, float(np.abs(twin.position[: twin.count] - start).max()))
            assert twin.gaps() == (0.0, 0.0)
        assert moved > 0.01  # they walked


def test_rvo2s_tree_splits_the_edges_that_cross_a_splitting_line():
    """A hard map's rectangles: the line of a splitting edge runs through other rectangles,
    whose edges the tree splits there (seed 4's eight rectangles become 36 vertices). The
    vertices, their links and convexity are pyrvo's own."""
    for seed in (4, 14, 3):
        polygons = obstacle_polygons(generate_scenario("hard", seed), SCALE)
        sim = pyrvo.RVOSimulator()
        for polygon in polygons:
            sim.add_obstacle(polygon)
        sim.process_obstacles()
        count = sim.get_num_obstacle_vertices()
        theirs = [sim.get_obstacle_vertex(k).to_tuple() for k in range(count)]
        point, following, before, _, convex, tree = rvo2_vertices(polygons)
        assert np.array_equal(point, np.array(theirs, F)) and len(tree) == count
        assert [sim.get_next_obstacle_vertex(k) for k in range(count)] == following.tolist()
        assert [sim.get_prev_obstacle_vertex(k) for k in range(count)] == before.tolist()
        assert convex.all()  # rectangles' corners and split points alike
        assert (count > 4 * len(polygons)) == (seed != 3)


@pytest.mark.parametrize("see", [True, False], ids=["seen", "unseen"])
@pytest.mark.parametrize("difficulty, layout", [("open", "circle"), ("hard", "free")])
def test_the_environment_moves_its_crowd_alike_with_either_engine(difficulty, layout, see):
    """The compiled kernel is the crowd's engine by default (``pedestrian_engine = auto``);
    pyrvo, asked for, moves the same pedestrians to the same float over whole episodes, the
    robot driving among them, their steps cut short at walls and at the robot."""
    from navbench.env.config import EnvConfig
    from navbench.env.navigation import NavigationEnv
    from navbench.env.world.crowd import ORCA
    from navbench.env.world.orca_crowd import CompiledORCA

    traces = {}
    for engine in ("auto", "pyrvo"):
        config = EnvConfig(pedestrians=10, pedestrian_layout=layout, pedestrians_see_robot=see,
                           pedestrian_engine=engine)  # fmt: skip
        env = NavigationEnv(difficulty=difficulty, config=config)
        rng = np.random.default_rng(1)
        env.reset(seed=0)
        assert type(env.crowd.model) is (CompiledORCA if engine == "auto" else ORCA)
        trace = []
        for _ in range(300):
            _, _, terminated, truncated, _ = env.step(int(rng.choice(3, p=(0.6, 0.2, 0.2))))
            trace.append(env.pedestrians.copy())
            if terminated or truncated:
                env.reset(seed=int(rng.integers(1000)))
        traces[engine] = np.array(trace)
    assert np.abs(np.diff(traces["auto"], axis=0)).max() > 1.0  # they walk
    assert np.array_equal(traces["auto"], traces["pyrvo"])
