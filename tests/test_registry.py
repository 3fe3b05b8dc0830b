"""The method registry: built-in names, plug-ins through the ``navbench.methods`` entry points,
and clear errors for unknown or broken methods."""

import csv
import io
import json
from importlib.metadata import EntryPoint

import pytest

from conftest import run_navbench
from navbench import registry
from navbench.errors import InputError
from navbench.registry import MethodOptions, get_method, make_method, method_names, with_settings


def test_builtin_methods_are_listed_once_with_their_kinds():
    names = method_names()
    assert len(names) == len(set(names))
    assert set(method_names("planner")) >= {"astar", "optimal", "rrt", "rrtstar", "prmstar"}
    assert set(method_names("learned")) >= {"ppo", "a2c", "dqn"}
    assert get_method("ppo").sb3_class == "PPO"


def test_ompl_planners_are_table_rows_with_their_own_budgets_and_names():
    rrt = make_method("rrt", with_settings(MethodOptions(), "rrt", simplify=True))
    prm = make_method("prmstar", MethodOptions())
    assert (rrt.name, rrt.ompl_class, rrt.simplify, rrt.default_budget) == (
        "rrt",
        "RRT",
        True,
        3000,
    )
    assert (prm.name, prm.ompl_class, prm.roadmap, prm.default_budget) == (
        "prmstar",
        "PRMstar",
        True,
        1000,
    )


def test_an_unknown_name_lists_the_known_ones():
    with pytest.raises(InputError, match="unknown algorithm 'nope'; known algorithms are astar"):
        get_method("nope")


def fake_entry_points(*points):
    def entry_points(group):
        assert group == registry.ENTRY_POINT_GROUP
        return [EntryPoint(name, value, group) for name, value in points]

    return entry_points


def test_a_broken_plugin_and_a_non_method_are_refused_by_name(monkeypatch):
    monkeypatch.setattr(
        registry,
        "entry_points",
        fake_entry_points(("ghost", "no_such_module:Thing"), ("number", "math:pi")),
    )
    registry.get_method.cache_clear()
    try:
        assert "ghost" in method_names()  # listed without importing it
        with pytest.raises(InputError, match=r"plug-in method 'ghost' \(no_such_module:Thing\)"):
            get_method("ghost")
        with pytest.raises(InputError, match="neither a MethodSpec nor a class"):
            get_method("number")
    finally:
        registry.get_method.cache_clear()


def test_a_plugin_cannot_take_a_builtin_name(monkeypatch):
    # A loadable planner class under a built-in's name, beside the same class under its own.
    plugin = "navbench.planners.astar:GridAStar"
    monkeypatch.setattr(
        registry, "entry_points", fake_entry_points(("astar", plugin), ("mine", plugin))
    )
    registry.get_method.cache_clear()
    try:
        assert list(registry._plugin_entry_points()) == ["mine"]
        assert method_names().count("astar") == 1 and "mine" in method_names()
        assert get_method("astar").source == "navbench"
        assert get_method("mine").source != "navbench"
    finally:
        registry.get_method.cache_clear()


