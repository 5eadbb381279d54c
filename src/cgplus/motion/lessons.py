"""What a failed execution teaches the planners: typed failures into constraints for the next plan.

The executor names why an action failed (:class:`cgplus.constraints.Failure`);
:func:`learn` turns that into what the next plan must honour
(:class:`cgplus.constraints.Constraints`):

- the arm cannot reach or take the object at a place pose -> that place
  is excluded for the object (:class:`~cgplus.constraints.ExcludedRegion`);
- a movable object stops every grasp at the pick or the place, or blocks the
  path -> it is moved first (:class:`~cgplus.constraints.MoveFirst`, an
  ordering edge for the task planner); when that is known already, or the
  other way round was learned (no order can mend both), the place is
  excluded instead;
- the same at a pick from a pose the plan itself chose (a swap pose) -> that
  pose is excluded.

Some failures no re-plan can mend: no grasp fits the gripper, the object's
initial pose is out of reach of every station, a door without a handle.
:func:`learn` says so (:attr:`Lesson.final`), so the loop answers
``unreachable`` at once instead of re-planning blindly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..constraints import Cause, Constraints, ExcludedRegion, Failure, MoveFirst
from ..graph import ContactGraph

EXCLUDED_MIN = 0.03
"""m: the least radius of an excluded place (about a gripper's footprint)."""
AT_START = 1e-3
"""m: a pick this close to the object's initial position is a pick from its initial pose."""


@dataclass
class Lesson:
    """What one failure taught: the constraints added (``learned``), or ``final``: no plan can mend it."""

    learned: list = field(default_factory=list)
    final: bool = False
    why: str = ""

    def __bool__(self) -> bool:
        return bool(self.learned)


def excluded_radius(scene: ContactGraph, obj: str) -> float:
    """Radius (m) of the place disc excluded for ``obj``: half its larger horizontal extent, at least :data:`EXCLUDED_MIN`."""
    lo, hi = scene.nodes[obj].local_aabb()
    return float(max(EXCLUDED_MIN, 0.5 * max(hi[0] - lo[0], hi[1] - lo[1])))


def learn(constraints: Constraints, failure: Failure, scene: ContactGraph) -> Lesson:
    """Add to ``constraints`` what ``failure`` (of a plan for the initial ``scene``) teaches; see the module docstring."""
    o, cause = failure.object, failure.cause
    out = Lesson()
    if cause in (Cause.NO_GRASP, Cause.NO_HANDLE, Cause.TIMEOUT):
        out.final, out.why = True, failure.reason
        return out
    if o not in scene.nodes:
        return out
    at = None if failure.pose is None else np.asarray(failure.pose, float)
    at_start = at is not None and float(np.linalg.norm(at - scene.pose[o][:3, 3])) <= AT_START

    def region(why: str) -> None:
        if at is None:
            return
        r = ExcludedRegion(o, tuple(map(float, at)), excluded_radius(scene, o), why)
        if any(x.object == o and np.allclose(x.center, r.center, atol=1e-3) for x in constraints.regions):
            return
        constraints.add(r)
        out.learned.append(r)

    def move_first(why: str) -> bool:
        b = failure.blocker
        if b is None or b == o or b not in scene.nodes or not scene.nodes[b].movable:
            return False
        known = {(m.blocker, m.object) for m in constraints.move_first}
        if (o, b) in known or (b, o) in known:  # known already, or each before the other: the place must change
            return False
        m = MoveFirst(b, o, why)
        constraints.add(m)
        out.learned.append(m)
        return True

    if cause is Cause.OUT_OF_REACH:
        if at_start:
            out.final, out.why = True, failure.reason
        else:
            region(failure.reason)
        return out
    if move_first(failure.reason):
        return out
    if cause is Cause.NO_IK_PICK and at_start:
        return out  # the initial pose cannot be excluded; another seed may still order things otherwise
    region(failure.reason)
    return out
