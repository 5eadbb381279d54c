"""Goal configuration synthesis (paper section III): genetic structure search and pose optimisation."""

from .poses import PoseParams
from .structure import GAParams
from .synthesize import GoalResult, synthesize_goal

__all__ = ["GAParams", "PoseParams", "GoalResult", "synthesize_goal"]
