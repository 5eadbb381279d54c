"""The contact graph+ ``cg+ = (pt, E, A)`` of paper section II.

``pt`` is the scene parse tree: nodes are objects, edges are supporting
relations ``s_{p,c} = <v_p, v_c, p_{p,c}, (phi_p, t_p)>``: the parent, the
child, the child's pose, and the parent's surface. ``E`` are proximal
relations (pairs to collision-check, from a broad phase, :mod:`.proximal`).
``A`` are the attributes: each node's supporting surfaces and each
container's status.

Immutable per-object data lives in :class:`ObjectNode` and is shared between
copies of a graph; a :class:`ContactGraph` owns only five small dicts
(``parent``, ``surface``, ``pose``, ``status`` and the joint values ``q`` of
articulated containers, :mod:`.articulation`), so copies and subtree edits
are cheap and never copy geometry.
"""

from __future__ import annotations

import enum
import operator
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from itertools import compress

import numpy as np

from ..geometry import transforms as tf
from ..geometry.collision import PrimitiveBatch, aabb
from ..geometry.primitives import Primitive
from . import articulation
from .articulation import Joint
from .proximal import SpatialIndex
from .resting import RestingFace, resting_faces_of
from .surfaces import GROUND, ROOT, Surface


class ContainerStatus(enum.StrEnum):
    """The status attribute ``a^c`` of a container with a door or drawer (formats.md ``status``)."""

    OPENED = "opened"
    CLOSED = "closed"


def frozen_pose(T) -> np.ndarray:
    """``T`` as a read-only ``(4, 4)`` float array; an array of its own is frozen in place, not copied.

    Caches key on the identity of pose arrays (:meth:`ContactGraph.primitive_aabbs`,
    the planner's box cache), which is sound only if a pose is replaced,
    never mutated: a read-only array makes that a rule, not a hope.
    """
    arr = np.asarray(T, dtype=float)
    if arr.flags.writeable:
        if arr.base is not None:
            arr = arr.copy()  # a view: its base could still change it
        arr.flags.writeable = False  # the graph owns the array from now on
    return arr


class Poses(dict):
    """``{object: (4, 4) float}`` world poses whose arrays are read-only from the moment they enter."""

    def __init__(self, poses=()):
        super().__init__()
        self.update(poses)
        self.dirty: set[str] = set()
        """Objects written since the broad phase last synced (:meth:`.proximal.SpatialIndex.sync`)."""

    def __setitem__(self, obj: str, T) -> None:
        super().__setitem__(obj, frozen_pose(T))
        if hasattr(self, "dirty"):
            self.dirty.add(obj)

    def update(self, other=(), **kw) -> None:
        items = other.items() if hasattr(other, "items") else other
        for k, v in [*items, *kw.items()]:
            self[k] = v

    def setdefault(self, obj: str, T=None):
        if obj not in self:
            self[obj] = T
        return self[obj]

    def copy(self) -> Poses:
        out = Poses.__new__(Poses)
        dict.update(out, self)  # already frozen: share the arrays
        out.dirty = set(self.dirty)
        return out


@dataclass(frozen=True, eq=False)
class ObjectNode:
    """A scene entity ``v_i = <o_i, c_i, M_i, B_i>`` with its attributes.

    Parameters
    ----------
    id : str
        Unique instance label ``o_i``.
    cls : str
        Semantic label ``c_i``.
    primitives : tuple of Primitive
        Geometry ``M_i`` in the object frame.
    movable : bool
        False for fixtures, which are never picked.
    mass : float
    com : (3,) float
        Centre of mass in the object frame.
    surfaces : tuple of Surface
        Supporting attribute ``a^s``.
    has_status : bool
        Whether the object has a status attribute ``a^c`` (opened / closed).
    spec : dict
        Extra document fields to write back (e.g. ``surfaces: "auto"``).
    joint : Joint or None
        The door or drawer of an articulated container (motion.md); primitives
        are given in its closed configuration.
    """

    id: str
    cls: str
    primitives: tuple[Primitive, ...]
    movable: bool = True
    mass: float = 1.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    surfaces: tuple[Surface, ...] = ()
    has_status: bool = False
    spec: dict = field(default_factory=dict)
    joint: Joint | None = None

    def surface(self, name: str) -> Surface:
        """The surface called ``name``; ``KeyError`` if there is none."""
        return self._surface_index[name]

    @cached_property
    def _surface_index(self) -> dict[str, Surface]:
        return {s.name: s for s in self.surfaces}

    @cached_property
    def resting_faces(self) -> tuple[RestingFace, ...]:
        """Resting faces of the object, natural orientation first."""
        return resting_faces_of(self.primitives, self.com)

    @cached_property
    def contain_surfaces(self) -> tuple[Surface, ...]:
        return tuple(s for s in self.surfaces if s.is_contain)

    def local_aabb(self) -> np.ndarray:
        """Axis-aligned box ``(2, 3)`` of the geometry in the object frame (closed configuration)."""
        return self.world_aabb(np.eye(4))

    def world_aabb(self, T: np.ndarray) -> np.ndarray:
        """Axis-aligned box ``(2, 3)`` in the world at object pose ``T``."""
        boxes = np.stack([aabb(p, T @ p.frame) for p in self.primitives])
        return np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])


