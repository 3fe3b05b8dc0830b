"""RRT-Connect (Kuffner and LaValle 2000): two trees, from the start and from the goal, grown
toward each other."""

from navbench.planners.ompl_base import OmplPlanner


class RRTConnect(OmplPlanner):
    """OMPL's ``RRTConnect`` as the planner ``rrtconnect``."""

    name = "rrtconnect"
    ompl_class = "RRTConnect"
