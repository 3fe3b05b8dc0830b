"""What each method is given is declared on every row, and shown beside it."""

import csv
import json

from navbench.cli import main
from navbench.env.config import EnvConfig
from navbench.knowledge import knowledge_of
from navbench.model_cards import training_privileges
from navbench.registry import MethodOptions
from navbench.schema import short_knowledge


def test_every_kind_of_method_declares_what_it_is_given():
    options = MethodOptions()
    assert knowledge_of("astar", EnvConfig(), options) == (
        "map: full; pose: exact; shield: the map"
    )
    assert "pose: noisy (2 px)" in knowledge_of("optimal", EnvConfig(pose_noise=2.0), options)
    assert knowledge_of("dstar_lite", EnvConfig(), options).startswith("map: sensed")
    full, sensed = MethodOptions(map_knowledge="full"), MethodOptions(map_knowledge="sensed")
    assert knowledge_of("dstar_lite", EnvConfig(), full).startswith("map: full")
    assert knowledge_of("dwa", EnvConfig(), options).startswith("map: navigation function")
    assert knowledge_of("dwa", EnvConfig(), sensed).startswith("map: none")
    # The shipped policy's card says what its training had that its test does not.
    ppo = knowledge_of("ppo", EnvConfig(), options)
    assert ppo.startswith(
        "map: none; pose: exact, in its observation; shield: none; trained with: "
    )
    for privilege in ("geodesic reward", "demonstrations from the exact solver", "exact clearance"):
        assert privilege in ppo
    # The default environment is two of its training domains; moving obstacles are none.
    assert ppo.endswith("training domain: fixed, random (trained in this environment)")
    moving = knowledge_of("ppo", EnvConfig(moving_obstacles=4), options)
    assert moving.endswith("none (nearest: fixed, which differs in moving_obstacles)")
    assert "shield: sensed points, kept 2 px off" in knowledge_of(
        "dstar_lite", EnvConfig(), options
    )
    assert training_privileges(None) == "undeclared (no model card)"
    assert training_privileges({"config": {"env": {"reward": {}}}}) == (
        "nothing beyond its observation"
    )
    assert short_knowledge(ppo) == "map none"


def test_rows_the_summary_and_the_report_carry_it(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["evaluate", "--algo", "astar,dwa", "--episodes", "2", "--no-progress"]
    assert main([*argv, "--out", str(out), "--env", "map_knowledge=full"]) == 0
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    given = {r["algorithm"]: r["knowledge"] for r in rows}
    assert given["astar"] == "map: full; pose: exact; shield: the map"
    assert given["dwa"].startswith("map: navigation function")
    run = json.loads(next(out.glob("run-*.json")).read_text())
    assert run["knowledge"] == given
    capsys.readouterr()
    assert main(["summary", "--rows", str(out / "episodes.csv")]) == 0
    assert "map: navigation function" in capsys.readouterr().out
    assert (
        main(["report", "--rows", str(out / "episodes.csv"), "-o", str(tmp_path / "r.html")]) == 0
    )
    page = (tmp_path / "r.html").read_text()
    assert "shield: the map" in page and "policy_training" in page
