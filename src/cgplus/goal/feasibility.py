"""Quick proofs that a rough goal admits no configuration, before any search.

Each test is a necessary condition; when one fails the goal is infeasible and
the message says what to change. Passing them all proves nothing.
"""

from __future__ import annotations

import numpy as np

from ..graph import ROOT
from ..problem import RelationKind
from .problem import SynthesisProblem


def _slots_under(sp: SynthesisProblem, t: str) -> list[tuple[str, str]]:
    """Fixed slots of ``t`` and of the fixtures below it; for a movable ``t``, all its surfaces."""
    g0 = sp.g0
    if t == ROOT:
        return [(ROOT, "ground")]
    if g0.nodes[t].movable:
        return [(t, s) for f in sp.faces(t) for s in sp.usable.get((t, f), [])]
    below = [t, *[d for d in g0.descendants(t) if not g0.nodes[d].movable]]
    return [(p, s) for (p, s) in sp.fixture_slots if p in below]


def _fits_somewhere(sp: SynthesisProblem, o: str, slots) -> bool:
    return any(sp.fits(o, f, slot) for f in sp.faces(o) for slot in slots)


def _smallest(sp: SynthesisProblem, o: str) -> str:
    f = min(sp.faces(o), key=lambda f: sp.fp_area[o, f])
    a, b = sp.fp_dims[o, f]
    return f"{a:.3f} x {b:.3f} m footprint, {sp.height[o, f]:.3f} m tall"


def infeasibility_reason(sp: SynthesisProblem) -> str | None:
    """A reason a person can act on if the goal is certainly infeasible, else ``None``."""
    g0, goal = sp.g0, sp.goal
    on_target: dict[str, str] = {}
    edges: dict[str, set[str]] = {}
    for r in goal.relations:
        o, t = r.object, r.target
        if o == t:
            return f"relation '{r}' asks {o} to be {r.kind} itself"
        if not g0.nodes[o].movable and not r.holds(g0):
            return f"{o} is a fixture (movable: false) and cannot be moved, but the goal asks '{r}'"
        if r.kind == RelationKind.ON and on_target.setdefault(o, t) != t:
            return f"contradictory goal: {o} cannot be on both {on_target[o]} and {t}"
        edges.setdefault(o, set()).add(t)
        if g0.nodes[o].movable and not g0.nodes[o].resting_faces and not r.holds(g0):
            return f"{o} has no face it can rest on (a sphere?), so it cannot be placed anywhere"
    for o, a in on_target.items():
        # on a fixture, the object's ancestors are that fixture's: every "in" must be among them
        if a != ROOT and not g0.nodes[a].movable:
            above = {a, *g0.ancestors(a)}
            for r in goal.relations:
                if r.object == o and r.kind == RelationKind.IN and r.target != ROOT and r.target not in above:
                    return (
                        f"contradictory goal: {o} must be on {a}, which is not in {r.target}, "
                        f"so {o} cannot be in {r.target}"
                    )
    cycle = _find_cycle(edges)
    if cycle:
        return "the goal relations form a cycle: " + " in ".join(cycle)
    for r in goal.relations:
        o, t = r.object, r.target
        if not g0.nodes[o].movable or r.holds(g0):
            continue
        if t != ROOT and not g0.nodes[t].surfaces and (r.kind == RelationKind.ON or not _slots_under(sp, t)):
            return f"{t} has no supporting surface (type none), so {o} cannot be {r.kind} it"
        slots = (
            [(t, s) for (p, s) in _slots_under(sp, t) if p == t] if r.kind == RelationKind.ON else _slots_under(sp, t)
        )
        if _fits_somewhere(sp, o, slots):
            continue
        enclosed = all(np.isfinite(sp.slot_height[slot]) for slot in slots)
        if r.kind == RelationKind.IN and not enclosed:
            # maybe on another movable object that itself rests on t
            hosts = [m for m in sp.movable if m != o and _fits_somewhere(sp, m, _slots_under(sp, t))]
            if any(_fits_somewhere(sp, o, _slots_under(sp, m)) for m in hosts):
                continue
        where = "on" if r.kind == RelationKind.ON else "in"
        return (
            f"{o} ({_smallest(sp, o)} at its smallest) fits {where} no surface of {t}; "
            f"use a larger {t} or a smaller {o}"
        )
    return _capacity_reason(sp)


def _find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    color: dict[str, int] = {}
    path: list[str] = []

    def visit(u: str) -> list[str] | None:
        color[u] = 1
        path.append(u)
        for v in sorted(edges.get(u, ())):
            if color.get(v) == 1:
                return path[path.index(v) :] + [v]
            if color.get(v) is None:
                c = visit(v)
                if c:
                    return c
        path.pop()
        color[u] = 2
        return None

    for u in sorted(edges):
        if color.get(u) is None:
            c = visit(u)
            if c:
                return c
    return None


def _capacity_reason(sp: SynthesisProblem) -> str | None:
    """Objects that must go in a closed volume (a container with only contain surfaces) must fit its volume."""
    g0, goal = sp.g0, sp.goal
    for t in {r.target for r in goal.relations if r.kind == RelationKind.IN and r.target != ROOT}:
        node = g0.nodes[t]
        if not node.surfaces or any(not s.is_contain for s in node.surfaces):
            continue
        must = {r.object for r in goal.relations if r.kind == RelationKind.IN and r.target == t}
        vol = sum(sum(p.volume for p in g0.nodes[o].primitives) for o in must)
        cap = sum(float(np.prod(s.box[1] - s.box[0])) for s in node.surfaces)
        if vol > cap:
            return (
                f"the objects that must go in {t} ({', '.join(sorted(must))}) have {vol * 1000:.1f} L of volume, "
                f"more than its interior holds ({cap * 1000:.1f} L)"
            )
    return None
