"""Noise streams: every source of noise is a function of the scenario, the step and the source.

The environment's noise (ray readings, ray dropout, forward steps, turns) and the moving
obstacles' start are drawn from a *counter-based* generator: the draw for source ``channel`` at
step ``counter`` is a hash of ``(key, counter, channel)``, where ``key`` comes from the scenario
(its seed, else its content hash). Nothing depends on the method, the actions, the worker or the
order of runs, so every method on a scenario meets the same draws; and a reset costs one hash
instead of seeding generators (numpy's seeding is some 50 us, which bound a batch's resets).
The hash is splitmix64's finaliser (Steele, Lea and Flood, 2014), whose outputs pass BigCrush as
a counter-based generator; numpy's generators cannot be called from the compiled step.

The pose a planner's tracker is told (:mod:`navbench.evaluation.episode`) is drawn once per
step in Python, from a numpy stream of the same scenario (:func:`noise_streams`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from navbench.scenarios import Scenario

#: A constant of navbench's noise, so that it never coincides with another use of a scenario's
#: seed (the generator draws its map from the seed itself).
NOISE_STREAMS = 20261214

#: Tags of the families of draws a scenario's key is made for.
ENV_NOISE, POSE_NOISE, MOVERS, PEDESTRIANS = 0, 1, 2, 3

#: Normal channels of a forward step's and a turn's noise (ray k uses uniform channels 2k,
#: 2k + 1 and 2R + k, R rays: far below these).
STEP_CHANNEL = 1 << 20
TURN_CHANNEL = STEP_CHANNEL + 1

_MASK = (1 << 64) - 1
_GOLDEN = 0x9E3779B97F4A7C15


def _mix_int(z: int) -> int:
    """splitmix64's finaliser on a Python int (the compiled :func:`mix` is the same function)."""
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def scenario_key(scenario: Scenario, tag: int = ENV_NOISE) -> int:
    """The 64-bit key of ``scenario``'s draws of family ``tag``: from its seed, or from its
    content hash when it has none."""
    base = scenario.seed if scenario.seed is not None else int(scenario.content_hash, 16)
    z = _mix_int((base & _MASK) ^ _mix_int(NOISE_STREAMS))
    return _mix_int((z + _GOLDEN * (tag + 1)) & _MASK)


def noise_streams(scenario: Scenario, count: int, tag: int = 0) -> tuple[np.random.Generator, ...]:
    """``count`` independent numpy streams of ``scenario`` (``tag`` tells families apart), for
    draws made in Python."""
    key = scenario.seed if scenario.seed is not None else int(scenario.content_hash, 16)
    children = np.random.SeedSequence([key, NOISE_STREAMS, tag]).spawn(count)
    return tuple(np.random.Generator(np.random.PCG64(child)) for child in children)


_U_GOLDEN = np.uint64(_GOLDEN)
_U_M1 = np.uint64(0xBF58476D1CE4E5B9)
_U_M2 = np.uint64(0x94D049BB133111EB)
_U_CHANNEL = np.uint64(0xD1B54A32D192ED03)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TWO_53 = 2.0**-53


@numba.njit(cache=True, inline="always")
def mix(z):
    """splitmix64's finaliser on a uint64."""
    z = (z ^ (z >> _S30)) * _U_M1
    z = (z ^ (z >> _S27)) * _U_M2
    return z ^ (z >> _S31)


@numba.njit(cache=True, inline="always")
def uniform(key, counter, channel):
    """A uniform draw in (0, 1) for ``(key, counter, channel)``."""
    z = mix(key + np.uint64(counter) * _U_GOLDEN + np.uint64(channel) * _U_CHANNEL)
    return (float(z >> _S11) + 0.5) * _TWO_53


@numba.njit(cache=True, inline="always")
def normal(key, counter, channel):
    """A standard normal draw for ``(key, counter, channel)`` (Box and Muller, from the uniforms
    of channels ``2 channel`` and ``2 channel + 1``)."""
    u = uniform(key, counter, 2 * channel)
    v = uniform(key, counter, 2 * channel + 1)
    return math.sqrt(-2.0 * math.log(u)) * math.cos(2.0 * math.pi * v)
