"""Shared fixtures. pygame runs headless in every test."""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import pytest

from navbench.scenario import generate_suite


@pytest.fixture(scope="session")
def hard_suite():
    """Ten generated hard scenarios (seeds 123-132)."""
    return generate_suite("hard", 10, 123)
