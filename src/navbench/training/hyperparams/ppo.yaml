# PPO (Stable-Baselines3), one section per difficulty profile, in the style of rl-zoo3.
# Keys are the fields of navbench.training.config.TrainConfig; `hyperparams` are those of
# PPOHyperparams (its defaults are the thesis's: separate [128, 128] policy and value networks,
# 4096 steps per rollout over all envs, batch 1024, lr 3e-4, gamma 0.99, lambda 0.95, clip 0.2,
# entropy 0.01, 10 epochs). Override any key with `navbench train --set key=value`.
# n_envs 32: benchmarks/train_throughput.py measures about 7x the thesis set-up with 32 batched
# envs and 6x with 16 (the target is 6x); the shipped model was trained with 32.
warmup:
  total_timesteps: 500000
  n_envs: 32
  hyperparams: {}
medium:
  total_timesteps: 1000000
  n_envs: 32
  hyperparams: {}
hard:
  total_timesteps: 2000000
  n_envs: 32
  hyperparams: {}
