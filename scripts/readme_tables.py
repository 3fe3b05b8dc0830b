"""The README's claims, from the results of ``examples/conditions.toml``,
``examples/unicycle.toml`` and ``examples/real_maps.toml`` that the project ships, and the
crowd tables of ``docs/conditions.md``, from those of ``examples/crowds.toml``.

``docs/results/conditions/`` holds ``episodes.csv.gz``, ``baselines.csv`` and ``manifest.json``
of one run of the main job's conditions at 300 scenarios each, on test maps;
``docs/results/unicycle/`` the same of the unicycle robot's 200 test tasks, and
``docs/results/real_maps/`` of the real maps' 10 test problems each, ``docs/results/crowds/``
of the crowd-density sweep's 50 test scenarios a level. This script
renders the README's sentences and tables from the episodes, with navbench's own statistics,
and writes them between the README's ``<!-- results:NAME -->`` and ``<!-- /results:NAME -->``
markers; ``--check`` only says whether the README holds what the results give
(``tests/test_readme.py`` runs it). Only rows of test maps are used: a row of a development or
training map stops the script.

Usage: ``python scripts/readme_tables.py [--check]`` (after ``navbench benchmark
examples/conditions.toml --out results/conditions``, then copying its episodes.csv gzipped,
baselines.csv and manifest.json in, to take new results in).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from navbench.io import load_episodes
from navbench.report.pairs import ALPHA, pairwise
from navbench.report.summary import markdown
from navbench.report.text import interval_text
from navbench.report.wins import (
    LEADING_HEADER,
    decision_statement,
    leading_rows,
    sentences,
    where_each_wins,
)
from navbench.stats import summarise_method
from navbench.stats.differences import fewest_discordant

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results" / "conditions"
UNICYCLE = ROOT / "docs" / "results" / "unicycle"
REAL_MAPS = ROOT / "docs" / "results" / "real_maps"
CROWDS = ROOT / "docs" / "results" / "crowds"
REPLICATION = ROOT / "docs" / "results" / "replication"
BARN = ROOT / "docs" / "results" / "barn"
QUESTION = ROOT / "docs" / "results" / "crowd_question"
README = ROOT / "README.md"
CONDITIONS_PAGE = ROOT / "docs" / "conditions.md"


def wins_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The compact table of each condition's best set, then one sentence per condition: who
    is best there, whom they beat and by how much."""
    standings = where_each_wins(rows)
    said = "\n".join(f"- {text}" for text in sentences(standings).values())
    return markdown(LEADING_HEADER, leading_rows(standings)) + "\n\n" + said


def question_best(rows: Sequence[Mapping[str, Any]]) -> str:
    """The question's best set in its two settings, judged in the family of all its rows (the
    unicycle twins' and every verdict's sentence are on the conditions page)."""
    table = leading_rows(where_each_wins(rows))
    return markdown(LEADING_HEADER, [row for row in table if "unicycle" not in str(row[0])])


def thesis_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The thesis comparison: the thesis's methods on 300 hard maps, the map known."""
    thesis = [r for r in rows if r["difficulty"] == "hard" and r.get("variation") == "default"]
    header = (
        "method",
        "success (95 % CI)",
        "path px, solved",
        "optimality ratio",
        "steps ratio",
        "SPL",
        "failures",
    )
    methods = dict.fromkeys(r["algorithm"] for r in thesis)
    summaries = {m: summarise_method([r for r in thesis if r["algorithm"] == m]) for m in methods}
    table = []
    for method in sorted(methods, key=lambda m: -(summaries[m]["spl"] or 0.0)):
        s = summaries[method]
        failures = ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in s["failures"].items())
        table.append(
            [
                seeds_label(method, thesis),
                interval_text(s["success"]),
                f"{s['path_length_mean'].value:.1f}",
                f"{s['optimality_ratio_mean'].value:.3f}",
                f"{s['steps_ratio_mean'].value:.3f}",
                f"{s['spl']:.3f}",
                failures or "none",
            ]
        )
    return markdown(header, table)


