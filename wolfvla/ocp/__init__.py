"""Optimal-control motion synthesis: phases -> Crocoddyl problem -> Box-FDDP -> checks.

``synthesize(make_skill("walk_forward", distance=1.0))`` returns a checked Trajectory.
"""

from wolfvla.ocp.skills import SKILLS, make_skill
from wolfvla.ocp.synthesize import synthesize

__all__ = ["SKILLS", "make_skill", "synthesize"]
