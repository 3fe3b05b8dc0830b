"""Map converters: real maps into suites of proven tasks, one module per source (MovingAI,
ROS map_server with its files in ``ros_files``, BARN's worlds)."""