def test_the_example_plugin_runs_through_evaluate_into_the_same_rows(plugin_path, tmp_path):
    help_text = run_navbench(["evaluate", "--help"], tmp_path, plugin_path).stdout
    assert "straight" in help_text and "rrtconnect" in help_text
    out = tmp_path / "results"
    args = ["evaluate", "--algo", "straight,astar", "--difficulty", "warmup", "--episodes", "6"]
    result = run_navbench([*args, "--out", str(out), "--no-progress"], tmp_path, plugin_path)
    assert result.returncode == 0, result.stderr
    with (out / "episodes.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    straight = [r for r in rows if r["algorithm"] == "straight"]
    astar = [r for r in rows if r["algorithm"] == "astar"]
    assert len(straight) == len(astar) == 6
    assert [r["scenario_hash"] for r in straight] == [r["scenario_hash"] for r in astar]
    # Some map has the free straight line (else the check below would check nothing).
    assert any(row["outcome"] == "goal" for row in straight)
    for row in straight:
        # Either the free straight line, driven to the goal, or no path at all.
        assert row["outcome"] in ("goal", "no_path"), row
        if row["outcome"] == "goal":
            assert float(row["planned_length"]) == pytest.approx(
                float(row["optimal_length"]), rel=1e-3
            )
    # Without the plug-in on the path the name is unknown, and nothing is written.
    missing = run_navbench([*args, "--out", str(tmp_path / "none")], tmp_path)
    assert missing.returncode == 2 and "unknown algorithm 'straight'" in missing.stderr
    assert not (tmp_path / "none").exists()


class HalfOnline:
    """Acts, but never begins an episode and reports no options."""

    def __init__(self, options):
        pass

    def act(self, pose, observation):
        return 0


def _builds_a_half_online(options):
    return HalfOnline(options)


HALF_SPEC = registry.MethodSpec("halfspec", "online", "builds a HalfOnline", _builds_a_half_online)


def test_a_plugin_that_keeps_no_protocol_whole_is_refused_naming_what_it_lacks(monkeypatch):
    monkeypatch.setattr(
        registry,
        "entry_points",
        fake_entry_points(
            ("half", f"{__name__}:HalfOnline"), ("halfspec", f"{__name__}:HALF_SPEC")
        ),
    )
    registry.get_method.cache_clear()
    try:
        message = (
            r"'half' .* keeps no method protocol \(navbench.methods\): as planner it lacks "
            r"plan, options; as online it lacks begin, options; as learned it lacks predict, "
            r"options"
        )
        with pytest.raises(InputError, match=message):
            get_method("half")
        # A MethodSpec is built when a run needs it, and what it builds is checked then.
        assert get_method("halfspec").kind == "online"
        with pytest.raises(InputError, match="builds a HalfOnline, which lacks begin, options"):
            registry.make_method("halfspec", registry.MethodOptions())
    finally:
        registry.get_method.cache_clear()


class TurnInPlace:
    """Turns left every step: an online plug-in with only the documented methods."""

    def __init__(self, options):
        self.steps = 0

    def begin(self, scenario, config):
        self.steps = 0

    def act(self, pose, observation):
        self.steps += 1
        return 1

    def options(self):
        return {"turn": "left"}


def test_an_online_plugin_written_to_the_docs_runs_without_statistics(monkeypatch):
    from navbench.env.config import EnvConfig
    from navbench.evaluation.episode import run_episode
    from navbench.scenarios import generate_suite

    monkeypatch.setattr(
        registry, "entry_points", fake_entry_points(("turner", f"{__name__}:TurnInPlace"))
    )
    registry.get_method.cache_clear()
    try:
        assert get_method("turner").kind == "online"
        method = make_method("turner", MethodOptions())
        config = EnvConfig(max_steps=30)
        scenario = generate_suite("warmup", 1, seed=3)[0]
        result = run_episode(method, scenario, scenario.seed, config)
    finally:
        registry.get_method.cache_clear()
    # It turned in place to the cap, and its effort columns are empty, not an AttributeError.
    assert result.outcome == "timeout" and result.steps == method.steps == 30
    assert result.nodes_expanded is None and result.replans is None


def test_the_example_plugins_of_every_kind_run_through_evaluate_and_benchmark(
    plugin_path, tmp_path
):
    """examples/plugin's three methods, written to docs/plugins.md's contract: a planner
    (straight), an online method (compass) and a policy (compass_policy, the same rule read
    from the observation), through `evaluate` and through a benchmark's pool of workers."""
    spec = tmp_path / "plugins.toml"
    spec.write_text(
        'algorithms = ["straight", "compass", "compass_policy"]\n'
        'difficulties = ["warmup"]\nseeds = [123]\nepisodes = 4\nworkers = 2\n'
    )
    runs = {
        "evaluate": [
            "evaluate", "--algo", "straight,compass,compass_policy", "--difficulty", "warmup",
            "--episodes", "4", "--seed", "123", "--no-progress",
        ],
        "benchmark": ["benchmark", str(spec), "--no-progress"],
    }  # fmt: skip
    found = {}
    for name, args in runs.items():
        out = tmp_path / name
        result = run_navbench([*args, "--out", str(out)], tmp_path, plugin_path)
        assert result.returncode == 0, result.stderr
        with (out / "episodes.csv").open() as handle:
            found[name] = {(r["algorithm"], r["scenario_hash"]): r for r in csv.DictReader(handle)}
    assert found["evaluate"].keys() == found["benchmark"].keys()
    assert len(found["evaluate"]) == 12
    for name, rows in found.items():
        compass = {h: r for (a, h), r in rows.items() if a == "compass"}
        policy = {h: r for (a, h), r in rows.items() if a == "compass_policy"}
        # One rule, told the pose or reading the observation: the same episodes.
        assert {h: (r["outcome"], r["steps"]) for h, r in compass.items()} == {
            h: (r["outcome"], r["steps"]) for h, r in policy.items()
        }, name
        assert any(r["outcome"] == "goal" for r in compass.values())
        assert {r["knowledge"] for r in compass.values()} == {
            "map: none; pose: told; goal: its position"
        }
        # PlannerMethod's own declaration, which the straight planner inherits.
        straight = [r for (a, _), r in rows.items() if a == "straight"]
        assert {r["knowledge"] for r in straight} == {"map: full; pose: exact; shield: the map"}
        # No statistics(): the online method's effort columns are empty.
        assert all(r["nodes_expanded"] == "" for r in compass.values())


def test_option_reaches_a_plugins_settings_and_its_own_check_refuses_a_bad_value(
    plugin_path, tmp_path
):
    args = ["evaluate", "--algo", "compass,astar", "--difficulty", "warmup", "--episodes", "3"]
    runs = {}
    for tolerance in ("0.5", "1.0"):
        out = tmp_path / tolerance
        option = ["--option", f"compass.tolerance={tolerance}", "--no-progress"]
        result = run_navbench([*args, *option, "--out", str(out)], tmp_path, plugin_path)
        assert result.returncode == 0, result.stderr
        with (out / "episodes.csv").open() as handle:
            runs[tolerance] = [r for r in csv.DictReader(handle) if r["algorithm"] == "compass"]
    (record,) = (tmp_path / "1.0").glob("run-*.json")
    manifest = json.loads(record.read_text())
    assert manifest["algorithms"]["compass"] == {"tolerance": 1.0}
    # Another setting is another configuration: its rows carry another hash.
    hashes = {t: {r["config_hash"] for r in rows} for t, rows in runs.items()}
    assert len(hashes["0.5"]) == len(hashes["1.0"]) == 1 and hashes["0.5"] != hashes["1.0"]
    # A benchmark takes the same option into the same rows.
    spec = tmp_path / "grid.toml"
    spec.write_text(
        'algorithms = ["compass", "astar"]\ndifficulties = ["warmup"]\nseeds = [123]\n'
        "episodes = 3\nworkers = 1\n"
    )
    out = tmp_path / "bench"
    bench = ["benchmark", str(spec), "--option", "compass.tolerance=1.0", "--no-progress"]
    result = run_navbench([*bench, "--out", str(out)], tmp_path, plugin_path)
    assert result.returncode == 0, result.stderr
    with (out / "episodes.csv").open() as handle:
        benched = [r for r in csv.DictReader(handle) if r["algorithm"] == "compass"]
    assert [(r["config_hash"], r["outcome"], r["steps"]) for r in benched] == [
        (r["config_hash"], r["outcome"], r["steps"]) for r in runs["1.0"]
    ]
    for bad, message in (
        ("compass.tolerance=2", "--option compass: compass.tolerance must be in (0, 1], got 2"),
        ("compass.speed=1", "--option compass: unknown key 'speed'; known keys are tolerance"),
        ("mppi.samples=9", "'mppi' is not among the methods this run runs (compass, astar)"),
        ("compass=1", "--option takes METHOD.FIELD=VALUE"),
    ):
        out = tmp_path / "bad"
        result = run_navbench([*args, "--option", bad, "--out", str(out)], tmp_path, plugin_path)
        assert result.returncode == 2 and message in result.stderr, (bad, result.stderr)
        assert not out.exists()


def test_a_builtins_old_flag_is_its_option_with_a_note(tmp_path, capsys):
    from navbench.cli import main

    found = {}
    for name, flags in (
        ("old", ["--inflation", "square", "--corner-cutting"]),
        ("new", ["--option", "astar.inflation=square", "--option", "astar.corner_cutting=true"]),
        ("default", []),
    ):
        out = tmp_path / name
        args = ["evaluate", "--algo", "astar", "--episodes", "4", "--out", str(out), *flags]
        assert main([*args, "--no-progress"]) == 0
        found[name] = (out / "episodes.csv").read_text(), capsys.readouterr().err
        (record,) = out.glob("run-*.json")
        manifest = json.loads(record.read_text())
        found[name] += (manifest["algorithms"]["astar"],)
    assert "--inflation is deprecated: write --option astar.inflation=square" in found["old"][1]
    assert "--corner-cutting is deprecated" in found["old"][1] and found["new"][1] == ""
    assert found["old"][2] == found["new"][2]
    assert found["new"][2]["inflation"] == "square" and found["new"][2]["corner_cutting"] is True
    assert found["default"][2]["inflation"] == "round"
    rows = {k: [r["outcome"] for r in csv.DictReader(io.StringIO(v[0]))] for k, v in found.items()}
    assert rows["old"] == rows["new"]


def test_a_subclass_of_a_base_must_define_its_kinds_own_methods():
    from navbench.methods import OnlineMethod, PlannerMethod, kind_of

    class BeginsOnly(OnlineMethod):
        def begin(self, scenario, config):
            pass

    class Plans(PlannerMethod):
        def plan(self, scenario, seed, budget=None):
            return None

    # The base's own act() raises NotImplementedError: it is not the plug-in's.
    assert kind_of(BeginsOnly) == (None, "as online it lacks act")
    assert kind_of(Plans) == ("planner", "")
    assert Plans().options() == {} and Plans().statistics() == {}
    assert BeginsOnly().knowledge(None) == "undeclared" and BeginsOnly().refuses(None) is None


def test_a_learned_plugins_own_refusal_stops_a_run_before_any_work(plugin_path, tmp_path):
    out = tmp_path / "out"
    args = ["evaluate", "--algo", "compass_policy", "--env", "action=unicycle", "--episodes", "2"]
    result = run_navbench([*args, "--out", str(out)], tmp_path, plugin_path)
    assert result.returncode == 2, result.stderr
    assert "compass_policy is a rule for the default primitives" in result.stderr
    assert not out.exists()
