"""What goal synthesis precomputes about a scene: resting faces, surface sizes, fits.

Everything here depends only on the objects' geometry and the rough goal,
never on a candidate structure, so the genetic algorithm evaluates a
structure with dictionary look-ups instead of geometry.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely

from ..geometry import transforms as tf
from ..graph import ROOT, ContactGraph
from ..problem import Goal, RelationKind
from ..rules.physics import polygon_depth
from ..tolerances import TOL
from .fit import cannot_fit, fitting_yaws

Slot = tuple[str, str]  # (parent id, surface name)


def _rect_dims(poly) -> tuple[float, float]:
    """Sides (short, long) of the minimum rotated rectangle of a polygon."""
    r = shapely.minimum_rotated_rectangle(poly)
    xy = np.asarray(r.exterior.coords)[:4]
    a = float(np.linalg.norm(xy[1] - xy[0]))
    b = float(np.linalg.norm(xy[2] - xy[1]))
    return (min(a, b), max(a, b))


_DIMS: dict = {}
"""``id(outline) -> (outline, dims)``: a resting face's outline is shared between scenes of the same geometry."""


def _outline_dims(outline) -> tuple[float, float]:
    """:func:`_rect_dims` of a resting face's outline, remembered (the entry holds the outline: its id stays its)."""
    hit = _DIMS.get(id(outline))
    if hit is not None and hit[0] is outline:
        return hit[1]
    if len(_DIMS) >= 16384:
        _DIMS.clear()
    dims = _rect_dims(outline)
    _DIMS[id(outline)] = (outline, dims)
    return dims


MIN_CONTACT_AREA = 1e-4
"""m2: with a stability margin, a face must touch at least this much (a mesh's 1 cm2 facets, formats.md)."""


FLAT_BAND = 5e-4
"""m: a mesh touches the plane where its hull comes this close (R4's 2 mm band also takes a curved bottom)."""


def face_steadiness(node, face) -> tuple[float, float]:
    """``(depth, area)``: how deep the object's own centre of mass lies in the real contact of ``face``, and its area.

    For analytic shapes the real contact is the footprint without R4's 1 mm
    buffer. A mesh's hull facet may be merged from nearly coplanar triangles,
    so that a rounded bottom looks flat within R4's 2 mm band; there the
    contact is only what lies within :data:`FLAT_BAND` of the plane.
    """
    c = tf.apply(face.rest, np.asarray(node.com, float)[None])[0]
    if all(p.kind != "mesh" for p in node.primitives):
        real = face.footprint.buffer(-TOL.footprint_buffer)
    else:
        pts = np.vstack([tf.apply(face.rest @ p.frame, p.points) for p in node.primitives])
        low = pts[pts[:, 2] <= pts[:, 2].min() + FLAT_BAND][:, :2]
        real = shapely.convex_hull(shapely.multipoints(low))
    return polygon_depth(real, c[:2]), float(real.area)


def _steady_faces(node, margin: float) -> frozenset:
    """The faces of ``node`` steady under ``margin``; remembered by the faces (:class:`~cgplus.graph.resting.
    RestingFaces`), which scenes of the same geometry share."""
    faces = node.resting_faces
    if margin <= 0 or not faces:
        return frozenset(range(len(faces)))
    memo = getattr(faces, "memo", None)
    key = ("steady", margin)
    if memo is not None and key in memo:
        return memo[key]
    steadiness = [face_steadiness(node, f) for f in faces]
    ok = frozenset(i for i, (d, a) in enumerate(steadiness) if d >= margin and a >= MIN_CONTACT_AREA)
    out = ok or frozenset([max(range(len(faces)), key=lambda i: steadiness[i][0])])
    if memo is not None:
        memo[key] = out
    return out


def face_of_pose(g: ContactGraph, obj: str) -> int:
    """Index of the resting face ``obj`` stands on in ``g`` (0 for an object without faces)."""
    return g.current_face(obj) if g.nodes[obj].resting_faces else 0


FREE_ALL = 256
"""Scenes with at most this many movable objects let the structure search move every one of them.

In a larger scene only what the goal can touch is free (:func:`free_objects`);
the rest keeps its pose and takes part as an obstacle, found by the broad
phase (time grows with what moves, not with the scene).
"""


FEW_ON_TARGET = 64
"""A goal target with at most this many objects on it frees them too (they may have to make room)."""


