"""Rendering: frames show what the state says, headless, and pygame stays lazy."""

import numpy as np
import pytest

from helpers import box_scenario
from navbench.env.navigation import NavigationEnv


def colour_at(frame, x, y):
    return tuple(int(c) for c in frame[int(y), int(x)])


def test_rgb_array_frame_draws_obstacles_goal_robot_and_trail():
    from navbench.env import rendering

    scenario = box_scenario(obstacles=[(300, 100, 60, 120)])
    env = NavigationEnv(render_mode="rgb_array")
    env.reset(options={"scenario": scenario})
    for action in [0] * 10 + [1] * 3:  # the turns take the rays off the trail
        env.step(action)
    frame = env.render()
    assert frame.shape == (576, 768, 3) and frame.dtype == np.uint8
    assert colour_at(frame, 330, 160) == rendering.OBSTACLE
    assert colour_at(frame, 700, 280) == rendering.GOAL
    x, y, heading = env.pose
    assert colour_at(frame, x - 6, y + 6) == rendering.ROBOT
    nose = (x + 7 * np.cos(heading), y + 7 * np.sin(heading))
    assert colour_at(frame, *nose) == rendering.HEADING
    assert colour_at(frame, 120, 288) == rendering.TRAIL
    assert colour_at(frame, 600, 500) == rendering.BACKGROUND


def test_rays_are_coloured_by_proximity():
    from navbench.env import rendering

    assert rendering.ray_colour(0.0)[0] > rendering.ray_colour(0.0)[1]  # near: red
    assert rendering.ray_colour(1.0)[1] > rendering.ray_colour(1.0)[0]  # far: green


def test_human_mode_opens_a_window_headless():
    env = NavigationEnv(render_mode="human")
    env.reset(seed=0)
    env.step(0)
    assert env.render() is None
    env.close()


def test_render_without_mode_warns_and_returns_nothing():
    env = NavigationEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_saved_png_reads_back(tmp_path):
    import pygame

    from navbench.env.rendering import save_png

    env = NavigationEnv(render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    path = save_png(frame, tmp_path / "frame.png")
    back = pygame.surfarray.array3d(pygame.image.load(str(path))).transpose(1, 0, 2)
    assert np.array_equal(back, frame)
    assert [p.name for p in tmp_path.iterdir()] == ["frame.png"]
