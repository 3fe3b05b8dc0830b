"""Robot kinds (navbench.env.robot.kinds): each kind owns its actions, features, units and step,
and a third kind is one class and a registration."""

import numpy as np
import pytest
from gymnasium import spaces

from navbench.env.config import EnvConfig
from navbench.env.layout import FORWARD, OBS_RAYS, UNI_RAYS
from navbench.env.navigation import NavigationEnv
from navbench.env.robot.dynamics import step_batch
from navbench.env.robot.kinds import (
    Primitives,
    Unicycle,
    kind_names,
    register_kind,
    robot_kind,
    unregister_kind,
)
from navbench.errors import InputError
from navbench.evaluation.episode import run_episode
from navbench.scenarios import generate_suite, get_profile


class TwoButtons(Primitives):
    """A toy kind: forward or turn left, nothing else (the primitives' step takes both)."""

    name = "two_buttons"

    def action_space(self):
        return spaces.Discrete(2)

    def command(self, action):
        if action not in (0, 1):
            raise InputError(f"a two_buttons action is 0 (forward) or 1 (left), got {action!r}")
        return int(action)

    def check_batch(self, actions):
        if actions.dtype.kind not in "iu" or actions.min() < 0 or actions.max() > 1:
            raise InputError("two_buttons actions are 0 (forward) or 1 (left)")

    def random_action(self, rng):
        return int(rng.integers(2))

    def turn_action(self, config, side=1.0):
        return 1


@pytest.fixture
def two_buttons():
    register_kind(TwoButtons(), step=step_batch)
    yield
    unregister_kind("two_buttons")


def test_the_built_in_kinds_own_their_spaces_features_and_units():
    primitives, unicycle = EnvConfig().kind, EnvConfig(action="unicycle").kind
    assert isinstance(primitives, Primitives) and isinstance(unicycle, Unicycle)
    assert kind_names()[:2] == ("primitives", "unicycle")
    assert primitives.action_space() == spaces.Discrete(3)
    assert unicycle.action_space() == spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
    assert (primitives.length_unit, unicycle.length_unit) == ("px", "m")
    assert len(primitives.features) == OBS_RAYS and len(unicycle.features) == UNI_RAYS
    config = EnvConfig(action="unicycle", v_max=0.5, v_min=-0.8, metres_per_px=0.02)
    assert config.speed_px == pytest.approx(40.0) and config.step_reach == pytest.approx(10.0)
    assert EnvConfig().speed_px == pytest.approx(6.0 / 0.25) and EnvConfig().step_reach == 6.0
    # Stopped as far as v_min lets it, turning at full rate either way.
    assert np.allclose(unicycle.turn_action(EnvConfig(action="unicycle"), -1.0), [-1.0, -1.0])
    assert primitives.turn_action(EnvConfig(), -1.0) == 2


def test_each_kind_refuses_an_action_it_cannot_take_naming_it():
    with pytest.raises(InputError, match=r"0 \(forward\), 1 \(left\) or 2 \(right\), got 3"):
        robot_kind("primitives").command(3)
    with pytest.raises(InputError, match="must not be NaN"):
        robot_kind("unicycle").command([0.0, float("nan")])
    with pytest.raises(InputError, match="two numbers"):
        robot_kind("unicycle").command([1.0, 2.0, 3.0])


def test_an_unknown_kind_is_refused_naming_the_known_ones():
    with pytest.raises(InputError, match="action must be one of primitives, unicycle"):
        EnvConfig(action="two_buttons")
    with pytest.raises(InputError, match="registered already"):
        register_kind(type("Other", (Unicycle,), {"name": "primitives"})())
    with pytest.raises(InputError, match="cannot be removed"):
        unregister_kind("unicycle")


def test_a_third_kind_is_one_class_and_a_registration(two_buttons):
    config = EnvConfig(action="two_buttons")
    assert config.identity() != EnvConfig().identity()  # its rows are told apart
    env = NavigationEnv(config=config)
    assert env.action_space == spaces.Discrete(2)
    scenario = generate_suite(get_profile("warmup"), 1, seed=3).scenarios[0]
    env.reset(options={"scenario": scenario})
    x0 = env.pose[0]
    env.step(FORWARD)
    assert env.pose[0] == pytest.approx(x0 + config.forward_step)  # the primitives' step
    heading = env.pose[2]
    env.step(1)
    assert env.pose[2] == pytest.approx(heading + config.turn_angle)
    with pytest.raises(InputError, match="two_buttons action is 0"):
        env.step(2)
    # Through the one episode loop: a policy of the new kind's actions, to a row's end.
    result = run_episode(_ForwardThenLeft(), scenario, 0, config)
    assert (result.outcome, result.steps) == _replayed(scenario, config)


class _ForwardThenLeft:
    """Forward when the ray ahead is clear, else left: a policy of two buttons."""

    def predict(self, obs, episode_start=None, deterministic=True):
        return (FORWARD if obs[OBS_RAYS] > 0.1 else 1), None


def _replayed(scenario, config):
    """The same policy driven by hand through the environment: the episode's outcome and
    steps, which the episode loop must give too."""
    env = NavigationEnv(config=config)
    obs, _ = env.reset(options={"scenario": scenario})
    policy = _ForwardThenLeft()
    for steps in range(1, config.max_steps + 1):
        obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
        if terminated or truncated:
            return info["outcome"], steps
    raise AssertionError("the episode outlived its step cap")