def free_objects(g0: ContactGraph, goal: Goal) -> list[str]:
    """The movable objects the structure search may move, in scene order.

    Every movable one when the scene has at most :data:`FREE_ALL`; otherwise
    the objects the goal names (as object or target), everything stacked on
    them, what stands on a target that holds at most :data:`FEW_ON_TARGET`
    objects, what the containers the goal fills or opens and closes hold
    (it may have to make room, or ride along), and what stands where a door
    or drawer that ends opened comes to rest. The others stay where they
    are, like fixtures: they are obstacles for the poses and slots to put
    things on, never moved.
    """
    movable = [o for o, n in g0.nodes.items() if n.movable]
    if len(movable) <= FREE_ALL:
        return movable
    named = {x for r in goal.relations for x in (r.object, r.target) if x != ROOT}
    hosts = {r.target for r in goal.relations if r.kind == RelationKind.IN and r.target != ROOT} | set(goal.status)
    free: set[str] = set()
    for x in named:
        if x in g0.nodes and g0.nodes[x].movable:
            free.update(g0.subtree(x))
    for h in hosts:
        if h in g0.nodes:  # what is inside it, also in a drawer or on a shelf of a fixture inside it
            free.update(d for d in g0.descendants(h) if g0.nodes[d].movable and h in g0.containers_of(d))
    for t in named:  # what stands on a target may have to make room, unless it is a table of thousands
        kids = g0.children(t) if t in g0.nodes else []
        if len(kids) <= FEW_ON_TARGET:
            free.update(d for c in kids for d in g0.subtree(c) if g0.nodes[d].movable)
    # what stands where a door or drawer ends must move to a new spot
    from ..geometry.collision import aabb
    from .keep_out import final_parts

    idx = None
    for prims in final_parts(g0, goal).values():
        idx = idx or g0.spatial_index()
        for _c, prim, M in prims:
            for o in idx.objects_near(aabb(prim, M)):
                if o in g0.nodes and g0.nodes[o].movable:
                    free.update(d for d in g0.subtree(o) if g0.nodes[d].movable)
    return [o for o in movable if o in free]


