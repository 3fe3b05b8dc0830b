"""Informed RRT* (Gammell et al. 2014): RRT* that samples only the ellipse that can still
improve the path."""

from navbench.planners.ompl_base import OmplPlanner


class InformedRRTStar(OmplPlanner):
    """OMPL's ``InformedRRTstar`` as the planner ``informed_rrtstar``."""

    name = "informed_rrtstar"
    ompl_class = "InformedRRTstar"
