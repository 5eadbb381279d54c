"""``cgplus check``: scenes and plans against rules R1-R7 of formats.md.

The plan is replayed action by action on a copy of the initial scene; after
each action the rules are evaluated on what the action could have changed
(the moved subtree, the supports and containers above it), which equals a
full re-check because nothing else moved since it was last checked.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..geometry.collision import DistanceQuery
from ..graph import ROOT, ContactGraph
from ..graph.contact_graph import changed_objects
from ..problem import Action, ActionType, Goal, Plan, apply_action
from .access import pick_blocked, place_blocked, status_blocked
from .physics import (
    ContactCache,
    below_ground,
    containment_violation,
    describe_sweep,
    penetrations,
    proven_stable,
    stability_violations,
    sweep_penetrations,
)


@dataclass(frozen=True)
class Violation:
    """One broken rule: where, ``rule`` (R1..R7), objects, message.

    ``action`` is the index of the action after which the rule breaks
    (``None`` for the scene itself); ``at_end`` marks what is judged once the
    plan is over (R7, and R1's empty hand), reported at "end of plan" with
    ``action`` the last action's index.
    """

    action: int | None
    rule: str
    objects: tuple[str, ...]
    message: str
    at_end: bool = False

    @property
    def where(self) -> str:
        if self.at_end:
            return "end of plan"
        return "scene" if self.action is None else f"action {self.action}"

    def __str__(self) -> str:
        return f"{self.where}: {self.rule}: {', '.join(self.objects)}: {self.message}"


_AT_ONCE = 32
"""From this many objects, R4 first tries :func:`.physics.proven_stable` on all of them together."""


def _physical(
    g: ContactGraph,
    objs: list[str],
    action: int | None,
    query: DistanceQuery,
    collide_against: list[str] | None = None,
    collide: list[str] | None = None,
    deadline=None,
    contacts: ContactCache | None = None,
) -> list[Violation]:
    out = []
    held = g.in_hand()
    # many objects: most are shown stable at once (those sharing a surface: alone on one, as in a stack, the
    # setup costs more than the exact test); the exact test for the rest is one pass, where the supports under
    # a stack share their sums
    stable = proven_stable(g, objs, min_group=2) if len(objs) >= _AT_ONCE else set()
    coms = g.subtree_coms([o for o in objs if o != ROOT and o not in held and o not in stable and g.nodes[o].movable])
    unstable = stability_violations(g, list(coms), coms, contacts, deadline)
    for k, o in enumerate(objs):
        if deadline is not None and k % 64 == 0:
            deadline.check()
        if o in held or o == ROOT:
            continue
        node = g.nodes[o]
        if node.movable:
            why = unstable.get(o)
            if why:
                out.append(Violation(action, "R4", (o,), why))
        why = containment_violation(g, o)
        if why:
            out.append(Violation(action, "R5", (o,), why))
    focus = [o for o in (objs if collide is None else collide) if o not in held]
    if focus:
        pool = [o for o in g.nodes if o not in held] if collide_against is None else collide_against
        for a, b, sd in penetrations(g, focus, pool, query, deadline=deadline):
            out.append(Violation(action, "R6", (a, b), f"penetrate by {-sd * 1000:.1f} mm (limit 1 mm)"))
        for o, depth in below_ground(g, focus):
            out.append(
                Violation(action, "R6", (o, ROOT), f"reaches {depth * 1000:.1f} mm below the ground (limit 1 mm)")
            )
    return out


def _types(**args) -> None:
    """``TypeError`` naming the argument that is not of its type (and where to get one)."""
    for name, (value, kind, loader) in args.items():
        if not isinstance(value, kind):
            raise TypeError(f"{name} must be a {kind.__name__} (see {loader}), not {type(value).__name__}")


def check_scene(g: ContactGraph, deadline=None) -> list[Violation]:
    """R4-R6 on every object of a scene (R4 for movable objects only).

    ``deadline`` (a :class:`cgplus.utils.Deadline`), when given, is checked
    between objects: it raises :class:`cgplus.errors.PlanningTimeout`.
    """
    _types(g=(g, ContactGraph, "cgplus.load_scene"))
    return _physical(g, list(g.nodes), None, DistanceQuery(), deadline=deadline)


def check_changes(g0: ContactGraph, g: ContactGraph, deadline=None) -> list[Violation]:
    """R4-R6 on ``g``, given that ``g0`` passes :func:`check_scene`: only what differs is judged.

    What moved (:func:`cgplus.graph.contact_graph.changed_objects`) and what
    rests on it are checked for R4-R6, against every object for R6 through
    the broad phase; the supports above its new and its old place for R4
    (their load changed) and R5 (the link that enters a container carries the
    moved one). Nothing else changed since ``g0`` was checked, so this equals
    :func:`check_scene` on ``g`` at the cost of what moved.
    """
    _types(g0=(g0, ContactGraph, "cgplus.load_scene"), g=(g, ContactGraph, "cgplus.load_scene"))
    moved = dict.fromkeys(changed_objects(g0, g))
    for o in list(moved):
        moved.update(dict.fromkeys(g.children(o)))  # a child whose support moved under it
    affected = dict(moved)
    for o in moved:
        for x in (o, g0.parent.get(o)):
            if x is not None and x != ROOT and x in g.nodes:
                affected[x] = None
                affected.update(dict.fromkeys(g.ancestors(x)))
    if not affected:
        return []
    return _physical(g, list(affected), None, DistanceQuery(), collide=list(moved), deadline=deadline)


def _access(g: ContactGraph, a: Action, i: int, hand: str | None) -> list[Violation]:
    """R1 (one hand) here; R2 and R3 from :mod:`.access`, which the planner shares."""
    v: list[Violation] = []
    o = a.object
    match a.type:
        case ActionType.PICK:
            if hand is not None:
                v.append(Violation(i, "R1", (o, hand), f"hand already holds {hand}"))
            blocked = pick_blocked(g, o, a.source)
        case ActionType.PLACE:
            if hand != o:
                v.append(
                    Violation(i, "R1", (o,), "is not in the hand" if hand is None else f"hand holds {hand}, not {o}")
                )
            blocked = place_blocked(g, a.target, a.surface)
        case ActionType.OPEN | ActionType.CLOSE:
            if hand is not None:
                v.append(Violation(i, "R1", (o, hand), f"{a.type} needs an empty hand, holding {hand}"))
            blocked = status_blocked(g, a.type, o)
    v.extend(Violation(i, b.rule, (o, *b.objects), b.message) for b in blocked)
    return v


def _sweep(g: ContactGraph, a: Action, i: int, query: DistanceQuery) -> list[Violation]:
    """R6 over the sweep of an ``open`` / ``close`` of articulated ``a.object`` (``g`` before the action)."""
    c = a.object
    j = g.nodes[c].joint
    kind = a.type
    if (g.status.get(c) == "opened") == (kind == "open"):  # already there: R3 reports it, nothing moves
        return []
    what = "door" if j.type == "revolute" else "drawer"
    out = []
    for other, frac, sd in sweep_penetrations(g, c, kind, query):
        out.append(
            Violation(
                i,
                "R6",
                (c, other),
                f"{kind} {c}: its {what} passes through {other} {describe_sweep(frac, kind)} "
                f"(penetrates by {-sd * 1000:.1f} mm, limit 1 mm)",
            )
        )
    return out


def check_plan(scene: ContactGraph, plan: Plan, goal: Goal, check_initial: bool = True) -> list[Violation]:
    """Replay ``plan`` on ``scene`` and list every violation of R1-R7.

    Parameters
    ----------
    scene : ContactGraph
        The initial scene (not modified).
    plan : Plan
        Actions to replay; only a solved plan has actions.
    goal : Goal
        Relations and statuses that must hold after the last action (R7).
    check_initial : bool
        Also check the initial scene itself (R4-R6).
    """
    _types(scene=(scene, ContactGraph, "cgplus.load_scene"), plan=(plan, Plan, "cgplus.load_plan"))
    _types(goal=(goal, Goal, "cgplus.load_goal"))
    g = scene.copy()
    query = DistanceQuery()
    contacts = ContactCache()  # a place loads the supports under it without moving them
    out = check_scene(g) if check_initial else []
    hand: str | None = None
    for i, a in enumerate(plan.actions):
        if a.object not in g.nodes:
            out.append(Violation(i, "R2", (a.object,), "no such object in the scene"))
            continue
        out.extend(_access(g, a, i, hand))
        if a.type == ActionType.PICK:
            old_parent = g.parent.get(a.object)
            apply_action(g, a)
            hand = a.object
            # the old parent's support lost weight: itself and its ancestors may now tip
            affected = [] if old_parent in (None, ROOT) else [old_parent, *g.ancestors(old_parent)]
            out.extend(_physical(g, affected, i, query, collide=[], contacts=contacts))
        elif a.type == ActionType.PLACE:
            if a.target != ROOT and (a.target not in g.nodes or a.target in g.subtree(a.object)):
                out.append(Violation(i, "R4", (a.object, a.target), f"cannot place on {a.target}"))
                continue
            if hand == a.object:
                hand = None
            apply_action(g, a)
            moved = g.subtree(a.object)
            above = [] if a.target == ROOT else [a.target, *g.ancestors(a.target)]
            # R5 of containers above: re-check the link that enters each container
            links = [o for o in [a.object, *above] if g.parent.get(o) not in (None, ROOT)]
            out.extend(
                _physical(g, list(dict.fromkeys([*moved, *above, *links])), i, query, collide=moved, contacts=contacts)
            )
        else:
            if g.nodes[a.object].joint is not None and g.status.get(a.object) in ("opened", "closed"):
                out.extend(_sweep(g, a, i, query))
            apply_action(g, a)
            if g.nodes[a.object].joint is not None:
                # R5 in the new configuration: a drawer closed back into its carcass, its load in the drawer
                ride = [o for o in g.subtree(a.object)]
                out.extend(_physical(g, ride, i, query, collide=[], contacts=contacts))
    if hand is not None:
        out.append(
            Violation(len(plan.actions) - 1 if plan.actions else None, "R1", (hand,), "plan ends holding it", True)
        )
    last = len(plan.actions) - 1 if plan.actions else None
    for r in goal.relations:
        if r.object in g.nodes and not r.holds(g):
            out.append(Violation(last, "R7", (r.object, r.target), f"goal '{r}' does not hold", True))
    for c, s in goal.status.items():
        if g.status.get(c) != s:
            out.append(Violation(last, "R7", (c,), f"ends {g.status.get(c)}, goal is {s}", True))
    return out
