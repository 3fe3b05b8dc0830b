"""One training recipe over several training seeds, with the rliable package (Agarwal et al.
2021) rather than estimators of its own: the interquartile mean and the mean of a per-episode
score over seeds x scenarios, each with a stratified bootstrap interval that resamples both
(``task_bootstrap``), and each seed's own mean.

Scenarios are matched by content hash; a scenario that not every seed ran is left out.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from navbench.errors import InputError
from navbench.schema import scenario_key
from navbench.stats.intervals import CONFIDENCE, RANDOM_STATE, spl_terms

#: Bootstrap resamples of the intervals.
REPS = 2000
#: The metrics aggregated, each a per-episode score in [0, 1].
SCORES = ("success", "spl")


@dataclass(frozen=True)
class SeedAggregate:
    """One recipe (a group of labels, one per seed) on one condition."""

    method: str
    labels: tuple[str, ...]
    scenarios: int
    iqm: dict[str, tuple[float, float, float]]
    """Per score, ``(point, low, high)``: the interquartile mean over seeds x scenarios."""
    mean: dict[str, tuple[float, float, float]]
    """Per score, ``(point, low, high)``: the mean."""
    per_seed: dict[str, tuple[float, ...]]
    """Per score, each seed's mean over the scenarios, in the order of ``labels``."""


def score_matrix(
    rows: Sequence[Mapping[str, Any]], labels: Sequence[str], score: str
) -> tuple[np.ndarray, list[str]]:
    """``(seeds, scenarios)`` scores of the labels on the scenarios all of them ran, and those
    scenarios' keys (:func:`~navbench.schema.scenario_key`, sorted)."""
    by_label: dict[str, dict[tuple[str, str, str], Mapping[str, Any]]] = {
        label: {} for label in labels
    }
    for r in rows:
        if r["algorithm"] in by_label:
            by_label[r["algorithm"]][scenario_key(r)] = r
    missing = [label for label, episodes in by_label.items() if not episodes]
    if missing:
        raise InputError(f"no rows carry the label {missing[0]!r}")
    common = sorted(set.intersection(*(set(e) for e in by_label.values())))
    if not common:
        raise InputError(f"the labels {', '.join(labels)} share no scenario")
    matrix = np.empty((len(labels), len(common)))
    for i, label in enumerate(labels):
        episodes = [by_label[label][h] for h in common]
        if score == "success":
            matrix[i] = [float(bool(r["success"])) for r in episodes]
        elif score == "spl":
            matrix[i] = spl_terms(episodes)
        else:
            raise ValueError(f"score must be 'success' or 'spl', got {score!r}")
    return matrix, common


def aggregate(
    rows: Sequence[Mapping[str, Any]], groups: Mapping[str, Sequence[str]], reps: int = REPS
) -> list[SeedAggregate]:
    """The aggregate of every group ``method -> labels`` (one label per training seed)."""
    from rliable import metrics

    out = []
    for method, labels in groups.items():
        if len(labels) < 2:
            raise InputError(f"{method}: give at least two seeds' labels, got {list(labels)}")
        matrices = {score: score_matrix(rows, labels, score)[0] for score in SCORES}

        def estimators(scores: np.ndarray) -> np.ndarray:
            return np.array([metrics.aggregate_iqm(scores), metrics.aggregate_mean(scores)])

        points, intervals = _estimates(matrices, estimators, reps)
        iqm, mean = {}, {}
        for score in SCORES:
            (i_point, m_point), ci = points[score], intervals[score]
            iqm[score] = (float(i_point), float(ci[0, 0]), float(ci[1, 0]))
            mean[score] = (float(m_point), float(ci[0, 1]), float(ci[1, 1]))
        out.append(
            SeedAggregate(
                method,
                tuple(labels),
                matrices["success"].shape[1],
                iqm,
                mean,
                {s: tuple(float(v) for v in matrices[s].mean(axis=1)) for s in SCORES},
            )
        )
    return out


def _estimates(scores: Mapping[str, np.ndarray], func: Any, reps: int) -> tuple[dict, dict]:
    """rliable's point estimates and stratified bootstrap intervals over runs and tasks, the
    same every time: its resampling draws from NumPy's global generator (whatever random state
    it is given), so that generator is seeded for the call and then put back as it was."""
    from rliable import library

    saved = np.random.get_state()
    np.random.seed(RANDOM_STATE)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # arch deprecates RandomState
            return library.get_interval_estimates(
                dict(scores),
                func,
                reps=reps,
                confidence_interval_size=CONFIDENCE,
                task_bootstrap=True,
            )
    finally:
        np.random.set_state(saved)


def profile(
    rows: Sequence[Mapping[str, Any]], groups: Mapping[str, Sequence[str]], reps: int = REPS
) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The performance profile of every group: the thresholds, and per method the fraction of
    (seed, scenario) episodes whose SPL is above each, with its ``(low, high)`` stratified
    bootstrap band."""
    from rliable import library

    scores = {m: score_matrix(rows, labels, "spl")[0] for m, labels in groups.items()}
    thresholds = np.linspace(0.0, 1.0, 101)
    # create_performance_profile with a fixed random state, which it does not take itself.
    profiles, bands = _estimates(
        scores, lambda matrix: library.score_distributions(matrix, thresholds), reps
    )
    return thresholds, profiles, bands
