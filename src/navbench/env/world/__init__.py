"""The world around the robot: moving obstacles, pedestrians and their crowd models, the
geodesic fields they walk by, and the obstacles near the robot."""
