"""The one episode loop every method runs through.

A method is either a *planner* (anything with ``plan(scenario, seed, budget)``), whose plan is
then driven by the :class:`~navbench.planners.tracker.PathTracker`, or a *policy* (anything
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

from navbench.env.config import EnvConfig
from navbench.env.navigation import NavigationEnv
from navbench.env.noise import POSE_NOISE, noise_streams
from navbench.errors import WorkerCrashedError
from navbench.methods import OnlineMethod, PlannerMethod
from navbench.planners.base import PlanResult, length_to_goal_disc
from navbench.planners.tracker import make_tracker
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

    @property
    def success(self) -> bool:
        return self.outcome == "goal"


#: The outcome of a plan that was found but, driven, ran out of steps.
TRACKING_TIMEOUT = "tracking_timeout"


def run_episode(
    method: Any,
    scenario: Scenario,
    seed: int,
    config: EnvConfig,
    budget: int | None = None,
    render_mode: str | None = None,
    on_frame: Callable[[np.ndarray], None] | None = None,
) -> EpisodeResult:
    """Run ``method`` on ``scenario`` once. A planner that raises yields an ``error`` result.

    With ``render_mode`` the episode is drawn after the reset and after every step (with a
    planner's plan); ``rgb_array`` frames go to ``on_frame``.
    """
    plan: PlanResult | None = None
    decision = 0.0  # wall time spent deciding actions
    if isinstance(method, PlannerMethod):
        plan = _plan(method, scenario, seed, budget)
        if not plan.success:
            return _plan_failure(plan)
        started = time.perf_counter()
        tracker = make_tracker(plan.path, scenario, config)
        decision += time.perf_counter() - started
    online = isinstance(method, OnlineMethod)
    if online:
        method.begin(scenario, config)
    # What a planner's tracker or an online planner is told of the pose (policies see the
    # observation instead).
    sensed_pose = _pose_sensor(scenario, config)
    env = NavigationEnv(config=config, render_mode=render_mode)
    env.plan = plan.path if plan is not None else None
    obs, _ = env.reset(options={"scenario": scenario})
    _show(env, on_frame)
    reward, steps, turns = 0.0, 0, 0
    min_clearance = math.inf
    done, info = False, {}
    while not done:
        if plan is not None:
            started = time.perf_counter()
            action = tracker.act(sensed_pose(env.pose))
            decision += time.perf_counter() - started
        elif online:
            started = time.perf_counter()
            action = method.act(sensed_pose(env.pose), obs)
            decision += time.perf_counter() - started
        else:
            started = time.perf_counter()
            action, _ = method.predict(
                obs, episode_start=np.array([steps == 0]), deterministic=True
            )
            decision += time.perf_counter() - started
        action = int(np.asarray(action))
        obs, step_reward, terminated, truncated, info = env.step(action)
        reward += step_reward
        steps += 1
        turns += action != 0
        min_clearance = min(min_clearance, info["clearance"])
        done = terminated or truncated
        _show(env, on_frame)
    env.close()
    trail = env.trail
    effort = method.statistics() if online else {}
    return EpisodeResult(
        _outcome(info["outcome"], plan),
        path_length=_driven(trail, info["is_success"], scenario),
        planned_length=plan.planned_length if plan else None,
        steps=steps,
        reward=reward,
        nodes_expanded=plan.nodes_expanded if plan else effort.get("nodes_expanded"),
        collision_checks=plan.collision_checks if plan else None,
        planning_time_s=plan.planning_time_s if plan else effort.get("planning_time_s"),
        decision_time_s=decision / steps,
        replans=effort.get("replans"),
        min_clearance=min_clearance,
        total_turning=turns * config.turn_angle,
        trail=tuple(trail),
        final_pose=env.pose,
        plan_path=plan.path if plan else (),
    )


def _outcome(outcome: str, plan: PlanResult | None) -> str:
    """The episode's outcome; a plan that was found but, driven, ran out of steps is not the
    policy's kind of timeout."""
    return TRACKING_TIMEOUT if plan is not None and outcome == "timeout" else outcome


def _driven(trail: list[tuple[float, float]], success: bool, scenario: Scenario) -> float:
    """The length driven: up to the first entry into the goal disc on success."""
    if success:
        return length_to_goal_disc(trail, scenario.goal, scenario.goal_radius)
    return _polyline_length(trail)


def _pose_sensor(scenario: Scenario, config: EnvConfig) -> Callable[[Any], Any]:
    """What the tracker is told of the pose: the true one, or with ``config.pose_noise`` px of
    Gaussian noise per axis from the scenario's own stream (the same draws for every planner)."""
    if config.pose_noise == 0:
        return lambda pose: pose
    (stream,) = noise_streams(scenario, 1, tag=POSE_NOISE)
    sigma = config.pose_noise

    def sensed(pose: Any) -> Any:
        dx, dy = stream.normal(0.0, sigma, 2)
        return (pose[0] + dx, pose[1] + dy, pose[2])

    return sensed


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
