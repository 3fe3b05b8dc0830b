# SAC (Stable-Baselines3) for the unicycle robot's continuous commands; keys as in
# ppo.yaml, `hyperparams` those of SACHyperparams. `navbench train --algo sac --env
# action=unicycle` takes the hard-unicycle section: the tasks, reward and warm start of
# ppo.yaml's hard-unicycle recipe, with 8 environments (an off-policy method takes one
# gradient step per environment step, so more environments only lengthen the wait).
hard-unicycle:
  total_timesteps: 500000
  n_envs: 8
  update_threads: 1
  map_pool: 10000
  eval_freq: 50000
  eval_episodes: 50
  demonstrations: 2000
  domains:
    - {name: random, envs: 4, task: random}
    - name: noisy
      envs: 2
      task: random
      env: {ray_noise: 2.0, ray_dropout: 0.02, motion_noise_step: 0.5, motion_noise_turn: 0.02}
    - {name: moving, envs: 2, task: random, env: {moving_obstacles: 4}}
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
    gamma: 0.995
