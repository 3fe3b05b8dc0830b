# RecurrentPPO (sb3-contrib): PPO with an LSTM policy. Keys as in ppo.yaml; `hyperparams` are
# those of RecurrentPPOHyperparams (PPO's, plus lstm_hidden_size 64, n_lstm_layers 1 and no
# LSTM of the value network's own, which halves the recurrent work of an update).
# `hard` is the recipe of the shipped recurrent model: ppo.yaml's recipe as it was before the
# oscillation cost (reward, warm start, PPO settings) with memory in place of two stacked
# frames, over four domains of 8 envs (the fixed task, random tasks, random tasks under noise,
# random tasks among 4 moving obstacles), for 3 M steps. The warm start is cloned along runs
# of 64 consecutive samples. On examples/memory.yaml's budget (2 M steps, the same four
# domains) it beat the frame-stacked MLP on path length in every condition (README, "Memory
# where the map is unknown").
warmup:
  total_timesteps: 500000
  n_envs: 32
  hyperparams: {}
medium:
  total_timesteps: 1000000
  n_envs: 32
  hyperparams: {}
hard:
  total_timesteps: 3000000
  n_envs: 32
  # As the shipped model was trained: one PyTorch thread throughout, a fresh map each reset.
  update_threads: 1
  map_pool: 0
  eval_freq: 250000
  eval_episodes: 50
  demonstrations: 2000
  domains:
    - {name: fixed, envs: 8}
    - {name: random, envs: 8, task: random}
    - name: noisy
      envs: 8
      task: random
      env: {ray_noise: 2.0, ray_dropout: 0.02, motion_noise_step: 0.5, motion_noise_turn: 0.02}
    - name: moving
      envs: 8
      task: random
      env: {moving_obstacles: 4, obstacle_speed: 2.0}
  frame_stack: 1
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
  hyperparams:
    features: goal_frame
    lr_schedule: linear
    gamma: 0.995
    ent_coef: 0.003
