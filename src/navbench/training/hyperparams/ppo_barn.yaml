# PPO for BARN (`navbench train --algo ppo_barn --difficulty barn --env action=unicycle`): the
# Jackal at the limits of BARN's published DWA (robot=jackal) with its 720-beam, 270-degree
# scan (lidar=jackal_lms1xx), trained on the 150 training worlds of navbench's split of BARN
# (data/barn/barn-training.json, every reset one of them) and its checkpoints chosen on the 50
# development worlds (data/barn/barn-development.json); the 50 test worlds are never seen. The
# reward and warm start are the unicycle recipe's (ppo.yaml, hard-unicycle): the geodesic
# progress on the world's map, a cost per period of time, the exact clearance, and a start
# cloned from the exact solver's path driven by Regulated Pure Pursuit on training worlds.
# Suite paths are relative to the working directory: run it from the repository's root.
barn-unicycle:
  total_timesteps: 2000000
  n_envs: 32
  update_threads: 1
  eval_freq: 250000
  eval_episodes: 50
  demonstrations: 1000
  domains:
    - name: barn
      envs: 32
      suite: data/barn/barn-training.json
      eval_suite: data/barn/barn-development.json
  frame_stack: 2
  env:
    robot: jackal
    lidar: jackal_lms1xx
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
