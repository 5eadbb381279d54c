"""Re-planning from an observed scene (closed loop): :func:`replan`, ``cgplus replan``.

A robot carries out a plan, looks, and sees the scene not quite as the plan
expected: an object pushed aside, a placement that slid, an object that fell
off its stack onto the table, a new obstacle. :func:`replan` plans the rest
of the work from what it sees, as cheaply as the change allows, in tiers:

1. **kept** -- the goal configuration still holds: the remaining actions
   are replayed from the observed scene, each place re-anchored to where its
   target now is (a child placed on a plate that slid goes onto the plate
   where it is), each pick from where the object now rests.
2. **put back** -- what moved and no remaining action moves again is put
   back where the plan expected it (relative to its support), first, then
   the rest as in 1.
3. **re-sorted** -- the goal configuration of 2 (or of 1) is kept, and the
   task planner orders the moves from the observed scene afresh (what is in
   the way of what may have changed).
4. **re-posed** -- what is in the way of the goal configuration and no goal
   relation names (a new box on a plate the stack needs) goes onto a
   fixture's top; the structure is kept, Algorithm 1 finds the poses
   (paper III-B, no structure search) and the task planner the order.
5. **re-planned** -- goal synthesis and task planning from the observed
   scene, as ``cgplus plan`` would (an object gone, or nothing above worked).

Every tier's plan is checked by ``cgplus check``'s rules from the observed
scene before it is returned; the first one that passes is the answer, and
``stats["replan"]`` says which tier it was and what had changed.

:mod:`.push` is the demonstration in PyBullet (``cgplus simulate --push``).
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np

from .._args import goal_arg, scene_arg, seed_arg, time_limit_arg
from ..errors import PlanningTimeout, Status
from ..graph import ROOT, ContactGraph
from ..problem import Action, ActionType, Goal, Plan, Relation, RelationKind, apply_action
from ..tolerances import TOL
from ..utils import Deadline

MOVED_M = 1e-4
"""Metres: an object observed this far from where the plan expected it has moved."""
MOVED_RAD = 1e-3
"""Radians: ... or turned this much."""

TIERS = ("unchanged", "kept", "put-back", "re-sorted", "re-posed", "re-planned")
"""What :func:`replan` did, cheapest first (``stats["replan"]["tier"]``)."""


def expected_scene(scene: ContactGraph, plan: Plan, done: int) -> ContactGraph:
    """The scene the plan expects after its first ``done`` actions."""
    g = scene.copy()
    for a in plan.actions[:done]:
        apply_action(g, a)
    return g


def _moved(A: np.ndarray, B: np.ndarray) -> bool:
    if np.linalg.norm(A[:3, 3] - B[:3, 3]) > MOVED_M:
        return True
    D = A[:3, :3].T @ B[:3, :3] - np.eye(3)
    return float(np.linalg.norm(D)) / np.sqrt(2.0) > MOVED_RAD


def changes(expected: ContactGraph, observed: ContactGraph) -> dict[str, list[str]]:
    """What the observation changed: ``moved`` (pose, support or surface), ``added`` and ``removed`` objects."""
    moved = []
    for o in expected.nodes:
        if o not in observed.nodes:
            continue
        if (
            expected.parent[o] != observed.parent[o]
            or expected.surface[o] != observed.surface[o]
            or _moved(expected.pose[o], observed.pose[o])
        ):
            moved.append(o)
    added = [o for o in observed.nodes if o not in expected.nodes]
    removed = [o for o in expected.nodes if o not in observed.nodes]
    return {"moved": moved, "added": added, "removed": removed}


def goal_of_configuration(goal_scene: ContactGraph) -> Goal:
    """A goal that the configuration ``goal_scene`` meets exactly: every movable object on its support there.

    For re-planning without the original goal: stricter than a rough goal
    (nothing may end elsewhere), but met by the plan's own goal scene.
    """
    rels = tuple(Relation(o, RelationKind.ON, goal_scene.parent[o]) for o, n in goal_scene.nodes.items() if n.movable)
    return Goal(rels, {c: s for c, s in goal_scene.status.items() if goal_scene.nodes[c].has_status})


def _frame(g: ContactGraph, target: str, surface: str) -> np.ndarray:
    return np.eye(4) if target == ROOT else g.surface_frame(target, surface)


def _reanchored(observed: ContactGraph, expected: ContactGraph, actions: list[Action], front=()) -> tuple:
    """``front`` then ``actions`` replayed on ``observed``: each place moved with its target's surface.

    ``expected`` is the scene the plan expected before ``actions``; the two
    replays run side by side, and a place's pose keeps its offset from the
    target's surface frame (a pick names the support the object rests on
    now). Returns ``(actions, final scene)``.
    """
    g, e = observed.copy(), expected.copy()
    out = []
    for a in front:
        apply_action(g, a)
        out.append(a)
    for a in actions:
        ga = a
        if a.type == ActionType.PICK:
            ga = replace(a, source=g.parent.get(a.object, a.source))
        elif a.type == ActionType.PLACE and (a.target in g.nodes or a.target == ROOT):
            offset = np.linalg.inv(_frame(e, a.target, a.surface)) @ a.pose
            ga = replace(a, pose=_frame(g, a.target, a.surface) @ offset)
        apply_action(e, a)
        apply_action(g, ga)
        out.append(ga)
    return out, g


def _put_back(observed: ContactGraph, expected: ContactGraph, objs: list[str]) -> list[Action]:
    """Pick and place actions that return each of ``objs`` to where ``expected`` has it, relative to its support."""
    out = []
    order = sorted(objs, key=expected.depth)  # a support before what it carries
    g = observed.copy()
    for o in order:
        p, s = expected.parent[o], expected.surface[o]
        if p != ROOT and p not in g.nodes:
            continue
        offset = np.linalg.inv(_frame(expected, p, s)) @ expected.pose[o]
        T = _frame(g, p, s) @ offset
        pick = Action(ActionType.PICK, o, source=g.parent[o])
        place = Action(ActionType.PLACE, o, target=p, surface=s, pose=T)
        apply_action(g, pick)
        apply_action(g, place)
        out += [pick, place]
    return out


def replan(
    scene: ContactGraph,
    plan: Plan,
    done: int,
    observed: ContactGraph,
    goal: Goal | None = None,
    *,
    seed: int = 0,
    time_limit: float | Deadline | None = 60.0,
    margin: float | None = None,
) -> Plan:
    """Plan the rest of ``plan`` from the scene as ``observed`` after its first ``done`` actions.

    Parameters
    ----------
    scene : ContactGraph, path or dict
        The scene ``plan`` was made from (a file or document is read with :func:`cgplus.load_scene`).
    plan : Plan or path
        A solved plan of ``scene``, with its goal scene.
    done : int
        How many of its actions were carried out (0 to ``len(plan.actions)``).
        A scene has no hand: when the last of them is a pick, the object is
        where ``observed`` shows it resting, and the pick counts as not done
        (``stats["replan"]["done"]`` is one less, ``"held"`` names it).
    observed : ContactGraph, path or dict
        The scene as it is now (valid, R4-R6): objects may have moved, fallen
        onto another support, appeared (obstacles) or gone.
    goal : Goal, path or dict, optional
        The plan's rough goal; without it, every movable object must end on
        its support in the plan's goal scene (:func:`goal_of_configuration`).
    seed, time_limit, margin
        As for :func:`cgplus.plan` (used by the tiers that search).

    Returns
    -------
    Plan
        From ``observed``: ``solved`` with actions that pass ``cgplus check``
        from ``observed``, or what planning from ``observed`` answered.
        ``stats["replan"]``: ``tier`` (:data:`TIERS`), ``moved``, ``added``,
        ``removed``, ``done``, ``tried`` (tiers tried); ``timings["replan"]``.
    """
    from ..pipeline import plan as plan_from_scratch
    from ..pipeline import require_valid_scene
    from ..rules import check_changes, check_plan
    from ..task import plan_task

    t0 = time.perf_counter()
    scene = scene_arg(scene)
    observed = scene_arg(observed, "observed")
    if isinstance(plan, (str, os.PathLike, dict)):
        from ..io import load_plan

        plan = load_plan(plan, scene)
    if not isinstance(plan, Plan):
        raise TypeError(f"plan must be a cgplus Plan or a plan file path, not {type(plan).__name__}")
    if goal is not None:
        goal = goal_arg(goal, scene)  # written for the plan's scene; what it names and is gone: below
    if plan.status is not Status.SOLVED or plan.goal_scene is None:
        raise ValueError("plan must be a solved cgplus Plan with its goal scene")
    if isinstance(done, bool) or not isinstance(done, int) or not 0 <= done <= len(plan.actions):
        raise ValueError(f"done must be an action count in [0, {len(plan.actions)}], got {done!r}")
    held = None
    if done and plan.actions[done - 1].type == ActionType.PICK:
        # a scene has no hand: the object picked last is seen resting somewhere, so the pick is not done
        held = plan.actions[done - 1].object
        done -= 1
    seed = seed_arg(seed)
    deadline = time_limit if isinstance(time_limit, Deadline) else Deadline(time_limit_arg(time_limit))
    expected = expected_scene(scene, plan, done)
    what = changes(expected, observed)
    gone = set(what["removed"])
    if goal is None:  # the plan's own configuration, without what is no longer there
        goal = goal_of_configuration(plan.goal_scene)
        goal = Goal(tuple(r for r in goal.relations if r.object not in gone and r.target not in gone),
                    {c: v for c, v in goal.status.items() if c not in gone})  # fmt: skip
    # what is gone is not picked or placed any more; a place onto it leaves only planning afresh
    onto_gone = any(a.type == ActionType.PLACE and a.target in gone for a in plan.actions[done:])
    rest = [a for a in plan.actions[done:] if a.object not in gone]
    later = {a.object for a in rest if a.type == ActionType.PICK}
    tried: list[str] = []

    def answer(tier: str, p: Plan) -> Plan:
        info = {"tier": tier, "done": done, "tried": tried, **what}
        if held is not None:
            info["held"] = held
        p.stats = {**(p.stats or {}), "replan": info}
        p.timings = {**(p.timings or {}), "replan": time.perf_counter() - t0}
        p.seed = seed
        return p

    in_the_way: set[str] = set()

    def valid(actions: list[Action], final: ContactGraph) -> Plan | None:
        candidate = Plan(Status.SOLVED, actions, seed=seed, goal_scene=final)
        bad = check_plan(observed, candidate, goal, check_initial=False)
        in_the_way.update(o for v in bad for o in v.objects)
        return candidate if not bad else None

    lost = sorted({x for r in goal.relations for x in (r.object, r.target)} | set(goal.status))
    lost = [x for x in lost if x != ROOT and x not in observed.nodes]
    if lost:
        why = f"proof (goal): the goal names {', '.join(lost)}, which the observed scene does not have"
        return answer("re-planned", Plan(Status.INFEASIBLE, reason=why, seed=seed))
    final = None
    try:
        require_valid_scene(observed, deadline=deadline)  # once: every tier's plan is then checked from it
        if not onto_gone:
            # 1: the goal configuration as it stands, every place re-anchored to its target where it is now
            tried.append("kept")
            actions, final = _reanchored(observed, expected, rest)
            p = valid(actions, final)
            if p is not None:
                return answer("unchanged" if not (what["moved"] or what["added"] or gone) else "kept", p)
            deadline.check()
            # 2: what moved and nothing moves again goes back where the plan expected it, first
            back = [o for o in what["moved"] if o not in later and observed.nodes[o].movable]
            if back:
                tried.append("put-back")
                actions, final = _reanchored(observed, expected, rest, _put_back(observed, expected, back))
                p = valid(actions, final)
                if p is not None:
                    return answer("put-back", p)
                deadline.check()
            # 3: that goal configuration, if it is one (R4-R6, R7), the moves ordered afresh from the observed scene
            broken = check_changes(observed, final, deadline)
            in_the_way.update(o for v in broken for o in v.objects)
            out = None
            if not broken and not goal.unmet(final):
                tried.append("re-sorted")
                out = plan_task(observed, final, goal, seed=seed, time_limit=deadline, margin=_margin(margin))
            if out is not None and out.status is Status.SOLVED:
                p = valid(out.actions, out.goal_scene or final)
                if p is not None:
                    p.stats = dict(out.stats or {})
                    return answer("re-sorted", p)
            deadline.check()
            # 4: what is in the way and no relation names goes onto a fixture; Algorithm 1 poses the rest
            named = {x for r in goal.relations for x in (r.object, r.target)}
            aside = [
                o for o in sorted(in_the_way) if o in observed.nodes and observed.nodes[o].movable and o not in named
                and (o in what["added"] or o in what["moved"])
            ]  # fmt: skip
            if aside:
                tried.append("re-posed")
                p = _re_posed(observed, final, goal, aside, seed, deadline, margin)
                if p is not None and p.status is Status.SOLVED:
                    q = valid(p.actions, p.goal_scene)
                    if q is not None:
                        q.stats = dict(p.stats or {})
                        return answer("re-posed", q)
            deadline.check()
    except PlanningTimeout as exc:
        return answer("re-planned", Plan(Status.TIMEOUT, reason=str(exc), seed=seed))
    except ValueError:
        pass  # the goal configuration is no configuration of the observed objects: plan afresh
    # 5: from scratch, from the observed scene
    tried.append("re-planned")
    out = plan_from_scratch(observed, goal, seed=seed, time_limit=deadline, margin=margin)
    return answer("re-planned", out)


def _re_posed(observed, final, goal, aside, seed, deadline, margin) -> Plan | None:
    """The structure of ``final`` with ``aside`` moved onto the largest fixture top, posed by Algorithm 1, sorted.

    Algorithm 1 runs from ``final`` (the goal configuration as re-anchored), so
    the placements the structure keeps keep their poses; the plan is then
    sorted from ``observed``.
    """
    from ..goal.poses import PoseParams, synthesize_poses
    from ..goal.problem import SynthesisProblem
    from ..goal.structure import Genome
    from ..task import plan_task
    from ..utils import rng as make_rng

    m = _margin(margin)
    # on the goal configuration itself: what keeps its placement keeps its pose there (Alg. 1), only what is
    # moved aside and what it was in the way of are placed afresh
    sp = SynthesisProblem.build(final, goal, deadline, margin=m)
    slots = [
        (p, s) for p, s in sp.fixture_slots if p != "scene" and np.isfinite(sp.slot_area.get((p, s), np.inf) or 0)
    ] or list(sp.fixture_slots)
    if not slots:
        return None
    by_area = sorted(slots, key=lambda ps: -sp.slot_area.get(ps, 0.0))
    genome = Genome({o: (final.parent[o], final.surface[o], final.current_face(o)) for o in sp.movable})
    for o in aside:
        if o in genome:
            # elsewhere than where it is in the way (on the same surface Algorithm 1 would keep it there)
            here = (final.parent[o], final.surface[o])
            p, s = next((ps for ps in by_area if ps != here), by_area[0])
            genome[o] = (p, s, sp.face0[o])
    params = PoseParams(com_margin=max(PoseParams().com_margin, m + TOL.footprint_buffer)) if m > 0 else PoseParams()
    out = synthesize_poses(sp, genome, make_rng(seed), deadline, params)
    if out.scene is None:
        return None
    return plan_task(observed, out.scene, goal, seed=seed, time_limit=deadline, margin=m)


def _margin(margin: float | None) -> float:
    from ..goal import DEFAULT_MARGIN

    return DEFAULT_MARGIN if margin is None else float(margin)
