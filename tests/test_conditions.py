"""The conditions where classical assumptions break, as a benchmark runs them: the dynamic
window, map knowledge, sweeps and conditions of a benchmark file, and the where-each-method-
wins table."""

import csv
import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import box_scenario
from navbench.cli import main
from navbench.env.config import EnvConfig, env_config
from navbench.env.records import condition_record, condition_settings
from navbench.errors import InputError
from navbench.evaluation.benchmark import evaluations, load_spec, main_job
from navbench.evaluation.episode import run_episode
from navbench.evaluation.runner import Evaluation
from navbench.hashing import content_hash
from navbench.registry import MethodOptions, make_method
from navbench.report.wins import where_each_wins
from navbench.scenarios import generate_suite
from navbench.stats import holm

ROOT = Path(__file__).resolve().parents[1]


def test_dwa_drives_around_a_wall_with_the_map_and_counts_its_work():
    wall = box_scenario([(380, 150, 40, 300)], start=(100.0, 300.0), goal=(700.0, 300.0))
    dwa = make_method("dwa", MethodOptions())
    result = run_episode(dwa, wall, 0, EnvConfig())
    assert result.success
    assert result.replans == result.steps and result.nodes_expanded > result.steps
    assert result.planning_time_s > 0


def test_dwa_without_the_map_is_a_local_method_that_a_trap_can_hold():
    # A cup open away from the goal: the straight-line goal term leads into it.
    cup = box_scenario(
        [(400, 150, 30, 300), (250, 150, 150, 20), (250, 430, 150, 20)],
        start=(300.0, 300.0),
        goal=(700.0, 300.0),
    )
    known = run_episode(make_method("dwa", MethodOptions()), cup, 0, EnvConfig())
    sensed = run_episode(
        make_method("dwa", MethodOptions(map_knowledge="sensed")), cup, 0, EnvConfig()
    )
    assert known.success
    assert not sensed.success


def test_whole_map_planners_are_refused_on_a_sensed_map(tmp_path, capsys):
    suite = generate_suite("hard-random", 2, 5)
    with pytest.raises(InputError, match="astar plans on the whole map"):
        Evaluation(("astar",), suite, options=MethodOptions(map_knowledge="sensed"))
    Evaluation(("dstar_lite", "dwa", "ppo"), suite, options=MethodOptions(map_knowledge="sensed"))
    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "astar", "--episodes", "2", "--no-progress", "--out", str(out)]
    assert main([*argv, "--env", "map_knowledge=sensed"]) == 2
    assert "map_knowledge='sensed'" in capsys.readouterr().err
    for bad, named in (
        ("moving_obstacles=1000", "moving_obstacles"),
        ("obstacle_speed=-1", "obstacle_speed"),
        ("obstacle_speed=nan", "obstacle_speed"),
        ("moving_obstacles=true", "moving_obstacles"),
        ("map_knowledge=psychic", "map_knowledge"),
    ):
        assert main([*argv, "--env", bad]) == 2
        assert named in capsys.readouterr().err
    assert not out.exists()


