"""The one episode loop every method runs through.

A method is either a *planner* (anything with ``plan(scenario, seed, budget)``), whose plan is
then driven by the :class:`~navbench.controllers.tracker.PathTracker`, or a *policy* (anything
with ``predict(obs)``, as Stable-Baselines3's ``evaluate_policy`` accepts). Both drive the same
environment with the same three actions; the loop measures the same things for both.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from navbench.controllers.tracker import make_tracker
from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.errors import WorkerCrashedError
from navbench.evaluation.social import PERSONAL_SPACE_M, SocialTrack
from navbench.geometry import clearance
from navbench.methods import kind_of
from navbench.plans import PlanResult, length_to_goal_disc
from navbench.scenarios import Scenario


@dataclass(frozen=True)
class EpisodeResult:
    """What one method did on one scenario. ``None`` marks a value that does not apply."""

    outcome: str
    """``goal``, ``collision``, ``timeout`` (a policy or an online planner out of steps), or a
    planner's ``tracking_timeout`` (its plan, driven, ran out of steps), ``no_path``,
    ``budget``, ``infeasible``, ``error``."""
    path_length: float | None = None
    """Length driven, up to the first entry into the goal disc on success."""
    planned_length: float | None = None
    steps: int | None = None
    reward: float | None = None
    nodes_expanded: int | None = None
    collision_checks: int | None = None
    planning_time_s: float | None = None
    decision_time_s: float | None = None
    """Mean wall time per step of deciding: a policy's ``predict``, an online method's ``act``,
    a planner's tracker (its refinement of the plan included)."""
    min_clearance: float | None = None
    total_turning: float | None = None
    message: str | None = None
    replans: int | None = None
    """Methods that plan as they go: how many times they planned in the episode."""
    trail: tuple[tuple[float, float], ...] = field(default=(), repr=False)
    """Centres visited, from the start (not written to the results files)."""
    final_pose: tuple[float, float, float] | None = None
    """Where the robot ended, with its heading."""
    plan_path: tuple[tuple[float, float], ...] = field(default=(), repr=False)
    """A planner's waypoints (empty for policies)."""
    final_distance: float | None = None
    """How far the robot's centre ended from the goal disc (0 on success)."""
    extended_success: bool | None = None
    """Whether the goal was reached within the extended cap (the cap times the evaluation's
    ``cap_multiplier``): tells a slow method from a lost one."""
    extended_steps: int | None = None
    """Steps to the goal within the extended cap (``None`` when not reached)."""
    mean_clearance: float | None = None
    """Mean exact distance from the robot's surface to the static map over the poses
    visited, the start included."""
    angle_over_length: float | None = None
    """Total absolute heading change over path length, rad per px."""
    max_turn: float | None = None
    """The largest absolute heading change of one step, rad."""
    min_mover_distance: float | None = None
    """Least distance from the robot's surface to a moving obstacle's (``None``: none)."""
    near_miss_steps: int | None = None
    """Steps that ended within one robot radius of a moving obstacle's surface."""
    pedestrian_collisions: int | None = None
    """Among pedestrians (:mod:`navbench.evaluation.social`, ``None`` elsewhere): 1 when the
    episode ended in contact with one."""
    min_pedestrian_distance: float | None = None
    personal_space_steps: int | None = None
    time_to_goal: float | None = None
    pedestrian_delay_s: float | None = None
    personal_space_share: float | None = None
    personal_space_entries_per_s: float | None = None

    @property
    def success(self) -> bool:
        return self.outcome == "goal"


#: The outcome of a plan that was found but, driven, ran out of steps.
TRACKING_TIMEOUT = "tracking_timeout"


def _effort(method: Any) -> dict[str, Any]:
    """An online method's effort over the episode (``nodes_expanded``, ``replans``,
    ``planning_time_s``), where it reports one: ``statistics()`` is optional in the online
    contract, and a method without it leaves those columns empty."""
    report = getattr(method, "statistics", None)
    return dict(report()) if callable(report) else {}


