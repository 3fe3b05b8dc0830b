"""A killed run resumes and ends with exactly the rows of an uninterrupted run."""

import contextlib
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import frozen, processes, wait_continuing, wait_for
from navbench.cli import main

ARGS = [
    "evaluate",
    "--algo",
    "astar,rrtstar",
    "--budget",
    "1500",
    "--difficulty",
    "hard",
    "--episodes",
    "10",
    "--seed",
    "300",
    "--no-progress",
]


def rows_without_timing(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        row.pop("planning_time_s")
        row.pop("decision_time_s")
    return rows


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    assert main([*ARGS, "--out", str(out)]) == 0
    return rows_without_timing(out / "episodes.csv")


def default_sigint():
    # A shell that starts a job in the background makes it ignore SIGINT, and children inherit
    # that; restore the default so that Python turns SIGINT into KeyboardInterrupt.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def stuck(process, errors):
    """What the run's group was doing when it did not end: each member's state and kernel wait
    channel, then the Python stacks of the run's threads (faulthandler, on SIGABRT)."""
    members = []
    for pid, group, state in processes():
        if group == process.pid:
            with contextlib.suppress(OSError):
                wchan = Path(f"/proc/{pid}/wchan").read_text()
                members.append(f"{pid} {state} {wchan}")
    with contextlib.suppress(ProcessLookupError, subprocess.TimeoutExpired):
        os.kill(process.pid, signal.SIGABRT)
        process.wait(timeout=10)
    return f"members {members}; stderr:\n{errors.read_text()[-6000:]}"


def journal_lines(out):
    journals = list(out.glob(".journal-*.jsonl"))
    return len(journals[0].read_text().splitlines()) if journals else 0


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sig", "workers"), [(signal.SIGKILL, "1"), (signal.SIGINT, "1"), (signal.SIGKILL, "2")]
)
def test_killed_run_resumes_to_identical_rows(tmp_path, uninterrupted, sig, workers):
    out = tmp_path / "out"
    # stderr goes to a file, not a pipe: a pipe nobody reads until the run ends blocks the run
    # once it fills, and a process of the group that outlives the run would hold it open.
    errors = tmp_path / "stderr.txt"
    with errors.open("w") as stderr:
        process = subprocess.Popen(
            [sys.executable, "-m", "navbench.cli", *ARGS, "--out", str(out), "--workers", workers],
            env={**os.environ, "SDL_VIDEODRIVER": "dummy", "PYTHONFAULTHANDLER": "1"},
            stderr=stderr,
            start_new_session=True,
            preexec_fn=default_sigint,
        )
    wait_for(lambda: journal_lines(out) >= 4, "the header and 3 scenarios in the journal")
    with frozen(process.pid):  # the signal lands on a run with 3 to 9 scenarios done
        os.killpg(process.pid, sig) if sig == signal.SIGKILL else process.send_signal(sig)
    try:
        wait_continuing(process, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the run did not end within 60 s of its signal: {stuck(process, errors)}")
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)  # whatever of the group outlived the run
    assert process.returncode != 0
    if sig == signal.SIGINT:
        assert "run the same command with --resume" in errors.read_text()
    assert not (out / "episodes.csv").exists()  # nothing half-written
    done = journal_lines(out) - 1
    assert 3 <= done < 10
    assert main([*ARGS, "--out", str(out), "--workers", workers]) == 2  # refuses to start over
    assert main([*ARGS, "--out", str(out), "--workers", workers, "--resume"]) == 0
    assert rows_without_timing(out / "episodes.csv") == uninterrupted
    assert not list(out.glob(".journal-*.jsonl"))


def test_a_torn_last_line_is_dropped_and_a_foreign_journal_refused(tmp_path, uninterrupted):
    out = tmp_path / "out"
    assert main([*ARGS, "--out", str(out)]) == 0
    run_file = next(out.glob("run-*.json"))
    run_id = json.loads(run_file.read_text())["run_id"]
    journal = out / f".journal-{run_id}.jsonl"
    journal.write_text(json.dumps({"run_id": run_id}) + "\n" + '{"index": 0, "optim')
    (out / "episodes.csv").unlink()
    assert main([*ARGS, "--out", str(out), "--resume"]) == 0
    assert rows_without_timing(out / "episodes.csv") == uninterrupted
    journal.write_text(json.dumps({"run_id": "someone-else"}) + "\n")
    assert main([*ARGS, "--out", str(out), "--resume"]) == 2
    assert main([*ARGS, "--out", str(tmp_path / "fresh"), "--resume"]) == 2


