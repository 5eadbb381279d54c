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
from ..graph.surfaces import Surface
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
    faces = node.resting_faces
    if margin <= 0 or not faces:
        return frozenset(range(len(faces)))
    steadiness = [face_steadiness(node, f) for f in faces]
    ok = frozenset(i for i, (d, a) in enumerate(steadiness) if d >= margin and a >= MIN_CONTACT_AREA)
    return ok or frozenset([max(range(len(faces)), key=lambda i: steadiness[i][0])])


def face_of_pose(g: ContactGraph, obj: str) -> int:
    """Index of the resting face ``obj`` stands on in ``g`` (0 for an object without faces)."""
    return g.current_face(obj) if g.nodes[obj].resting_faces else 0


@dataclass
class SynthesisProblem:
    """Precomputed facts for goal synthesis on scene ``g0`` with rough goal ``goal``."""

    g0: ContactGraph
    goal: Goal
    movable: list[str] = field(default_factory=list)
    face0: dict[str, int] = field(default_factory=dict)
    # per object and face: outline (shadow) area, its rectangle dims, height
    fp_area: dict[tuple[str, int], float] = field(default_factory=dict)
    fp_dims: dict[tuple[str, int], tuple[float, float]] = field(default_factory=dict)
    height: dict[tuple[str, int], float] = field(default_factory=dict)
    # per slot: area, rectangle dims, box height (contain) or inf
    slot_area: dict[Slot, float] = field(default_factory=dict)
    slot_dims: dict[Slot, tuple[float, float]] = field(default_factory=dict)
    slot_height: dict[Slot, float] = field(default_factory=dict)
    # surfaces of a movable object usable when it rests on face f: obj -> f -> [names]
    usable: dict[tuple[str, int], list[str]] = field(default_factory=dict)
    # height of a surface of obj above its base when resting on face f
    surface_z: dict[tuple[str, int, str], float] = field(default_factory=dict)
    fixture_slots: list[Slot] = field(default_factory=list)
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
    need_pairs: tuple | None = field(default=None, repr=False)
    """The "in" relations of ``need_in`` as arrays of node numbers (:func:`.structure.need_pairs`)."""
    placement_terms: dict = field(default_factory=dict, repr=False)
    """Each placement's share of the fitness, by ``(object, parent, surface, face, parent's face)``."""

    @classmethod
    def build(cls, g0: ContactGraph, goal: Goal, deadline=None, margin: float = 0.0) -> SynthesisProblem:
        """Precompute everything for ``g0`` and ``goal``; ``deadline.check()`` is called as objects are done.

        ``margin`` is the planner's stability margin: a face whose real contact
        keeps the centre of mass less deep than that, or touches less than
        :data:`MIN_CONTACT_AREA`, is not one a moved object is put down on.
        """
        sp = cls(g0, goal, margin=margin)
        sp.movable = [o for o, n in g0.nodes.items() if n.movable]
        for k, o in enumerate(sp.movable):
            if deadline is not None and k % 8 == 0:
                deadline.check()
            node = g0.nodes[o]
            sp.face0[o] = face_of_pose(g0, o)
            for f, face in enumerate(node.resting_faces):
                sp.fp_area[o, f] = float(face.outline.area)
                sp.fp_dims[o, f] = _rect_dims(face.outline)
                sp.height[o, f] = float(face.height)
                up = -face.down
                names = []
                for s in node.surfaces:
                    n = s.frame[:3, 2]
                    if tf.angle_between(n, up) <= TOL.angle:
                        names.append(s.name)
                        sp.surface_z[o, f, s.name] = float((face.rest @ s.frame)[2, 3])
                sp.usable[o, f] = names
            sp.steady[o] = _steady_faces(node, margin)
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
        for p in [ROOT, *g0.nodes]:
            for s in g0.surfaces_of(p):
                sp._add_slot(p, s)
            if p == ROOT or not g0.nodes[p].movable:
                for s in g0.surfaces_of(p):
                    if p == ROOT or g0.surface_frame(p, s.name)[2, 2] >= np.cos(TOL.angle):
                        sp.fixture_slots.append((p, s.name))
        return sp

    def _add_slot(self, p: str, s: Surface) -> None:
        if s.region.unbounded:
            self.slot_area[p, s.name] = np.inf
            self.slot_dims[p, s.name] = (np.inf, np.inf)
        else:
            self.slot_area[p, s.name] = float(s.region.polygon.area)
            self.slot_dims[p, s.name] = _rect_dims(s.region.polygon)
        self.slot_height[p, s.name] = float(s.box[1, 2] - s.box[0, 2]) if s.is_contain else np.inf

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
        return range(len(self.g0.nodes[o].resting_faces))

    def slots_of(self, p: str, f: int | None) -> list[str]:
        """Usable surface names of ``p`` (fixture or scene: upward ones; movable: for face ``f``)."""
        if p == ROOT or not self.g0.nodes[p].movable:
            return [s for (q, s) in self.fixture_slots if q == p]
        return self.usable.get((p, f), [])
