"""Training curves from TensorBoard event files: one line per run, never mixed."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from navbench.errors import InputError

REWARD_TAG = "rollout/ep_rew_mean"
SUCCESS_TAG = "eval/success_rate"
STAGE_TAG = "curriculum/stage"


def find_runs(logdir: Path) -> list[Path]:
    """Folders under ``logdir`` that hold TensorBoard event files, one per run."""
    logdir = Path(logdir)
    if not logdir.exists():
        raise InputError(f"{logdir}: no such log folder")
    runs = sorted({p.parent for p in logdir.rglob("events.out.tfevents.*")})
    if not runs:
        raise InputError(f"{logdir}: holds no TensorBoard event files")
    return runs


def read_scalars(run: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``tag -> (steps, values)`` of one run's scalars."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run), size_guidance={"scalars": 0})
    acc.Reload()
    out = {}
    for tag in acc.Tags()["scalars"]:
        events = acc.Scalars(tag)
        out[tag] = (np.array([e.step for e in events]), np.array([e.value for e in events]))
    return out


def smooth(values: np.ndarray, weight: float = 0.9) -> np.ndarray:
    """Exponential moving average, debiased (TensorBoard's smoothing)."""
    out = np.empty_like(values, dtype=np.float64)
    avg, norm = 0.0, 0.0
    for i, v in enumerate(values):
        avg = weight * avg + (1 - weight) * v
        norm = weight * norm + (1 - weight)
        out[i] = avg / norm
    return out


def training_figure(logdir: Path) -> tuple[Figure, Any]:
    """Episode reward (raw and smoothed) and evaluation success rate, a line per run, with the
    curriculum's stage changes marked."""
    runs = find_runs(logdir)
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    reward_ax, success_ax = fig.subplots(1, 2)
    for i, run in enumerate(runs):
        colour = f"C{i}"
        label = str(run.relative_to(logdir)) if run != Path(logdir) else run.name
        scalars = read_scalars(run)
        if REWARD_TAG in scalars:
            steps, values = scalars[REWARD_TAG]
            reward_ax.plot(steps, values, color=colour, alpha=0.25, lw=1)
            reward_ax.plot(steps, smooth(values), color=colour, lw=1.8, label=label)
        if SUCCESS_TAG in scalars:
            steps, values = scalars[SUCCESS_TAG]
            success_ax.plot(steps, values, color=colour, marker="o", ms=3, label=label)
        if STAGE_TAG in scalars:
            steps, stages = scalars[STAGE_TAG]
            for step in steps[1:][np.diff(stages) != 0]:
                for ax in (reward_ax, success_ax):
                    ax.axvline(step, color=colour, ls=":", lw=1)
                success_ax.annotate(
                    "stage up",
                    (step, 1.0),
                    fontsize=7,
                    rotation=90,
                    va="top",
                    ha="right",
                    color=colour,
                )
    reward_ax.set_title("Episode reward (mean of the last 100; faint: raw, bold: smoothed)")
    reward_ax.set_xlabel("environment steps")
    reward_ax.set_ylabel("reward per episode")
    success_ax.set_title("Evaluation success rate (held-out suite)")
    success_ax.set_xlabel("environment steps")
    success_ax.set_ylabel("fraction of episodes solved")
    success_ax.set_ylim(0, 1.05)
    for ax in (reward_ax, success_ax):
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    return fig, (reward_ax, success_ax)


def aggregated_training_figure(logdir: Path) -> tuple[Figure, Any]:
    """The runs under ``logdir`` as seeds of one recipe: the mean over them of the smoothed
    episode reward and of the evaluation success rate, with a 95 % confidence band (Student's t
    over the seeds), on the steps that every run reached."""
    runs = find_runs(logdir)
    if len(runs) < 2:
        raise InputError(f"{logdir}: --aggregate needs at least two runs, found {len(runs)}")
    scalars = [read_scalars(run) for run in runs]
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    reward_ax, success_ax = fig.subplots(1, 2)
    for ax, tag, smoothed in ((reward_ax, REWARD_TAG, True), (success_ax, SUCCESS_TAG, False)):
        curves = [s[tag] for s in scalars if tag in s and len(s[tag][0]) > 0]
        if len(curves) < 2:
            continue
        steps, mean, low, high = mean_band(curves, smoothed)
        ax.plot(steps, mean, color="C0", lw=2, label=f"mean of {len(curves)} seeds")
        ax.fill_between(steps, low, high, color="C0", alpha=0.25, label="95 % CI")
        for s, v in curves:
            ax.plot(s, smooth(v) if smoothed else v, color="0.6", lw=0.7, alpha=0.6)
        ax.legend(fontsize=8)
    reward_ax.set_title("Episode reward over seeds (smoothed; grey: each seed)")
    reward_ax.set_xlabel("environment steps")
    reward_ax.set_ylabel("reward per episode")
    success_ax.set_title("Evaluation success rate over seeds (held-out suite)")
    success_ax.set_xlabel("environment steps")
    success_ax.set_ylabel("fraction of episodes solved")
    success_ax.set_ylim(0, 1.05)
    return fig, (reward_ax, success_ax)


def mean_band(
    curves: list[tuple[np.ndarray, np.ndarray]], smoothed: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The mean of ``(steps, values)`` curves and its 95 % t-interval across them, on the first
    curve's steps up to where the shortest ends (the others interpolated there)."""
    from scipy import stats as scipy_stats

    end = min(s[-1] for s, _ in curves)
    grid = curves[0][0][curves[0][0] <= end]
    values = np.array(
        [np.interp(grid, s, smooth(v) if smoothed else v) for s, v in curves], dtype=np.float64
    )
    mean = values.mean(axis=0)
    half = scipy_stats.t.ppf(0.975, len(curves) - 1) * values.std(axis=0, ddof=1)
    half /= np.sqrt(len(curves))
    return grid, mean, mean - half, mean + half
