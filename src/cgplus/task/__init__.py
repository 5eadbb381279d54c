"""Task planning on cg+ (paper section IV).

- :mod:`.edits`: graph edit operations between the parse trees (IV-A),
- :mod:`.dependencies`: temporal dependencies, the partial order (IV-B),
- :mod:`.sort`: the depth-first topological sort with geometric checks (IV-C),
- :mod:`.intermediate`: intermediate poses on the swap surface,
- :mod:`.planner`: :func:`plan_task`, the three together.
"""

from .dependencies import Move, PartialOrder, goal_moves, temporal_constraints
from .edits import EditOp, edit_operations, exact_ged, parse_tree
from .intermediate import NoFreePose, find_free_pose
from .planner import plan_task
from .sort import SortResult, topological_sort

__all__ = [
    "EditOp",
    "edit_operations",
    "exact_ged",
    "parse_tree",
    "Move",
    "PartialOrder",
    "goal_moves",
    "temporal_constraints",
    "SortResult",
    "topological_sort",
    "NoFreePose",
    "find_free_pose",
    "plan_task",
]
