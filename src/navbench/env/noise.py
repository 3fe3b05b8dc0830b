"""Noise streams: every source of noise draws from its own stream, seeded by the scenario."""

from __future__ import annotations

import numpy as np

from navbench.scenarios import Scenario


def noise_streams(scenario: Scenario, count: int, tag: int = 0) -> tuple[np.random.Generator, ...]:
    """``count`` independent random streams of ``scenario`` (``tag`` tells families apart):
    seeded by its seed, or by its content hash when it has none, never by the method, the
    worker or the order of runs."""
    key = scenario.seed if scenario.seed is not None else int(scenario.content_hash, 16)
    children = np.random.SeedSequence([key, NOISE_STREAMS, tag]).spawn(count)
    return tuple(np.random.Generator(np.random.PCG64(child)) for child in children)


#: A constant of navbench's noise streams, so that they never coincide with another use of a
#: scenario's seed (the generator draws its map from the seed itself).
NOISE_STREAMS = 20261214
