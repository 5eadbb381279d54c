"""Task planning on cg+ (paper section IV).

- :mod:`.edits`: graph edit operations between the parse trees, and the
  moves they become (IV-A),
- :mod:`.dependencies`: temporal dependencies, the partial order (IV-B),
- :mod:`.sort`: the depth-first topological sort with geometric checks, and
  its repair loop (IV-C),
- :mod:`.feasibility`: the checks of one action during the sort,
- :mod:`.intermediate`: intermediate poses in free space,
- :mod:`.planner`: :func:`plan_task`, the short driver.
"""

from .dependencies import ConstraintCycle, PartialOrder, temporal_constraints
from .edits import EditOp, Move, edit_operations, exact_ged, goal_moves, parse_tree
from .intermediate import NoFreePose, find_free_pose
from .planner import plan_task
from .sort import Repair, SortResult, sort_with_repairs, topological_sort

__all__ = [
    "EditOp",
    "edit_operations",
    "exact_ged",
    "parse_tree",
    "Move",
    "PartialOrder",
    "goal_moves",
    "temporal_constraints",
    "ConstraintCycle",
    "Repair",
    "SortResult",
    "sort_with_repairs",
    "topological_sort",
    "NoFreePose",
    "find_free_pose",
    "plan_task",
]
