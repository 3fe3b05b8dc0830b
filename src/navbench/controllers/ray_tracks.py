"""What moves, as a robot's rays see it: the hits the static map does not explain, in clusters,
each with a constant velocity from its centroid's motion between two steps.

``mppi`` and ``dwa`` predict moving obstacles and pedestrians with it: neither is told where
anything that moves is, only what its rays hit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from navbench.env.sensing.pose import pose_declaration
from navbench.geometry import disc_clearance

#: How far (px) two of the rays' unexplained hits may lie to belong to one moving obstacle.
CLUSTER_GAP = 30.0
#: A hit farther than this (px) from the static map is unexplained by it: something moving.
UNEXPLAINED = 2.0


def local_knowledge(
    config: Any, map_knowledge: str, known_map: str, unknown_map: str
) -> dict[str, str]:
    """What a local controller of the rays (``dwa``, ``mppi``) is given: the map as
    ``known_map`` says (``unknown_map`` when its ``map_knowledge`` is ``sensed``), the pose,
    and a shield of the map and the current rays."""
    known = map_knowledge in ("auto", "full")
    return {
        "map": known_map if known else unknown_map,
        "pose": pose_declaration(config),
        "shield": "the map and the current rays" if known else "the current rays",
    }


def unexplained(points: np.ndarray, boxes: np.ndarray, arena: tuple[float, float]) -> np.ndarray:
    """Which of the rays' hit ``points`` the static map (``boxes``, the walls) does not
    explain: a mask."""
    room = np.array([disc_clearance((px, py), 0.0, boxes, arena) for px, py in points])
    return room.reshape(-1) > UNEXPLAINED


class MoverTracks:
    """The moving obstacles as the rays see them: clusters of unexplained hits, each with a
    constant velocity estimated from its centroid's motion between steps."""

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.points = np.zeros((0, 2))
        self.velocities = np.zeros((0, 2))
        self._centroids = np.zeros((0, 2))

    def update(self, points: np.ndarray) -> None:
        if not len(points):
            self.points = self.velocities = self._centroids = np.zeros((0, 2))
            return
        labels = _clusters(points)
        centroids = np.array([points[labels == k].mean(axis=0) for k in range(labels.max() + 1)])
        centroids = centroids.reshape(-1, 2)
        velocity = np.zeros_like(centroids)
        for k, c in enumerate(centroids):
            if len(self._centroids):
                d = np.hypot(*(self._centroids - c).T)
                j = int(np.argmin(d))
                if d[j] < CLUSTER_GAP:
                    velocity[k] = c - self._centroids[j]  # px per period
        self.points = points
        self.velocities = velocity[labels]
        self._centroids = centroids

    def predicted(self, periods: int) -> np.ndarray:
        """Where the hit points will be ``periods`` periods from now."""
        return self.points + periods * self.velocities


def _clusters(points: np.ndarray) -> np.ndarray:
    """A cluster label per point: points within :data:`CLUSTER_GAP` of each other, chained."""
    labels = np.full(len(points), -1)
    current = 0
    for i in range(len(points)):
        if labels[i] >= 0:
            continue
        labels[i] = current
        stack = [i]
        while stack:
            j = stack.pop()
            near = np.flatnonzero((labels < 0) & (np.hypot(*(points - points[j]).T) < CLUSTER_GAP))
            labels[near] = current
            stack.extend(near.tolist())
        current += 1
    return labels
