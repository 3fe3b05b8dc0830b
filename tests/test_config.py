"""Strict typed configuration from mappings."""

import pytest

from navbench.env.config import EnvConfig, RewardWeights
from navbench.errors import InputError
from navbench.validation import from_mapping, parse_assignments


def test_nested_mapping_builds_a_frozen_config():
    config = from_mapping(EnvConfig, {"max_steps": 200, "reward": {"progress": 0.5}})
    assert config.max_steps == 200 and config.reward == RewardWeights(progress=0.5)
    with pytest.raises(AttributeError):
        config.max_steps = 3  # type: ignore[misc]


def test_a_misspelt_key_is_an_error_naming_it():
    with pytest.raises(InputError, match="unknown key 'max_step'"):
        from_mapping(EnvConfig, {"max_step": 200})
    with pytest.raises(InputError, match=r"env.reward: unknown key 'progres'"):
        from_mapping(EnvConfig, {"reward": {"progres": 1}}, "env")


def test_wrong_types_are_errors_naming_the_key():
    with pytest.raises(InputError, match="max_steps must be an integer"):
        from_mapping(EnvConfig, {"max_steps": "many"})
    with pytest.raises(InputError, match="ray_range must be a number"):
        from_mapping(EnvConfig, {"ray_range": True})
    with pytest.raises(InputError, match="reward.safety_threshold"):
        RewardWeights(safety_threshold=2.0)
    with pytest.raises(InputError, match="n_rays must be a positive integer"):
        EnvConfig(n_rays=0)


@pytest.mark.parametrize("text", ["nan", "inf", "-Infinity"])
def test_a_non_finite_number_from_the_command_line_is_refused_as_such(text):
    # FIELD=nan is not JSON and reaches the check as text; the message says what is wrong.
    overrides = parse_assignments([f"ray_noise={text}"], "--env")
    with pytest.raises(InputError, match="--env.ray_noise must be finite, got"):
        from_mapping(EnvConfig, overrides, "--env")