def test_sweeps_and_conditions_of_a_benchmark_file(tmp_path):
    grid = tmp_path / "grid.toml"
    grid.write_text(
        'algorithms = ["astar", "dstar_lite"]\ndifficulties = ["hard-random"]\nepisodes = 2\n'
        '[[sweeps]]\nfield = "map_knowledge"\nlevels = ["full", "sensed"]\n'
        '[[sweeps]]\nfield = "obstacle_speed"\nlevels = [1, 3.5]\n'
        "env = { moving_obstacles = 2 }\n"
        '[[conditions]]\nname = "crowded"\nalgorithms = ["dwa"]\nepisodes = 3\n'
        "env = { moving_obstacles = 6 }\n"
    )
    spec, base = load_spec(grid)
    runs = {label.split(" / ")[1]: run for label, run in evaluations(spec, base)}
    assert list(runs) == [
        "map_knowledge=full",
        "map_knowledge=sensed",
        "obstacle_speed=1",
        "obstacle_speed=3.5",
        "crowded",
    ]
    # A* sits out the sensed level; every other level keeps it.
    assert runs["map_knowledge=sensed"].algorithms == ("dstar_lite",)
    assert runs["map_knowledge=full"].algorithms == ("astar", "dstar_lite")
    assert runs["obstacle_speed=3.5"].config.moving_obstacles == 2
    assert runs["obstacle_speed=3.5"].config.obstacle_speed == 3.5
    assert runs["crowded"].algorithms == ("dwa",) and len(runs["crowded"].suite) == 3
    for text, message in (
        ('[[conditions]]\nname = "x"\nalgorithms = ["astra"]\n', "unknown algorithm"),
        ('[[conditions]]\nname = "x"\nalgorithms = []\n', "at least one method"),
        (
            '[[conditions]]\nname = "x"\nalgorithms = ["dwa"]\n'
            '[[conditions]]\nname = "x"\nalgorithms = ["dwa"]\n',
            "names must be unique",
        ),
        ('[[sweeps]]\nfield = "ray_noise"\nlevels = [true]\n', "levels"),
    ):
        grid.write_text(text)
        with pytest.raises(InputError, match=message):
            load_spec(grid)


def test_the_main_job_adds_the_conditions_with_the_methods_that_fit_them():
    spec, base = load_spec(None)
    assert spec == main_job() and spec.training_seeds == "all"
    labels = [label for label, _ in evaluations(spec, base)]
    assert labels[0] == "hard-seed123 / default"
    conditions = {c.name: c for c in spec.conditions}
    robots = {"random": "primitives", "unicycle": "unicycle"}
    assert set(conditions) == {
        f"{robot}-{what}" for robot in robots for what in ("known", "unknown", "moving")
    } | {"random-noisy", "random-crowd", "random-crowd-invisible"}
    # Among pedestrians, CrowdNav's ORCA baseline (told their states) beside those that see rays,
    # with the pedestrians reacting to the robot and, as in CrowdNav, not seeing it.
    crowd = conditions["random-crowd"]
    assert crowd.env["pedestrians"] > 0 and "orca_robot" in crowd.algorithms
    invisible = conditions["random-crowd-invisible"]
    assert invisible.env == {**crowd.env, "pedestrians_see_robot": False}
    assert invisible.algorithms == crowd.algorithms
    # Every learned method runs all of its recipe's training seeds.
    assert spec.training_seeds == "all"
    # ... and the policy trained among them beside the one that never met a pedestrian.
    assert {"ppo", "ppo_crowd", "dwa"} <= set(crowd.algorithms)
    for name, condition in conditions.items():
        # Each robot's shipped learned policy: the discrete PPO, the continuous SAC.
        learner = "sac" if name.startswith("unicycle") else "ppo"
        assert learner in condition.algorithms and condition.difficulty == "hard-random"
        assert condition.env.get("action", "primitives") == robots[name.split("-")[0]]
        if name.endswith("unknown"):
            assert "astar" not in condition.algorithms
            assert condition.env["map_knowledge"] == "sensed"
    # The unicycle's conditions run its field controllers and its own policy.
    for name in ("unicycle-known", "unicycle-moving"):
        assert set(conditions[name].algorithms) == {"sac", "astar", "dwa", "mppi"}


def _rows(method, successes, spl_length=100.0):
    return [
        {
            "algorithm": method,
            "difficulty": "hard",
            "variation": "default",
            "scenario_hash": f"s{i}",
            "seed": i,
            "success": ok,
            "path_length": spl_length,
            "optimal_length": 100.0,
        }
        for i, ok in enumerate(successes)
    ]


