"""The fixed scenarios: valid initial scenes, and the property that makes each hard.

Each hard property is proven by arithmetic on the sizes read from the
documents (scenarios.md asks for it, so that a planner that solves a scenario
has really done the work). Where a proof is about fitting, the rules'
tolerances (formats.md R5, R6: 1 mm) are granted to the objects.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np
import pytest
from shapely.geometry import Point, Polygon
from shapely.geometry import box as rect

from cgplus.examples import get_example
from cgplus.tolerances import TOL

from ._checks import GAP, check_initial_scene
from ._geometry import SceneGeometry, aabb, inradius, shadow, volume_and_centroid

FIXED = ["wardrobe", "two-boxes-cabinet", "motivation", "four-objects", "door-blocked"]


@pytest.fixture(scope="module", params=FIXED)
def fixed(request):
    return request.param, *get_example(request.param)


def test_initial_scene_is_valid(fixed):
    name, scene, goal = fixed
    check_initial_scene(scene, goal)
    assert scene["name"] == name
    assert scene["swap"] == ["table"]


def test_goal_containers_offer_only_their_interior(fixed):
    """``in`` means "has it as an ancestor": a surface on a container's roof or
    outside would let the goal be met without putting anything inside."""
    _, scene, goal = fixed
    sg = SceneGeometry(scene)
    for target in {r["in"] for r in goal["relations"] if "in" in r}:
        assert {s["type"] for s in sg.objects[target]["surfaces"]} == {"contain"}, target


def test_fixtures_are_marked(fixed):
    _, scene, _ = fixed
    fixtures = {"table", "wardrobe", "cabinet", "cabinet_1", "cabinet_2", "drawer", "pedestal"}
    for o in scene["objects"]:
        assert (o.get("movable", True) is False) == (o["id"] in fixtures), o["id"]


# --------------------------------------------------------------------------
# helpers


def _prim(sg: SceneGeometry, obj_id: str) -> dict:
    (prim,) = sg.objects[obj_id]["geometry"]
    return prim


def _interior(sg: SceneGeometry, obj_id: str, name: str = "inside") -> np.ndarray:
    """(width, depth, height) of a contain box."""
    box = sg.surface(obj_id, name)["box"]
    return np.subtract(box["max"], box["min"])


class Rest(NamedTuple):
    """One way to rest: height, footprint sides (a rectangle's, or a disc's diameter
    twice) and footprint area."""

    height: float
    a: float
    b: float
    area: float


def _resting_footprints(prim: dict, ceiling: float) -> list[Rest]:
    """Each way a primitive can rest (R4) that fits under ``ceiling`` (plus R5's 1 mm)."""
    limit = ceiling + TOL.contain
    if prim["type"] == "box":
        s = prim["size"]
        out = []
        for k in range(3):
            a, b = (s[j] for j in range(3) if j != k)
            out.append(Rest(s[k], a, b, a * b))
    else:
        r, h = prim["radius"], prim["height"]
        out = [Rest(h, 2 * r, 2 * r, math.pi * r * r), Rest(2 * r, h, 2 * r, 2 * r * h)]
    return [f for f in out if f.height <= limit]


def _min_area(prim: dict, ceiling: float) -> float:
    """Smallest footprint area of a primitive among the ways it fits under ``ceiling``."""
    ways = _resting_footprints(prim, ceiling)
    assert ways, "does not fit at all"
    return min(f.area for f in ways)


def _outer_size(sg: SceneGeometry, obj_id: str) -> np.ndarray:
    """Outer extents of the object, a door (a ``joint``'s part) left out: the carcass."""
    part = sg.objects[obj_id].get("joint", {}).get("part")
    door = set(part) if isinstance(part, list) else set()
    inv = np.linalg.inv(sg.T[obj_id])  # in the object frame: the wardrobe's cabinet is turned
    bounds = [aabb(p, inv @ T) for k, (p, T) in enumerate(sg.primitives(obj_id)) if k not in door]
    lo = np.min([b[0] for b in bounds], axis=0)
    hi = np.max([b[1] for b in bounds], axis=0)
    return hi - lo


def _floor_grown(w: float, d: float) -> float:
    """Floor area with R5's 1 mm tolerance granted on every side."""
    return (w + 2 * TOL.contain) * (d + 2 * TOL.contain)


# --------------------------------------------------------------------------
# wardrobe (paper V-B)


@pytest.fixture(scope="module")
def wardrobe():
    scene, goal = get_example("wardrobe")
    return SceneGeometry(scene), goal


def test_wardrobe_demo_sizes_and_nesting(wardrobe):
    sg, goal = wardrobe
    for obj_id, size in [
        ("wardrobe", (1.5, 0.7, 1.9)),
        ("cabinet", (0.66, 0.62, 0.91)),
        ("drawer", (0.55, 0.5, 0.3)),
        ("table", (0.8, 1.2, 0.8)),
        ("purple_box", (0.1, 0.3, 0.3)),
        ("brown_box", (0.1, 0.2, 0.2)),
        ("cylinder", (0.2, 0.2, 0.1)),
    ]:
        np.testing.assert_allclose(_outer_size(sg, obj_id), size, atol=1e-9)
    chain = [(o, sg.objects[o]["parent"], sg.objects[o]["surface"]) for o in sg.objects]
    assert ("drawer", "cabinet", "inside") in chain
    assert ("cabinet", "wardrobe", "inside") in chain
    for c in ("wardrobe", "cabinet", "drawer"):
        assert sg.objects[c]["status"] == "closed"
        assert goal["status"][c] == "closed"
    on_table = {o for o, p, _ in chain if p == "table"}
    in_drawer = {o for o, p, _ in chain if p == "drawer"}
    assert on_table == {"cup", "bottle", "purple_box"}
    assert in_drawer == {"brown_box", "cylinder"}
    assert {r["object"] for r in goal["relations"] if r.get("in") == "drawer"} == (on_table | in_drawer)


def test_wardrobe_bottle_must_lie_flat(wardrobe):
    sg, _ = wardrobe
    w, d, h = _interior(sg, "drawer")
    bottle = _prim(sg, "bottle")
    assert bottle["height"] > h + TOL.contain  # upright it sticks out of the drawer
    assert 2 * bottle["radius"] <= h  # lying flat it is low enough ...
    assert bottle["height"] + 2 * GAP <= max(w, d)  # ... and short enough


def test_wardrobe_purple_box_fits_only_on_its_largest_face(wardrobe):
    sg, _ = wardrobe
    *_, h = _interior(sg, "drawer")
    ways = _resting_footprints(_prim(sg, "purple_box"), h)
    assert [(round(f.a, 9), round(f.b, 9)) for f in ways] == [(0.3, 0.3)]


def test_wardrobe_brown_box_is_in_the_purple_boxs_way(wardrobe):
    """Wherever the lying purple box goes in the drawer, it hits the brown box.

    Lying flat (the only way it fits), the purple box's footprint is a square
    of side a containing, at any yaw, the disc of radius a / 2 around its
    centre; its half-extent along x and y is at least a / 2, so the centre
    lies in C = [a/2, W - a/2] x [a/2, D - a/2] (1 mm more for R5). The discs
    around the corners of C have a common part R, covered by every
    placement. The brown box stands over R, and is too tall for the purple
    box to pass above it, so the two overlap by more than R6 allows.
    """
    sg, _ = wardrobe
    w, d, h = _interior(sg, "drawer")
    ((t, a, b, _),) = _resting_footprints(_prim(sg, "purple_box"), h)
    assert a == b
    rho, tol = a / 2, TOL.contain
    corners = [(x, y) for x in (rho - tol, w - rho + tol) for y in (rho - tol, d - rho + tol)]
    # Buffered points are inscribed polygons: R is only under-estimated.
    covered = Point(corners[0]).buffer(rho, quad_segs=256)
    for c in corners[1:]:
        covered = covered.intersection(Point(c).buffer(rho, quad_segs=256))
    floor = np.array(sg.surface("drawer", "inside")["box"]["min"])
    T_floor = sg.T["drawer"] @ np.vstack([np.hstack([np.eye(3), floor[:, None]]), [0, 0, 0, 1]])
    (brown_prim, T_brown) = sg.primitives("brown_box")[0]
    brown = shadow(brown_prim, np.linalg.inv(T_floor) @ T_brown)
    overlap_radius = inradius(brown.intersection(covered))
    # Heights: the purple box's slab [z0, z0 + t] with z0 <= h - t, the brown box [0, hb].
    hb = aabb(brown_prim, T_brown)[1][2] - aabb(brown_prim, T_brown)[0][2]
    assert hb + t > h + tol  # cannot lie on top of the brown box
    z_overlap = min(t, hb - (h + tol - t))
    depth = min(overlap_radius, z_overlap / 2)  # a ball this big lies in both
    assert depth > TOL.penetration


def test_wardrobe_five_objects_do_not_fit_on_the_drawer_floor(wardrobe):
    sg, _ = wardrobe
    w, d, h = _interior(sg, "drawer")
    objs = ("cup", "bottle", "purple_box", "brown_box", "cylinder")
    needed = sum(_min_area(_prim(sg, o), h) for o in objs)
    assert needed > _floor_grown(w, d)


def test_wardrobe_paper_configuration_fits(wardrobe):
    """The paper's goal configuration, laid out explicitly, is valid.

    On the floor: the purple box lying flat in a corner, the bottle lying
    beside it, the brown box (moved) standing behind it; on the purple box:
    the cylinder and the cup, on opposite corners.
    """
    sg, _ = wardrobe
    w, d, h = _interior(sg, "drawer")
    g = GAP
    ((t, a, *_),) = _resting_footprints(_prim(sg, "purple_box"), h)
    bottle, cyl, cup = (_prim(sg, o) for o in ("bottle", "cylinder", "cup"))
    brown = sorted(_prim(sg, "brown_box")["size"])  # narrow, wide, tall
    bd, bl = 2 * bottle["radius"], bottle["height"]
    floor = {
        "purple_box": (rect(g, g, g + a, g + a), t),
        "bottle": (rect(a + 3 * g, g, a + 3 * g + bd, g + bl), bd),
        "brown_box": (rect(g, a + 3 * g, g + brown[2], a + 3 * g + brown[0]), brown[1]),
    }
    room = rect(g, g, w - g, d - g).buffer(1e-9)
    for shape, height in floor.values():
        assert room.contains(shape) and height <= h
    for (_, (s1, _)), (_, (s2, _)) in itertools.combinations(floor.items(), 2):
        assert s1.distance(s2) >= g - 1e-9
    top = floor["purple_box"][0].buffer(-g + 1e-9)
    rc, ru = cyl["radius"], cup["radius"]
    c_cyl = Point(2 * g + rc, 2 * g + rc).buffer(rc)
    c_cup = Point(a - ru, a - ru).buffer(ru)
    assert top.contains(c_cyl) and top.contains(c_cup)
    assert c_cyl.distance(c_cup) >= g
    assert t + cyl["height"] <= h and t + cup["height"] <= h


# --------------------------------------------------------------------------
# two-boxes-cabinet (paper V-C) and motivation (Fig. 1)


def test_two_boxes_cannot_stand_side_by_side():
    scene, goal = get_example("two-boxes-cabinet")
    sg = SceneGeometry(scene)
    w, d, h = _interior(sg, "cabinet_2")
    large, small = _prim(sg, "large_box"), _prim(sg, "small_box")
    # Neither fits standing on a side face: each can only lie flat.
    for prim in (large, small):
        ways = _resting_footprints(prim, h)
        assert [f.height for f in ways] == [min(prim["size"])]
    # Flat, their footprints together are larger than the floor.
    assert _min_area(large, h) + _min_area(small, h) > _floor_grown(w, d)
    assert {(r["object"], r["in"]) for r in goal["relations"]} == {
        ("large_box", "cabinet_2"),
        ("small_box", "cabinet_2"),
    }
    assert sg.objects["cabinet_2"]["status"] == "closed" == goal["status"]["cabinet_2"]


def test_two_boxes_fit_stacked():
    scene, _ = get_example("two-boxes-cabinet")
    sg = SceneGeometry(scene)
    w, d, h = _interior(sg, "cabinet_2")
    large, small = sorted(_prim(sg, "large_box")["size"]), sorted(_prim(sg, "small_box")["size"])
    assert large[0] + small[0] <= h  # both flat, one on the other
    assert large[2] + 2 * GAP <= min(w, d)  # the large one fits the floor, at any position
    assert small[1] <= large[1] and small[2] <= large[2]  # the small one fits its top


def test_motivation_cabinet_is_too_narrow_for_both():
    scene, goal = get_example("motivation")
    sg = SceneGeometry(scene)
    w, d, h = _interior(sg, "cabinet")
    box, cyl = _prim(sg, "box"), _prim(sg, "cylinder")
    assert [f.height for f in _resting_footprints(box, h)] == [min(box["size"])]  # flat only
    assert [f.height for f in _resting_footprints(cyl, h)] == [cyl["height"]]  # upright only
    assert _min_area(box, h) + _min_area(cyl, h) > _floor_grown(w, d)
    assert w < d  # narrow: the width is the short side
    assert {r["object"] for r in goal["relations"]} == {"box", "cylinder"}
    assert sg.objects["cabinet"]["status"] == "closed" == goal["status"]["cabinet"]


def test_motivation_objects_fit_stacked():
    scene, _ = get_example("motivation")
    sg = SceneGeometry(scene)
    w, d, h = _interior(sg, "cabinet")
    box, cyl = sorted(_prim(sg, "box")["size"]), _prim(sg, "cylinder")
    assert box[0] + cyl["height"] <= h
    assert box[2] + 2 * GAP <= min(w, d) and 2 * cyl["radius"] + 2 * GAP <= min(w, d)
    assert 2 * cyl["radius"] <= box[1]  # the cylinder stands on the box's top


# --------------------------------------------------------------------------
# four-objects (Fig. 3)

SECTION_Z = 0.015
"""Height above the pedestal's top at which the objects' sections are compared (m)."""


def _section_radius(prim: dict, z: float) -> float:
    """Smallest radius, over the ways the primitive can rest, of the disc that its
    horizontal section at height ``z`` holds around its centre of mass."""
    kind = prim["type"]
    if kind == "box":  # a prism: the section is the resting face
        s = sorted(prim["size"])
        assert s[0] > z
        return s[0] / 2
    r, h = prim["radius"], prim["height"]
    if kind == "cone":  # only on its base
        assert h > z
        return r * (1 - z / h)
    assert kind == "cylinder" and h > z and 2 * r > z
    lying = min(h / 2, math.sqrt(r * r - (r - z) ** 2))  # a rectangle h x 2 chord
    return min(r, lying)


def test_pedestal_holds_one_object_at_a_time():
    """No two objects stand side by side, unloaded, on the pedestal's top.

    Standing on the top (R4), an object's centre of mass lies within 1 mm of
    the top's polygon, so two of them are at most its diameter + 2 mm apart.
    At 1.5 cm above the top each object's section holds a disc of radius
    rho around its centre of mass (whichever way it rests), and R6 lets
    those discs overlap by 1 mm at most: two objects need rho_i + rho_j - 1 mm
    between their centres, more than the top offers.

    The argument is about objects that carry nothing: a load placed far off
    an object's centre moves the centre of mass of the pair (a counterweighted
    cantilever), which these rules do not forbid and which would also meet
    the goal.
    """
    scene, goal = get_example("four-objects")
    sg = SceneGeometry(scene)
    polygon = np.array(sg.surface("pedestal", "top")["polygon"])
    diameter = max(np.linalg.norm(p - q) for p, q in itertools.combinations(polygon, 2))
    movers = [r["object"] for r in goal["relations"]]
    rho = {o: _section_radius(_prim(sg, o), SECTION_Z) for o in movers}
    reach = diameter + 2 * TOL.com_margin + TOL.penetration
    for i, j in itertools.combinations(movers, 2):
        assert rho[i] + rho[j] > reach, (i, j)


def test_four_objects_supporting_attributes():
    scene, goal = get_example("four-objects")
    sg = SceneGeometry(scene)
    assert sg.objects["box"]["surfaces"] == "auto"
    assert sg.objects["disk"]["surfaces"] == "auto"
    assert _prim(sg, "disk")["type"] == "cylinder"
    assert _prim(sg, "disk")["height"] < _prim(sg, "disk")["radius"]  # a disk
    for c in ("cone_1", "cone_2"):
        assert sg.objects[c]["surfaces"] == [] and _prim(sg, c)["type"] == "cone"
    assert {(r["object"], r["above"]) for r in goal["relations"]} == {
        (o, "pedestal") for o in ("box", "disk", "cone_1", "cone_2")
    }


def test_four_objects_tower_of_the_figure_is_valid():
    """The tower of Fig. 3g: disk on the pedestal, box and cone side by side on
    the disk, the other cone on the box; footprints fit, the tower balances."""
    scene, _ = get_example("four-objects")
    sg = SceneGeometry(scene)
    disk, bx, cone = _prim(sg, "disk"), _prim(sg, "box"), _prim(sg, "cone_1")
    r, rc = disk["radius"], cone["radius"]
    sx, sy = sorted(bx["size"])[1:][::-1]  # rests on its largest face
    # On the disk's top (disk centre at the origin): box to -x, cone to +x.
    x_box = -(sx / 2 + GAP)
    x_cone = rc + 4 * GAP
    box_fp = rect(x_box - sx / 2, -sy / 2, x_box + sx / 2, sy / 2)
    cone_fp = Point(x_cone, 0.0).buffer(rc)
    cap = Point(0.0, 0.0).buffer(r, quad_segs=256)
    assert cap.contains(box_fp) and cap.contains(cone_fp)
    assert box_fp.distance(cone_fp) >= GAP
    # The second cone on the box's centre: its base within the box's top.
    assert 2 * rc <= min(sx, sy) + 1e-9
    # Balance: the centre of mass of the whole tower over the pedestal's top.
    mass = {k: 500.0 * volume_and_centroid(p)[0] for k, p in (("d", disk), ("b", bx), ("c", cone))}
    x_com = (mass["b"] * x_box + mass["c"] * x_box + mass["c"] * x_cone) / (mass["d"] + mass["b"] + 2 * mass["c"])
    top = Polygon(sg.surface("pedestal", "top")["polygon"])
    assert top.buffer(-GAP).contains(Point(x_com, 0.0))


# --------------------------------------------------------------------------
# doors and drawers (motion.md): the hinged doors, the sliding drawer, door-blocked


def _joint(sg: SceneGeometry, obj_id: str) -> dict:
    return sg.objects[obj_id]["joint"]


def _swept_disc(sg: SceneGeometry, obj_id: str):
    """The door's swing seen from above: the annulus sector its panel sweeps, as a shapely polygon (world xy),
    and the door's z range. The hinge axis is vertical; the panel is a box of the door's primitive."""
    j = _joint(sg, obj_id)
    ((prim, T),) = [sg.primitives(obj_id)[k] for k in j["part"]]
    T_obj = sg.T[obj_id]
    hinge = (T_obj @ np.array([*j["origin"], 1.0]))[:2]
    lo, hi = aabb(prim, T)
    corners = np.array([[x, y] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    reach = float(np.max(np.linalg.norm(corners - hinge, axis=1)))
    # the panel's corners turn about the hinge by `opened`; sample the arc of the farthest corner
    a0 = math.atan2(*(corners[np.argmax(np.linalg.norm(corners - hinge, axis=1))] - hinge)[::-1])
    angles = np.linspace(a0, a0 + j["opened"], 64)
    arc = hinge + reach * np.column_stack([np.cos(angles), np.sin(angles)])
    return Polygon([tuple(hinge), *map(tuple, arc)]), (lo[2], hi[2])


def test_door_blocked_box_stands_in_the_swing():
    """The box's footprint meets the door's swept sector deeper than R6 allows, at heights the door spans."""
    scene, goal = get_example("door-blocked")
    sg = SceneGeometry(scene)
    assert sg.objects["cabinet"]["status"] == "closed" and goal["status"] == {"cabinet": "closed"}
    assert _joint(sg, "cabinet")["type"] == "revolute"
    sector, (z0, z1) = _swept_disc(sg, "cabinet")
    (prim, T) = sg.primitives("box")[0]
    blo, bhi = aabb(prim, T)
    footprint = rect(blo[0], blo[1], bhi[0], bhi[1])
    assert inradius(footprint.intersection(sector)) > TOL.penetration
    assert min(bhi[2], z1) - max(blo[2], z0) > TOL.penetration
    # and the box is not in the way of anything else: it only blocks the door
    assert not footprint.intersects(rect(*_cabinet_xy(sg)))


def _cabinet_xy(sg: SceneGeometry):
    lo = np.min([aabb(p, T)[0] for p, T in sg.primitives("cabinet")], axis=0)
    hi = np.max([aabb(p, T)[1] for p, T in sg.primitives("cabinet")], axis=0)
    return lo[0], lo[1], hi[0], hi[1]


@pytest.mark.parametrize("name", ["wardrobe", "two-boxes-cabinet", "motivation", "door-blocked"])
def test_cabinets_have_hinged_doors_that_swing_out(name):
    """Every door is one panel over the open front, turning a quarter turn outwards about a vertical hinge."""
    scene, _ = get_example(name)
    sg = SceneGeometry(scene)
    doors = [o for o, d in sg.objects.items() if d.get("joint", {}).get("type") == "revolute"]
    assert doors
    for o in doors:
        j = _joint(sg, o)
        assert j["axis"] == [0.0, 0.0, 1.0] and abs(abs(j["opened"]) - math.pi / 2) < 1e-6
        assert len(j["part"]) == 1
        # opened, the panel lies outside the carcass: in front of its front face (object -y)
        ((prim, _),) = [sg.primitives(o)[k] for k in j["part"]]
        inv = np.linalg.inv(sg.T[o])
        carcass_lo = np.min(
            [aabb(p, inv @ T)[0] for k, (p, T) in enumerate(sg.primitives(o)) if k not in j["part"]], axis=0
        )
        c, s_ = math.cos(j["opened"]), math.sin(j["opened"])
        R = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
        origin = np.array(j["origin"])
        panel_T = next(T for k, (p, T) in enumerate(sg.primitives(o)) if k in j["part"])
        lo, hi = aabb(prim, inv @ panel_T)
        pts = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        opened = (pts - origin) @ R.T + origin
        assert opened[:, 1].max() <= carcass_lo[1] + 1e-9


def test_wardrobe_drawer_slides_out_045_and_stays_in_the_wardrobe():
    """The drawer (``part: "all"``) slides 0.45 m out of the cabinet's front; opened, it and the cabinet's
    door stay inside the wardrobe's interior, which every opened state of the plan needs (R5)."""
    sg, _ = SceneGeometry(get_example("wardrobe")[0]), None
    j = _joint(sg, "drawer")
    assert j["type"] == "prismatic" and j["part"] == "all" and j["opened"] == pytest.approx(0.45)
    assert "contain" in {s["type"] for s in sg.objects["drawer"]["surfaces"]}
    w_box = np.array([sg.surface("wardrobe", "inside")["box"][k] for k in ("min", "max")])
    T_w_inv = np.linalg.inv(sg.T["wardrobe"])
    shift = np.eye(4)
    shift[:3, 3] = np.array(j["axis"]) * j["opened"]
    for p, T in sg.primitives("drawer"):
        lo, hi = aabb(p, T_w_inv @ sg.T["drawer"] @ shift @ np.linalg.inv(sg.T["drawer"]) @ T)
        assert np.all(lo >= w_box[0] - TOL.contain) and np.all(hi <= w_box[1] + TOL.contain)
    # the cabinet's door, opened
    jc = _joint(sg, "cabinet")
    c, s_ = math.cos(jc["opened"]), math.sin(jc["opened"])
    R = np.eye(4)
    R[:3, :3] = [[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]]
    o = np.eye(4)
    o[:3, 3] = jc["origin"]
    turn = o @ R @ np.linalg.inv(o)
    ((p, T),) = [sg.primitives("cabinet")[k] for k in jc["part"]]
    lo, hi = aabb(p, T_w_inv @ sg.T["cabinet"] @ turn @ np.linalg.inv(sg.T["cabinet"]) @ T)
    assert np.all(lo >= w_box[0] - TOL.contain) and np.all(hi <= w_box[1] + TOL.contain)
