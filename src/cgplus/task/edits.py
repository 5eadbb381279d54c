"""Graph edit operations between the initial and the goal parse tree (paper IV-A, eq. 4).

An edit of the parse tree ``pt`` maps to a robot action:

- delete(``s_{p,c}``) -> ``Pick(v_p, v_c)``,
- insert(``s_{p,c}``) -> ``Place(v_p, v_c)`` at the goal world pose,
- substitute(``a^c_i``, opened / closed) -> ``Open(v_i)`` / ``Close(v_i)``.

A supporting relation is kept when the child keeps its parent, its surface
and its pose relative to the parent (``T_parent^-1 T_child``); a kept child
rides along with its parent, so a subtree whose relation is unchanged costs
nothing. Every delete, insert and substitution costs 1, and
:func:`edit_operations` is a minimum-cost edit path: :func:`exact_ged` checks
it against networkx's exact graph edit distance on the two parse trees.

With one arm a delete is directly followed by its insert: a :class:`Move`
(pick and place). :func:`goal_moves` turns the edit path into moves; the
repairs of the sort (IV-C) edit that list with :func:`insert_aside` (an
intermediate pose on the swap surface, a delete/insert pair that the paper
adds when "no valid order exists"), :func:`insert_carry` and
:func:`carry_to_goal` (a move that takes its object's whole subtree along).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph, ContainerStatus
from ..graph.articulation import closed_pose
from ..problem import Action, ActionType

if TYPE_CHECKING:
    import networkx as nx  # imported where used: the plan path never needs it

SAME_POSE_M = 1e-6
"""Two relative poses are the same when their translations differ by at most this (m) ..."""
SAME_POSE_RAD = 1e-6
"""... and their rotations by at most this (rad)."""


def relative_pose(g: ContactGraph, obj: str) -> np.ndarray:
    """``T_parent^-1 T_obj`` ``(4, 4)``: the pose vector ``p_{p,c}`` of the relation above ``obj``."""
    p = g.parent[obj]
    if p is None:
        raise ValueError(f"g: {obj} is held and has no supporting relation")
    T = closed_pose(g, obj)  # an opened drawer still rests where it rests when closed
    return T if p == ROOT else tf.inverse(g.pose[p]) @ T


def same_pose(A: np.ndarray, B: np.ndarray) -> bool:
    """Whether two ``(4, 4)`` transforms agree within 1e-6 m and 1e-6 rad."""
    if np.linalg.norm(A[:3, 3] - B[:3, 3]) > SAME_POSE_M:
        return False
    # ||R_A^T R_B - I||_F / sqrt(2) is the rotation angle to first order, without arccos's loss near 0
    D = A[:3, :3].T @ B[:3, :3] - np.eye(3)
    return float(np.linalg.norm(D)) / np.sqrt(2.0) <= SAME_POSE_RAD


def relation_changed(g0: ContactGraph, gg: ContactGraph, obj: str) -> bool:
    """Whether the supporting relation above ``obj`` differs between ``g0`` and ``gg``."""
    p = g0.parent[obj]
    if p != gg.parent[obj] or g0.surface[obj] != gg.surface[obj]:
        return True
    if gg.pose[obj] is g0.pose[obj] and (p == ROOT or gg.pose[p] is g0.pose[p]) and gg.q.get(obj) == g0.q.get(obj):
        return False  # the very same pose arrays (replaced, never mutated): no arithmetic needed
    return not same_pose(relative_pose(g0, obj), relative_pose(gg, obj))


def reoriented(g0: ContactGraph, gg: ContactGraph, obj: str) -> bool:
    """Whether ``obj`` rests on another face in ``gg``: its own up direction changed (yaw does not count)."""
    up0 = g0.pose[obj][2, :3]  # world +z in the object frame: row 2 of R
    upg = gg.pose[obj][2, :3]
    return float(np.linalg.norm(up0 - upg)) > SAME_POSE_RAD


class EditKind(enum.StrEnum):
    """The edit operations of paper IV-A."""

    DELETE = "delete"
    """A supporting relation removed: the object is picked."""
    INSERT = "insert"
    """A supporting relation added: the object is placed."""
    SUBSTITUTE = "substitute"
    """A container's status changed: it is opened or closed."""


@dataclass(frozen=True, eq=False)
class EditOp:
    """One edit of the parse tree (paper IV-A) and the action it becomes.

    Parameters
    ----------
    kind : EditKind
        ``delete``, ``insert`` or ``substitute``.
    object : str
        The child of the edited relation, or the container whose status changes.
    parent, surface : str or None
        delete: the initial parent and surface; insert: the goal ones.
    pose : (4, 4) float or None
        insert: the goal world pose of ``object``.
    status : ContainerStatus or None
        substitute: the new status, ``opened`` or ``closed``.
    cost : float
        ``c(e_i)`` of eq. (4).
    """

    kind: EditKind
    object: str
    parent: str | None = None
    surface: str | None = None
    pose: np.ndarray | None = None
    status: ContainerStatus | None = None
    cost: float = 1.0

    def action(self) -> Action:
        """The robot action of this edit (a pick names the initial parent)."""
        match self.kind:
            case EditKind.DELETE:
                return Action(ActionType.PICK, self.object, source=self.parent)
            case EditKind.INSERT:
                return Action(ActionType.PLACE, self.object, target=self.parent, surface=self.surface, pose=self.pose)
            case EditKind.SUBSTITUTE:
                opens = self.status == ContainerStatus.OPENED
                return Action(ActionType.OPEN if opens else ActionType.CLOSE, self.object)

    def __str__(self) -> str:
        if self.kind == EditKind.SUBSTITUTE:
            return f"substitute({self.object}, {self.status})"
        return f"{self.kind}({self.parent}:{self.surface} -> {self.object})"


