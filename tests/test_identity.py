"""Labelled methods that never pool: a method is its label and its configuration, rows of
one identity on one scenario and seed replace each other, and a label that would name two
configurations is refused."""

import csv

import pytest

from navbench.cli import main
from navbench.errors import InputError
from navbench.evaluation.benchmark import evaluations, load_spec
from navbench.evaluation.runner import Evaluation
from navbench.scenarios import generate_suite


def _rows(folder):
    return list(csv.DictReader((folder / "episodes.csv").open()))


def test_rerunning_or_overlapping_commands_never_duplicate_a_row(tmp_path):
    out = tmp_path / "out"
    base = ["evaluate", "--episodes", "3", "--no-progress", "--out", str(out)]
    assert main([*base, "--algo", "astar"]) == 0
    assert main([*base, "--algo", "astar,optimal"]) == 0  # another run, the same A*
    assert main([*base, "--algo", "astar", "--budget", "50"]) == 0  # A* reads no budget
    rows = _rows(out)
    assert sorted(r["algorithm"] for r in rows) == ["astar"] * 3 + ["optimal"] * 3
    assert {r["method"] for r in rows} == {"astar", "optimal"}


def test_a_label_names_its_own_method_and_a_clash_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    base = ["evaluate", "--episodes", "2", "--no-progress", "--out", str(out)]
    assert main([*base, "--algo", "astar"]) == 0
    before = (out / "episodes.csv").read_bytes()
    # The same name for another configuration would pool with the first: refused, unwritten.
    assert main([*base, "--algo", "astar", "--resolution", "6"]) == 2
    assert "already holds 'astar'" in capsys.readouterr().err
    assert (out / "episodes.csv").read_bytes() == before
    # Under a label of its own it is a method of its own.
    assert main([*base, "--algo", "astar", "--resolution", "6", "--label", "astar-6px"]) == 0
    rows = _rows(out)
    assert sorted({r["algorithm"] for r in rows}) == ["astar", "astar-6px"]
    assert {r["method"] for r in rows} == {"astar"}
    assert len({r["config_hash"] for r in rows}) == 2
    capsys.readouterr()
    assert main(["summary", "--rows", str(out / "episodes.csv")]) == 0
    table = capsys.readouterr().out
    assert "| astar-6px |" in table and "| astar |" in table
    for bad, message in (
        ("../x", "must be letters"),
        ("a,b", "2 labels for 1 algorithms"),
        ("", "must be letters"),
    ):
        assert main([*base, "--algo", "astar", "--label", bad]) == 2
        assert message in capsys.readouterr().err


def test_labels_in_a_benchmark_file(tmp_path):
    import shutil

    from navbench.model_cards import shipped_model

    shutil.copy(shipped_model("ppo"), tmp_path / "other.pt")
    grid = tmp_path / "grid.toml"
    grid.write_text(
        'algorithms = ["astar", {name = "astar", label = "astar-again"}, '
        '{name = "ppo", label = "ppo-other", model = "other.pt"}]\nepisodes = 2\n'
    )
    spec, base = load_spec(grid)
    runs = [run for _, run in evaluations(spec, base)]
    assert [run.labels for run in runs] == [("astar",), ("astar-again",), ("ppo-other",)]
    assert runs[2].options.model == str(tmp_path / "other.pt")
    grid.write_text('algorithms = ["astar", {name = "astar"}]\n')
    with pytest.raises(InputError, match="labels must differ"):
        load_spec(grid)
    grid.write_text('algorithms = [{name = "astar", label = "a b"}]\n')
    with pytest.raises(InputError, match="must be letters"):
        load_spec(grid)


def test_evaluation_labels_are_checked():
    suite = generate_suite("hard", 1, 3)
    with pytest.raises(InputError, match="differ"):
        Evaluation(("astar", "optimal"), suite, labels=("x", "x"))
    run = Evaluation(("astar",), suite, labels=("mine",))
    assert run.label("astar") == "mine" and run.resolved()["labels"] == {"astar": "mine"}
    assert run.run_id() != Evaluation(("astar",), suite).run_id()
    assert Evaluation(("astar",), suite, labels=("astar",)).run_id() == (
        Evaluation(("astar",), suite).run_id()
    )


def test_the_shipped_model_is_named_the_same_wherever_navbench_is_installed(tmp_path):
    # Its absolute path would make the rows' config_hash and the run id differ between two
    # checkouts of one commit; the package-relative name and the content hash do not.
    import shutil

    from navbench.model_cards import model_name, shipped_model
    from navbench.registry import MethodOptions, make_method

    options = make_method("ppo", MethodOptions()).options()
    assert options["model"] == "navbench/models/ppo_hard.pt"
    assert str(shipped_model("ppo").parent) not in str(options)
    # The report still finds the card beside it from that name.
    from navbench.report.html import policy_training

    training = policy_training({"run": {"algorithms": {"ppo": options}}})
    assert training[options["model"]]["trained_with"].startswith("navbench train")
    copy = tmp_path / "ppo_hard.pt"
    shutil.copy(shipped_model("ppo"), copy)
    assert model_name(copy) == str(copy)