def test_the_wins_table_pairs_episodes_and_tests_them():
    n = 300  # enough for TOST to call all-solved methods equivalent within 5 points
    rows = (
        _rows("best", [True] * n)
        + _rows("weak", [True] * 60 + [False] * (n - 60))
        + _rows("same", [True] * n, spl_length=100.0)
        + _rows("longer", [True] * n, spl_length=125.0)
    )
    standings = {s.method: s for s in where_each_wins(rows)}
    assert standings["best"].verdict == "best (leads)" and standings["best"].versus is None
    weak = standings["weak"].versus
    assert weak.pair.discordant == (240, 0) and weak.sign == -1  # the pair is (best, weak)
    # McNemar: 240 discordant episodes, all one way: 2 / 2^240, then Holm over the family of
    # 24 tests (six pairs, four tests each), this the least of them.
    assert weak.pair.differences["success"].p == pytest.approx(24 * 2 / 2**240)
    assert standings["weak"].verdict.startswith("below best in success, -0.80")
    assert standings["same"].best and not standings["longer"].best and not standings["weak"].best
    assert standings["same"].verdict == "best, equivalent to best in success and mean SPL (TOST)"
    assert "tied" not in " ".join(s.verdict for s in standings.values())
    assert standings["longer"].verdict == (
        "below best in mean SPL, -0.200 [-0.200, -0.200] (equivalent in success)"
    )
    assert standings["longer"].beaten_by == ("best", "same")
    assert standings["longer"].beaten_on == ("spl", "spl")
    # Another condition has a best of its own.
    other = [dict(r, variation="moving") for r in _rows("weak", [True] * 4)]
    standings = where_each_wins(rows + other)
    assert [s.method for s in standings if s.condition == "hard / moving"] == ["weak"]


def test_holm_keeps_order_and_skips_what_does_not_apply():
    assert holm([0.01, None, 0.04, 0.03]) == pytest.approx([0.03, None, 0.06, 0.06])
    assert holm([]) == []


