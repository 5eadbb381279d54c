"""Geometric and access feasibility of one action during the sort (paper IV-C).

Every check the sort makes lives here: access (R2, R3) in
:func:`pick_access`, :func:`place_access` and :func:`status_access`; the
geometry (R4-R6) in :class:`PlacementChecker` (``after_pick``,
``after_place``, ``after_status``).

The checks are those ``cgplus check`` replays (rules R3-R6 of formats.md),
evaluated only on what an action can change: the moved subtree, the
supports and containers above it, and the objects whose boxes overlap it.
World AABBs are cached per pose array (poses are replaced, never mutated),
and one coal query object is reused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.collision import DistanceQuery
from ..graph import ROOT, ContactGraph
from ..problem import ActionType
from ..rules.access import pick_blocked, place_blocked, status_blocked
from ..rules.physics import (
    ContactCache,
    containment_violation,
    penetrations,
    shallow_supports,
    stability_violation,
    stability_violations,
)


def _why(blocked) -> str | None:
    return "; ".join(b.message for b in blocked) or None


def pick_access(g: ContactGraph, obj: str) -> str | None:
    """Why ``obj`` cannot be picked now (R2, R3), or ``None``."""
    return _why(pick_blocked(g, obj))


def place_access(g: ContactGraph, target: str, surface: str) -> str | None:
    """Why nothing can be placed on ``target:surface`` now (R3), or ``None``."""
    return _why(place_blocked(g, target, surface))


def status_access(g: ContactGraph, kind: ActionType, c: str) -> str | None:
    """Why ``c`` cannot be opened / closed now (R3), or ``None``."""
    return _why(status_blocked(g, kind, c))


@dataclass
class Verdict:
    """Outcome of a placement check: ``reason`` (``None`` when valid) and the objects in the way."""

    reason: str | None = None
    blockers: set = field(default_factory=set)

    @property
    def ok(self) -> bool:
        return self.reason is None


class PlacementChecker:
    """R4-R6 after a pick or a place, with cached world AABBs and one coal query."""

    def __init__(self, query: DistanceQuery | None = None, keep_out=None, margin: float = 0.0):
        self.query = query or DistanceQuery()
        self.keep_out = keep_out
        """Optional ``keep_out(g, moved) -> reason | None``: space a placement must leave free (a door's sweep)."""
        self.margin = margin
        """The planner's stability margin (m) for the movable supports a place loads: R4 passes
        with the centre of mass 1 mm outside, a simulator does not, so a support that takes a new load must
        keep it this deep inside its real contact (a later counterweight may be placed first instead)."""
        self.contacts = ContactCache()
        """Contacts of objects that did not move: a place loads every support under it, it moves none of them."""

    def box(self, g: ContactGraph, obj: str) -> np.ndarray:
        """World AABB ``(2, 3)`` of ``obj`` at its current pose (the graph's broad phase)."""
        return g.spatial_index().object_box(obj)

    def near(self, g: ContactGraph, objs: list[str], exclude: set) -> list[str]:
        """Objects not in ``exclude`` whose AABB overlaps the union AABB of ``objs``."""
        idx = g.spatial_index()
        boxes = np.stack([idx.object_box(o) for o in objs])
        return idx.objects_near(np.stack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)]), exclude=exclude)

    def _rest(self, g: ContactGraph, objs: list[str], held: set, coms: dict | None = None) -> str | None:
        coms = self._coms(g, objs, held) if coms is None else coms
        unstable = stability_violations(g, list(coms), coms, self.contacts)
        for o in objs:
            if o == ROOT or o in held:
                continue
            if g.nodes[o].movable:
                why = unstable.get(o)
                if why:
                    return f"{o} unstable: {why}"
            why = containment_violation(g, o)
            if why:
                return f"{o} not contained: {why}"
        return None

    @staticmethod
    def _coms(g: ContactGraph, objs: list[str], held: set) -> dict:
        """Centres of mass of the movable ones of ``objs`` with what they carry, in one pass (nested subtrees)."""
        return g.subtree_coms([o for o in objs if o != ROOT and o not in held and g.nodes[o].movable])

    def after_pick(self, g: ContactGraph, old_parent: str | None) -> Verdict:
        """The old parent and the supports below it still stand once the weight is lifted."""
        if old_parent in (None, ROOT):
            return Verdict()
        return Verdict(self._rest(g, [old_parent, *g.ancestors(old_parent)], g.in_hand()))

    def tipping_after_pick(self, g: ContactGraph, old_parent: str | None) -> list[str]:
        """The movable supports, from ``old_parent`` down, that tip once the weight is lifted (R4), nearest first."""
        if old_parent in (None, ROOT):
            return []
        held = g.in_hand()
        return [
            o
            for o in [old_parent, *g.ancestors(old_parent)]
            if o not in held and g.nodes[o].movable and stability_violation(g, o, contacts=self.contacts)
        ]

    def after_status(self, before: ContactGraph, after: ContactGraph, kind: str, c: str) -> Verdict:
        """The geometry of an open or close of ``c`` (``before`` / ``after`` it): valid, or what is in the way.

        Status changes have no geometry yet (R3 is :func:`status_access`), so
        every one passes; the sweep of an articulated part (R6 along its
        motion) belongs here, with the objects it hits as ``blockers``.
        """
        return Verdict()

    def after_place(self, g: ContactGraph, obj: str) -> Verdict:
        """``obj`` was just placed: its subtree and everything above it are valid (R4-R6)."""
        moved = g.subtree(obj)
        target = g.parent[obj]
        above = [] if target == ROOT else [target, *g.ancestors(target)]
        held = g.in_hand()
        pen = penetrations(g, moved, None, self.query, exclude=held)
        mset = set(moved)
        blockers = {x for a, b, _ in pen for x in (a, b) if x not in mset}
        objs = list(dict.fromkeys([*moved, *above]))
        coms = self._coms(g, objs, held)
        why = self._rest(g, objs, held, coms)
        if why is None and pen:
            a, b, sd = pen[0]
            why = f"{a} and {b} penetrate by {-sd * 1000:.1f} mm"
        if why is None and self.margin > 0:
            why = self._margin_violation(g, above, held, coms)
        if why is None and self.keep_out is not None:
            why = self.keep_out(g, moved)
        return Verdict(why, blockers)

    def _margin_violation(self, g: ContactGraph, supports: list[str], held: set, coms: dict) -> str | None:
        loaded = [o for o in supports if o not in held and g.nodes[o].movable]
        for o, depth in shallow_supports(g, loaded, coms, self.margin, self.contacts)[:1]:
            if depth < self.margin:
                return (
                    f"{o} would carry its load {depth * 1000:.1f} mm inside its support "
                    f"(the planner's margin is {self.margin * 1000:.1f} mm)"
                )
        return None
