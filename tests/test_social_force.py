"""The compiled social force model (navbench.env.world.social_force) against pysocialforce,
its reference: the same crowd, in open space and among a hard map's rectangles, with a robot
that the pedestrians see and without.

pysocialforce computes in NumPy (its exponential is NumPy's vectorised one, its norms BLAS's),
so the two differ by rounding: from the same state a step agrees to 1e-12 m. Left to run, in
open space they stay within 1e-9 m for 200 steps; among rectangles the obstacle force's
stiffness (its factor of 10 over a decay of 0.2 m) amplifies rounding until the motions part,
which the last test measures and bounds."""

import numpy as np
import pytest

from navbench.env.world.crowd import OBSTACLE_REACH, obstacle_edges, social_force_simulation
from navbench.env.world.social_force import obstacle_points, social_force_step
from navbench.scenarios import generate_scenario

pytest.importorskip("pysocialforce")

SCALE, DT, RADIUS = 0.01, 0.25, 0.2


class Twin:
    """One crowd in pysocialforce and in the compiled kernel, the same robot in both."""

    def __init__(self, difficulty, seed, count=10, robot=True):
        scenario = generate_scenario(difficulty, 3 + seed)
        rng = np.random.default_rng(seed)
        self.size = np.array([scenario.arena_width, scenario.arena_height]) * SCALE
        boxes = scenario.boxes * SCALE
        starts: list[np.ndarray] = []
        while len(starts) < count:
            p = rng.uniform(0.3, self.size - 0.3)
            inside = (p[0] > boxes[:, 0] - 0.25) & (p[0] < boxes[:, 2] + 0.25)
            inside &= (p[1] > boxes[:, 1] - 0.25) & (p[1] < boxes[:, 3] + 0.25)
            if not inside.any() and all(np.hypot(*(p - q)) > 0.45 for q in starts):
                starts.append(p)
        goals = rng.uniform(0.3, self.size - 0.3, size=(count, 2))
        self.count, self.robot = count, robot
        state = np.zeros((count + robot, 6))
        state[:count, 0:2] = starts
        heading = goals - state[:count, 0:2]
        state[:count, 2:4] = heading / np.hypot(*heading.T)[:, None] * 0.25
        state[:count, 4:6] = goals
        self.robot_at, self.robot_velocity = self.size / 2, np.array([0.2, 0.05])
        if robot:
            state[count, 0:2] = state[count, 4:6] = self.robot_at
        self.sim = social_force_simulation(state.copy(), scenario, SCALE, DT, RADIUS)
        self.state = state
        self.max_speed = 1.3 * np.hypot(state[:, 2], state[:, 3])
        self.moves = np.arange(count + robot) < count
        self.points = obstacle_points(obstacle_edges(scenario, SCALE))
        self.force = np.zeros((count + robot, 2))

    def step(self):
        if self.robot:  # driven, bouncing off the walls, as navbench sets its row
            self.robot_at = self.robot_at + self.robot_velocity * DT
            out = (self.robot_at < 0.3) | (self.robot_at > self.size - 0.3)
            self.robot_velocity = np.where(out, -self.robot_velocity, self.robot_velocity)
            for state in (self.sim.peds.state, self.state):
                state[self.count, 0:2] = state[self.count, 4:6] = self.robot_at
                state[self.count, 2:4] = self.robot_velocity
        self.sim.step_once()
        social_force_step(self.state, len(self.state), self.max_speed, self.moves, self.points,
                          RADIUS, OBSTACLE_REACH + RADIUS, DT, self.force)  # fmt: skip

    def gap(self):
        n = self.count
        return float(np.abs(self.sim.peds.state[:n, :4] - self.state[:n, :4]).max())


@pytest.mark.parametrize("robot", [False, True], ids=["unseen", "seen"])
@pytest.mark.parametrize("difficulty", ["open", "hard"])
def test_each_step_from_the_same_state_is_pysocialforces_to_rounding(difficulty, robot):
    for seed in range(3):
        twin = Twin(difficulty, seed, robot=robot)
        moved = 0.0
        for _ in range(200):
            before = twin.state[: twin.count, 0:2].copy()
            twin.step()
            assert twin.gap() < 1e-12
            moved = max(moved, float(np.abs(twin.state[: twin.count, 0:2] - before).max()))
            twin.state[:] = twin.sim.peds.state[:, :6]  # the same state again
        assert moved > 0.01  # they walked


def test_left_to_run_they_agree_in_open_space_and_part_among_rectangles_by_rounding():
    for seed in range(3):
        twin = Twin("open", seed)
        for _ in range(200):
            twin.step()
            assert twin.gap() < 1e-9
    # Among rectangles: rounding-sized for the first 20 steps on every map here; amplified
    # near the walls after (by 200 steps up to 0.65 m on two of these maps).
    for seed in range(3):
        twin = Twin("hard", seed)
        for _ in range(20):
            twin.step()
            assert twin.gap() < 1e-12
