# DQN (Stable-Baselines3); keys as in ppo.yaml, `hyperparams` those of DQNHyperparams.
warmup:
  total_timesteps: 500000
  n_envs: 4
  hyperparams: {}
medium:
  total_timesteps: 1000000
  n_envs: 4
  hyperparams: {}
hard:
  total_timesteps: 2000000
  n_envs: 4
  hyperparams: {}
