"""Validity checks of example documents, written from formats.md (R4-R6 and bad input).

Stricter than the rules where the examples promise more: objects rest within
0.1 mm of their surface, centres of mass lie at least 5 mm inside their
support, and separate objects keep at least 5 mm apart.
"""

from __future__ import annotations

import itertools
import re

import numpy as np
from shapely.geometry import MultiPoint, Point

from ._geometry import SceneGeometry, aabb, gaps, hull_points, lowest_z, to_frame

GAP = 0.005
"""Clearance the examples promise between separate objects (m)."""
REST = 1e-4
"""How exactly a movable object's lowest point must sit on its surface (m)."""
COM_INSET = 0.005
"""How far inside its support a centre of mass must project (m)."""
EPS = 1e-6
ID = re.compile(r"[A-Za-z0-9_.-]+")


def check_documents(scene: dict, goal: dict) -> None:
    """Formats, ids, explicit tree, fixtures, statuses, swap and goal references."""
    assert scene["format"] == "cgplus-scene/1"
    assert goal["format"] == "cgplus-goal/1"
    ids = [o["id"] for o in scene["objects"]]
    assert len(ids) == len(set(ids)), "duplicate ids"
    assert all(ID.fullmatch(i) and i != "scene" for i in ids)
    sg = SceneGeometry(scene)
    for o in scene["objects"]:
        assert "parent" in o and "surface" in o, f"{o['id']}: implicit parent or surface"
        if o["parent"] == "scene":
            assert o["surface"] == "ground"
        else:
            parent = sg.objects[o["parent"]]
            sg.surface(parent["id"], o["surface"])  # exists, explicitly
            if o.get("movable", True) is False:
                assert parent.get("movable", True) is False, f"fixture {o['id']} on a movable"
        assert o["geometry"], o["id"]
        surfaces = o["surfaces"]
        assert surfaces == "auto" or isinstance(surfaces, list)
        has_contain = isinstance(surfaces, list) and any(s["type"] == "contain" for s in surfaces)
        if "status" in o:
            assert o["status"] in ("opened", "closed") and has_contain, o["id"]
    for k in ids:  # the parent relation is a tree rooted at scene
        seen, p = {k}, sg.parent(k)
        while p != "scene":
            assert p not in seen, f"parent cycle through {k}"
            seen.add(p)
            p = sg.parent(p)
    assert set(scene.get("swap", [])) <= set(ids)
    for rel in goal["relations"]:
        kinds = set(rel) - {"object"}
        assert len(kinds) == 1 and kinds <= {"on", "in", "above"}, rel
        assert rel["object"] in sg.objects and rel[kinds.pop()] in sg.objects, rel
    for k, v in goal.get("status", {}).items():
        assert v in ("opened", "closed") and "status" in sg.objects[k], k


def check_resting(scene: dict) -> None:
    """Every movable object lies on its surface's plane, its centre of mass well inside.

    The centre of mass of the object with its descendants must project at
    least :data:`COM_INSET` inside both the parent's surface polygon and the
    object's contact footprint (its points within 2 mm of the plane).
    """
    sg = SceneGeometry(scene)
    for k, o in sg.objects.items():
        if o.get("movable", True) is False:
            continue
        z, polygon = sg.support_plane(o["parent"], o["surface"])
        prims = sg.primitives(k)
        low = min(lowest_z(p, T) for p, T in prims)
        assert abs(low - z) <= REST, f"{k}: lowest point {low:.6f} but surface at {z:.6f}"
        pts = np.vstack([hull_points(p, T) for p, T in prims])
        contact = MultiPoint(pts[pts[:, 2] <= low + 0.002][:, :2]).convex_hull
        support = contact.intersection(polygon)
        com = Point(sg.subtree_com(k)[:2])
        assert support.buffer(-COM_INSET).contains(com), f"{k}: centre of mass near the edge"


def check_separation(scene: dict, gap: float = GAP) -> None:
    """No two objects penetrate; separate objects keep ``gap`` apart.

    A parent and its child may touch (the child rests on it) but are
    otherwise ``gap`` apart too: a box in a drawer touches the drawer's floor,
    not its walls.
    """
    sg = SceneGeometry(scene)
    prims = {k: sg.primitives(k) for k in sg.objects}
    for a, b in itertools.combinations(sg.objects, 2):
        related = sg.parent(a) == b or sg.parent(b) == a
        for pa, pb in itertools.product(prims[a], prims[b]):
            z_gap, xy = gaps(pa, pb)
            c = max(z_gap, xy)
            # Resting contact: one on top of the other, their shadows overlapping.
            resting = related and abs(z_gap) <= EPS and xy < 0.0
            assert resting or c >= gap - EPS, f"{a} and {b}: clearance {c:.6f}"


def check_contained(scene: dict) -> None:
    """Objects on a ``contain`` surface, with all their descendants, lie inside its box (R5)."""
    sg = SceneGeometry(scene)
    for k, o in sg.objects.items():
        p = o["parent"]
        if p == "scene" or sg.surface(p, o["surface"])["type"] != "contain":
            continue
        box = sg.surface(p, o["surface"])["box"]
        lo, hi = np.array(box["min"]), np.array(box["max"])
        for q in [k, *sg.descendants(k)]:
            for prim, T in sg.primitives(q):
                qlo, qhi = aabb(prim, to_frame(sg.T[p], T))
                assert np.all(qlo >= lo - EPS) and np.all(qhi <= hi + EPS), f"{q} sticks out of {p}'s {o['surface']}"


def check_initial_scene(scene: dict, goal: dict) -> None:
    """All of the above."""
    check_documents(scene, goal)
    check_resting(scene)
    check_separation(scene)
    check_contained(scene)