def run_episode(
    method: Any,
    scenario: Scenario,
    seed: int,
    config: EnvConfig,
    budget: int | None = None,
    render_mode: str | None = None,
    on_frame: Callable[[np.ndarray], None] | None = None,
    cap_multiplier: float = 1.0,
    personal_space_m: float = PERSONAL_SPACE_M,
) -> EpisodeResult:
    """Run ``method`` on ``scenario`` once. A planner that raises yields an ``error`` result.

    An episode still running at ``config.max_steps`` ends there as a timeout, and its result
    is what it was then; with ``cap_multiplier`` above 1 it then drives on, to the cap times
    the multiplier, only for ``extended_success`` and ``extended_steps``. Nothing a method
    sees depends on the cap, so the first ``max_steps`` are those of a run with the cap alone.
    The social metrics count ``personal_space_m`` metres round each pedestrian as theirs.

    With ``render_mode`` the episode is drawn after the reset and after every step (with a
    planner's plan); ``rgb_array`` frames go to ``on_frame``.
    """
    plan: PlanResult | None = None
    decision = 0.0  # wall time spent deciding actions
    kind = kind_of(type(method))[0]
    if kind == "planner":
        plan = _plan(method, scenario, seed, budget)
        if not plan.success:
            return _plan_failure(plan)
        started = time.perf_counter()
        tracker = make_tracker(plan.path, scenario, config)
        decision += time.perf_counter() - started
    online = kind == "online"
    config = _begin(method, scenario, config, online)
    cap, limit = config.max_steps, extended_cap(config.max_steps, cap_multiplier)
    env = NavigationEnv(
        config=dataclasses.replace(config, max_steps=limit), render_mode=render_mode
    )
    env.plan = plan.path if plan is not None else None
    obs, _ = env.reset(options={"scenario": scenario})
    _show(env, on_frame)
    track = _Track(env.pose, config.kind.turn_step(config))
    track.social = SocialTrack.of(env, personal_space_m)
    at_cap: EpisodeResult | None = None
    done, info = False, {}
    while not done:
        started = time.perf_counter()
        # What a planner's tracker, an online planner and a policy's observation are told of
        # the pose: the true one, or the environment's noisy draw (the same for every method).
        told = env.sensed_pose
        if plan is not None:
            action = tracker.act(told, env.velocity)
        elif online:
            action = _online_action(method, env, told, obs)
        else:
            action, _ = method.predict(
                obs, episode_start=np.array([track.steps == 0]), deterministic=True
            )
        decision += time.perf_counter() - started
        action = _as_action(action, config)
        obs, step_reward, terminated, truncated, info = env.step(action)
        track.add(env, action, step_reward, info["clearance"])
        track.collided_with = info["collided_with"]
        done = terminated or truncated
        _show(env, on_frame)
        if not done and track.steps == cap:
            at_cap = _result(track, "timeout", env, scenario, plan, online, method, decision)
            track.social = None  # the social metrics stand as they were at the cap
    env.close()
    if at_cap is None:
        result = _result(track, info["outcome"], env, scenario, plan, online, method, decision)
        return dataclasses.replace(
            result,
            extended_success=result.success,
            extended_steps=result.steps if result.success else None,
        )
    reached = info["outcome"] == "goal"
    return dataclasses.replace(
        at_cap, extended_success=reached, extended_steps=track.steps if reached else None
    )


def _begin(method: Any, scenario: Scenario, config: EnvConfig, online: bool) -> EnvConfig:
    """Start an online method on ``scenario``; the environment the method runs in: a policy
    that observes pedestrians' states gets its slots (nothing else changes)."""
    if online:
        method.begin(scenario, config)
    environment = getattr(method, "environment", None)
    return environment(config) if environment is not None else config


def _online_action(method: Any, env: NavigationEnv, pose: Any, obs: np.ndarray) -> Any:
    """An online method's action; the methods that declare it (``see_people``) are told the
    pedestrians' states first."""
    if hasattr(method, "see_people"):
        method.see_people(env.pedestrians, env.pedestrian_velocities, env.pedestrian_radius)
    return method.act(pose, obs)


def extended_cap(cap: int, multiplier: float) -> int:
    """The step cap times ``multiplier`` (at least the cap itself)."""
    return max(cap, math.ceil(cap * multiplier))


def _as_action(action: Any, config: EnvConfig) -> Any:
    """A method's action (a policy's ``predict`` gives an array) as the environment takes it:
    one primitive, or a velocity command."""
    return config.kind.from_method(action)


class _Track:
    """What the episode measures step by step, so that its result can be taken at the cap."""

    def __init__(self, start: tuple[float, float, float], turn_angle: float | None) -> None:
        self.poses = [start]
        self.steps = 0
        self.reward = 0.0
        self.turns = 0
        self.turn_angle = turn_angle
        self.min_clearance = math.inf
        self.mover_gaps: list[float] = []
        self.social: SocialTrack | None = None
        self.collided_with: str | None = None

    def add(self, env: NavigationEnv, action: int, reward: float, clearance: float) -> None:
        self.poses.append(env.pose)
        self.steps += 1
        self.reward += reward
        if self.turn_angle is not None:  # the primitives' turns (the unicycle's: headings)
            self.turns += action != 0
        self.min_clearance = min(self.min_clearance, clearance)
        boxes = env.moving_obstacles
        if len(boxes):
            x, y, _ = env.pose
            gx = np.maximum.reduce([boxes[:, 0] - x, np.zeros(len(boxes)), x - boxes[:, 2]])
            gy = np.maximum.reduce([boxes[:, 1] - y, np.zeros(len(boxes)), y - boxes[:, 3]])
            self.mover_gaps.append(float(np.hypot(gx, gy).min()) - env.scenario.robot_radius)
        if self.social is not None:
            self.social.add(env)


