"""Training sweeps: one run per (seed, hyperparameter combination), on a process pool or Ray.

Each member is an ordinary ``navbench train`` run in its own folder under the sweep folder, so
it can be evaluated, plotted (one curve per run) and resumed like any other; ``sweep.csv``
lists the members with their settings and best held-out success.
"""

from __future__ import annotations

import csv
import io
import itertools
import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from navbench.errors import InputError
from navbench.io import inside, safe_file_name, write_atomic
from navbench.overrides import parse_assignment
from navbench.training.config import load_train_config
from navbench.training.state import RunState


def members(seeds: Sequence[int], grid: Sequence[str]) -> list[tuple[str, list[str]]]:
    """``(name, overrides)`` of every member: the seeds times the grid's combinations.

    ``grid`` entries read ``key=v1,v2,...`` (``hyperparams.learning_rate=1e-4,3e-4``).
    """
    axes = []
    for entry in grid:
        keys, raw = parse_assignment(entry, "--grid")
        values = raw.split(",") if isinstance(raw, str) else [raw]
        if isinstance(raw, list):
            values = raw
        axes.append([f"{'.'.join(keys)}={v}" for v in values])
    out = []
    for seed in seeds:
        for combo in itertools.product(*axes) if axes else [()]:
            label = "_".join([f"seed{seed}"] + [c.split(".")[-1] for c in combo])
            out.append((safe_file_name(label.replace("=", "-")), [f"seed={seed}", *combo]))
    return out


def train_member(algo: str, difficulty: str, overrides: list[str], run_dir: str) -> dict[str, Any]:
    """Train one member (in a worker process or a Ray task)."""
    from navbench.training.loop import train

    config = load_train_config(algo, difficulty, overrides=overrides)
    train(config, Path(run_dir), progress_bar=False)
    state = RunState.load(Path(run_dir))
    best = state.best or {}
    return {
        "run": Path(run_dir).name,
        "overrides": " ".join(overrides),
        "timesteps": state.timesteps,
        "best_success_rate": best.get("success_rate"),
        "best_at": best.get("timesteps"),
        "wall_clock_s": round(state.wall_clock_s, 1),
    }


def run_sweep(
    algo: str,
    difficulty: str,
    plan: list[tuple[str, list[str]]],
    out: Path,
    backend: str = "local",
    workers: int = 2,
    address: str | None = None,
    common: Sequence[str] = (),
) -> list[dict[str, Any]]:
    """Train every member of ``plan`` under ``out``; returns their summaries (plan order)."""
    for _, overrides in plan:  # refuse a bad key before any training starts
        load_train_config(algo, difficulty, overrides=[*common, *overrides])
    jobs = [
        (algo, difficulty, [*common, *overrides], str(inside(out, name)))
        for name, overrides in plan
    ]
    if backend == "ray":
        try:
            import ray
        except ImportError:
            raise InputError("--backend ray needs Ray: pip install 'navbench[ray]'") from None
        if not ray.is_initialized():
            ray.init(
                address=address,
                include_dashboard=False,
                log_to_driver=False,
                configure_logging=False,
            )
        remote = ray.remote(train_member)
        results = ray.get([remote.remote(*job) for job in jobs])
    elif backend == "local":
        context = multiprocessing.get_context("forkserver")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            results = list(pool.map(train_member, *zip(*jobs)))
    else:
        raise InputError(f"backend must be 'local' or 'ray', got {backend!r}")
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(results[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(results)
    write_atomic(out / "sweep.csv", buffer.getvalue())
    return results
