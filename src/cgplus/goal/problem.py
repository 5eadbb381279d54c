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
from ..problem import Goal
from ..tolerances import TOL

Slot = tuple[str, str]  # (parent id, surface name)


def _rect_dims(poly) -> tuple[float, float]:
    """Sides (short, long) of the minimum rotated rectangle of a polygon."""
    r = shapely.minimum_rotated_rectangle(poly)
    xy = np.asarray(r.exterior.coords)[:4]
    a = float(np.linalg.norm(xy[1] - xy[0]))
    b = float(np.linalg.norm(xy[2] - xy[1]))
    return (min(a, b), max(a, b))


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

    @classmethod
    def build(cls, g0: ContactGraph, goal: Goal) -> SynthesisProblem:
        sp = cls(g0, goal)
        sp.movable = [o for o, n in g0.nodes.items() if n.movable]
        for o in sp.movable:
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
        """Whether face ``f`` of ``o`` can go on ``slot``.

        A contain slot must hold the object's outline and height; a support slot
        holds anything whose centre of mass it can carry (an overhang is stable,
        eq. 2), so only the occupation of the fitness limits it.
        """
        if not np.isfinite(self.slot_height[slot]):
            return True
        a, b = self.fp_dims[o, f]
        A, B = self.slot_dims[slot]
        return a <= A + 1e-9 and b <= B + 1e-9 and self.height[o, f] <= self.slot_height[slot] + 1e-9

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
