"""BIT* (Gammell et al. 2015): batches of informed samples, searched in order of potential
path cost."""

from navbench.planners.ompl_base import OmplPlanner


class BITStar(OmplPlanner):
    """OMPL's ``BITstar`` as the planner ``bitstar``."""

    name = "bitstar"
    ompl_class = "BITstar"
