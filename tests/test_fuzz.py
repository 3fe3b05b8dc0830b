"""Every subcommand driven with malformed files and arguments: each run ends in exit code 0 or
2 (or argparse's 2), never a traceback, and no file that existed before is changed."""

import hashlib
import json
import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from navbench.cli import main
from navbench.scenarios import generate_suite, save_suite

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"

#: Malformed contents for any input file: bytes, text, JSON, TOML and YAML that is almost right.
JUNK = st.one_of(
    st.binary(max_size=200),
    st.text(max_size=200),
    st.just("[" * 50_000 + "]" * 50_000),
    st.just('{"format": "navbench.scenarios/1", "name": 1}'),
    st.just("algorithms = []\n"),
    st.just('algorithms = ["astar"]\nepisodes = 1e400\n'),
    st.just('algorithms = ["astar"]\nseeds = [-3]\n'),
    st.just("hard:\n  hyperparams: [1, 2]\n"),
    st.just("type octile\nheight 3\nwidth 99999999999999999999\nmap\n"),
    st.just("version 1\n0\tm.map\t3\t3\t0\t0\t1\t1\tnan\n"),
    st.just("algorithm,difficulty\n1,2\n"),
)

#: Values for numeric options: negative, zero, huge, not finite, not a number.
NUMBERS = st.sampled_from(["0", "-5", "1e9", "1000000000", "nan", "inf", "x", "", "2", "3.5"])


def suite_mutations(valid: dict) -> st.SearchStrategy:
    """A valid suite with one field replaced by something wrong."""
    values = st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**400), max_value=10**400),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=20),
        st.lists(st.integers(), max_size=5),
    )
    paths = st.sampled_from(
        [
            ("name",),
            ("arena", "width"),
            ("robot_radius",),
            ("scenarios", 0, "start"),
            ("scenarios", 0, "seed"),
            ("scenarios", 0, "obstacles"),
            ("scenarios", 0, "obstacles", 0),
            ("scenarios", 1, "id"),
            ("scenarios", 0, "start_heading"),
        ]
    )

    def mutate(path_and_value):
        path, value = path_and_value
        data = json.loads(json.dumps(valid))
        target = data
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        return json.dumps(data)

    return st.tuples(paths, values).map(mutate)


def commands(inputs: dict[str, Path], out: Path) -> st.SearchStrategy:
    """Argument lists for every subcommand, built around one malformed input or value."""
    n = NUMBERS
    junk, suite = str(inputs["junk"]), str(inputs["suite"])
    options = [
        st.tuples(n).map(lambda v: ["scenarios", "generate", "--count", v[0], "-o", f"{out}/s"]),
        st.just(["scenarios", "generate", "--profile", junk, "-o", f"{out}/s.json"]),
        st.tuples(n).map(lambda v: ["scenarios", "show", suite, "--index", v[0]]),
        st.just(["scenarios", "show", junk]),
        st.tuples(n).map(
            lambda v: ["scenarios", "from-movingai", junk, "--cell", v[0], "-o", f"{out}/m"]
        ),
        st.tuples(n).map(
            lambda v: [
                "scenarios",
                "from-movingai",
                str(DATA / "empty-8-8.map"),
                "--count",
                v[0],
                "-o",
                f"{out}/m.json",
            ]
        ),
        st.just(["scenarios", "check-movingai", junk]),
        st.just(
            ["scenarios", "check-movingai", str(DATA / "empty-8-8-even-10.scen"), "--map", junk]
        ),
        st.tuples(n, n).map(
            lambda v: [
                "evaluate",
                "--algo",
                "astar",
                "--episodes",
                v[0],
                "--budget",
                v[1],
                "--out",
                f"{out}/e",
                "--no-progress",
            ]
        ),
        st.tuples(n).map(
            lambda v: [
                "evaluate",
                "--algo",
                "astar",
                "--resolution",
                v[0],
                "--episodes",
                "1",
                "--out",
                f"{out}/e",
                "--no-progress",
            ]
        ),
        st.just(["evaluate", "--algo", "astar", "--scenarios", junk, "--out", f"{out}/e"]),
        st.just(
            ["evaluate", "--algo", "ppo", "--model", junk, "--episodes", "1", "--out", f"{out}/e"]
        ),
        st.just(["benchmark", junk, "--out", f"{out}/b", "--no-progress"]),
        st.just(["summary", "--rows", junk]),
        st.just(["report", "--rows", junk, "-o", f"{out}/r.html"]),
        st.just(["plot", "comparison", "--rows", junk, "-o", f"{out}/c.png"]),
        st.tuples(n).map(
            lambda v: [
                "plot",
                "trajectory",
                "--scenarios",
                suite,
                "--index",
                v[0],
                "-o",
                f"{out}/t.png",
            ]
        ),
        st.tuples(n).map(
            lambda v: [
                "render",
                "--algo",
                "astar",
                "--scenarios",
                suite,
                "--fps",
                v[0],
                "-o",
                f"{out}/a.gif",
            ]
        ),
        st.just(["plot", "training", "--logdir", junk, "-o", f"{out}/l.png"]),
        st.just(["train", "--config", junk, "--timesteps", "64", "--out", f"{out}/run"]),
        st.tuples(n).map(
            lambda v: [
                "train",
                "--set",
                f"n_envs={v[0]}",
                "--timesteps",
                "-1",
                "--out",
                f"{out}/run",
            ]
        ),
        st.tuples(n).map(
            lambda v: ["sweep", "--seeds", v[0], "--grid", "x=1", "--out", f"{out}/sw"]
        ),
    ]
    return st.one_of(options)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz")
    suite = root / "suite.json"
    save_suite(generate_suite("warmup", 2, 7), suite)
    return root, suite


def snapshot(root: Path, out: Path) -> dict[str, str]:
    return {
        str(p): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in root.rglob("*")
        if p.is_file() and out not in p.parents
    }


@pytest.mark.slow
@settings(
    # The same examples on every run, so that CI is reproducible; NAVBENCH_FUZZ_EXAMPLES=N
    # explores N fresh random ones instead.
    max_examples=int(os.environ.get("NAVBENCH_FUZZ_EXAMPLES", "150")),
    derandomize="NAVBENCH_FUZZ_EXAMPLES" not in os.environ,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_malformed_input_never_ends_in_a_traceback_or_changes_a_file(
    workspace, capsys, monkeypatch, data
):
    root, suite = workspace
    monkeypatch.chdir(root)
    valid = json.loads(suite.read_text())
    junk = root / "junk"
    content = data.draw(st.one_of(JUNK, suite_mutations(valid)))
    junk.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8", "replace"))
    out = root / "out"
    argv = data.draw(commands({"junk": junk, "suite": suite}, out))
    before = snapshot(root, out)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own refusal of a malformed option
        code = exc.code
    err = capsys.readouterr().err
    assert code in (0, 2), (argv, err)
    assert "Traceback" not in err
    assert snapshot(root, out) == before
    if code == 2 and not err.startswith("usage:"):
        assert err.startswith("navbench: error: "), err