def _check_same_objects(g0: ContactGraph, gg: ContactGraph) -> None:
    if set(g0.nodes) != set(gg.nodes):
        extra = sorted(set(g0.nodes) ^ set(gg.nodes))
        raise ValueError(f"gg: objects differ from g0's: {', '.join(extra)}")
    held = [o for o in g0.nodes if g0.parent.get(o) is None or gg.parent.get(o) is None]
    if held:
        raise ValueError(f"g0/gg: objects without a parent: {', '.join(sorted(held))}")


def final_status(g0: ContactGraph, gg: ContactGraph, status: dict | None = None) -> dict[str, str]:
    """Goal status of every container: ``status`` (the rough goal's), else ``gg``'s, else the initial one."""
    out = dict(g0.status)
    out.update({c: s for c, s in gg.status.items() if c in out})
    out.update(status or {})
    return out


def edit_operations(g0: ContactGraph, gg: ContactGraph, status: dict | None = None) -> list[EditOp]:
    """A minimum-cost edit path from ``pt_0`` to ``pt_g`` (paper eq. 4).

    Parameters
    ----------
    g0, gg : ContactGraph
        Initial and goal scenes with the same objects, every one with a parent.
    status : dict of str to str, optional
        Goal status of containers (default: ``gg.status``; unlisted: the initial one).

    Returns
    -------
    list of EditOp
        For each movable object whose relation changed (breadth first in
        ``g0``): a delete then an insert; then one substitution per container
        whose status changes, outermost first.

    Raises
    ------
    ValueError
        When the graphs hold different objects or a fixture's relation changes.
    """
    _check_same_objects(g0, gg)
    goal = final_status(g0, gg, status)
    ops: list[EditOp] = []
    for layer in g0.layers():
        for o in layer:
            if not relation_changed(g0, gg, o):
                continue
            if not g0.nodes[o].movable:
                raise ValueError(f"gg: fixture {o} changes its supporting relation")
            ops.append(EditOp(EditKind.DELETE, o, g0.parent[o], g0.surface[o]))
            ops.append(EditOp(EditKind.INSERT, o, gg.parent[o], gg.surface[o], pose=gg.pose[o]))
    changed = [c for c in g0.status if goal.get(c) != g0.status[c]]
    changed.sort(key=lambda c: len(g0.containers_of(c)))
    ops.extend(EditOp(EditKind.SUBSTITUTE, c, status=goal[c]) for c in changed)
    return ops


def edit_cost(ops: list[EditOp]) -> float:
    """Total cost ``sum c(e_i)`` of an edit path."""
    return float(sum(op.cost for op in ops))


def parse_tree(g: ContactGraph, status: dict | None = None) -> nx.DiGraph:
    """The parse tree ``pt`` of ``g`` as a labelled DiGraph (root ``scene``).

    Node attribute ``label``: ``(instance id, status or None)``; edge
    attributes ``surface`` and ``rel`` (the ``(4, 4)`` relative pose).
    """
    import networkx as nx

    st = dict(g.status) if status is None else status
    T = nx.DiGraph()
    T.add_node(ROOT, label=(ROOT, None))
    for o in g.nodes:
        T.add_node(o, label=(o, st.get(o)))
    for o in g.nodes:
        T.add_edge(g.parent[o], o, surface=g.surface[o], rel=relative_pose(g, o))
    return T


def exact_ged(g0: ContactGraph, gg: ContactGraph, status: dict | None = None, timeout: float | None = None) -> float:
    """Exact graph edit distance between the parse trees of ``g0`` and ``gg`` (paper eq. 4, [abu2015exact]).

    Costs: a node substitution costs 0 for the same instance with the same
    status, 1 when only the status differs; a relation substituted with
    another surface or relative pose costs 2 (a delete and an insert), a
    relation deleted or inserted 1. Matching two different instances, or
    deleting / inserting a node, costs more than any edit path that keeps
    the instances, so the optimum keeps them and equals the cost of
    :func:`edit_operations`.
    """
    import networkx as nx

    _check_same_objects(g0, gg)
    T0 = parse_tree(g0)
    Tg = parse_tree(gg, final_status(g0, gg, status))
    big = 10.0 * (T0.number_of_nodes() + 1)

    def node_subst(a: dict, b: dict) -> float:
        if a["label"][0] != b["label"][0]:
            return big
        return 0.0 if a["label"][1] == b["label"][1] else 1.0

    def edge_subst(a: dict, b: dict) -> float:
        return 0.0 if a["surface"] == b["surface"] and same_pose(a["rel"], b["rel"]) else 2.0

    return float(
        nx.graph_edit_distance(
            T0,
            Tg,
            node_subst_cost=node_subst,
            node_del_cost=lambda a: big,
            node_ins_cost=lambda a: big,
            edge_subst_cost=edge_subst,
            edge_del_cost=lambda a: 1.0,
            edge_ins_cost=lambda a: 1.0,
            roots=(ROOT, ROOT),
            timeout=timeout,
        )
    )


