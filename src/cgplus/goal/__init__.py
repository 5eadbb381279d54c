"""Goal configuration synthesis (paper section III): genetic structure search and pose optimisation."""

from .structure import GAParams
from .poses import PoseParams
from .synthesize import GoalResult, synthesize_goal

__all__ = ["GAParams", "PoseParams", "GoalResult", "synthesize_goal"]
