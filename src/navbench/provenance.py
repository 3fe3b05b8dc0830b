"""Where numbers came from: the software and the machine, for a manifest and a report.

Planning and decision times are wall-clock, so a comparison of them is only as good as the
record of what ran them: the package versions, the git commit, the CPU, the thread settings
and the load average when the record was made.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

from navbench._version import __version__

#: The packages whose versions shape the rows.
PACKAGES = (
    "navbench",
    "numpy",
    "numba",
    "gymnasium",
    "stable-baselines3",
    "torch",
    "shapely",
    "ompl",
    "scipy",
    "pandas",
    "matplotlib",
    "pygame",
    "ray",
    "rliable",
)


def machine() -> dict[str, Any]:
    """Versions, commit, host, CPU, threads and load average, now."""
    return {
        "navbench_version": __version__,
        "git_commit": git_commit(),
        "packages": package_versions(),
        "python": platform.python_version(),
        "host": platform.node(),
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cpu_count": os.cpu_count(),
        "load_average": _load_average(),
        "threads": {
            k: os.environ.get(k)
            for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
        },
    }


def package_versions() -> dict[str, str | None]:
    versions: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def git_commit() -> str | None:
    """The commit navbench runs from, when it runs from a git checkout."""
    return resolve_commit("HEAD", Path(__file__).resolve().parent)


def resolve_commit(reference: str, where: Path | None = None) -> str | None:
    """The commit a git reference (``HEAD``, a tag, a branch, a commit prefix) names in the
    checkout at ``where`` (the current folder by default), or ``None`` where it names none."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--verify", "--quiet", f"{reference}^{{commit}}"],
            cwd=where,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages (``None`` where the system has none)."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except (OSError, AttributeError):
        return None
