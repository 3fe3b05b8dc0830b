"""Exact geometry: ray casting, swept disc motion and clearance, against known answers."""

import math

import numpy as np
import pytest

from helpers import ray_march
from navbench.geometry import (
    boxes_from_rects,
    cast_rays,
    disc_clearance,
    disc_travel,
    ray_box_entry,
    ray_boxes,
    ray_distance,
)

BOX = np.array([[100.0, 100.0, 200.0, 150.0]])  # x0, y0, x1, y1


def test_boxes_from_rects_converts_corner_and_size():
    assert boxes_from_rects([[10, 20, 30, 40]]).tolist() == [[10, 20, 40, 60]]


def test_ray_enters_box_at_its_near_face():
    assert ray_box_entry(50.0, 120.0, 1.0, 0.0, 100.0, 100.0, 200.0, 150.0) == pytest.approx(50.0)
    assert ray_box_entry(50.0, 120.0, -1.0, 0.0, 100.0, 100.0, 200.0, 150.0) == math.inf
    assert ray_box_entry(50.0, 90.0, 1.0, 0.0, 100.0, 100.0, 200.0, 150.0) == math.inf


def test_ray_distance_is_capped_by_walls_and_range():
    empty = np.zeros((0, 4))
    assert ray_distance(50.0, 50.0, -1.0, 0.0, empty, 0, 768.0, 576.0, 240.0) == 50.0
    assert ray_distance(50.0, 50.0, 1.0, 0.0, empty, 0, 768.0, 576.0, 240.0) == 240.0
    assert ray_distance(50.0, 120.0, 1.0, 0.0, BOX, 1, 768.0, 576.0, 240.0) == 50.0


@pytest.mark.parametrize("angle", np.linspace(0, 2 * math.pi, 37))
def test_ray_distance_matches_a_march(angle):
    boxes = boxes_from_rects([[150, 80, 60, 90], [40, 200, 100, 30], [300, 300, 20, 200]])
    d = ray_distance(120.0, 180.0, math.cos(angle), math.sin(angle), boxes, 3, 400.0, 576.0, 240.0)
    marched = ray_march(120.0, 180.0, angle, boxes, 400.0, 576.0, 240.0)
    assert abs(d - marched) < 0.1


def test_disc_travel_stops_at_the_face_the_corner_and_the_wall():
    r = 10.0
    # Head-on: the disc's front touches x = 100 when its centre is at x = 90.
    assert disc_travel(50.0, 120.0, 1.0, 0.0, r, BOX, 1, 768.0, 576.0) == pytest.approx(40.0)
    # Passing just beside the box: the rounded corner, not the grown box, decides.
    dy = 95.0 - 100.0  # centre 5 px above the top face, so only the corner circle is hit
    t = disc_travel(50.0, 100.0 + dy, 1.0, 0.0, r, BOX, 1, 768.0, 576.0)
    assert t == pytest.approx(100.0 - 50.0 - math.sqrt(r * r - dy * dy))
    # Clear of the corner by more than the radius: only the right wall stops it.
    assert disc_travel(50.0, 85.0, 1.0, 0.0, r, BOX, 1, 768.0, 576.0) == pytest.approx(768 - r - 50)


def test_disc_travel_cannot_tunnel_through_a_thin_box():
    thin = boxes_from_rects([[100, 0, 1, 576]])
    assert disc_travel(50.0, 300.0, 1.0, 0.0, 12.0, thin, 1, 768.0, 576.0) == pytest.approx(38.0)


def test_clearance_measures_surface_to_nearest_obstacle_or_wall():
    assert disc_clearance((80.0, 120.0), 10.0, BOX, (768.0, 576.0)) == pytest.approx(10.0)
    assert disc_clearance((20.0, 300.0), 10.0, BOX, (768.0, 576.0)) == pytest.approx(10.0)
    assert disc_clearance((150.0, 120.0), 10.0, BOX, (768.0, 576.0)) < 0


def test_a_ray_along_a_box_edge_hits_it_as_one_at_an_angle_does():
    # The default start (22, 288) looks along y = 288; a box whose bottom edge is y = 288 is
    # touched by that ray, as the closed box it is (a ray at any other angle that touches an
    # edge counts as a hit too).
    boxes = np.array([[195.0, 213.0, 270.0, 288.0]])
    assert ray_distance(28.0, 288.0, 1.0, 0.0, boxes, 1, 768.0, 576.0, 240.0) == 167.0
    assert ray_distance(28.0, 288.0001, 1.0, 0.0, boxes, 1, 768.0, 576.0, 240.0) == 240.0
    up = np.array([[20.0, 100.0, 28.0, 150.0]])  # its right edge is x = 28
    assert ray_distance(28.0, 288.0, 0.0, -1.0, up, 1, 768.0, 576.0, 240.0) == 138.0


@pytest.mark.parametrize("seed", range(20))
def test_the_fan_of_rays_cast_together_gives_each_rays_own_numbers(seed):
    rng = np.random.default_rng(seed)
    corners = rng.uniform(0, 400, (12, 2))
    boxes = np.hstack([corners, corners + rng.uniform(5, 80, (12, 2))])
    # Some rays along the axes, one from a box's edge: the slab test's special cases.
    angles = np.concatenate([rng.uniform(-math.pi, math.pi, 20), np.arange(4) * math.pi / 2])
    origins = [tuple(rng.uniform(0, 480, 2)) for _ in range(30)] + [(boxes[0, 0], boxes[0, 3])]
    for ox, oy in origins:
        rays = np.zeros((5, angles.size))
        rays[0], rays[1] = np.cos(angles), np.sin(angles)
        rays[0, -4:] = [1.0, 0.0, -1.0, 0.0]
        rays[1, -4:] = [0.0, 1.0, 0.0, -1.0]
        with np.errstate(divide="ignore"):
            rays[2] = np.where(rays[0] != 0, 1 / rays[0], 0.0)
            rays[3] = np.where(rays[1] != 0, 1 / rays[1], 0.0)
        rays[4] = rng.uniform(50, 600, angles.size)
        expected = [
            ray_boxes(ox, oy, rays[0, r], rays[1, r], boxes, len(boxes), rays[4, r])
            for r in range(angles.size)
        ]
        cast_rays(ox, oy, rays, boxes, len(boxes))
        assert rays[4].tolist() == expected  # exactly, not approximately
