"""RRT* (Karaman and Frazzoli 2011): RRT with rewiring; asymptotically optimal, it improves its
path until the budget ends."""

from navbench.planners.ompl_base import OmplPlanner


class RRTStar(OmplPlanner):
    """OMPL's ``RRTstar`` as the planner ``rrtstar``."""

    name = "rrtstar"
    ompl_class = "RRTstar"