class ContactGraph:
    """A scene as a contact graph+ (see the module docstring).

    Parameters
    ----------
    nodes : dict of str to ObjectNode
        Every object but the root ``scene``.
    parent, surface : dict of str to str
        The supporting relation of each object: its parent's id (``scene`` for
        the root) and the parent's surface name. An object held by the hand
        has parent ``None``.
    pose : dict of str to (4, 4) float
        World pose of each object; kept as :class:`Poses`, whose arrays are
        read-only (replace a pose, never mutate it).
    status : dict of str to ContainerStatus
        ``opened`` / ``closed`` of each object that has a status.
    swap : tuple of str
        Objects whose surfaces may hold things temporarily (paper IV, ``v_swap``).
    q : dict of str to float, optional
        Joint value of each articulated object; default from its status. The
        poses are those of this configuration (a drawer's subtree displaced).
    """

    robot = None
    """The scene's robot (:class:`cgplus.robot.RobotSpec`, motion.md) or None; shared by copies."""

    def __init__(self, nodes, parent, surface, pose, status=None, swap=None, name: str = "", q=None):
        self.nodes: dict[str, ObjectNode] = nodes
        self.parent: dict[str, str | None] = parent
        self.surface: dict[str, str | None] = surface
        self.pose: Poses = pose if isinstance(pose, Poses) else Poses(pose)
        self.status: dict[str, ContainerStatus] = {o: ContainerStatus(s) for o, s in (status or {}).items()}
        self.q: dict[str, float] = {
            o: float(n.joint.value(self.status.get(o))) for o, n in nodes.items() if n.joint is not None
        }
        self.q.update(q or {})
        self.name = name
        if swap is None:
            swap = tuple(n.id for n in nodes.values() if not n.movable and any(not s.is_contain for s in n.surfaces))
        self.swap: tuple[str, ...] = tuple(swap)
        self._index: SpatialIndex | None = None
        self._index_pos = 0
        self.memo: dict = {}
        """What the planner derives from this scene's configurations, remembered by the scene itself (shared by
        its copies, and gone with them): ``memo[name]`` is one cache, keyed by what the result depends on."""
        self._children: dict[str, list[str]] = {ROOT: []}
        for i in nodes:
            self._children.setdefault(i, [])
        for i in nodes:
            p = parent.get(i)
            if p is not None:
                self._children.setdefault(p, []).append(i)

    # -- copies ----------------------------------------------------------------
    def copy(self) -> ContactGraph:
        """A copy sharing every ObjectNode and pose array (poses are replaced, never mutated)."""
        g = ContactGraph.__new__(ContactGraph)
        g.nodes = self.nodes
        g.parent = dict(self.parent)
        g.surface = dict(self.surface)
        g.pose = self.pose.copy()
        g.status = dict(self.status)
        g.q = dict(self.q)
        g.name = self.name
        g.swap = self.swap
        g.robot = self.robot
        g._index, g._index_pos = self._index, self._index_pos  # shared: it syncs to whichever graph asks
        g.memo = self.memo
        g._children = dict(self._children)  # lists shared: an edit replaces the list it changes, never mutates it
        return g

    # -- structure -------------------------------------------------------------
    def __contains__(self, obj: str) -> bool:
        return obj in self.nodes

    def __iter__(self) -> Iterator[str]:
        return iter(self.nodes)

    def __len__(self) -> int:
        return len(self.nodes)

    def children(self, obj: str) -> list[str]:
        """Objects resting directly on ``obj`` (any surface)."""
        return self._children.get(obj, [])

    def children_on(self, obj: str, surface: str) -> list[str]:
        """Objects resting on surface ``surface`` of ``obj``."""
        return [c for c in self.children(obj) if self.surface[c] == surface]

    def descendants(self, obj: str) -> list[str]:
        """Every object supported directly or indirectly by ``obj``, parents before children."""
        out = []
        stack = list(reversed(self.children(obj)))
        while stack:
            c = stack.pop()
            out.append(c)
            stack.extend(reversed(self.children(c)))
        return out

    def subtree(self, obj: str) -> list[str]:
        """``obj`` and its descendants."""
        return [obj, *self.descendants(obj)]

    def ancestors(self, obj: str) -> list[str]:
        """The objects ``obj`` rests on, directly or not: its parent first, up to the root (excluded)."""
        out = []
        p = self.parent.get(obj)
        while p is not None and p != ROOT:
            out.append(p)
            p = self.parent.get(p)
        return out

    def is_ancestor(self, a: str, obj: str) -> bool:
        if a == ROOT:
            return True
        p = self.parent.get(obj)
        while p is not None and p != ROOT:
            if p == a:
                return True
            p = self.parent.get(p)
        return False

    def depth(self, obj: str) -> int:
        return len(self.ancestors(obj)) + 1

    def layers(self) -> list[list[str]]:
        """Objects by depth below the root, breadth first (Alg. 1's layers)."""
        out, layer = [], list(self.children(ROOT))
        while layer:
            out.append(layer)
            layer = [c for o in layer for c in self.children(o)]
        return out

    def containers_of(self, obj: str) -> list[str]:
        """Containers that ``obj`` is *inside* (formats.md), nearest first.

        ``obj`` is inside ``c`` when the path from ``obj`` up to ``c`` enters
        ``c`` through one of ``c``'s ``contain`` surfaces.
        """
        out = []
        cur = obj
        p = self.parent.get(cur)
        while p is not None and p != ROOT:
            if self.parent_surface(cur).is_contain:
                out.append(p)
            cur, p = p, self.parent.get(p)
        return out

    # -- geometry of relations -------------------------------------------------
    def node_surface(self, obj: str, name: str) -> Surface:
        """Surface ``name`` of ``obj`` (``scene`` has only ``ground``)."""
        if obj == ROOT:
            if name != GROUND.name:
                raise KeyError(name)
            return GROUND
        return self.nodes[obj].surface(name)

    def surfaces_of(self, obj: str) -> tuple[Surface, ...]:
        return (GROUND,) if obj == ROOT else self.nodes[obj].surfaces

    def parent_surface(self, obj: str) -> Surface:
        """The surface ``obj`` rests on."""
        return self.node_surface(self.parent[obj], self.surface[obj])

    def surface_frame(self, obj: str, name: str) -> np.ndarray:
        """World frame ``(4, 4)`` of surface ``name`` of ``obj``."""
        base = np.eye(4) if obj == ROOT else self.pose[obj]
        return base @ self.node_surface(obj, name).frame

    def placement(self, parent: str, surface: str, face: RestingFace, x: float, y: float, yaw: float) -> np.ndarray:
        """World pose of a child resting on ``face`` at ``(x, y, yaw)`` in the surface frame."""
        return self.surface_frame(parent, surface) @ tf.planar(x, y, yaw) @ face.rest

    def current_face(self, obj: str) -> int:
        """Index of the resting face ``obj`` stands on: the one whose ``down`` is nearest the way down.

        "Down" is against its surface's normal, or world -z while it is held.
        """
        faces = self.nodes[obj].resting_faces
        if not faces:
            raise ValueError(f"{obj} has no resting face")
        p = self.parent.get(obj)
        n = np.array([0.0, 0.0, 1.0]) if p is None else self.surface_frame(p, self.surface[obj])[:3, 2]
        down = self.pose[obj][:3, :3].T @ -n
        return int(np.argmax([f.down @ down for f in faces]))

    def subtree_com(self, obj: str) -> tuple[np.ndarray, float]:
        """World centre of mass ``(3,)`` and total mass of ``obj`` with its descendants."""
        return self.subtree_coms([obj])[obj]

    def subtree_coms(self, objs) -> dict[str, tuple[np.ndarray, float]]:
        """:meth:`subtree_com` of each of ``objs``, summing each object once however many subtrees hold it.

        The supports under a stack each carry the whole stack above them: their
        sums share the sums of their children, so a chain of ``k`` supports
        costs ``O(k)``, not ``O(k^2)``.
        """
        objs = list(objs)
        wanted = set(objs)
        covered: dict[str, bool] = {}  # whether a node or one of its supports is wanted

        def covers(x) -> bool:
            path = []
            while x is not None and x != ROOT and x not in covered and x not in wanted:
                path.append(x)
                x = self.parent.get(x)
            hit = x in wanted or covered.get(x, False)
            for y in path:
                covered[y] = hit
            return hit

        order: list[str] = []  # pre-order of every wanted subtree not inside another, with each parent's place
        up: list[int] = []
        roots: set[str] = set()
        for o in objs:
            if o in roots or covers(self.parent.get(o)):
                continue  # summed with the wanted support under it
            roots.add(o)
            stack = [(o, -1)]
            while stack:
                x, k = stack.pop()
                up.append(k)
                k = len(order)
                order.append(x)
                stack.extend((c, k) for c in self._children.get(x, ()))
        if not order:
            return {}
        T = np.stack([self.pose[x] for x in order])
        local = np.array([self.nodes[x].com for x in order], float).reshape(-1, 3)
        m = np.array([self.nodes[x].mass for x in order], float)
        world = m[:, None] * (np.einsum("nij,nj->ni", T[:, :3, :3], local) + T[:, :3, 3])
        # children before parents, each sum added once into its parent's (plain sums: no cancellation)
        sm, sx, sy, sz = m.tolist(), *world.T.tolist()
        for i in range(len(order) - 1, -1, -1):
            p = up[i]
            if p >= 0:
                sm[p] += sm[i]
                sx[p] += sx[i]
                sy[p] += sy[i]
                sz[p] += sz[i]
        com = np.array([sx, sy, sz]).T / np.array(sm)[:, None]
        com.flags.writeable = False  # the answers are rows of one array: read-only, like poses
        out = {x: (com[i], sm[i]) for i, x in enumerate(order) if x in wanted}
        return {o: out[o] for o in objs}

    def world_aabb(self, obj: str) -> np.ndarray:
        """World AABB ``(2, 3)`` of ``obj`` in the current configuration (a door where it is now)."""
        node = self.nodes[obj]
        if node.joint is None or node.joint.moves_all:
            return node.world_aabb(self.pose[obj])
        M = articulation.primitive_frames(self, obj)
        boxes = np.stack([aabb(p, T) for p, T in zip(node.primitives, M)])
        return np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])

    def spatial_index(self) -> SpatialIndex:
        """The broad phase: world boxes of every primitive in this graph's configuration (shared with copies)."""
        if self._index is None or self._index.nodes is not self.nodes:
            self._index = SpatialIndex(self)
            self._index_pos = 0
            self.pose.dirty = set()
        else:
            self._index.sync(self)
        return self._index

    def primitive_table(self) -> tuple[list[str], dict[str, slice], PrimitiveBatch, np.ndarray]:
        """Every primitive of the scene: owner per primitive, each object's slice, the batch, local frames."""
        idx = self.spatial_index()
        return idx.owners, idx.slices, idx.batch, idx.frames

    def primitive_aabbs(self) -> tuple[list[str], dict[str, slice], np.ndarray, np.ndarray]:
        """World AABBs ``(n, 2, 3)`` and frames ``(n, 4, 4)`` of every primitive: views of :meth:`spatial_index`.

        Returns ``(owners, slices, boxes, world_frames)``; ``slices[obj]`` indexes
        obj's primitives. Read them before the next edit of any graph sharing the index.
        """
        idx = self.spatial_index()
        return idx.owners, idx.slices, idx.boxes, idx.M

    def _doors(self) -> list[str]:
        """Articulated objects whose joint moves only some primitives."""
        return [o for o, n in self.nodes.items() if n.joint is not None and not n.joint.moves_all]

    # -- edits -----------------------------------------------------------------
    def _unlink(self, obj: str) -> None:
        p = self.parent.get(obj)
        if p is not None:
            kids = self._children[p] = list(self._children[p])  # copies share the lists: replace, never mutate
            kids.remove(obj)

    def move_subtree(self, obj: str, parent: str, surface: str, T_world: np.ndarray) -> None:
        """Attach ``obj`` to ``surface`` of ``parent`` at world pose ``T_world``; descendants follow rigidly."""
        delta = T_world @ tf.inverse(self.pose[obj])
        for d in self.descendants(obj):
            self.pose[d] = delta @ self.pose[d]
        self.pose[obj] = T_world
        self._unlink(obj)
        self.parent[obj] = parent
        self.surface[obj] = surface
        self._children[parent] = [*self._children.get(parent, ()), obj]

    def detach(self, obj: str) -> None:
        """Lift ``obj`` (with its descendants) off its parent: it is held, parent ``None``."""
        self._unlink(obj)
        self.parent[obj] = None
        self.surface[obj] = None

    def set_status(self, obj: str, status: ContainerStatus) -> None:
        """Set the status attribute of ``obj``; an articulated one moves to that configuration."""
        self.status[obj] = ContainerStatus(status)
        j = self.nodes[obj].joint if obj in self.nodes else None
        if j is not None:
            articulation.set_joint(self, obj, j.value(status))

    def to_networkx(self):
        """The scene as a :class:`networkx.DiGraph`: an edge from each object's parent to it (the root is ``scene``).

        Node attributes: ``cls``, ``movable``, ``status`` (``"opened"`` / ``"closed"`` or None), ``pose``
        (the world pose, ``(4, 4)``; the identity for the root), ``mass``; edge attributes: ``surface``, the
        parent's surface the child rests on. An object in the hand has no edge. A copy: changing it
        changes nothing here.
        """
        import networkx as nx

        out = nx.DiGraph(name=self.name)
        out.add_node(ROOT, cls=ROOT, movable=False, status=None, pose=np.eye(4), mass=None)
        for o, n in self.nodes.items():
            status = self.status.get(o)
            out.add_node(o, cls=n.cls, movable=n.movable, status=None if status is None else str(status),
                         pose=np.array(self.pose[o]), mass=n.mass)  # fmt: skip
        for o in self.nodes:
            if self.parent.get(o) is not None:
                out.add_edge(self.parent[o], o, surface=self.surface[o])
        return out

    def held(self) -> list[str]:
        """Objects currently without a parent (in the hand)."""
        return [o for o, p in self.parent.items() if p is None]

    def in_hand(self) -> set[str]:
        """Every object that moves with the hand: the held ones and all they carry.

        The rules skip these (formats.md: what the hand holds is not checked
        between its pick and its place); renderers draw them apart.
        """
        return {o for h in self.held() for o in self.subtree(h)}


def changed_objects(g0: ContactGraph, g: ContactGraph) -> list[str]:
    """Objects of ``g`` whose pose, support or joint is not the one they have in ``g0``, in ``g0``'s order.

    Poses are replaced, never mutated (:func:`frozen_pose`), so a pose array
    that is the same object is the same pose: comparing identities costs a
    pass in C over the dictionaries, no geometry (the incremental checks).
    """
    ids = list(g0.nodes)
    changed = set(compress(ids, map(operator.is_not, map(g.pose.get, ids), map(g0.pose.get, ids))))
    if g.parent != g0.parent or g.surface != g0.surface:
        changed.update(o for o in ids if g.parent.get(o) != g0.parent.get(o) or g.surface.get(o) != g0.surface.get(o))
    if g.q != g0.q:
        changed.update(o for o in ids if g.q.get(o) != g0.q.get(o))
    return [o for o in ids if o in changed] if changed else []
