"""The robot: its kinds (actions, observation features, units), the named robots, the step
kernels, the motion, the reward and how a step ends."""
