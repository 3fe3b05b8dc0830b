"""Shared fixtures. pygame runs headless in every test."""

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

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


ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def plugin_path(tmp_path_factory):
    """``examples/plugin`` installed, as pip installs it, into a folder of its own: put it on
    PYTHONPATH and its entry point registers the method ``straight``."""
    target = tmp_path_factory.mktemp("plugin")
    # Built from a copy: test processes that install it at once would share its build folder.
    source = tmp_path_factory.mktemp("plugin-source") / "plugin"
    shutil.copytree(
        ROOT / "examples" / "plugin", source, ignore=shutil.ignore_patterns("build", "*.egg-info")
    )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--target",
            str(target),
            str(source),
        ],
        check=True,
        capture_output=True,
    )
    return target


#: Debian's headless Chromium and its driver (a test tool's own browser download cannot work
#: here); the browser tests skip without them.
CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")


def headless_chromium(user_data: Path, capabilities: dict | None = None):
    """A Selenium driver of Debian's Chromium, headless as root, with a fresh profile in
    ``user_data`` and no network of its own (updates, sync, first-run pages off)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={user_data}",
    ):
        options.add_argument(flag)
    options.binary_location = CHROMIUM
    for name, value in (capabilities or {}).items():
        options.set_capability(name, value)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def run_navbench(args, cwd, extra_path=None, timeout=600):
    """``navbench ARGS`` in a fresh interpreter (optionally with ``extra_path`` importable)."""
    env = dict(os.environ)
    if extra_path is not None:
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(extra_path), env.get("PYTHONPATH")]))
    return subprocess.run(
        [sys.executable, "-m", "navbench.cli", *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def shipped_card(
    model: str,
    algo: str,
    flags: str = "",
    overrides: tuple[str, ...] = (),
    difficulty: str = "hard",
):
    """The card of the shipped ``models/<model>.pt``, checked against what it claims: one
    ``navbench train --algo ALGO FLAGS--seed N`` command retrains it (its configuration is the
    recipe's, with ``overrides``, at that seed), and its weights hash is the file's. Returns the
    card, the recipe's configuration and the seed."""
    import hashlib
    import json
    import re

    import navbench
    from navbench.training.config import load_train_config

    folder = Path(navbench.__file__).parent / "models"
    card = json.loads((folder / f"{model}.json").read_text())
    command = re.fullmatch(
        rf"navbench train --algo {algo} {flags}--seed (\d+) --out \S+ \(.*\)", card["trained_with"]
    )
    assert command, card["trained_with"]  # nothing set beside the section but the seed
    seed = int(command[1])
    assert card["training_seed"] == seed  # the rows' training_seed comes from it
    config = load_train_config(algo, difficulty, overrides=[*overrides, f"seed={seed}"])
    assert config.to_dict() == card["config"]  # every field, the hyperparameters resolved
    weights = (folder / f"{model}.pt").read_bytes()
    assert hashlib.sha256(weights).hexdigest() == card["model_sha256"]
    return card, config, seed


def wait_for(condition, what, timeout=120.0):
    """Block until ``condition()`` holds, or fail naming ``what``: a test waits for the state
    it needs (a file, a line in it, a process), never for a length of time. The condition is
    checked every 10 ms; ``timeout`` only bounds a run that never gets there."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"waited {timeout:g} s for {what}")
        time.sleep(0.01)


@contextlib.contextmanager
def frozen(process_group):
    """The process group stopped (SIGSTOP) inside the block and continued after it, so that
    what a test checks of it cannot change while it checks."""
    os.killpg(process_group, signal.SIGSTOP)
    try:
        yield
    finally:
        os.killpg(process_group, signal.SIGCONT)
        _continue_stragglers(process_group)


def wait_continuing(process, timeout):
    """Wait for ``process`` (a group's leader) to end, continuing any member of its group
    still stopped: a child forked as the group stopped may take its SIGSTOP after the group's
    SIGCONT, and stay stopped with its parent waiting on it.

    Raises:
        subprocess.TimeoutExpired: when it has not ended within ``timeout`` seconds.
    """
    deadline = time.monotonic() + timeout
    while process.poll() is None:
        if time.monotonic() > deadline:
            raise subprocess.TimeoutExpired(process.args, timeout)
        _continue_stragglers(process.pid)
        time.sleep(0.1)
    return process.returncode


def _continue_stragglers(process_group):
    """Continue any member of the group still stopped. A process forked as the group was
    stopped (an OMPL planner's child, which its parent then waits for) has been seen to miss
    the group's SIGCONT and stay stopped, its parent blocked on it for ever."""
    for _ in range(100):
        stopped = [
            pid for pid, group, state in processes() if group == process_group and state == "T"
        ]
        if not stopped:
            return
        for pid in stopped:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGCONT)
        time.sleep(0.01)


def processes():
    """``(pid, process group, state)`` of every process, from /proc."""
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()  # after the command's name
        yield int(entry.name), int(fields[2]), fields[0]
