"""RRT (LaValle 1998): a tree grown toward uniform samples; the first path found."""

from navbench.planners.ompl_base import OmplPlanner


class RRT(OmplPlanner):
    """OMPL's ``RRT`` as the planner ``rrt``."""

    name = "rrt"
    ompl_class = "RRT"
