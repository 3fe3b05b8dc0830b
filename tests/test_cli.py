"""The command line: real runs, and bad input ending in exit code 2 with a clear message."""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from navbench.cli import main
from navbench.scenarios import load_suite

ROOT = Path(__file__).resolve().parents[1]


def test_generate_and_show(tmp_path, capsys):
    suite_path = tmp_path / "suite.json"
    assert (
        main(
            [
                "scenarios",
                "generate",
                "--difficulty",
                "hard",
                "--count",
                "5",
                "--seed",
                "123",
                "-o",
                str(suite_path),
            ]
        )
        == 0
    )
    suite = load_suite(suite_path)
    assert [s.id for s in suite] == [f"hard-{s}" for s in range(123, 128)]
    assert (
        main(
            ["scenarios", "show", str(suite_path), "--index", "3", "-o", str(tmp_path / "map.png")]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "hard-126" in out and suite[3].content_hash in out
    assert (tmp_path / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_custom_profile_file(tmp_path):
    (tmp_path / "sparse.toml").write_text(
        '[profile]\nname = "sparse"\nobstacle_count = 3\nwidth_range = [40, 60]\n'
        "height_range = [40, 60]\nmin_margin = 30\n"
    )
    out = tmp_path / "s.json"
    assert (
        main(
            [
                "scenarios",
                "generate",
                "--profile",
                str(tmp_path / "sparse.toml"),
                "--count",
                "2",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    assert [len(s.obstacles) for s in load_suite(out)] == [3, 3]


def test_demo_drives_the_controller_and_draws_an_episode(tmp_path, capsys):
    from PIL import Image

    from navbench.agents.scripted import GapFollower
    from navbench.env.config import EnvConfig
    from navbench.evaluation.episode import run_episode

    assert main(["demo", "--count", "4", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    suite = load_suite(tmp_path / "suite.json")
    assert [s.id for s in suite] == [f"hard-{s}" for s in range(123, 127)]
    # The table and the tally say what the controller really did on each scenario.
    results = [run_episode(GapFollower(EnvConfig()), s, s.seed, EnvConfig()) for s in suite]
    for scenario, result in zip(suite, results):
        assert f"{scenario.id:<14} {result.outcome:<10} {result.steps:>5}" in out
    reached = sum(r.success for r in results)
    assert f"{reached}/4 reached the goal" in out
    # The picture is the arena, drawn with the robot's trail on it.
    picture = Image.open(tmp_path / "episode.png")
    assert picture.size == (768, 576)
    assert len(picture.getcolors(maxcolors=100_000)) > 5


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["scenarios", "generate", "--difficulty", "extreme", "-o", "x.json"],
            "unknown difficulty 'extreme'",
        ),
        (["scenarios", "generate", "--count", "0", "-o", "x.json"], "count must be a positive"),
        (["scenarios", "show", "missing.json"], "no such suite file"),
        (["scenarios", "generate", "--profile", "nope.toml", "-o", "x.json"], "cannot read"),
    ],
)
def test_bad_input_exits_2_with_a_message(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "x.json").exists()


def test_show_refuses_an_index_out_of_range_and_a_malformed_suite(tmp_path, capsys):
    path = tmp_path / "suite.json"
    main(["scenarios", "generate", "--count", "2", "-o", str(path)])
    assert main(["scenarios", "show", str(path), "--index", "5"]) == 2
    assert "out of range" in capsys.readouterr().err
    data = json.loads(path.read_text())
    data["scenarios"][1]["obstacles"][0][2] = -4
    path.write_text(json.dumps(data))
    assert main(["scenarios", "show", str(path)]) == 2
    assert "scenario 1 (hard-124): obstacles[0]" in capsys.readouterr().err


def test_argparse_errors_exit_2():
    with pytest.raises(SystemExit) as exc:
        main(["scenarios", "generate", "--count", "many", "-o", "x.json"])
    assert exc.value.code == 2


def test_import_and_help_stay_light():
    code = (
        "import sys, navbench, navbench.cli\n"
        "heavy = [m for m in ('torch', 'numba', 'pygame', 'matplotlib', 'ompl', 'ray',"
        " 'stable_baselines3') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "[]"
    help_run = subprocess.run(
        [sys.executable, "-m", "navbench.cli", "--help"], capture_output=True, text=True, check=True
    )
    assert "scenarios" in help_run.stdout and "demo" in help_run.stdout


def test_ctrl_c_that_an_extension_reports_as_its_own_error_is_still_an_interruption(
    monkeypatch, capsys
):
    import argparse

    from navbench import cli, interrupt

    def interrupted(args):
        interrupt.REQUESTED.set()  # what the SIGINT handler does before it raises
        raise SystemError("CPUDispatcher returned a result with an exception set")

    def broken(args):
        raise SystemError("a bug")

    parser = argparse.ArgumentParser()
    parser.set_defaults(run=interrupted, resume=False)
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    assert main([]) == 130
    assert "run the same command with --resume" in capsys.readouterr().err
    # Without Ctrl-C the same error is a bug, and it is raised.
    parser.set_defaults(run=broken)
    with pytest.raises(SystemError, match="a bug"):
        main([])


@pytest.mark.parametrize(
    ("seed", "said"),
    [
        (123, None),
        (950_000, "note: the suite holds development maps"),
        (1_000_000, "warning: the suite holds training maps"),
    ],
)
def test_evaluate_says_when_its_maps_are_not_test_maps(tmp_path, capsys, seed, said):
    argv = ["evaluate", "--algo", "astar", "--episodes", "2", "--seed", str(seed)]
    assert main([*argv, "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    if said is None:
        assert "maps" not in err
    else:
        assert f"navbench: {said}" in err and "test on seeds below 900,000" in err


def test_the_seed_families_meet_without_a_gap():
    from navbench.scenarios.seeds import family_note, seed_family
    from navbench.training.suites import EVAL_SEED

    assert [seed_family(s) for s in (0, 899_999, 900_000, 999_999, 1_000_000)] == [
        "test",
        "test",
        "development",
        "development",
        "training",
    ]
    assert seed_family(EVAL_SEED) == "development"
    assert family_note([123, None, 5000]) is None
    assert family_note([123, 2_000_000]).startswith("warning")


def test_the_commands_that_show_an_episode_take_env(tmp_path, monkeypatch, capsys):
    """watch, render and plot trajectory run under --env as evaluate does: a step cap of 5
    ends astar's episode there, and the unicycle drives a learned method's unicycle model."""
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    suite = tmp_path / "suite.json"
    assert main(["scenarios", "generate", "--count", "1", "--seed", "123", "-o", str(suite)]) == 0
    gif = tmp_path / "episode.gif"
    render = ["render", "--algo", "astar", "--scenarios", str(suite), "-o", str(gif)]
    assert main([*render, "--env", "max_steps=5"]) == 0
    assert "after 5 steps; 6 frames" in capsys.readouterr().out
    assert main(["watch", "--algo", "astar", "--episodes", "1", "--env", "max_steps=7"]) == 0
    assert "after 7 steps" in capsys.readouterr().out
    unicycle = ["render", "--algo", "ppo", "--scenarios", str(suite), "-o", str(gif)]
    assert main([*unicycle, "--env", "action=unicycle"]) == 0
    unicycle_said = capsys.readouterr().out
    assert main(["render", "--algo", "ppo", "--scenarios", str(suite), "-o", str(gif)]) == 0
    assert capsys.readouterr().out != unicycle_said
    picture = tmp_path / "paths.png"
    plot = ["plot", "trajectory", "--scenarios", str(suite), "--algo", "astar", "-o", str(picture)]
    assert main([*plot, "--env", "max_steps=5"]) == 0 and picture.stat().st_size > 0
    # An unknown field is named, as evaluate names it.
    assert main(["watch", "--algo", "astar", "--env", "bogus=1"]) == 2
    assert "--env: unknown key 'bogus'" in capsys.readouterr().err


def _leaves(parser, path=()):
    """Every leaf command of ``parser``: its words and its parser."""
    import argparse

    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for sub in subs:
        for name, child in sub.choices.items():
            yield from _leaves(child, (*path, name))


def test_every_command_has_a_description_and_every_argument_help():
    import argparse

    from navbench.cli import build_parser

    leaves = list(_leaves(build_parser()))
    assert len(leaves) >= 20
    for words, parser in leaves:
        assert parser.description, " ".join(words)
        for action in parser._actions:
            shown = action.help != argparse.SUPPRESS
            assert not shown or action.help, f"{' '.join(words)}: {action.dest} has no help"
            assert "%%" not in parser.format_help(), " ".join(words)


def test_a_count_of_scenarios_is_episodes_and_a_rows_file_is_rows_everywhere():
    import argparse

    from navbench.cli import build_parser

    for words, parser in _leaves(build_parser()):
        for action in parser._actions:
            hidden = action.help == argparse.SUPPRESS
            if "--episodes" in action.option_strings and not hidden:
                assert action.type is int and action.metavar == "COUNT", " ".join(words)
            if "--rows" in action.option_strings:
                assert action.metavar == "CSV", " ".join(words)


def test_env_option_and_the_results_folder_are_one_shared_flag_each():
    """--env, --option and a results folder come from one parent parser each: every command
    that has one has the same help, metavar and kind of value, and the commands that run
    episodes all take --env."""
    import argparse

    from navbench.cli import build_parser

    seen: dict[str, set] = {"--env": set(), "--option": set()}
    having_env = set()
    for words, parser in _leaves(build_parser()):
        for action in parser._actions:
            for flag in seen.keys() & set(action.option_strings):
                seen[flag].add((action.help, action.metavar, type(action)))
                having_env |= {" ".join(words)} if flag == "--env" else set()
    assert all(len(kinds) == 1 for kinds in seen.values()), seen
    (env_kind,) = seen["--env"]
    assert env_kind[1] == "FIELD=VALUE" and env_kind[2] is argparse._AppendAction
    assert {"evaluate", "watch", "render", "plot trajectory", "train"} <= having_env
    folders = set()
    for command in ("evaluate", "benchmark"):
        parser = dict(_leaves(build_parser()))[(command,)]
        (out,) = [a for a in parser._actions if "--out" in a.option_strings]
        folders.add((out.help.split(" (default")[0], out.metavar, out.type))
    assert len(folders) == 1


def test_an_old_spelling_still_works_and_says_what_to_write_instead(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "astar", "--difficulty", "warmup", "--episodes", "2"]
    assert main([*argv, "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["summary", "--episodes", str(out / "episodes.csv")]) == 0
    said = capsys.readouterr()
    assert "--episodes is deprecated here: write --rows" in said.err
    assert "astar" in said.out
    assert main(["summary", "--rows", str(out / "episodes.csv")]) == 0
    assert "deprecated" not in capsys.readouterr().err


def test_plot_trajectory_takes_one_index_a_flag_and_the_old_list_with_a_note(tmp_path, capsys):
    from navbench.scenarios import generate_suite, save_suite

    suite = tmp_path / "s.json"
    save_suite(generate_suite("warmup", 3, 5), suite)
    base = ["plot", "trajectory", "--scenarios", str(suite), "--algo", "astar"]
    assert main([*base, "--index", "0", "--index", "2", "-o", str(tmp_path / "a.png")]) == 0
    assert "deprecated" not in capsys.readouterr().err
    assert main([*base, "--index", "0,2", "-o", str(tmp_path / "b.png")]) == 0
    assert "write --index 0 --index 2" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([*base, "--index", "two", "-o", str(tmp_path / "c.png")])
    assert "a scenario's index is a number, got 'two'" in capsys.readouterr().err


def test_the_help_lists_every_command_once_by_role_and_the_old_movingai_still_runs(capsys):
    from navbench.cli import COMMAND_ROLES, DEPRECATED_COMMANDS, build_parser

    parser = build_parser()
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    listed = [name for names in COMMAND_ROLES.values() for name in names]
    assert sorted(listed) == sorted(set(commands.choices) - set(DEPRECATED_COMMANDS))
    text = parser.format_help()
    for role, names in COMMAND_ROLES.items():
        assert f"\n{role}:\n" in text and all(f"\n  {n} " in text for n in names), role
    assert "movingai" not in text.replace("check-movingai", "")
    scen = str(ROOT / "data" / "movingai" / "arena.map.scen")
    assert main(["scenarios", "check-movingai", scen]) == 0
    new = capsys.readouterr()
    assert main(["movingai", scen]) == 0
    old = capsys.readouterr()
    assert old.out == new.out and new.err == ""
    assert "write navbench scenarios check-movingai" in old.err
