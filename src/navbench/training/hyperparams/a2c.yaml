# A2C (Stable-Baselines3); keys as in ppo.yaml, `hyperparams` those of A2CHyperparams.
warmup:
  total_timesteps: 500000
  n_envs: 16
  hyperparams: {}
medium:
  total_timesteps: 1000000
  n_envs: 16
  hyperparams: {}
hard:
  total_timesteps: 2000000
  n_envs: 16
  hyperparams: {}
