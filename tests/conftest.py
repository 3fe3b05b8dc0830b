"""Shared fixtures. pygame runs headless in every test."""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import pytest

from navbench.scenarios import generate_suite


@pytest.fixture
def local_ray():
    """A local two-CPU Ray for the test, shut down after it (skipped without Ray)."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="session")
def hard_suite():
    """Ten generated hard scenarios (seeds 123-132)."""
    return generate_suite("hard", 10, 123)
