"""Strict typed configuration from mappings."""

import pytest

from navbench.env.config import EnvConfig, RewardWeights
from navbench.errors import InputError
from navbench.overrides import assignments, get_dotted, parse_value
from navbench.validation import from_mapping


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
    # FIELD=nan reaches the check as a number that is not finite; the message says so.
    overrides = assignments([f"ray_noise={text}"], "--env")
    with pytest.raises(InputError, match="--env.ray_noise must be finite, got"):
        from_mapping(EnvConfig, overrides, "--env")


def test_one_syntax_reads_every_kind_of_value():
    assert parse_value("360") == 360 and isinstance(parse_value("360"), int)
    assert parse_value("1e-4") == 1e-4  # YAML 1.1 alone would keep it as text
    assert parse_value("2.5") == 2.5
    assert parse_value("true") is True
    assert parse_value("[128, 128]") == [128, 128]
    assert parse_value("{name: fixed, envs: 12}") == {"name": "fixed", "envs": 12}
    assert parse_value("geodesic") == "geodesic"
    assert parse_value("") == ""  # an empty value is text, which a number field refuses


def test_assignments_nest_dotted_fields_and_later_ones_win():
    base = {"reward": {"goal": 1.0, "collision": 1.0}, "ray_range": 240}
    merged = assignments(["reward.goal=10", "ray_range=360", "ray_range=300"], "--set", base)
    assert merged == {"reward": {"goal": 10, "collision": 1.0}, "ray_range": 300}
    assert base["reward"]["goal"] == 1.0  # the mapping given is left as it was
    assert get_dotted(merged, "reward.goal") == 10
    assert get_dotted(merged, "reward.nope") is None and get_dotted(merged, "ray_range.x") is None
    with pytest.raises(InputError, match=r"--env ray_range.x=1: ray_range is not a section"):
        assignments(["ray_range=3", "ray_range.x=1"], "--env")
    with pytest.raises(InputError, match="--set takes FIELD=VALUE, got 'frame_stack'"):
        assignments(["frame_stack"], "--set")


def test_env_set_and_grid_read_a_value_alike(tmp_path):
    from navbench.cli.evaluate import environment
    from navbench.training.config import load_train_config
    from navbench.training.sweep import members

    condition = environment(["reward.goal=1e1", "map_knowledge=sensed"])
    assert condition.config.reward.goal == 10.0 and condition.map_knowledge == "sensed"
    trained = load_train_config("ppo", "hard", overrides=["env.reward.goal=1e1"])
    assert trained.env.reward.goal == 10.0
    (_, grid), *_ = members([0], ["env.reward.goal=1e1,2e1"])
    assert load_train_config("ppo", "hard", overrides=grid).env.reward.goal == 10.0
