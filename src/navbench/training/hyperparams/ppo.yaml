# PPO (Stable-Baselines3), one section per difficulty profile, in the style of rl-zoo3.
# Keys are the fields of navbench.training.config.TrainConfig; `hyperparams` are those of
# PPOHyperparams (its defaults are the thesis's: separate [128, 128] policy and value networks,
# 4096 steps per rollout over all envs, batch 1024, lr 3e-4, gamma 0.99, lambda 0.95, clip 0.2,
# entropy 0.01, 10 epochs). Override any key with `navbench train --set key=value`.
# n_envs 32: benchmarks/train_throughput.py measures about 7x the thesis set-up with 32 batched
# envs and 6x with 16 (the target is 6x).
#
# `hard` is the recipe of the shipped model (src/navbench/models/ppo_hard.json), so that
# `navbench train --algo ppo --difficulty hard --seed 4` retrains it: three domains (the fixed
# task, random tasks, random tasks under noise), the geodesic progress reward (it knows the
# map; the observation does not), a warm start cloned from 2,000 episodes of the exact
# solver's tracker, two stacked frames, the goal-frame features, a cost of 0.5 on a turn that
# undoes the last, and the best of 24 held-out evaluations on the development suites (seeds
# from 900000, never a test suite).
warmup:
  total_timesteps: 500000
  n_envs: 32
  hyperparams: {}
medium:
  total_timesteps: 1000000
  n_envs: 32
  hyperparams: {}
hard:
  total_timesteps: 6000000
  n_envs: 32
  # As the shipped model was trained: one PyTorch thread throughout (the update too), resets
  # drawn from 10,000 maps per domain made before training.
  update_threads: 1
  map_pool: 10000
  eval_freq: 250000
  eval_episodes: 50
  demonstrations: 2000
  # Domain randomisation: the fixed task, random tasks, and random tasks under noise.
  domains:
    - {name: fixed, envs: 12}
    - {name: random, envs: 12, task: random}
    - name: noisy
      envs: 8
      task: random
      env: {ray_noise: 2.0, ray_dropout: 0.02, motion_noise_step: 0.5, motion_noise_turn: 0.02}
  frame_stack: 2
  env:
    reward:
      progress: 0.05
      progress_distance: geodesic
      directional: 0.0
      alignment: 0.0
      goal: 10.0
      collision: 10.0
      time_forward: 0.15
      clearance_margin: 6.0
      safety: 0.15
      # A turn that undoes the last one costs 0.5: a deterministic policy otherwise locks into
      # turning left, right, left, ... where two ways look alike, which the sampled policy of
      # training escapes and so never learns to avoid.
      oscillation: 0.5
  hyperparams:
    features: goal_frame
    lr_schedule: linear
    gamma: 0.995
    ent_coef: 0.003
# The unicycle robot (`navbench train --algo ppo --env action=unicycle`): a Gaussian policy over
# the velocity command, the TurtleBot3 Burger's limits. Random tasks, then random tasks under
# noise and among 4 moving obstacles; the geodesic progress reward with a cost per period of
# time (so that the time to the goal counts, not only the path), and a cost on changing omega;
# a warm start cloned from the exact solver's path driven by Regulated Pure Pursuit.
hard-unicycle:
  total_timesteps: 3000000
  n_envs: 32
  update_threads: 1
  map_pool: 10000
  eval_freq: 250000
  eval_episodes: 50
  demonstrations: 2000
  domains:
    - {name: random, envs: 16, task: random}
    - name: noisy
      envs: 8
      task: random
      env: {ray_noise: 2.0, ray_dropout: 0.02, motion_noise_step: 0.5, motion_noise_turn: 0.02}
    - {name: moving, envs: 8, task: random, env: {moving_obstacles: 4}}
  frame_stack: 2
  env:
    action: unicycle
    reward:
      progress: 0.05
      progress_distance: geodesic
      directional: 0.0
      alignment: 0.0
      goal: 10.0
      collision: 10.0
      time_forward: 0.15
      clearance_margin: 6.0
      safety: 0.15
      oscillation: 0.1
  hyperparams:
    lr_schedule: linear
    gamma: 0.995
    ent_coef: 0.0