# -- moves: the edit path as pick-and-place pairs, and the edits the repairs make to it --


class MoveKind(enum.StrEnum):
    """Where a move puts its object: at its goal placement, or aside in temporary space (paper IV-C)."""

    GOAL = "goal"
    ASIDE = "aside"


@dataclass(frozen=True, eq=False)
class Move:
    """A pick of ``object`` and its place: at its goal (``MoveKind.GOAL``) or in temporary space (``ASIDE``).

    ``target``, ``surface`` and ``pose`` (world, ``(4, 4)``) are the goal
    placement; an aside move leaves them ``None`` for the sort to choose.
    ``id`` is stable across re-planning, so constraints can name moves.
    ``carry``: the move takes the whole subtree along, children with moves
    of their own included (they leave it where it is put: on the swap
    surface for an aside, at the goal for a goal move).
    """

    id: int
    object: str
    kind: MoveKind = MoveKind.GOAL
    target: str | None = None
    surface: str | None = None
    pose: np.ndarray | None = None
    carry: bool = False

    def __str__(self) -> str:
        where = "swap" if self.kind == MoveKind.ASIDE else f"{self.target}:{self.surface}"
        return f"move {self.object} -> {where}{' (with its subtree)' if self.carry else ''}"


def goal_moves(ops: list[EditOp]) -> list[Move]:
    """One goal move per delete/insert pair of the edit path, in its order."""
    out = []
    for op in ops:
        if op.kind == EditKind.INSERT:
            out.append(Move(len(out), op.object, MoveKind.GOAL, op.parent, op.surface, op.pose))
    return out


def insert_aside(
    moves: list[Move], extra: list[tuple[int, int]], before: int
) -> tuple[list[Move], list[tuple[int, int]]]:
    """Put an aside move of its object before move ``before``.

    Extra constraints that made ``before`` precede another move ("this
    object leaves first") now name the aside move, which is the one that
    takes the object away.
    """
    new_id = max(m.id for m in moves) + 1
    i = next(k for k, m in enumerate(moves) if m.id == before)
    moves = [*moves[:i], Move(new_id, moves[i].object, MoveKind.ASIDE), *moves[i:]]
    extra = [(new_id if b == before else b, a) for b, a in extra]
    return moves, extra


def carry_to_goal(
    moves: list[Move], extra: list[tuple[int, int]], first: int, then: int
) -> tuple[list[Move], list[tuple[int, int]]]:
    """Let goal move ``first`` carry its object's whole subtree, and order it before move ``then``.

    The children with moves of their own ride along to the goal and leave
    from there (the ordering alternative to :func:`insert_carry`, with no
    extra move).
    """
    moves = [
        Move(m.id, m.object, m.kind, m.target, m.surface, m.pose, carry=True) if m.id == first else m for m in moves
    ]
    return moves, extra if (first, then) in extra else [*extra, (first, then)]


def insert_carry(
    moves: list[Move], extra: list[tuple[int, int]], obj: str, then: int, gg: ContactGraph
) -> tuple[list[Move], list[tuple[int, int]], int]:
    """Send ``obj`` with its whole subtree to the swap surface before move ``then``.

    The carrying aside goes before ``obj``'s first move; an aside already
    there becomes a carrying one. An object without moves (its relation is
    unchanged) gets the aside and a move back to its goal pose in ``gg``,
    both just before ``then`` in the list.

    Returns
    -------
    moves, extra
        With the carrying aside and the constraint ``(aside, then)``.
    aside : int
        The id of the carrying aside.
    """
    mine = [k for k, m in enumerate(moves) if m.object == obj]
    if mine and moves[mine[0]].kind == MoveKind.ASIDE:
        k = mine[0]
        m = moves[k]
        moves = [*moves[:k], Move(m.id, obj, MoveKind.ASIDE, carry=True), *moves[k + 1 :]]
        aside = m.id
    elif mine:
        moves, extra = insert_aside(moves, extra, moves[mine[0]].id)
        aside = max(m.id for m in moves)
        moves = [Move(m.id, m.object, m.kind, carry=True) if m.id == aside else m for m in moves]
    else:
        aside = max(m.id for m in moves) + 1
        back = Move(aside + 1, obj, MoveKind.GOAL, gg.parent[obj], gg.surface[obj], gg.pose[obj])
        i = next(k for k, m in enumerate(moves) if m.id == then)
        moves = [*moves[:i], Move(aside, obj, MoveKind.ASIDE, carry=True), back, *moves[i:]]
    if (aside, then) not in extra:
        extra = [*extra, (aside, then)]
    return moves, extra, aside
