# PPO among pedestrians, given their states: ppo_crowd's recipe (ppo_crowd.yaml, whose notes
# hold for this one), with slots in the observation for the exact positions and velocities of
# the 4 nearest pedestrians within the rays' range, as CrowdNav's policies are given them.
# The recipe of the shipped model src/navbench/models/ppo_crowd_states_hard.json: `navbench
# train --algo ppo_crowd_states --seed 1` retrains it (seed 1 of three, chosen on development
# suites: its card).
hard:
  base: ppo_crowd.yaml
  env:
    observed_pedestrians: 4