def unicycle_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The unicycle robot's methods on the same test tasks, a method a row and a condition a
    column (success and mean SPL), the discrete policy on the primitives robot beside them in
    the map-known column; then the sentences of its conditions and of the two robots paired on
    the same tasks, in seconds (each robot's own top speed would make two clocks)."""
    conditions = [c for c in dict.fromkeys(str(r.get("variation")) for r in rows) if c != "default"]
    titles = [condition_title(c).removeprefix("the unicycle robot, ") for c in conditions]
    # Where each column's rows come from, per robot: the primitives ran the map known only.
    sources = {
        "unicycle": {c: c for c in conditions},
        "primitives": {"unicycle-known": "default"},
    }
    table = []
    for robot, source in sources.items():
        subset = [r for r in rows if r.get("variation") in source.values()]
        for method in dict.fromkeys(r["algorithm"] for r in subset):
            mine = [r for r in subset if r["algorithm"] == method]
            label = seeds_label(method, mine)
            cells = [label if robot == "unicycle" else f"{label}, the primitives robot"]
            for condition in conditions:
                own = [r for r in mine if r.get("variation") == source.get(condition)]
                cells.append(_success_and_spl(own))
            table.append(cells)
    robot_rows = [r for r in rows if r.get("variation") != "default"]
    said = "\n".join(
        f"- {text}" for text in sentences(where_each_wins(robot_rows + both_robots(rows))).values()
    )
    note = "Success / mean SPL, on the same tasks in every column."
    return markdown(["method", *titles], table) + "\n\n" + note + "\n\n" + said


def _success_and_spl(rows: Sequence[Mapping[str, Any]]) -> str:
    """``success / mean SPL`` of ``rows``, or empty where a method does not run."""
    if not rows:
        return ""
    s = summarise_method(rows)
    return f"{s['success'].value:.2f} / {s['spl']:.3f}"


def seeds_label(method: str, rows: Sequence[Mapping[str, Any]]) -> str:
    """``method``, with the number of training seeds behind its rows where there are several
    (a recipe's rows: its failures are counted over every seed's episodes)."""
    seeds = {r.get("training_seed") for r in rows if r["algorithm"] == method}
    seeds.discard(None)
    return f"{method} ({len(seeds)} seeds)" if len(seeds) > 1 else method


def both_robots(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The primitives robot's rows and the unicycle's with the map known as one condition,
    paired on the same tasks: each method named with its robot, efficiency in seconds."""
    out = []
    for r in rows:
        robot = {"default": "primitives", "unicycle-known": "unicycle"}.get(str(r["variation"]))
        if robot is not None:
            out.append(dict(r, variation="robots-known", algorithm=f"{r['algorithm']}-{robot}"))
    return out


def real_maps_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Success on each real map, the map known and unknown: a method a row, a map and
    condition a column (empty where the method does not run), then the settings the maps
    chose."""
    columns = {}
    for r in rows:
        condition = "unknown" if str(r["variation"]).endswith("unknown") else "known"
        columns.setdefault((str(r["suite"]), str(r["variation"])), condition)
    header = ["method"] + [f"{suite.split('-', 1)[1]}, {c}" for (suite, _), c in columns.items()]
    table = []
    for method in dict.fromkeys(r["algorithm"] for r in rows):
        cells = [method]
        for suite, variation in columns:
            own = [
                r
                for r in rows
                if r["algorithm"] == method and r["suite"] == suite and r["variation"] == variation
            ]
            cells.append(f"{summarise_method(own)['success'].value:.2f}" if own else "")
        table.append(cells)
    # The settings each map chose, the grid planners' and the sampling planners' together.
    settings: dict[str, dict[str, None]] = {}
    for r in rows:
        parts = settings.setdefault(str(r["suite"]).split("-", 1)[1], {})
        parts.update(dict.fromkeys(p for p in str(r.get("settings") or "").split("; ") if p))
    said = "; ".join(f"{name}: {', '.join(parts)}" for name, parts in settings.items())
    return markdown(header, table) + f"\n\nSuccess over 10 problems each. The settings: {said}."


def barn_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """BARN's test worlds, a method a row and the map known and unknown a column (success, mean
    BARN score, mean time of the solved), the published Gazebo baseline beside them."""
    conditions = {"barn-known": "the map known", "barn-unknown": "the map unknown"}
    header = ["method", *conditions.values()]
    # BARN's published baseline, as the challenge's repository gives it (shipped beside the
    # rows): its DWA is given no map, a costmap from its laser.
    published = json.loads((BARN / "published.json").read_text(encoding="utf-8"))
    table = [
        [
            f"{published['method']} (published: {published['worlds']} of BARN's own worlds, "
            f"{published['runs_per_world']} runs each)",
            "",
            f"{published['success']:.3f} / {published['score']:.4f} / {published['time_s']:.1f}",
        ]
    ]
    for method in dict.fromkeys(r["algorithm"] for r in rows):
        mine = [r for r in rows if r["algorithm"] == method]
        cells = [seeds_label(method, mine)]
        for condition in conditions:
            cells.append(_barn_cell([r for r in mine if r["variation"] == condition]))
        table.append(cells)
    return markdown(header, table)


def _barn_cell(rows: Sequence[Mapping[str, Any]]) -> str:
    """``success / mean score / mean time of the solved`` of ``rows`` (empty where the method
    does not run)."""
    if not rows:
        return ""
    s = summarise_method(rows)  # its time_s_mean is over the solved episodes
    time = "n/a" if s["time_s_mean"] is None else f"{s['time_s_mean'].value:.1f}"
    return f"{s['success'].value:.3f} / {s['barn_score_mean'].value:.4f} / {time}"


def barn_verdicts(rows: Sequence[Mapping[str, Any]]) -> str:
    """The verdicts of each BARN condition, as the README's other conditions have them."""
    return "\n".join(f"- {text}" for text in sentences(where_each_wins(rows)).values())


def crowds_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Success at each crowd density: a method a row, a layout and count a column."""
    levels = list(dict.fromkeys(str(r["variation"]) for r in rows))
    header = ["method"] + [level.replace("/pedestrians=", ", ") for level in levels]
    table = []
    for method in dict.fromkeys(r["algorithm"] for r in rows):
        cells = [method]
        for level in levels:
            own = [r for r in rows if r["algorithm"] == method and r["variation"] == level]
            cells.append(f"{summarise_method(own)['success'].value:.2f}")
        table.append(cells)
    return markdown(header, table)


def social_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The social metrics among 10 pedestrians, each layout: means over the episodes (time to
    the goal over those solved), then the sentences of every level."""
    header = (
        "layout",
        "method",
        "success",
        "pedestrian collisions",
        "min distance, px",
        "personal space, share of time",
        "personal-space entries per s",
        "time to goal, s",
        "pedestrians' delay, s",
    )
    table = []
    for level in ("circle/pedestrians=10", "rectangles/pedestrians=10"):
        subset = [r for r in rows if r["variation"] == level]
        for method in dict.fromkeys(r["algorithm"] for r in subset):
            own = [r for r in subset if r["algorithm"] == method]
            cells = [_mean(own, name) for name in SOCIAL_SHOWN]
            table.append([level.split("/")[0], method, *cells])
    said = "\n".join(f"- {text}" for text in sentences(where_each_wins(rows)).values())
    return markdown(header, table) + "\n\n" + said


def question_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Issue 40's question (examples/crowd_question.toml): each condition's methods with their
    success, collisions, time to the goal and social metrics (means over the episodes, every
    training seed's for a recipe), then the paired tests' verdicts of each condition."""
    header = (
        "condition",
        "method",
        "success",
        "collisions",
        "pedestrian collisions",
        "time to goal, s",
        "min distance, px (m on the unicycle)",
        "personal space, share of time",
        "pedestrians' delay, s",
    )
    shown = (
        "success",
        "collision",
        "pedestrian_collisions",
        "time_to_goal",
        "min_pedestrian_distance",
        "personal_space_share",
        "pedestrian_delay_s",
    )
    table = []
    for level in dict.fromkeys(str(r["variation"]) for r in rows):
        subset = [r for r in rows if r["variation"] == level]
        for method in dict.fromkeys(r["algorithm"] for r in subset):
            own = [dict(r, collision=float(r["outcome"] == "collision")) for r in subset
                   if r["algorithm"] == method]  # fmt: skip
            cells = [_mean(own, name) for name in shown]
            table.append([level, seeds_label(method, subset), *cells])
    said = "\n".join(f"- {text}" for text in sentences(where_each_wins(rows)).values())
    return markdown(header, table) + "\n\n" + said


#: The social table's columns after the method, as the rows name them.
SOCIAL_SHOWN = (
    "success",
    "pedestrian_collisions",
    "min_pedestrian_distance",
    "personal_space_share",
    "personal_space_entries_per_s",
    "time_to_goal",
    "pedestrian_delay_s",
)


def _mean(rows: Sequence[Mapping[str, Any]], name: str) -> str:
    values = [float(r[name]) for r in rows if r.get(name) not in (None, "")]
    values = [v for v in values if v == v]  # NaN: an empty cell
    return f"{sum(values) / len(values):.2f}" if values else "n/a"


def condition_title(variation: str) -> str:
    from navbench.report.text import VARIATION_TITLES

    return VARIATION_TITLES.get(variation, variation)


def power_sentence(rows: Sequence[Mapping[str, Any]]) -> str:
    """The decision rule and its family, and how large a success difference the table's
    scenarios could detect at all: the fewest discordant scenarios, all one way, that pass
    Holm's strictest step (McNemar's exact p of k against 0 is 2^(1-k))."""
    pairs = pairwise(rows)
    family = pairs[0].family.tests
    needed = fewest_discordant(ALPHA, family)
    sizes = sorted({p.episodes for p in pairs})
    shown = ", ".join(f"{needed / n:.2f} at n = {n}" for n in sizes)
    return (
        f"{decision_statement(pairs)} A difference in success is significant only when at "
        f"least {needed} scenarios are solved by one method and not the other, all the same "
        f"way: the smallest detectable difference is {shown}."
    )


def replication_block(rows: Sequence[Mapping[str, Any]]) -> str:
    """The share of the claims' verdicts that held on the second range (``scripts/
    replication.py`` lists each)."""
    from navbench.report.replication import replicate, replication_sentence

    first = test_rows(load_episodes(str(RESULTS / "episodes.csv.gz")))
    return replication_sentence(replicate(first, rows))


def test_rows(rows: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """``rows``, all of test maps: the README quotes nothing tuned or trained on."""
    other = sorted({str(r["seed_family"]) for r in rows} - {"test"})
    if other:
        raise SystemExit(f"the shipped results hold rows of {', '.join(other)} maps")
    return list(rows)


#: Each marked block: the shipped results it is rendered from, how, and the page it is on.
TABLES = {
    "wins": (RESULTS, wins_table, README),
    "power": (RESULTS, power_sentence, README),
    "thesis": (RESULTS, thesis_table, README),
    "unicycle": (UNICYCLE, unicycle_table, README),
    "real_maps": (REAL_MAPS, real_maps_table, README),
    "crowds": (CROWDS, crowds_table, CONDITIONS_PAGE),
    "social": (CROWDS, social_table, CONDITIONS_PAGE),
    "replication": (REPLICATION, replication_block, README),
    "barn": (BARN, barn_table, README),
    "barn_verdicts": (BARN, barn_verdicts, CONDITIONS_PAGE),
    "crowd_question": (QUESTION, question_table, CONDITIONS_PAGE),
    "crowd_question_best": (QUESTION, question_best, README),
}


def render(
    page: str, results: Mapping[Path, Sequence[Mapping[str, Any]]], path: Path = README
) -> str:
    """``page`` (the text of ``path``) with every marked table of that page rendered anew from
    the ``results`` of its folder."""
    for name, (folder, table, where) in TABLES.items():
        if where != path or folder not in results:
            continue
        pattern = re.compile(rf"(<!-- results:{name} -->\n).*?(<!-- /results:{name} -->)", re.S)
        if not pattern.search(page):
            raise SystemExit(f"{path.name} has no <!-- results:{name} --> block")
        rendered = table(results[folder])
        page = pattern.sub(lambda m, t=rendered: m.group(1) + t + "\n" + m.group(2), page)
    return page


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say if the README is current")
    args = parser.parse_args(argv)
    # A second range ships once the claims' range has been run with it (the replication).
    results = {
        folder: test_rows(load_episodes(str(folder / "episodes.csv.gz")))
        for folder in {folder for folder, _, _ in TABLES.values()}
        if (folder / "episodes.csv.gz").is_file()
    }
    stale = []
    for path in dict.fromkeys(where for _, _, where in TABLES.values()):
        text = path.read_text(encoding="utf-8")
        fresh = render(text, results, path)
        if fresh != text:
            stale.append(path.name)
            if not args.check:
                path.write_text(fresh, encoding="utf-8")
    if args.check and stale:
        print(f"{', '.join(stale)}: the tables differ from docs/results: run this script")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