def _result(
    track: _Track,
    outcome: str,
    env: NavigationEnv,
    scenario: Scenario,
    plan: PlanResult | None,
    online: bool,
    method: Any,
    decision: float,
) -> EpisodeResult:
    """The episode's result as it stands after ``track.steps`` steps."""
    trail = [(x, y) for x, y, _ in track.poses]
    success = outcome == "goal"
    effort = _effort(method) if online else {}
    path = _driven(trail, success, scenario)
    headings = np.asarray([h for _, _, h in track.poses])
    turned = np.abs((np.diff(headings) + math.pi) % (2 * math.pi) - math.pi)
    x, y, _ = track.poses[-1]
    gaps = track.mover_gaps
    social = (
        track.social.metrics(track.steps, outcome, track.collided_with, env.config.dt)
        if track.social is not None
        else {}
    )
    return EpisodeResult(
        _outcome(outcome, plan),
        path_length=path,
        planned_length=plan.planned_length if plan else None,
        steps=track.steps,
        reward=track.reward,
        nodes_expanded=plan.nodes_expanded if plan else effort.get("nodes_expanded"),
        collision_checks=plan.collision_checks if plan else None,
        planning_time_s=plan.planning_time_s if plan else effort.get("planning_time_s"),
        decision_time_s=decision / track.steps,
        replans=effort.get("replans"),
        min_clearance=track.min_clearance,
        total_turning=(
            float(turned.sum()) if track.turn_angle is None else track.turns * track.turn_angle
        ),
        trail=tuple(trail),
        final_pose=track.poses[-1],
        plan_path=plan.path if plan else (),
        final_distance=0.0 if success else _goal_gap(x, y, scenario),
        mean_clearance=_mean_clearance(trail, scenario),
        angle_over_length=float(turned.sum()) / path if path > 0 else None,
        max_turn=float(turned.max()) if turned.size else 0.0,
        min_mover_distance=min(gaps) if gaps else None,
        near_miss_steps=sum(g < scenario.robot_radius for g in gaps) if gaps else None,
        **social,
    )


def _goal_gap(x: float, y: float, scenario: Scenario) -> float:
    gx, gy = scenario.goal
    return max(0.0, math.hypot(gx - x, gy - y) - scenario.goal_radius)


def _mean_clearance(trail: list[tuple[float, float]], scenario: Scenario) -> float:
    """The mean exact clearance to the static map (rectangles and walls) of the centres."""
    boxes = scenario.boxes
    width, height = scenario.arena
    radius = scenario.robot_radius
    total = sum(clearance(x, y, radius, boxes, len(boxes), width, height) for x, y in trail)
    return total / len(trail)


def _outcome(outcome: str, plan: PlanResult | None) -> str:
    """The episode's outcome; a plan that was found but, driven, ran out of steps is not the
    policy's kind of timeout."""
    return TRACKING_TIMEOUT if plan is not None and outcome == "timeout" else outcome


def _driven(trail: list[tuple[float, float]], success: bool, scenario: Scenario) -> float:
    """The length driven: up to the first entry into the goal disc on success."""
    if success:
        return length_to_goal_disc(trail, scenario.goal, scenario.goal_radius)
    return _polyline_length(trail)


def _plan(method: Any, scenario: Scenario, seed: int, budget: int | None) -> PlanResult:
    """The planner's answer, timed; a planner that raises answers ``error``."""
    try:
        started = time.perf_counter()
        plan = method.plan(scenario, seed, budget)
    except WorkerCrashedError:
        raise  # killed from outside: not the planner's result, the run stops to resume
    except Exception as exc:  # a failing planner is data, not a crash
        return PlanResult("error", reason=f"{type(exc).__name__}: {exc}")
    if plan.planning_time_s is None:
        plan = _with_time(plan, time.perf_counter() - started)
    return plan


def _plan_failure(plan: PlanResult) -> EpisodeResult:
    return EpisodeResult(
        plan.outcome,
        nodes_expanded=plan.nodes_expanded,
        collision_checks=plan.collision_checks,
        planning_time_s=plan.planning_time_s,
        message=plan.reason,
    )


def _show(env: NavigationEnv, on_frame: Callable[[np.ndarray], None] | None) -> None:
    # Human mode draws inside reset() and step() already.
    if env.render_mode == "rgb_array" and on_frame is not None:
        on_frame(env.render())


def _with_time(plan: PlanResult, seconds: float) -> PlanResult:
    return dataclasses.replace(plan, planning_time_s=seconds)


def _polyline_length(points: list[tuple[float, float]]) -> float:
    p = np.asarray(points, dtype=np.float64)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0
