"""Scenarios: the model and suite files, the difficulty profiles, the map generator, the
solvability proof and the conversion of MovingAI grid maps into suites."""

from navbench.scenarios.generator import (
    default_goal,
    default_start,
    generate_scenario,
    generate_suite,
)
from navbench.scenarios.profiles import PROFILES, Profile, get_profile, with_task
from navbench.scenarios.scenario import (
    SUITE_FORMAT,
    Arena,
    Scenario,
    Suite,
    dumps_suite,
    load_suite,
    save_suite,
    suite_from_dict,
)

__all__ = [
    "PROFILES",
    "SUITE_FORMAT",
    "Arena",
    "Profile",
    "Scenario",
    "Suite",
    "default_goal",
    "default_start",
    "dumps_suite",
    "generate_scenario",
    "generate_suite",
    "get_profile",
    "load_suite",
    "save_suite",
    "suite_from_dict",
    "with_task",
]
