# PPO among pedestrians with attention over them (CrowdAttention, SARL-like: agents/
# crowd_attention.py): ppo_crowd's reward, warm start and choice of checkpoint (ppo_crowd.yaml,
# whose notes hold for this one), with a set of pedestrians in the observation instead of
# stacked frames.
#
# What the policy is given: its rays, the goal and its own motion, and a set of 20 slots, each
# the position and velocity of a pedestrian within the rays' range whose centre no rectangle
# hides (pedestrians_occluded), nearest first, with a mask of the slots that hold someone. It
# is never given the map. The reward's geodesic progress knows the map in training only.
#
# Seven domains, from few pedestrians to many, both crowd models, the robot seen and unseen
# (seeds of at least 1,000,000 for training, development suites from 900000 for the choice of
# checkpoint, never a test suite):
# - CrowdNav's circle crossing in open space, 5 ORCA pedestrians to whom the robot is
#   invisible (CrowdNav's own setting), and 5 who see it;
# - the circle with 10 social-force pedestrians;
# - 10 ORCA pedestrians among the rectangles of medium maps, and 20 social-force ones;
# - random tasks on hard maps among 5 ORCA pedestrians who see the robot (the crowd
#   benchmark's reacting condition), and among 2 who do not.
# 20 slots hold every pedestrian of every domain: a condition with more is refused.
hard:
  base: ppo_crowd.yaml
  total_timesteps: 3000000
  frame_stack: 1
  domains:
    - name: circle-invisible
      envs: 6
      difficulty: open
      env: {pedestrians: 5, pedestrian_layout: circle, pedestrians_see_robot: false}
    - name: circle
      envs: 4
      difficulty: open
      env: {pedestrians: 5, pedestrian_layout: circle}
    - name: circle-social
      envs: 4
      difficulty: open
      env: {pedestrians: 10, pedestrian_layout: circle, pedestrian_model: social_force}
    - name: rectangles
      envs: 4
      difficulty: medium
      env: {pedestrians: 10}
    - name: rectangles-social
      envs: 4
      difficulty: medium
      env: {pedestrians: 20, pedestrian_model: social_force}
    - name: random-crowd
      envs: 6
      task: random
      env: {pedestrians: 5}
    - name: random-few
      envs: 4
      task: random
      env: {pedestrians: 2, pedestrians_see_robot: false}
  env:
    observed_pedestrians: 20
    pedestrians_occluded: true
    # navbench's compiled crowd for both models (the social force's default is pysocialforce,
    # whose rows the shipped results are; the two agree to 1e-12 m a step: docs/speed.md).
    pedestrian_engine: compiled
  hyperparams:
    features: crowd_attention
