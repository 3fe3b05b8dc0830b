"""Training callbacks: evaluation on a fixed held-out suite, best model, curriculum promotion."""

from __future__ import annotations

import csv
import io
import statistics
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from navbench import interrupt
from navbench.agents.policies import LearnedPolicy
from navbench.agents.weights import export_policy
from navbench.evaluation.episode import run_episode
from navbench.io import atomic_file, write_atomic
from navbench.planners.optimal import shortest_path
from navbench.training.config import TrainConfig
from navbench.training.state import RunState
from navbench.training.suites import eval_suite, map_pool, stage_profile

EVAL_COLUMNS = (
    "timesteps",
    "stage",
    "difficulty",
    "episodes",
    "success_rate",
    "collisions",
    "timeouts",
    "mean_reward",
    "mean_optimality_ratio",
    "promoted",
    "domains",
)


class SuiteEvalCallback(BaseCallback):
    """Every ``eval_freq`` steps: run the model deterministically on the stage's held-out suite
    through the one episode loop, log ``eval/*`` scalars (success rate included) to
    TensorBoard, append a row to ``evaluations.csv``, keep ``best_model.zip`` (on the final
    stage, by success rate then optimality), and promote the curriculum when the success rate
    reaches the threshold."""

    def __init__(self, config: TrainConfig, run_dir: Path, state: RunState) -> None:
        super().__init__()
        self.config = config
        self.run_dir = Path(run_dir)
        self.state = state
        self._suites: dict[tuple[str, str], tuple[Any, list[float]]] = {}
        self._last = state.last_eval if state.last_eval is not None else state.timesteps

    def _on_step(self) -> bool:
        interrupt.check()  # a Ctrl-C swallowed somewhere in a step still stops (and saves)
        if self.num_timesteps - self._last >= self.config.eval_freq:
            self._last = self.num_timesteps
            self.evaluate()
        return True

    def _suite(self, difficulty: str, domain: Any) -> tuple[Any, list[float]]:
        key = (difficulty, domain.name)
        if key not in self._suites:
            suite = eval_suite(self.config, difficulty, domain)
            self._suites[key] = (suite, [shortest_path(s).length for s in suite])
        return self._suites[key]

    def evaluate(self) -> dict[str, Any]:
        stage = self.state.stage
        difficulty = self.state.difficulty
        env = self.config.env
        policy = LearnedPolicy(
            self.config.algo,
            self.model,
            None,
            self.config.frame_stack,
            env.observed_pedestrians,
            env.pedestrians_occluded,
        )
        results, optima, rates = [], [], {}
        # Each domain on its own development suite and conditions; the success rate kept is
        # the mean over the domains (their suites are of one size).
        for domain, env in self.config.domain_envs():
            suite, lengths = self._suite(difficulty, domain)
            ran = [run_episode(policy, s, 0, env) for s in suite]
            rates[domain.name] = sum(r.success for r in ran) / len(ran)
            results += ran
            optima += lengths
        solved = [(r, o) for r, o in zip(results, optima) if r.success]
        row: dict[str, Any] = {
            "timesteps": self.num_timesteps,
            "stage": stage,
            "difficulty": difficulty,
            "episodes": len(results),
            "success_rate": len(solved) / len(results),
            "collisions": sum(r.outcome == "collision" for r in results),
            "timeouts": sum(r.outcome == "timeout" for r in results),
            "mean_reward": statistics.fmean(r.reward for r in results),
            "mean_optimality_ratio": (
                statistics.fmean(r.path_length / o for r, o in solved) if solved else None
            ),
            "promoted": False,
            "domains": " ".join(f"{name}:{rate:.3f}" for name, rate in rates.items())
            if self.config.domains
            else "",
        }
        for key in ("success_rate", "mean_reward", "collisions", "timeouts"):
            self.logger.record(f"eval/{key}", row[key])
        if self.config.domains:
            for name, rate in rates.items():
                self.logger.record(f"eval/success_rate/{name}", rate)
        if row["mean_optimality_ratio"] is not None:
            self.logger.record("eval/optimality_ratio", row["mean_optimality_ratio"])
        self.logger.record("curriculum/stage", stage)
        final = stage == len(self.state.stages) - 1
        if final:
            self._keep_best(row)
        elif self.config.curriculum and row["success_rate"] >= self.config.curriculum_threshold:
            self._promote(row)
        self.logger.dump(self.num_timesteps)
        self.state.last_eval = self.num_timesteps
        self._append(row)
        self.state.save(self.run_dir, self.config.to_dict())
        return row

    def _keep_best(self, row: dict[str, Any]) -> None:
        ratio = row["mean_optimality_ratio"] or float("inf")
        score = (row["success_rate"], -ratio)
        best = self.state.best
        if best is None or score > (best["success_rate"], -best["ratio"]):
            self.state.best = {
                "timesteps": self.num_timesteps,
                "success_rate": row["success_rate"],
                "ratio": ratio,
            }
            with atomic_file(self.run_dir / "best_model.zip") as tmp:
                self.model.save(tmp)
            export_policy(
                self.model,
                self.config.algo,
                self.run_dir / "best_model.pt",
                self.config.env.observed_pedestrians,
                self.config.env.pedestrians_occluded,
            )

    def _promote(self, row: dict[str, Any]) -> None:
        stage = self.state.stage + 1
        difficulty = self.state.stages[stage]
        self.training_env.set_attr("profile", stage_profile(self.config, difficulty))
        # A pool holds one stage's maps: the next stage draws from its own.
        pool = map_pool(self.config, difficulty, 0, None, self.config.env)
        self.training_env.set_attr("pool", pool)
        self.state.stage = stage
        self.state.promotions.append(
            {"timesteps": self.num_timesteps, "to": difficulty, "success_rate": row["success_rate"]}
        )
        row["promoted"] = True
        self.logger.record("curriculum/promoted_to", stage)

    def _append(self, row: dict[str, Any]) -> None:
        path = self.run_dir / "evaluations.csv"
        # Earlier rows are rewritten under the current columns (a run resumed from before a
        # column was added keeps them, with that column empty).
        earlier = list(csv.DictReader(io.StringIO(path.read_text()))) if path.exists() else []
        buffer = io.StringIO()
        writer = csv.DictWriter(
            buffer, fieldnames=EVAL_COLUMNS, lineterminator="\n", restval="", extrasaction="ignore"
        )
        writer.writeheader()
        writer.writerows(earlier)
        writer.writerow({k: "" if v is None else v for k, v in row.items()})
        write_atomic(path, buffer.getvalue())


class UpdateThreads(BaseCallback):
    """PyTorch's thread count per phase: ``collect`` while a rollout is collected (one small
    batch at a time, where threads only cost), ``update`` while the policy learns from it
    (large batches, the environments idle)."""

    def __init__(self, collect: int, update: int) -> None:
        super().__init__()
        self.collect = collect
        self.update = update

    def _on_rollout_start(self) -> None:
        import torch

        torch.set_num_threads(self.collect)

    def _on_rollout_end(self) -> None:
        import torch

        torch.set_num_threads(self.update)

    def _on_step(self) -> bool:
        return True
