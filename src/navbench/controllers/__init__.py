"""Controllers: what drives the robot step by step. The tracker and Regulated Pure Pursuit
(which drive a plan), the dynamic window, MPPI, and the crowd models' robots."""
