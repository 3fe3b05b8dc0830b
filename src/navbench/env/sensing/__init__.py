"""What the robot senses: its rays and observation, the counter-based noise draws, and the
pose a method is told."""
