"""Replanners on sensed maps: A* replanned from scratch and D* Lite, on the grid the robot's
own rays have revealed."""