@pytest.mark.slow
def test_a_second_run_beside_a_live_one_is_refused_without_harming_it(tmp_path):
    out = tmp_path / "out"
    # Long enough that both second attempts start while the first is going (checked below).
    args = [*ARGS[: ARGS.index("--episodes") + 1], "60", *ARGS[ARGS.index("--episodes") + 2 :]]
    first = subprocess.Popen(
        [sys.executable, "-m", "navbench.cli", *args, "--out", str(out)],
        env={**os.environ, "SDL_VIDEODRIVER": "dummy"},
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    wait_for(lambda: journal_lines(out) >= 2, "the first run's first scenario in its journal")
    # Stopped, the first run is live (it holds the folder) however fast the machine is.
    with frozen(first.pid):
        for extra in ([], ["--resume"]):  # neither starting over nor "resuming" a live run
            second = subprocess.run(
                [sys.executable, "-m", "navbench.cli", *args, "--out", str(out), *extra],
                capture_output=True,
                text=True,
            )
            assert second.returncode == 2
            assert "another run of this command is in progress" in second.stderr
            assert "interrupted" not in second.stderr
    first.wait(timeout=600)
    assert first.returncode == 0, first.stderr.read()
    with open(out / "episodes.csv", newline="") as handle:
        assert len(list(csv.DictReader(handle))) == 2 * 60  # two methods, every scenario once
    assert not list(out.glob(".journal-*.jsonl"))


def _stat(pid):
    """(state, parent pid) of a process from /proc, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return fields[0], int(fields[1])


def alive(pid):
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"


def children(pid):
    found = []
    for entry in filter(str.isdigit, os.listdir("/proc")):
        stat = _stat(entry)
        if stat is not None and stat[0] != "Z" and stat[1] == pid:
            found.append(int(entry))
    return found


def command_line(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as handle:
            return handle.read().decode(errors="replace")
    except OSError:
        return ""


def pool_workers(pid):
    """The pool's worker processes under ``pid``: its children, less multiprocessing's
    resource tracker, or the forkserver's children when the pool starts workers from one."""
    kids = [c for c in children(pid) if "resource_tracker" not in command_line(c)]
    servers = [c for c in kids if "forkserver" in command_line(c)]
    return children(servers[0]) if servers else kids


def kill(pid):
    """SIGKILL ``pid``, if it has not ended (and been reaped) since it was listed."""
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)


def planner_queries(pid):
    """The OMPL planners' per-query processes: the children of the pool's workers."""
    return [q for w in pool_workers(pid) for q in children(w)]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("algorithms", "episodes", "victim"),
    [
        ("astar,rrtstar", 10, pool_workers),
        ("ppo", 40, pool_workers),
        ("rrtstar", 10, planner_queries),
    ],
)
def test_a_killed_worker_ends_the_run_cleanly_and_it_resumes(
    tmp_path, algorithms, episodes, victim
):
    # The last --algo and --episodes win over those in ARGS.
    args = [*ARGS, "--algo", algorithms, "--episodes", str(episodes)]
    reference = tmp_path / "reference"
    assert main([*args, "--out", str(reference)]) == 0
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "navbench.cli", *args, "--out", str(out), "--workers", "2"],
        env={**os.environ, "SDL_VIDEODRIVER": "dummy"},
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        targets = []

        def found_victim():
            if journal_lines(out) >= 3:  # the header and 2 scenarios
                targets[:] = victim(process.pid)
            return bool(targets)

        wait_for(found_victim, "2 scenarios done and a process to kill")
        workers = pool_workers(process.pid)
        kill(targets[0])
        # A planner's query lives a fraction of a second and may have ended before the signal
        # reached it, so queries are killed until the run ends (a worker lives for the run).
        while victim is planner_queries and process.poll() is None:
            for query in planner_queries(process.pid):
                kill(query)
            time.sleep(0.01)
        _, stderr = process.communicate(timeout=60)
        assert process.returncode == 2, stderr
        assert "killed" in stderr or "died" in stderr
        assert "--resume" in stderr and "Traceback" not in stderr
        wait_for(lambda: not any(map(alive, workers)), "the workers to end", timeout=10)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert not (out / "episodes.csv").exists()
    assert 2 <= journal_lines(out) - 1 < episodes
    assert main([*args, "--out", str(out), "--workers", "2", "--resume"]) == 0
    assert rows_without_timing(out / "episodes.csv") == rows_without_timing(
        reference / "episodes.csv"
    )
