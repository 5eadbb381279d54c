"""Validity rules R1-R7 of formats.md as predicates over a contact graph, and the plan replay.

The planner uses the predicates to test candidates; ``cgplus check`` uses
:func:`check_plan` to judge a finished plan, replaying it from the file and
trusting nothing the planner computed.
"""

from .check import Violation, check_changes, check_plan, check_scene
from .physics import containment_violation, penetrations, stability_violation

__all__ = [
    "Violation",
    "check_changes",
    "check_plan",
    "check_scene",
    "stability_violation",
    "containment_violation",
    "penetrations",
]
