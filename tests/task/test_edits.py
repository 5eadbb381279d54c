"""Graph edit operations (paper IV-A): the edit path reaches the goal tree, with no spare edit."""

from __future__ import annotations

import numpy as np
import pytest
import task_scenes as S

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT, ContactGraph, ObjectNode
from cgplus.graph.surfaces import contain_surface, support_surface
from cgplus.problem import apply_action
from cgplus.task import edit_operations, exact_ged
from cgplus.task.edits import edit_cost, final_status, relation_changed


def _random_tree(rng: np.random.Generator, n: int) -> ContactGraph:
    """A parse tree of ``n`` objects (a few fixtures, a few with a status); geometry is irrelevant here."""
    nodes, parent, surface, pose, status = {}, {}, {}, {}, {}
    ids = [f"o{i}" for i in range(n)]
    for i, o in enumerate(ids):
        movable = i >= 1 and rng.random() < 0.8
        has_status = rng.random() < 0.4
        surfs = (support_surface("s0", 0.05, S.rect(0.1, 0.1)), contain_surface("s1", [-0.05] * 3, [0.05] * 3))
        nodes[o] = ObjectNode(o, o, (P.box([0.1, 0.1, 0.1]),), movable=movable, surfaces=surfs, has_status=has_status)
        if has_status:
            status[o] = "closed" if rng.random() < 0.5 else "opened"
        parent[o] = ROOT if i == 0 or not movable else ids[int(rng.integers(0, i))]
        if not movable:
            parent[o] = ROOT
        surface[o] = "ground" if parent[o] == ROOT else str(rng.choice(["s0", "s1"]))
    for o in ids:  # world poses, parents first (ids are in a topological order)
        rel = tf.planar(*rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi))
        pose[o] = rel if parent[o] == ROOT else pose[parent[o]] @ rel
    return ContactGraph(nodes, parent, surface, pose, status)


def _random_goal(rng: np.random.Generator, g0: ContactGraph) -> tuple[ContactGraph, dict]:
    gg = g0.copy()
    movable = [o for o in gg.nodes if gg.nodes[o].movable]
    for o in rng.permutation(movable)[: int(rng.integers(0, len(movable) + 1))]:
        o = str(o)
        r = rng.random()
        if r < 0.5:  # re-parent (onto something outside its own subtree)
            options = [ROOT, *[p for p in gg.nodes if p not in gg.subtree(o)]]
            p = options[int(rng.integers(0, len(options)))]
            s = "ground" if p == ROOT else str(rng.choice(["s0", "s1"]))
        else:  # same parent: same or other surface
            p, s = gg.parent[o], gg.surface[o]
            if p != ROOT and r < 0.7:
                s = "s1" if s == "s0" else "s0"
        base = np.eye(4) if p == ROOT else gg.pose[p]
        T = base @ tf.planar(*rng.uniform(-1, 1, 2), rng.uniform(-np.pi, np.pi))
        if r > 0.9:  # keep the relation exactly (a no-op edit)
            p, s, T = gg.parent[o], gg.surface[o], gg.pose[o]
        gg.move_subtree(o, p, s, T)
    status = {c: ("opened" if rng.random() < 0.5 else "closed") for c in g0.status if rng.random() < 0.5}
    return gg, status


def _replay(g0: ContactGraph, gg: ContactGraph, ops) -> ContactGraph:
    """The edits' actions on ``g0``: every pick, then the places top-down in the goal tree, then open / close.

    (The order is the task planner's business, section IV-B: here only the edits themselves are judged.)
    """
    depth = {o: len(gg.ancestors(o)) for o in gg.nodes}
    picks = [op for op in ops if op.kind == "delete"]
    places = sorted((op for op in ops if op.kind == "insert"), key=lambda op: depth[op.object])
    g = g0.copy()
    for op in [*picks, *places, *(op for op in ops if op.kind == "substitute")]:
        apply_action(g, op.action())
    return g


def _differences(g: ContactGraph, gg: ContactGraph, status: dict) -> list[str]:
    """Where ``g`` is not the goal: relations, world poses, statuses."""
    out = [o for o in gg.nodes if (g.parent[o], g.surface[o]) != (gg.parent[o], gg.surface[o])]
    out += [o for o in gg.nodes if not np.allclose(g.pose[o], gg.pose[o], atol=1e-9)]
    out += [c for c, s in final_status(g, gg, status).items() if g.status.get(c) != s]
    return out


@pytest.mark.parametrize("seed", range(12))
def test_the_edit_path_turns_the_initial_tree_into_the_goal_and_no_edit_is_spare(seed):
    rng = np.random.default_rng(seed)
    g0 = _random_tree(rng, int(rng.integers(5, 8)))
    gg, status = _random_goal(rng, g0)
    ops = edit_operations(g0, gg, status)
    assert len(ops) == edit_cost(ops)
    assert _differences(_replay(g0, gg, ops), gg, status) == []  # the actions reach the goal scene
    pairs = [ops[i : i + 2] for i, op in enumerate(ops) if op.kind == "delete"]
    for pair in pairs:  # without the pick and place of one object, the goal is not reached
        rest = [op for op in ops if all(op is not p for p in pair)]
        assert pair[0].object in _differences(_replay(g0, gg, rest), gg, status)
    for op in (op for op in ops if op.kind == "substitute"):
        rest = [o for o in ops if o is not op]
        assert op.object in _differences(_replay(g0, gg, rest), gg, status)
    if any(relation_changed(g0, gg, o) for o in g0.nodes):
        assert pairs  # a changed relation is edited


def test_riding_children_have_no_edits():
    g0, gg, _ = S.stack_swap()
    # move B with A still on it, A keeping its relative pose: only B's relation changes
    gg = g0.copy()
    S.move(gg, "B", "table", "top", 0.3, 0.1, 1.0)
    ops = edit_operations(g0, gg)
    assert [(op.kind, op.object) for op in ops] == [("delete", "B"), ("insert", "B")]
    assert not relation_changed(g0, gg, "A")
    assert exact_ged(g0, gg) == 2.0


def test_pose_change_on_same_parent_and_status_change_are_edits():
    g0, gg, goal = S.cabinet()
    gg2 = g0.copy()
    S.move(gg2, "box", "table", "top", -0.2, 0.0)  # same parent, other pose
    ops = edit_operations(g0, gg2, {"cabinet": "opened"})
    assert [op.kind for op in ops] == ["delete", "insert", "substitute"]
    assert ops[-1].action().type == "open"
    assert ops[0].action().type == "pick" and ops[1].action().type == "place"
    assert exact_ged(g0, gg2, {"cabinet": "opened"}) == 3.0


def test_fixture_relation_change_is_rejected():
    g0, _, _ = S.cabinet()
    gg = g0.copy()
    gg.move_subtree("cabinet", ROOT, "ground", tf.translation([2.0, 0, 0]))
    with pytest.raises(ValueError, match="fixture cabinet"):
        edit_operations(g0, gg)
