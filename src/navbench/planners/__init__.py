"""Classical planners behind one protocol (:class:`navbench.planners.base.Planner`), one per
file, plus the exact solver and the path tracker that drives any plan."""