def test_a_benchmark_with_conditions_reports_where_each_method_wins(tmp_path, capsys):
    grid = tmp_path / "grid.toml"
    grid.write_text(
        'algorithms = ["astar"]\nepisodes = 3\nworkers = 1\n'
        '[[conditions]]\nname = "moving"\nalgorithms = ["astar", "dwa"]\nepisodes = 4\n'
        "env = { moving_obstacles = 3, obstacle_speed = 3.0 }\n"
    )
    out = tmp_path / "out"
    assert main(["benchmark", str(grid), "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "Who wins where" in printed and "random tasks, moving" in printed
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    assert {(r["variation"], r["difficulty"]) for r in rows} == {
        ("default", "hard"),
        ("moving", "hard-random"),
    }
    page = (out / "report.html").read_text()
    assert page.index("Who wins where") < page.index("<h2>Summary</h2>")
    # The first screen: the rule and its family, the compact table of best sets, then the
    # sentences, then the figure, before any other table.
    lead = page.index('<table class="lead">')
    assert page.index("one Holm family") < lead < page.index('<div class="first">')
    assert page.index('<div class="first">') < page.index("data:image/png")
    assert page.index("data:image/png") < page.index("<table", lead + 1)
    assert "random tasks, moving" in page[lead : page.index("<table", lead + 1)]
    assert "<h2>Robustness</h2>" not in page  # conditions of their own are not a sweep
    # The moving condition's rows met moving obstacles: some method's episode differs from
    # the static map's, and reruns give the same rows.
    again = tmp_path / "again"
    assert main(["benchmark", str(grid), "--out", str(again), "--no-progress"]) == 0
    first = [(r["algorithm"], r["outcome"], r["path_length"]) for r in rows]
    second = [
        (r["algorithm"], r["outcome"], r["path_length"])
        for r in csv.DictReader((again / "episodes.csv").open())
    ]
    assert first == second
    assert np.isfinite([float(r["path_length"]) for r in rows if r["path_length"]]).all()


def test_a_benchmark_moves_to_another_range_of_seeds_whole():
    from navbench.evaluation.benchmark import with_first_seed

    spec = dataclasses.replace(
        main_job(), conditions=(dataclasses.replace(main_job().conditions[0], seed=77),)
    )
    moved = with_first_seed(spec, 50000)
    runs = evaluations(moved, Path("."))
    assert {run.suite[0].seed for _, run in runs} == {50000}
    assert with_first_seed(main_job(), 50000).seeds == (50000,)
    with pytest.raises(InputError, match="--seed"):
        with_first_seed(main_job(), -1)


def test_the_conditions_file_extends_the_main_job_into_the_spec_its_shipped_results_ran():
    """examples/conditions.toml restates nothing of the main job's file: it names it, and
    changes the seed, the count and two conditions' methods, and drops three. What that
    makes is the spec docs/results/conditions ran, to its hash."""
    spec, _ = load_spec(ROOT / "examples" / "conditions.toml")
    shipped = json.loads((ROOT / "docs/results/conditions/manifest.json").read_text())
    assert content_hash(dataclasses.asdict(spec), 16) == shipped["spec_hash"]
    main = {c.name: c for c in main_job().conditions}
    for condition in spec.conditions:
        assert condition.episodes is None and spec.episodes == 300  # all 300, from the file
        assert condition.env == main[condition.name].env
    assert [c.name for c in spec.conditions] == [n for n in main if n.startswith("random")]


def test_the_map_and_the_personal_space_are_the_evaluations_and_every_id_stays():
    """Neither is the environment's: EnvConfig refuses them, naming where they went. A
    condition's env table still sets them, and the runs' records and ids hold them where
    navbench 0.2 had them: examples/conditions.toml's runs get the shipped run ids (each one
    hashes every method's configuration, environment included; the rows shipped in 0.2 and
    those run again after the robot-velocity fix have the same) and environment records."""
    with pytest.raises(TypeError, match="map_knowledge is the evaluation's"):
        EnvConfig(map_knowledge="sensed")
    with pytest.raises(InputError, match="x.personal_space: personal_space is the evaluation's"):
        env_config({"personal_space": 0.8}, "x")
    with pytest.raises(InputError, match="map_knowledge must be one of auto, full, sensed"):
        MethodOptions(map_knowledge="psychic")
    with pytest.raises(InputError, match=r"personal_space must be a positive"):
        Evaluation(("astar",), generate_suite("hard", 1, 3), personal_space_m=0.0)
    spec, base = load_spec(ROOT / "examples" / "conditions.toml")
    shipped = json.loads((ROOT / "docs/results/conditions/manifest.json").read_text())
    records = {run["run_id"]: run for run in shipped["runs"].values()}
    runs = [run for _, run in evaluations(spec, base)]
    assert [run.run_id() for run in runs] == [run["run_id"] for run in shipped["runs"].values()]
    for run in runs:
        record, now = records[run.run_id()]["env"], run.resolved()["env"]
        assert list(now.items()) == list(record.items())
    sensed = next(run for run in runs if run.variation == "random-unknown")
    assert sensed.options.map_knowledge == "sensed"
    assert make_method("dstar_lite", sensed.options).map_knowledge == "sensed"
    # Every shipped record parts into the environment and the evaluation's keys, and back
    # (an old record lacks the fields that came after it: they hold their defaults).
    for manifest in sorted((ROOT / "docs" / "results").glob("*/manifest.json")):
        for run in json.loads(manifest.read_text())["runs"].values():
            again = condition_record(*condition_settings(run["env"], "env"))
            assert {name: again[name] for name in run["env"]} == run["env"]


def test_a_file_that_extends_a_shipped_one_is_checked(tmp_path):
    grid = tmp_path / "grid.toml"
    for text, message in (
        ('extends = "thesis"\n', "extends names a shipped benchmark file ('main'), got 'thesis'"),
        ('extends = "main"\n[[conditions]]\nname = "nowhere"\ndrop = true\n', "drops no"),
        ('extends = "main"\nconditions = 3\n', "conditions must be a list of tables"),
    ):
        grid.write_text(text)
        with pytest.raises(InputError, match=re.escape(message)):
            load_spec(grid)
    grid.write_text('extends = "main"\n[[conditions]]\nname = "mine"\nalgorithms = ["dwa"]\n')
    spec, _ = load_spec(grid)
    # A new condition comes after the inherited ones, which keep their own counts.
    assert spec.conditions[-1].name == "mine" and spec.conditions[0].episodes == 50
