"""The state of a training run, kept in its ``config.json`` beside the resolved configuration.

It records where the run is (the curriculum stage, the step count), what happened (promotions,
the best evaluation, the warm start) and how (the command, wall-clock time), so that
``--resume`` continues exactly where an interrupted run stopped.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from navbench import __version__
from navbench.errors import InputError
from navbench.io import write_atomic
from navbench.validation import from_mapping


@dataclass
class RunState:
    """Where a training run is and what it has done so far."""

    stages: list[str]
    """Difficulties trained in order (one, or the curriculum's)."""
    stage: int = 0
    """Index into ``stages`` of the stage being trained."""
    promotions: list[dict[str, Any]] = field(default_factory=list)
    """Curriculum promotions: ``{"timesteps", "to", "success_rate"}`` each."""
    timesteps: int = 0
    """Environment steps trained so far."""
    resumes: int = 0
    """How many times the run was resumed (each resume reseeds the environments)."""
    command: str | None = None
    """The command line that started (or last resumed) the run."""
    cloned: dict[str, Any] | None = None
    """What the warm start did (episodes, teacher successes, samples, losses), if any."""
    last_eval: int | None = None
    """Step count of the latest held-out evaluation."""
    best: dict[str, Any] | None = None
    """The best evaluation on the final stage: ``{"timesteps", "success_rate", "ratio"}``."""
    wall_clock_s: float = 0.0
    """Training time summed over every start of the run."""
    interrupted: bool = False
    """Whether the latest start ended on Ctrl-C."""

    @property
    def difficulty(self) -> str:
        """The difficulty being trained."""
        return self.stages[self.stage]

    def save(self, run_dir: Path, config: dict[str, Any]) -> None:
        """Write ``config.json``: the version, the resolved configuration and this state."""
        blob = {"navbench_version": __version__, "config": config, "state": self.to_dict()}
        write_atomic(Path(run_dir) / "config.json", json.dumps(blob, indent=2) + "\n")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def load(cls, run_dir: Path) -> RunState:
        """The state kept in ``run_dir/config.json``.

        Raises:
            InputError: when the file is missing, not JSON, or holds unknown state keys.
        """
        path = Path(run_dir) / "config.json"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))["state"]
        except FileNotFoundError:
            raise InputError(f"{path}: no such file; is {run_dir} a training run?") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as exc:
            raise InputError(f"{path}: not a training run's config.json: {exc}") from None
        return from_mapping(cls, data, f"{path}: state")
