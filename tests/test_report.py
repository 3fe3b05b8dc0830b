"""The report and the other analysis commands, end to end; the page is checked in Chromium."""

import csv
from pathlib import Path

import pytest
from PIL import Image

from conftest import CHROMEDRIVER, CHROMIUM, headless_chromium
from navbench.cli import main
from navbench.scenarios import generate_suite, save_suite


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A small evaluation (two planners, six hard scenarios, one with a forced failure)."""
    root = tmp_path_factory.mktemp("results")
    suite_path = root / "suite.json"
    save_suite(generate_suite("hard", 6, 123), suite_path)
    out = root / "out"
    # RRT with a budget too small to reach the goal on some maps gives real failures.
    assert (
        main(
            [
                "evaluate",
                "--algo",
                "astar,optimal,rrt",
                "--scenarios",
                str(suite_path),
                "--budget",
                "60",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    return suite_path, out


def test_summary_prints_a_markdown_table(results, capsys):
    _, out = results
    assert main(["summary", "--rows", str(out / "episodes.csv")]) == 0
    table = capsys.readouterr().out.splitlines()
    header = "| method | given | settings | difficulty | suite | variation | episodes |"
    assert table[0].startswith(header)
    assert table[1].startswith("|---|") and len(table) == 2 + 3
    # What each method was given stands beside it.
    given = "map: full; pose: exact; shield: the map"
    # Then the settings the map chose (none for the exact solver), the unit of its lengths
    # (px on the primitives), and its success.
    assert table[3].startswith(
        f"| optimal | {given} | — | hard | hard-seed123 | default | 6 | px | 1.00 ["
    )
    assert "| astar | " + given + " | grid 12 px | hard |" in "\n".join(table)
    assert "| rrt | " + given + " | budget 60 | hard |" in "\n".join(table)


def test_bad_episode_files_and_empty_selections_get_clear_messages(results, tmp_path, capsys):
    _, out = results
    assert main(["summary", "--rows", str(out / "episodes.csv"), "--difficulty", "warmup"]) == 2
    err = capsys.readouterr().err
    assert "no episode rows for difficulty 'warmup'; it holds hard" in err
    (tmp_path / "thin.csv").write_text("algorithm,success\nastar,true\n")
    assert (
        main(
            [
                "plot",
                "comparison",
                "--rows",
                str(tmp_path / "thin.csv"),
                "-o",
                str(tmp_path / "x.png"),
            ]
        )
        == 2
    )
    assert "missing columns difficulty, scenario_id" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_plot_commands_write_pictures(results, tmp_path, capsys):
    suite_path, out = results
    assert (
        main(
            [
                "plot",
                "comparison",
                "--rows",
                str(out / "episodes.csv"),
                "--difficulty",
                "hard",
                "-o",
                str(tmp_path / "cmp.png"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "plot",
                "trajectory",
                "--scenarios",
                str(suite_path),
                "--index",
                "0",
                "--index",
                "2",
                "--algo",
                "astar,optimal",
                "-o",
                str(tmp_path / "traj.png"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "plot",
                "trajectory",
                "--scenarios",
                str(suite_path),
                "--failures-of",
                "rrt",
                "--rows",
                str(out / "episodes.csv"),
                "--algo",
                "rrt,astar",
                "-o",
                str(tmp_path / "fail.png"),
            ]
        )
        == 0
    )
    out_text = capsys.readouterr().out
    rows = list(csv.DictReader((out / "episodes.csv").open()))
    failed = {r["scenario_id"] for r in rows if r["algorithm"] == "rrt" and r["success"] != "true"}
    assert failed  # the small budget gives real failures
    assert f"drew {len(rows)} episode rows to {tmp_path / 'cmp.png'}" in out_text
    assert f"drew 2 scenarios with astar, optimal to {tmp_path / 'traj.png'}" in out_text
    assert f"drew {len(failed)} scenarios with rrt, astar to {tmp_path / 'fail.png'}" in out_text
    sizes = {}
    for name in ("cmp.png", "traj.png", "fail.png"):
        picture = Image.open(tmp_path / name).convert("RGB")
        sizes[name] = picture.size
        # A drawn figure, not a blank canvas: many colours, most of them not white.
        colours = picture.getcolors(maxcolors=1_000_000)
        assert len(colours) > 50, name
    # One panel per scenario, up to three side by side: the wider figure has more of them.
    columns = {"traj.png": 2, "fail.png": min(len(failed), 3)}
    assert columns["traj.png"] != columns["fail.png"], failed  # else the widths tell nothing
    wider = max(columns, key=columns.get)
    assert sizes[wider][0] > sizes[min(columns, key=columns.get)][0]


def test_render_writes_an_animated_gif(results, tmp_path):
    from PIL import Image

    suite_path, _ = results
    assert (
        main(
            [
                "render",
                "--algo",
                "astar",
                "--scenarios",
                str(suite_path),
                "--index",
                "1",
                "-o",
                str(tmp_path / "ep.gif"),
            ]
        )
        == 0
    )
    with Image.open(tmp_path / "ep.gif") as gif:
        assert gif.n_frames > 50 and gif.size == (768, 576)


def test_watch_runs_headless_and_play_drives_with_keys(capsys):
    assert main(["watch", "--algo", "astar", "--difficulty", "warmup", "--seed", "3"]) == 0
    assert "astar on warmup-3: goal" in capsys.readouterr().out
    import pygame

    from navbench.env import play as play_module

    pygame.display.init()
    up = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP)
    steps = []
    original = play_module.NavigationEnv.step

    def counting_step(self, action):
        steps.append(action)
        return original(self, action)

    play_module.NavigationEnv.step = counting_step
    try:
        for _ in range(3):
            pygame.event.post(up)
        pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_LEFT))
        assert play_module.play(play_module.NavigationEnv().profile, 0, max_events=4) == "quit"
    finally:
        play_module.NavigationEnv.step = original
    assert steps == [0, 0, 0, 1]


@pytest.mark.skipif(not (CHROMIUM and CHROMEDRIVER), reason="Debian's chromium is not installed")
def test_report_loads_in_chromium_renders_its_images_and_sorts(results, tmp_path):
    from selenium.webdriver.common.by import By

    _, out = results
    page = tmp_path / "report.html"
    assert main(["report", "--rows", str(out / "episodes.csv"), "-o", str(page)]) == 0
    text = page.read_text()
    assert "http://" not in text and "https://" not in text  # nothing from the network
    driver = headless_chromium(tmp_path / "chromium", {"goog:loggingPrefs": {"browser": "ALL"}})
    try:
        driver.get(page.as_uri())
        assert driver.title == "navbench report"
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []
        rendered = driver.execute_script(
            "return Array.from(document.images).map(i => i.complete && i.naturalWidth > 0)"
        )
        assert rendered and all(rendered)
        table = driver.find_element(By.CSS_SELECTOR, "table.sortable")
        header = table.find_elements(By.TAG_NAME, "th")[4]  # path_length
        assert header.text == "path_length"

        def column():
            cells = driver.execute_script(
                "return Array.from(document.querySelectorAll('table.sortable tbody tr'))"
                ".map(r => r.cells[4].dataset.value)"
            )
            return [float(c) for c in cells if c != ""]

        header.click()
        assert column() == sorted(column())
        header.click()
        assert column() == sorted(column(), reverse=True)
        # A first screen a person reads at 1,400 px: nothing scrolls sideways, and the wins
        # figure is drawn large enough that its smallest text is at least 10 px.
        from navbench.plots.wins import SMALLEST_FONT_PT
        from navbench.report.html import REPORT_DPI

        driver.set_window_size(1400, 1800)
        scroll, inner = driver.execute_script(
            "return [document.documentElement.scrollWidth, window.innerWidth]"
        )
        assert scroll <= inner
        natural, shown = driver.execute_script(
            "const i = Array.from(document.images).find(i => i.alt.startsWith('success per "
            "condition')); return [i.naturalWidth, i.getBoundingClientRect().width]"
        )
        assert shown / natural * SMALLEST_FONT_PT * REPORT_DPI / 72 >= 10
        assert driver.find_element(By.CSS_SELECTOR, "table.lead").is_displayed()
        shot = Path(tmp_path / "report.png")
        driver.save_screenshot(str(shot))
        assert shot.stat().st_size > 10_000
    finally:
        driver.quit()


def test_the_failure_gallery_is_the_same_drawn_on_two_workers(results, tmp_path, capsys):
    suite_path, out = results
    pages = []
    for workers in ("1", "2"):
        page = tmp_path / f"report-{workers}.html"
        args = ["report", "--rows", str(out / "episodes.csv"), "--scenarios", str(suite_path)]
        assert main([*args, "--workers", workers, "-o", str(page)]) == 0
        pages.append(page.read_text())
    assert "failures drawn" in capsys.readouterr().out
    gallery = [p[p.index("<h2>Failures</h2>") : p.index("<h2>Episodes</h2>")] for p in pages]
    assert gallery[0].count("data:image/png") >= 1
    assert gallery[0] == gallery[1]
    bad = ["report", "--rows", str(out / "episodes.csv"), "--workers", "0"]
    assert main([*bad, "-o", str(tmp_path / "never.html")]) == 2
    assert "--workers must be at least 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "never.html").exists()


def test_a_terminal_gets_tables_that_fit_its_width(results, capsys, monkeypatch):
    _, out = results
    monkeypatch.setenv("COLUMNS", "100")
    assert main(["summary", "--rows", str(out / "episodes.csv"), "--format", "table"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert max(len(line) for line in lines) <= 100
    text = "\n".join(lines)
    assert "Summary" in text and "optimal" in text and "1.00" in text
    assert "given" not in text  # the long declaration is left to the files
    markdown = main(["summary", "--rows", str(out / "episodes.csv"), "--format", "markdown"])
    assert markdown == 0 and capsys.readouterr().out.startswith("| method | given |")


def test_the_gallery_takes_one_failure_of_each_cause_from_every_condition_in_turn():
    from navbench.report.figures import _methods_on, _one_of_each_cause

    def row(method, scenario, outcome, variation="default"):
        return {
            "algorithm": method,
            "method": method,
            "difficulty": "hard-random" if variation != "default" else "hard",
            "variation": variation,
            "suite": "s",
            "scenario_hash": scenario,
            "success": outcome == "goal",
            "outcome": outcome,
        }

    rows = [
        row("astar", "m1", "collision"),
        row("astar", "m2", "collision"),  # the same cause again: not drawn twice
        row("rrt", "m1", "budget"),
        row("dwa", "m3", "timeout", "random-moving"),
        row("astar", "m3", "goal", "random-moving"),
        row("ppo", "m3", "collision", "random-moving"),
        row("ppo", "m1", "goal"),  # ppo ran m1 in the default condition only
    ]
    picked = _one_of_each_cause(rows, 3)
    assert [(r["algorithm"], r["outcome"]) for r in picked] == [
        ("astar", "collision"),
        ("dwa", "timeout"),
        ("rrt", "budget"),
    ]
    assert _methods_on(rows, picked[1]) == ("dwa", "astar", "ppo")
    assert _methods_on(rows, picked[0]) == ("astar", "rrt", "ppo")
