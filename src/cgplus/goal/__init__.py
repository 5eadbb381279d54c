"""Goal configuration synthesis (paper section III): genetic structure search and pose optimisation."""

from .poses import PoseParams
from .structure import GAParams
from .synthesize import DEFAULT_MARGIN, GoalResult, synthesize_goal

__all__ = ["DEFAULT_MARGIN", "GAParams", "PoseParams", "GoalResult", "synthesize_goal"]
