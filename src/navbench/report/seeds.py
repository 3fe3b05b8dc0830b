"""One training recipe over several training seeds, aggregated as the field expects.

A learned policy's result is a draw from its training seed as much as from its test scenarios
(Henderson et al. 2018; Agarwal et al. 2021). Given the rows of one recipe trained with several
seeds (each seed's model evaluated under a label of its own on the same suite), this module
reports, with the rliable package (Agarwal et al. 2021) rather than estimators of its own:

- the interquartile mean (IQM) and the mean of success and of the per-episode SPL over seeds x
  scenarios, each with a stratified bootstrap 95 % interval that resamples the seeds and the
  scenarios (``task_bootstrap``);
- the spread across seeds: each seed's success rate and SPL, their least and greatest;
- a performance profile: for each threshold, the fraction of (seed, scenario) episodes whose
  SPL is above it, with its bootstrap band.

Scenarios are matched by content hash; a scenario that not every seed ran is left out.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from navbench.config import InputError
from navbench.stats import CONFIDENCE, RANDOM_STATE, spl_terms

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
    scenarios' hashes (sorted)."""
    by_label: dict[str, dict[str, Mapping[str, Any]]] = {label: {} for label in labels}
    for r in rows:
        if r["algorithm"] in by_label:
            by_label[r["algorithm"]][str(r["scenario_hash"])] = r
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
        else:
            matrix[i] = spl_terms(episodes)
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
                random_state=np.random.RandomState(RANDOM_STATE),
            )
    finally:
        np.random.set_state(saved)


HEADER = (
    "method",
    "seeds",
    "scenarios",
    "success IQM [95 % CI]",
    "success mean [95 % CI]",
    "SPL IQM [95 % CI]",
    "SPL mean [95 % CI]",
    "success per seed (in the order of the labels)",
    "SPL per seed (in the order of the labels)",
)


def aggregate_markdown(aggregates: Sequence[SeedAggregate]) -> str:
    """The aggregates as a Markdown table."""
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    for a in aggregates:
        cells = [a.method, str(len(a.labels)), str(a.scenarios)]
        cells += [_interval(a.iqm["success"]), _interval(a.mean["success"])]
        cells += [_interval(a.iqm["spl"]), _interval(a.mean["spl"])]
        cells += [_spread(a.per_seed["success"]), _spread(a.per_seed["spl"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _interval(estimate: tuple[float, float, float]) -> str:
    point, low, high = estimate
    return f"{point:.3f} [{low:.3f}, {high:.3f}]"


def _spread(values: Sequence[float]) -> str:
    return f"{', '.join(f'{v:.2f}' for v in values)} ({min(values):.2f} to {max(values):.2f})"


def performance_profile_figure(
    rows: Sequence[Mapping[str, Any]], groups: Mapping[str, Sequence[str]], reps: int = REPS
) -> Figure:
    """The fraction of (seed, scenario) episodes with an SPL above each threshold, per
    method, with its stratified bootstrap 95 % band."""
    from rliable import library

    scores = {m: score_matrix(rows, labels, "spl")[0] for m, labels in groups.items()}
    thresholds = np.linspace(0.0, 1.0, 101)
    # create_performance_profile with a fixed random state, which it does not take itself.
    profiles, bands = _estimates(
        scores, lambda matrix: library.score_distributions(matrix, thresholds), reps
    )
    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.subplots()
    for k, method in enumerate(scores):
        colour = f"C{k}"
        ax.plot(thresholds, profiles[method], color=colour, lw=2, label=method)
        low, high = bands[method]
        ax.fill_between(thresholds, low, high, color=colour, alpha=0.2)
    ax.set_xlabel("SPL threshold τ")
    ax.set_ylabel("fraction of episodes with SPL > τ")
    ax.set_title("Performance profile over seeds x scenarios (95 % CI)")
    ax.set_ylim(0, 1.02)
    ax.legend()
    return fig
