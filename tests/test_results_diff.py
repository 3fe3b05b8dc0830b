"""scripts/results_diff.py on the shipped results: what moved between two runs, and a refusal
when the two do not hold the same tasks."""

from __future__ import annotations

import csv
import gzip
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "docs" / "results" / "crowd_question" / "episodes.csv.gz"


def diff(before: str, after: str) -> subprocess.CompletedProcess:
    script = ROOT / "scripts" / "results_diff.py"
    return subprocess.run(
        [sys.executable, str(script), before, after], capture_output=True, text=True, cwd=ROOT
    )


def shipped_rows() -> tuple[list[str], list[dict[str, str]]]:
    with gzip.open(SHIPPED, "rt", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        return list(reader.fieldnames or []), list(reader)


def write(path: Path, fields: list[str], rows: list[dict[str, str]]) -> str:
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    return str(path)


def test_a_run_against_itself_moves_nothing():
    result = diff(str(SHIPPED), str(SHIPPED))
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith("14 of 14 condition-method pairs unchanged")


def test_one_episode_changed_moves_its_pair_alone(tmp_path):
    fields, rows = shipped_rows()
    chosen = [r for r in rows if r["variation"] == "reacting" and r["algorithm"] == "orca_robot"]
    assert len(chosen) == 300
    first_won = next(r for r in chosen if r["success"] == "true")
    won = sum(r["success"] == "true" for r in chosen)
    first_won["success"] = "false"
    result = diff(str(SHIPPED), write(tmp_path / "after.csv", fields, rows))
    assert result.returncode == 0, result.stderr
    moved = [line for line in result.stdout.splitlines() if line.startswith("| reacting |")]
    hit = f"{sum(float(r['pedestrian_collisions'] or 0) > 0 for r in chosen) / 300:.2f}"
    before, after = f"{won / 300:.2f}", f"{(won - 1) / 300:.2f}"
    assert moved == [f"| reacting | orca_robot | 300 | {before} | {after} | {hit} | {hit} |"]
    assert "13 of 14 condition-method pairs unchanged" in result.stdout


def test_files_with_other_tasks_are_refused(tmp_path):
    fields, rows = shipped_rows()
    result = diff(str(SHIPPED), write(tmp_path / "after.csv", fields, rows[1:]))
    assert result.returncode != 0
    assert "different tasks: 1 rows only before, 0 only after" in result.stderr
