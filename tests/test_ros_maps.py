"""ROS map_server maps in and out: Nav2's own files with their quirks, the three modes, the map
frame's origin and yaw, the round trip through to-ros, and bad input refused with nothing
written."""

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from navbench.cli import main
from navbench.converters.ros import rasterise, suite_from_ros
from navbench.converters.ros_files import MapFrame, load_ros_map, load_tasks
from navbench.planners.optimal import shortest_path
from navbench.scenarios import generate_suite, load_suite, save_suite

DATA = Path(__file__).resolve().parents[1] / "data" / "ros"


def _write_map(folder, pixels, name="m", **keys):
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(folder / f"{name}.pgm")
    meta = {"image": f"{name}.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}  # fmt: skip
    meta.update(keys)
    lines = [f"{k}: {v}" for k, v in meta.items() if v is not None]
    (folder / f"{name}.yaml").write_text("\n".join(lines) + "\n")
    return folder / f"{name}.yaml"


def test_nav2s_files_load_with_their_quirks():
    # testmap names a PNG in quotes, has a yaw of 1 rad; its PGM twin holds the same cells.
    png = load_ros_map(DATA / "testmap.yaml")
    assert png.image.name == "testmap.png" and png.origin == (2.0, 3.0, 1.0)
    grey = np.asarray(Image.open(DATA / "testmap.pgm"))
    assert np.array_equal(png.free, (1 - grey / 255.0) <= 0.196)
    # tb3_sandbox has no mode (trinary): 205 is unknown, 254 free, 0 occupied.
    sandbox = load_ros_map(DATA / "tb3_sandbox.yaml")
    pixels = np.asarray(Image.open(DATA / "tb3_sandbox.pgm"))
    assert np.array_equal(sandbox.free, pixels == 254)
    assert np.array_equal(sandbox.unknown, pixels == 205)


def test_trinary_scale_raw_and_negate_classify_as_map_server_does(tmp_path):
    shades = [[0, 100, 205, 254, 255]]
    trinary = load_ros_map(_write_map(tmp_path, shades, "t"))
    assert trinary.free.tolist() == [[False, False, False, True, True]]
    assert trinary.unknown.tolist() == [[False, True, True, False, False]]
    negated = load_ros_map(_write_map(tmp_path, shades, "n", negate=1))
    assert negated.free.tolist() == [[True, False, False, False, False]]
    scale = load_ros_map(_write_map(tmp_path, shades, "s", mode="scale"))
    assert scale.unknown.tolist() == trinary.unknown.tolist()  # graded cells count as unknown
    raw = load_ros_map(_write_map(tmp_path, [[0, 10, 50, 100, 255]], "r", mode="raw"))
    assert raw.free.tolist() == [[True, True, False, False, False]]
    assert raw.unknown.tolist() == [[False, False, True, False, True]]


def test_the_map_frame_carries_points_and_headings_both_ways():
    frame = MapFrame((2.0, 3.0, 1.0), 1.0, 0.01, (10.0, 20.0))
    for x, y in ((2.0, 3.0), (2.5, 3.7), (-1.0, 4.0)):
        px, py = frame.to_arena(x, y)
        assert frame.to_map(px, py) == pytest.approx((x, y))
    # The image's top-left corner is 1 m up the rotated y axis from the origin.
    corner = (2.0 - math.sin(1.0), 3.0 + math.cos(1.0))
    assert frame.to_arena(*corner) == pytest.approx((-10.0, -20.0))
    for yaw in (0.0, 0.3, -2.0):
        assert frame.heading_to_map(frame.heading_to_arena(yaw)) == pytest.approx(yaw)
    # A heading along the map's rotated +x is 0 in the arena; counter-clockwise is negative.
    assert frame.heading_to_arena(1.0) == pytest.approx(0.0)
    assert frame.heading_to_arena(1.0 + math.pi / 2) == pytest.approx(-math.pi / 2)


def test_from_ros_crops_to_the_reachable_cells_and_proves_each_task(tmp_path, capsys):
    out = tmp_path / "sandbox.json"
    argv = ["scenarios", "from-ros", str(DATA / "tb3_sandbox.yaml"), "--count", "4"]
    assert main([*argv, "--seed", "3", "-o", str(out)]) == 0
    assert "wrote 4 solvable scenarios" in capsys.readouterr().out
    suite = load_suite(out)
    source = suite.extras["source"]
    assert source["cell_px"] == pytest.approx(5.0) and source["unknown"] == "obstacle"
    free = load_ros_map(DATA / "tb3_sandbox.yaml").free
    _, cols = np.nonzero(free)
    first = suite[0]
    assert first.arena_width == pytest.approx((cols.max() - cols.min() + 1) * 5.0)
    # Every free cell's centre is outside every rectangle; every other cell's is inside one.
    col0, row0 = source["crop"]
    boxes = np.array(first.obstacles)
    for r in range(0, free.shape[0] - row0, 7):
        for c in range(0, free.shape[1] - col0, 7):
            x, y = (c + 0.5) * 5.0, (r + 0.5) * 5.0
            if x > first.arena_width or y > first.arena_height:
                continue
            inside = ((boxes[:, 0] < x) & (x < boxes[:, 0] + boxes[:, 2])
                      & (boxes[:, 1] < y) & (y < boxes[:, 1] + boxes[:, 3])).any()  # fmt: skip
            assert inside != free[r + row0, c + col0]
    for scenario in suite:
        assert scenario.extras["optimal_length"] == pytest.approx(shortest_path(scenario).length)
    # The same seed draws the same tasks.
    again, _ = suite_from_ros(DATA / "tb3_sandbox.yaml", count=4, seed=3)
    assert [s.start for s in again] == [s.start for s in suite]


def test_to_ros_then_from_ros_gives_the_same_map_and_optimum(tmp_path):
    suite, _ = suite_from_ros(DATA / "tb3_sandbox.yaml", count=2, seed=5)
    save_suite(suite, tmp_path / "s.json")
    out = tmp_path / "nav2"
    argv = ["scenarios", "to-ros", str(tmp_path / "s.json"), "--index", "1", "--out", str(out)]
    assert main(argv) == 0
    scenario = suite[1]
    stem = scenario.id
    assert {p.name for p in out.iterdir()} == {f"{stem}.pgm", f"{stem}.yaml", f"{stem}.tasks.yaml"}
    back, _ = suite_from_ros(out / f"{stem}.yaml", out / f"{stem}.tasks.yaml")
    # A ROS suite keeps its own cells and frame: the same rectangles, start, goal and optimum.
    assert back[0].obstacles == scenario.obstacles
    assert back[0].start == pytest.approx(scenario.start)
    assert back[0].start_heading == pytest.approx(scenario.start_heading)
    assert back[0].extras["optimal_length"] == pytest.approx(scenario.extras["optimal_length"])
    # The tasks are in the original map's frame: its origin, not the crop's.
    task = load_tasks(out / f"{stem}.tasks.yaml")[0]
    sandbox = MapFrame((-10.0, -10.0, 0.0), 384 * 0.05, 0.01)
    col0, row0 = suite.extras["source"]["crop"]
    px = (scenario.start[0] + col0 * 5.0, scenario.start[1] + row0 * 5.0)
    assert task.start[:2] == pytest.approx(sandbox.to_map(*px))


def test_a_generated_map_goes_out_and_back_within_a_cell(tmp_path):
    scenario = next(iter(generate_suite("hard", 1, 31)))
    suite = generate_suite("hard", 1, 31)
    save_suite(suite, tmp_path / "hard.json")
    out = tmp_path / "out"
    argv = ["scenarios", "to-ros", str(tmp_path / "hard.json"), "--resolution", "0.04"]
    assert main([*argv, "-o", str(out)]) == 0  # the folder's old spelling, still accepted
    back, _ = suite_from_ros(out / f"{scenario.id}.yaml", out / f"{scenario.id}.tasks.yaml")
    cell = 4.0
    # The rasterised rectangles cover every original one and reach at most a cell beyond.
    grid = rasterise(back[0], 1.0)
    original = rasterise(scenario, 1.0)
    assert not (original & ~grid).any()
    grown = np.zeros_like(original)
    for x, y, w, h in scenario.obstacles:
        grown[
            int(max(y - cell, 0)) : int(y + h + cell), int(max(x - cell, 0)) : int(x + w + cell)
        ] = True
    inner = grid[:, : original.shape[1]][: original.shape[0]]
    assert not (inner & ~grown).any()
    assert back[0].start == pytest.approx(scenario.start)
    optimum = shortest_path(scenario).length
    assert abs(back[0].extras["optimal_length"] - optimum) <= cell


@pytest.mark.parametrize(
    "keys, pixels, message",
    [
        ({"image": "missing.pgm"}, None, "does not exist"),
        ({"resolution": 0}, None, "'resolution' must be above 0"),
        ({"occupied_thresh": 1.5}, None, "'occupied_thresh' must lie in [0, 1]"),
        ({"free_thresh": 0.7}, None, "must be below 'occupied_thresh'"),
        ({"mode": "fuzzy"}, None, "'mode' must be one of"),
        ({}, np.zeros((4, 4)), "has no free cell"),
    ],
)
def test_bad_maps_are_refused_naming_the_file_and_key(tmp_path, capsys, keys, pixels, message):
    pixels = np.full((4, 4), 254) if pixels is None else pixels
    yaml_path = _write_map(tmp_path, pixels, **keys)
    out = tmp_path / "suite.json"
    assert main(["scenarios", "from-ros", str(yaml_path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "m.yaml" in err
    assert not out.exists()


def test_a_sixteen_bit_or_huge_image_and_bad_tasks_are_refused(tmp_path, capsys, monkeypatch):
    Image.fromarray(np.full((4, 4), 1000, dtype=np.uint16)).save(tmp_path / "deep.png")
    (tmp_path / "deep.yaml").write_text("image: deep.png\nresolution: 0.05\norigin: [0, 0, 0]\n")
    assert main(["scenarios", "from-ros", str(tmp_path / "deep.yaml"), "-o", "x.json"]) == 2
    assert "8-bit grey or RGB(A)" in capsys.readouterr().err
    import navbench.converters.ros_files as ros_maps

    monkeypatch.setattr(ros_maps, "MAX_PIXELS", 100)
    with pytest.raises(ValueError, match="over the limit of 100"):
        load_ros_map(DATA / "tb3_sandbox.yaml")
    monkeypatch.undo()
    out = tmp_path / "suite.json"
    cases = [
        ("tasks:\n  - {start: [50.0, 50.0, 0], goal: [-8.0, -8.0]}\n", "outside the map"),
        ("tasks:\n  - {start: [-10.0, -10.0, 0], goal: [0.5, 0.5]}\n", "outside the map"),
        ("tasks:\n  - {start: [0.0, 0.0, 0], goal: [0.5, 0.5]}\n", "inside an obstacle"),
        ("tasks:\n  - {start: [0.5, 0.5, 0], goal: [1.1, 0.0]}\n", "inside an obstacle"),
        ("tasks:\n  - {start: [0.0, 0.0], goal: [1.0, 1.0]}\n", "must be 3 finite numbers"),
        # A list where the mapping belongs is named as a tasks file, not a map's YAML.
        ("- {start: [0.5, 0.5, 0], goal: [1.0, 1.0]}\n", "a tasks file is a mapping with"),
    ]
    for text, message in cases:
        (tmp_path / "tasks.yaml").write_text(text)
        argv = ["scenarios", "from-ros", str(DATA / "tb3_sandbox.yaml"), "--tasks"]
        assert main([*argv, str(tmp_path / "tasks.yaml"), "-o", str(out)]) == 2
        assert message in capsys.readouterr().err
        assert not out.exists()


def test_an_image_that_declares_a_huge_size_is_refused_by_its_header(tmp_path, capsys):
    # 100,000 x 100,000 px in the header and no pixels: Pillow's own guard would raise a
    # DecompressionBombError (a traceback); navbench's limit names the size and the limit.
    (tmp_path / "big.pgm").write_bytes(b"P5\n100000 100000\n255\n")
    (tmp_path / "big.yaml").write_text("image: big.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    out = tmp_path / "out" / "suite.json"
    assert main(["scenarios", "from-ros", str(tmp_path / "big.yaml"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "100000 x 100000 pixels, over the limit of 25,000,000" in err
    assert "Traceback" not in err and not out.parent.exists()
    from PIL import Image

    assert Image.MAX_IMAGE_PIXELS is not None  # Pillow's guard is back for everyone else


def test_unknown_cells_are_obstacles_unless_read_as_free():
    blocked, _ = suite_from_ros(DATA / "tb3_sandbox.yaml", count=1, seed=2)
    opened, _ = suite_from_ros(DATA / "tb3_sandbox.yaml", count=1, seed=2, unknown_free=True)
    # The sandbox's world is a hexagon in a sea of unknown cells: read as free, the sea is
    # part of the arena, which then spans the whole 384 x 384 image (5 px a cell).
    assert blocked[0].arena_width < 600
    assert (opened[0].arena_width, opened[0].arena_height) == (1920.0, 1920.0)
    assert opened.extras["source"]["unknown"] == "free"