@dataclass
class SynthesisProblem:
    """Precomputed facts for goal synthesis on scene ``g0`` with rough goal ``goal``.

    ``movable`` are the objects the structure search moves (:func:`free_objects`);
    the per-face facts (``fp_area``, ``usable``, ``steady``, ...) are computed
    for them at once and for any other object when :meth:`faces` first asks;
    slot facts are computed when a slot is first looked at.
    """

    g0: ContactGraph
    goal: Goal
    movable: list[str] = field(default_factory=list)
    face0: dict[str, int] = field(default_factory=dict)
    # per object and face: outline (shadow) area, its rectangle dims, height
    fp_area: dict[tuple[str, int], float] = field(default_factory=dict)
    fp_dims: dict[tuple[str, int], tuple[float, float]] = field(default_factory=dict)
    height: dict[tuple[str, int], float] = field(default_factory=dict)
    # per slot: area, rectangle dims, box height (contain) or inf; filled when first read
    slot_area: dict[Slot, float] = field(default_factory=dict)
    slot_dims: dict[Slot, tuple[float, float]] = field(default_factory=dict)
    slot_height: dict[Slot, float] = field(default_factory=dict)
    # surfaces of a movable object usable when it rests on face f: obj -> f -> [names]
    usable: dict[tuple[str, int], list[str]] = field(default_factory=dict)
    # height of a surface of obj above its base when resting on face f
    surface_z: dict[tuple[str, int, str], float] = field(default_factory=dict)
    fixture_slots: list[Slot] = field(default_factory=list)
    """The upward slots of the root and of the fixtures (``movable: false``)."""
    # the goal relations of movable objects, by object: targets it must be in (ROOT aside) and on
    need_in: dict[str, frozenset] = field(default_factory=dict)
    need_on: dict[str, tuple[str, ...]] = field(default_factory=dict)
    above: dict[str, frozenset] = field(default_factory=dict)
    """Per object, the movable objects the goal puts in or on it."""
    fixture_unmet: int = 0
    """Relations of fixtures that do not hold (no structure changes them)."""
    margin: float = 0.0
    """The planner's stability margin (m): faces a moved object may take keep the centre of mass this deep."""
    steady: dict[str, frozenset] = field(default_factory=dict)
    """Per object, the faces it may be moved onto under ``margin`` (its steadiest one when none meets it)."""
    _fit: dict = field(default_factory=dict, repr=False)
    ancestor_cache: dict = field(default_factory=dict, repr=False)
    """Recent structures' ancestor sets (:func:`.structure.ancestor_sets`)."""
    unhappy_cache: dict = field(default_factory=dict, repr=False)
    """Recent structures' objects worth moving (:func:`.structure._unhappy`)."""
    fixture_tree: dict | None = field(default=None, repr=False)
    """The fixtures under each fixed support (:class:`.structure.Ancestry`), the same for every structure."""
    need_pairs: tuple | None = field(default=None, repr=False)
    """The "in" relations of ``need_in`` as arrays of node numbers (:func:`.structure.need_pairs`)."""
    placement_terms: dict = field(default_factory=dict, repr=False)
    """Each placement's share of the fitness, by ``(object, parent, surface, face, parent's face)``."""
    ends_opened: tuple = ()
    """Movable containers with a status that end ``opened``: no structure may put one inside a container that ends closed."""
    deadline: object = field(default=None, repr=False)
    """The caller's :class:`cgplus.utils.Deadline`, for proofs that may look at every object."""
    _free: frozenset = field(default=frozenset(), repr=False)
    _fixed_slots: dict[str, list[str]] = field(default_factory=dict, repr=False)

    def __post_init__(self):
        # slot facts on first use: a large scene has a slot on every box, the search looks at a few
        self.slot_area = _SlotTable(self, 0)
        self.slot_dims = _SlotTable(self, 1)
        self.slot_height = _SlotTable(self, 2)

    @classmethod
    def build(cls, g0: ContactGraph, goal: Goal, deadline=None, margin: float = 0.0) -> SynthesisProblem:
        """Precompute everything for ``g0`` and ``goal``; ``deadline.check()`` is called as objects are done.

        ``margin`` is the planner's stability margin: a face whose real contact
        keeps the centre of mass less deep than that, or touches less than
        :data:`MIN_CONTACT_AREA`, is not one a moved object is put down on.
        """
        sp = cls(g0, goal, margin=margin, deadline=deadline)
        sp.movable = free_objects(g0, goal)
        sp._free = frozenset(sp.movable)
        for k, o in enumerate(sp.movable):
            if deadline is not None and k % 8 == 0:
                deadline.check()
            sp.face0[o] = face_of_pose(g0, o)
            sp._describe(o)
        need_in: dict[str, set] = {}
        for r in goal.relations:
            if not g0.nodes[r.object].movable:
                sp.fixture_unmet += not r.holds(g0)
            elif r.kind == RelationKind.ON:
                sp.need_on[r.object] = (*sp.need_on.get(r.object, ()), r.target)
            elif r.target != ROOT:
                need_in.setdefault(r.object, set()).add(r.target)
        sp.need_in = {o: frozenset(ts) for o, ts in need_in.items()}
        above: dict[str, set] = {}
        for r in goal.relations:
            if g0.nodes[r.object].movable:
                above.setdefault(r.target, set()).add(r.object)
        sp.above = {t: frozenset(os) for t, os in above.items()}
        for p in [ROOT, *(o for o, n in g0.nodes.items() if not n.movable)]:
            sp.fixture_slots.extend((p, s) for s in sp._upward_slots(p))
        sp.ends_opened = tuple(o for o in sp.movable if sp.end_status(o) == "opened")
        return sp

    def end_status(self, c: str) -> str | None:
        """The status ``c`` must end with: the goal's, else the one it has (formats.md), ``None`` without one."""
        return self.goal.status.get(c, self.g0.status.get(c))

    def _describe(self, o: str) -> None:
        """The per-face facts of ``o``: outline area and rectangle, height, usable surfaces, steady faces."""
        node = self.g0.nodes[o]
        for f, face in enumerate(node.resting_faces):
            self.fp_area[o, f] = float(face.outline.area)
            self.fp_dims[o, f] = _outline_dims(face.outline)
            self.height[o, f] = float(face.height)
            up = -face.down
            names = []
            for s in node.surfaces:
                n = s.frame[:3, 2]
                if tf.angle_between(n, up) <= TOL.angle:
                    names.append(s.name)
                    self.surface_z[o, f, s.name] = float((face.rest @ s.frame)[2, 3])
            self.usable[o, f] = names
        self.steady[o] = _steady_faces(node, self.margin)

    def _upward_slots(self, p: str) -> list[str]:
        """Surfaces of ``p`` facing up where it stands (all of the root's): where something still can go."""
        g0 = self.g0
        return [s.name for s in g0.surfaces_of(p) if p == ROOT or g0.surface_frame(p, s.name)[2, 2] >= TOL.cos_angle]

    def every_movable(self):
        """Every movable object of the scene, free or not (for proofs), watching the deadline."""
        for k, (o, n) in enumerate(self.g0.nodes.items()):
            if self.deadline is not None and k % 64 == 0:
                self.deadline.check()
            if n.movable:
                yield o

    def is_free(self, o: str) -> bool:
        """Whether the structure search may move ``o`` (it is one of :attr:`movable`)."""
        return o in self._free

    def _slot_facts(self, slot: Slot) -> tuple[float, tuple[float, float], float]:
        """``(area, rectangle dims, box height or inf)`` of a slot; ``KeyError`` if there is no such surface."""
        s = self.g0.node_surface(*slot)
        if s.region.unbounded:
            area, dims = np.inf, (np.inf, np.inf)
        else:
            area, dims = float(s.region.polygon.area), _rect_dims(s.region.polygon)
        return area, dims, float(s.box[1, 2] - s.box[0, 2]) if s.is_contain else np.inf

    def fits(self, o: str, f: int, slot: Slot) -> bool:
        """Whether face ``f`` of ``o`` can go on ``slot``: there is a yaw at which it fits.

        A contain slot must hold the object's outline (at some yaw: a stick may
        lie diagonally) and its height; a support slot holds anything whose
        centre of mass it can carry (an overhang is stable, eq. 2), so only the
        occupation of the fitness limits it.
        """
        return self._fit_entry(o, f, slot)[0]

    def may_fit(self, o: str, f: int, slot: Slot) -> bool:
        """``False`` only with a proof that face ``f`` of ``o`` fits ``slot`` at no yaw, within R5's tolerance."""
        return self._fit_entry(o, f, slot)[1]

    def fit_yaws(self, o: str, f: int, slot: Slot) -> np.ndarray:
        """Yaws (surface frame, the slot's box axis-aligned) at which ``o`` on face ``f`` fits ``slot``, best first."""
        return self._fit_entry(o, f, slot)[2]

    def _fit_entry(self, o: str, f: int, slot: Slot) -> tuple[bool, bool, np.ndarray]:
        key = (o, f, slot)
        hit = self._fit.get(key)
        if hit is not None:
            return hit
        H = self.slot_height[slot]
        if not np.isfinite(H):
            hit = (True, True, np.zeros(0))
        else:
            pts = np.asarray(self.g0.nodes[o].resting_faces[f].outline.exterior.coords)
            A, B = self._box_sides(slot)
            h = self.height[o, f]
            yaws = fitting_yaws(pts, A, B) if h <= H + 1e-9 else np.zeros(0)
            slack = 2 * TOL.contain  # R5 lets geometry stick out 1 mm on each side
            provable = h > H + slack or cannot_fit(pts, A + slack, B + slack)
            hit = (len(yaws) > 0, not provable, yaws)
        self._fit[key] = hit
        return hit

    def _box_sides(self, slot: Slot) -> tuple[float, float]:
        """The sides (x, y) of a contain slot's box, in its surface frame."""
        p, s = slot
        lo, hi = self.g0.node_surface(p, s).box
        return float(hi[0] - lo[0]), float(hi[1] - lo[1])

    def overhangs(self, o: str, f: int, slot: Slot) -> bool:
        """Whether the outline of ``o`` on face ``f`` sticks out of ``slot`` in some direction."""
        a, b = self.fp_dims[o, f]
        A, B = self.slot_dims[slot]
        return a > A + 1e-9 or b > B + 1e-9

    def faces(self, o: str) -> range:
        """Indices of the resting faces of ``o``; its per-face facts are computed on the first call."""
        if o not in self.steady:
            self._describe(o)
        return range(len(self.g0.nodes[o].resting_faces))

    def slots_of(self, p: str, f: int | None) -> list[str]:
        """Usable surface names of ``p`` (what stays put, and the scene: upward ones; what moves: for face ``f``)."""
        if p == ROOT or p not in self._free:
            hit = self._fixed_slots.get(p)
            if hit is None:
                hit = self._fixed_slots[p] = self._upward_slots(p)
            return hit
        return self.usable.get((p, f), [])


class _SlotTable(dict):
    """One column of a :class:`SynthesisProblem`'s slot facts, each computed when first read (``get`` too)."""

    def __init__(self, sp: SynthesisProblem, column: int):
        super().__init__()
        self._sp, self._col = sp, column

    def __missing__(self, slot: Slot):
        facts = self._sp._slot_facts(slot)
        for table, value in zip((self._sp.slot_area, self._sp.slot_dims, self._sp.slot_height), facts):
            dict.__setitem__(table, slot, value)
        return facts[self._col]

    def get(self, slot, default=None):
        if slot in self:
            return dict.__getitem__(self, slot)
        try:
            return self[slot]
        except KeyError:
            return default
