# The memory comparison of the README: the frame-stacked MLP (ppo) against an LSTM policy
# (recurrent_ppo) on one budget, where the policy cannot see the whole map and obstacles move.
# Both read this file; only the network differs (and the stack: memory replaces it):
#   navbench train --algo ppo --config examples/memory.yaml --seed 0 --out runs/memory/mlp
#   navbench train --algo recurrent_ppo --config examples/memory.yaml --seed 0 \
#       --set frame_stack=1 --out runs/memory/lstm
# Four domains of 8 envs: the fixed task, random tasks, random tasks under noise, and random
# tasks among 4 obstacles moving at 2 px per step. The warm start, reward and PPO settings are
# ppo.yaml's `hard` recipe as it was before the oscillation cost of 0.5; the budget is a third
# of it.
hard:
  total_timesteps: 2000000
  n_envs: 32
  # As the comparison ran: one PyTorch thread throughout, a fresh map each reset.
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
  hyperparams:
    features: goal_frame
    lr_schedule: linear
    gamma: 0.995
    ent_coef: 0.003
