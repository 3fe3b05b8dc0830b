# PPO among pedestrians who react (ORCA, the pyrvo package), on the primitives: the recipe of
# the shipped model src/navbench/models/ppo_crowd_hard.json, which `navbench train --algo
# ppo_crowd --seed 2` retrains (seed 2 of three, chosen on development suites: its card).
# The policy sees the pedestrians through its rays only; its twin ppo_crowd_states
# (ppo_crowd_states.yaml) is also given their states, and is otherwise this.
#
# Four domains, each a condition the crowd benchmarks meet (seeds of at least 1,000,000 for
# training, development suites from 900000 for the choice of checkpoint, never a test suite):
# CrowdNav's circle crossing in open space with 5 and with 10 pedestrians, pedestrians walking
# among the rectangles of medium maps, and random tasks on hard maps among 5 pedestrians. The
# reward is ppo_hard's (geodesic progress, exact clearance); a collision with a pedestrian
# costs what one with a rectangle does. The warm start clones the exact solver's tracker,
# which ignores the pedestrians: it teaches the way to the goal, PPO the way round people.
hard:
  total_timesteps: 4000000
  n_envs: 32
  update_threads: 1
  map_pool: 2000
  eval_freq: 250000
  eval_episodes: 40
  demonstrations: 1000
  domains:
    - name: circle
      envs: 8
      difficulty: open
      env: {pedestrians: 5, pedestrian_layout: circle}
    - name: circle-dense
      envs: 8
      difficulty: open
      env: {pedestrians: 10, pedestrian_layout: circle}
    - name: rectangles
      envs: 8
      difficulty: medium
      env: {pedestrians: 10}
    - name: random-crowd
      envs: 8
      task: random
      env: {pedestrians: 5}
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
      oscillation: 0.5
  hyperparams:
    features: goal_frame
    lr_schedule: linear
    gamma: 0.995
    ent_coef: 0.003
