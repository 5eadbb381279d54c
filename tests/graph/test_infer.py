"""Inference of parents and surfaces from geometry (formats.md, "inferred")."""

from __future__ import annotations

import time

import numpy as np
import pytest
from graph_scenes import REAL_MESHES, Scene, at, bin_, is_tree, node, plate, real_mesh, table
from scipy.spatial.transform import Rotation

from cgplus.errors import InputError
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT
from cgplus.graph.infer import infer_parents, infer_parents_report, unsupported
from cgplus.graph.surfaces import contain_surface, support_surface


def _infer(sc: Scene, keep: dict[str, tuple] | None = None):
    parent, surface = sc.stripped()
    for i, (p, s) in (keep or {}).items():
        parent[i], surface[i] = p, s
    return infer_parents_report(sc.nodes, sc.pose, parent, surface, sc.index)


def plates_on_table(n=3, auto_table=False) -> Scene:
    sc = Scene()
    t, T = table(surfaces="auto" if auto_table else None)
    sc.add(t, T, ROOT, "ground")
    top = "0:+z" if auto_table else "top"
    z, below, surf = 0.75, "table", top
    for k in range(n):
        pl = plate(f"plate_{k}")
        sc.add(pl, at(0.1 + 0.01 * k, -0.05, z + 0.01, yaw=0.3 * k), below, surf)
        z += 0.02
        below, surf = pl.id, "0:+z"
    return sc


def cup_on_table() -> Scene:
    sc = Scene()
    t, T = table()
    sc.add(t, T, ROOT, "ground")
    sc.add(node("cup", [P.cylinder(0.04, 0.10)]), at(0.1, 0.0, 0.80), "table", "top")
    return sc


def box_in_bin() -> Scene:
    sc = Scene()
    t, T = table()
    sc.add(t, T, ROOT, "ground")
    sc.add(bin_("bin"), at(-0.2, 0.1, 0.75, yaw=0.4), "table", "top")
    sc.add(node("box", [P.box([0.1, 0.08, 0.06])]), at(-0.2, 0.1, 0.76 + 0.03, yaw=0.4), "bin", "inside")
    return sc


def drawer_in_cabinet() -> Scene:
    """A fixture chain: a cabinet with a shelf, a drawer (fixture) on the shelf, a cup in the drawer."""
    sc = Scene()
    cab = bin_("cabinet", inner=(0.5, 0.4, 0.6), wall=0.02, movable=False)
    sc.add(cab, at(1.0, 1.0, 0.0), ROOT, "ground")
    drawer = bin_("drawer", inner=(0.4, 0.3, 0.1), wall=0.01, movable=False)
    sc.add(drawer, at(1.0, 1.0, 0.02), "cabinet", "inside")
    sc.add(node("cup", [P.cylinder(0.03, 0.08)]), at(1.05, 0.95, 0.03 + 0.04), "drawer", "inside")
    return sc


SCENES = {
    "plates": plates_on_table,
    "plates_auto_table": lambda: plates_on_table(auto_table=True),
    "cup_on_table": cup_on_table,
    "box_in_bin": box_in_bin,
    "drawer_in_cabinet": drawer_in_cabinet,
}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_removing_parents_gives_the_same_tree(name):
    sc = SCENES[name]()
    parent, surface, floating = _infer(sc)
    assert parent == sc.parent
    assert surface == sc.surface
    assert floating == []
    assert is_tree(parent)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_given_parent_without_surface_gets_the_right_surface(name):
    sc = SCENES[name]()
    parent = dict(sc.parent)
    surface = {i: None for i in sc.nodes}
    p, s = infer_parents(sc.nodes, sc.pose, parent, surface)
    assert p == sc.parent and s == sc.surface


@pytest.mark.parametrize("name", sorted(SCENES))
def test_everything_given_is_kept(name):
    sc = SCENES[name]()
    p, s, floating = infer_parents_report(sc.nodes, sc.pose, sc.parent, sc.surface)
    assert p == sc.parent and s == sc.surface and floating == []


@pytest.mark.parametrize(
    "z, floats", [(0.0, False), (0.0015, False), (-0.0015, False), (0.003, True), (-0.003, True), (0.5, True)]
)
def test_ground_or_floating(z, floats):
    sc = Scene().add(node("box", [P.box([0.1, 0.1, 0.1])]), at(0.0, 0.0, 0.05 + z))
    parent, surface, floating = _infer(sc)
    assert parent["box"] == ROOT and surface["box"] == "ground"
    assert floating == (["box"] if floats else [])
    assert unsupported(sc.nodes, sc.pose, *sc.stripped()) == floating


@pytest.mark.parametrize("dz, on_table", [(0.0, True), (0.0019, True), (-0.0019, True), (0.0025, False)])
def test_gap_tolerance(dz, on_table):
    sc = cup_on_table()
    sc.pose["cup"] = at(0.1, 0.0, 0.80 + dz)
    parent, _, floating = _infer(sc)
    assert (parent["cup"] == "table") == on_table
    assert (floating == ["cup"]) == (not on_table)


def test_object_beside_the_region_is_not_on_it():
    sc = cup_on_table()
    sc.pose["cup"] = at(0.7, 0.0, 0.80)  # top height, but off the table's polygon (x <= 0.6)
    parent, _, floating = _infer(sc)
    assert parent["cup"] == ROOT and floating == ["cup"]


def test_overhanging_object_still_rests_where_footprint_overlaps():
    sc = cup_on_table()
    sc.pose["cup"] = at(0.61, 0.0, 0.80)  # centre off the edge, part of the base on the table
    parent, _, _ = _infer(sc)
    assert parent["cup"] == "table"


def test_contain_needs_centre_inside_the_box():
    # a contain box whose floor is larger than the region the object's centre may use
    s = contain_surface("inside", [-0.1, -0.1, 0.0], [0.1, 0.1, 0.2])
    holder = node("holder", [P.box([0.3, 0.3, 0.01], tf.translation([0, 0, -0.005]))], [s], movable=False)
    sc = Scene().add(holder, at(0, 0, 0.5), ROOT, "ground")
    sc.add(node("a", [P.box([0.1, 0.1, 0.05])]), at(0.05, 0.0, 0.525))  # centre inside
    sc.add(node("b", [P.box([0.1, 0.1, 0.05])]), at(0.13, 0.0, 0.525))  # footprint overlaps, centre out
    parent, surface, floating = _infer(sc, keep={"holder": (ROOT, "ground")})
    assert (parent["a"], surface["a"]) == ("holder", "inside")
    assert parent["b"] == ROOT and floating == ["b"]


def test_smallest_gap_wins():
    # a thin mat on the table: the cup stands on the mat, 1 mm above the table top
    sc = cup_on_table()
    sc.add(node("mat", [P.box([0.3, 0.3, 0.001])]), at(0.1, 0.0, 0.7505))
    sc.pose["cup"] = at(0.1, 0.0, 0.801)
    parent, surface, _ = _infer(sc)
    assert (parent["mat"], surface["mat"]) == ("table", "top")
    assert (parent["cup"], surface["cup"]) == ("mat", "0:+z")


@pytest.mark.parametrize("x, expect", [(0.05, "right"), (-0.05, "left")])
def test_largest_margin_breaks_ties(x, expect):
    # two tables meeting at x = 0; a box across the seam belongs to the side holding its centre of mass
    sc = Scene()
    for oid, cx in (("left", -0.6), ("right", 0.6)):
        t, T = table(oid, x=cx)
        sc.add(t, T)
    sc.add(node("box", [P.box([0.2, 0.1, 0.1])]), at(x, 0.0, 0.8))
    parent, surface, _ = _infer(sc)
    assert parent["left"] == ROOT and parent["right"] == ROOT
    assert (parent["box"], surface["box"]) == (expect, "top")


def test_margin_uses_the_centre_of_mass_of_the_subtree():
    # the box alone has its centre over the left table, but a heavy weight on its right end
    # moves the centre of mass of the box with its descendants over the right table
    sc = Scene()
    for oid, cx in (("left", -0.6), ("right", 0.6)):
        t, T = table(oid, x=cx)
        sc.add(t, T)
    sc.add(node("plank", [P.box([0.4, 0.1, 0.02])]), at(-0.05, 0.0, 0.76))
    sc.add(node("weight", [P.box([0.05, 0.05, 0.05])], mass=50.0), at(0.12, 0.0, 0.77 + 0.025))
    parent, _, _ = _infer(sc)
    assert parent["weight"] == "plank"
    assert parent["plank"] == "right"


def test_fixture_rests_on_fixtures_only():
    sc = Scene()
    sc.add(node("crate", [P.box([0.4, 0.4, 0.4])]), at(0, 0, 0.2))
    sc.add(node("lamp", [P.cylinder(0.05, 0.3)], movable=False), at(0, 0, 0.55))
    sc.add(node("shelf", [P.box([0.5, 0.5, 0.02])], movable=False), at(2, 0, 0.01))
    sc.add(node("post", [P.box([0.05, 0.05, 0.3])], movable=False), at(2, 0, 0.02 + 0.15))
    parent, surface, floating = _infer(sc)
    assert parent["lamp"] == ROOT and "lamp" in floating
    assert (parent["post"], surface["post"]) == ("shelf", "0:+z")
    assert parent["crate"] == ROOT


def test_no_cycles_between_mutual_supporters():
    # each box offers a surface at its own bottom reaching under the other: only one may use it
    sc = Scene()
    poly = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    for oid, x in (("a", 0.0), ("b", 0.3)):
        s = support_surface("under", -0.05, poly)
        sc.add(node(oid, [P.box([0.1, 0.1, 0.1])], [s]), at(x, 0.0, 0.05))
    parent, _, _ = _infer(sc)
    assert is_tree(parent)
    assert sorted(parent.values()).count(ROOT) >= 1


def test_an_object_does_not_rest_on_itself():
    sc = Scene().add(
        node("box", [P.box([0.1, 0.1, 0.1])], [support_surface("bottom", -0.05, [[-1, -1], [1, -1], [1, 1], [-1, 1]])]),
        at(0, 0, 0.3),
    )
    parent, _, floating = _infer(sc)
    assert parent["box"] == ROOT and floating == ["box"]


@pytest.mark.parametrize("degrees, on_table", [(0.5, True), (2.0, False)])
def test_tilted_surface_is_upward_within_a_degree(degrees, on_table):
    sc = cup_on_table()
    R = Rotation.from_euler("x", degrees, degrees=True).as_matrix()
    sc.pose["table"] = tf.make(R, [0, 0, 0.375])
    # the cup sits at the tilted top's height at its position, but the surface is not usable
    top = sc.pose["table"] @ sc.nodes["table"].surface("top").frame
    p = tf.apply(top, np.array([[0.1, 0.0, 0.0]]))[0]
    sc.pose["cup"] = tf.make(R, p) @ tf.translation([0, 0, 0.05])
    parent, _, _ = _infer(sc, keep={"table": (ROOT, "ground")})
    assert (parent["cup"] == "table") == on_table


def test_surface_without_parent_is_bad_input():
    sc = cup_on_table()
    parent, surface = sc.stripped()
    surface["cup"] = "top"
    with pytest.raises(InputError) as e:
        infer_parents(sc.nodes, sc.pose, parent, surface, sc.index)
    assert e.value.path == "$.objects[1].surface"


def test_parent_without_surfaces_is_bad_input():
    sc = cup_on_table()
    sc.add(node("ball", [P.sphere(0.03)]), at(0.3, 0.0, 0.78))
    parent, surface = sc.stripped()
    parent["ball"] = "cup"  # a cylinder has surfaces: fine
    infer_parents(sc.nodes, sc.pose, parent, surface)
    parent["cup"] = "ball"
    parent["ball"] = "table"
    with pytest.raises(InputError) as e:
        infer_parents(sc.nodes, sc.pose, parent, surface, sc.index)
    assert e.value.path == "$.objects[1].parent"
    assert "has parent ball which has no surfaces" in e.value.message


def test_given_parent_with_no_matching_surface_takes_the_nearest():
    sc = cup_on_table()
    sc.nodes["table"] = node(
        "table",
        sc.nodes["table"].primitives,
        [
            support_surface("low", 0.0, [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]]),
            support_surface("high", 0.3, [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]]),
        ],
        movable=False,
    )
    sc.pose["cup"] = at(0.1, 0.0, 0.75 + 0.05 + 0.2)  # well above both
    parent, surface = sc.stripped()
    parent["cup"] = "table"
    _, s = infer_parents(sc.nodes, sc.pose, parent, surface)
    assert s["cup"] == "high"


def test_parent_scene_without_surface_is_ground():
    sc = cup_on_table()
    parent, surface = sc.stripped()
    parent["table"] = ROOT
    _, s = infer_parents(sc.nodes, sc.pose, parent, surface)
    assert s["table"] == "ground"


@pytest.mark.parametrize("name, scale", REAL_MESHES[:6])
def test_real_mesh_on_a_table(name, scale):
    prim = real_mesh(name, scale)
    obj = node("thing", [prim])
    sc = cup_on_table()
    del sc.nodes["cup"], sc.pose["cup"], sc.parent["cup"], sc.surface["cup"]
    face = obj.resting_faces[0]
    top = sc.pose["table"] @ sc.nodes["table"].surface("top").frame
    sc.add(obj, top @ tf.planar(0.2, -0.1, 0.7) @ face.rest)
    parent, surface, floating = _infer(sc)
    assert (parent["thing"], surface["thing"]) == ("table", "top")
    assert floating == []


@pytest.mark.parametrize("name, scale", REAL_MESHES[:4])
def test_real_mesh_stacked_on_a_mesh_table(name, scale):
    import trimesh

    # the table of pybullet_data: its top is table.obj (a unit cube) scaled to 1.5 x 1 x 0.05
    top = real_mesh("table/table.obj", 1.0).mesh.copy()
    top.apply_scale([1.5, 1.0, 0.05])
    tab = node("table", [P.mesh(trimesh.Trimesh(top.vertices, top.faces))], movable=False)
    up = [s for s in tab.surfaces if s.frame[2, 2] > 0.99]
    assert len(up) == 1
    sc = Scene().add(tab, at(0, 0, 0.625), ROOT, "ground")
    obj = node("thing", [real_mesh(name, scale)])
    face = obj.resting_faces[0]
    sc.add(obj, sc.pose["table"] @ up[0].frame @ tf.planar(0.1, 0.1, 0.0) @ face.rest)
    parent, surface, _ = _infer(sc, keep={"table": (ROOT, "ground")})
    assert (parent["thing"], surface["thing"]) == ("table", up[0].name)


def _big_scene(n_tables=50):
    sc = Scene()
    for t in range(n_tables):
        tb, T = table(f"t{t}", x=1.5 * (t % 10), y=1.0 * (t // 10))
        sc.add(tb, T)
        x, y = 1.5 * (t % 10), 1.0 * (t // 10)
        sc.add(plate(f"p{t}a"), at(x + 0.2, y, 0.76))
        sc.add(plate(f"p{t}b"), at(x + 0.2, y, 0.78))
        sc.add(node(f"b{t}", [P.box([0.1, 0.1, 0.1])]), at(x - 0.3, y, 0.80))
    return sc


def test_two_hundred_objects_well_under_a_second():
    sc = _big_scene()
    assert len(sc.nodes) == 200
    _infer(sc)  # warm the cached geometry
    t0 = time.perf_counter()
    parent, surface, floating = _infer(sc)
    dt = time.perf_counter() - t0
    assert floating == []
    assert is_tree(parent)
    assert all(
        parent[f"p{t}b"] == f"p{t}a" and parent[f"p{t}a"] == f"t{t}" and parent[f"b{t}"] == f"t{t}" for t in range(50)
    )
    assert dt < 1.0, dt


@pytest.mark.parametrize("x, fast", [(0.1, True), (0.58, False)])
def test_the_overlap_of_a_footprint_the_region_holds_is_computed_only_when_asked(x, fast):
    # a cup well inside the table top: its overlap is its whole footprint, left for a tie to compute;
    # a cup over the edge: the exact intersection at once. Both equal footprint ∩ region.
    from cgplus.geometry.regions import convex_footprint
    from cgplus.graph.infer import _Candidate, _fit
    from cgplus.graph.resting import contact_points

    sc = cup_on_table()
    sc.pose["cup"] = at(x, 0.0, 0.80)
    surf = sc.nodes["table"].surface("top")
    F = sc.pose["table"] @ surf.frame
    c = _Candidate("table", surf, F, tf.inverse(F))
    f = _fit(sc.nodes["cup"], sc.pose["cup"], c, True)
    assert (f.footprint_of is not None) is fast
    T = c.inv @ sc.pose["cup"]
    exact = convex_footprint(contact_points(sc.nodes["cup"].primitives, T)[:, :2], 1e-3).intersection(
        surf.region.polygon
    )
    assert f.overlap.symmetric_difference(exact).area < 1e-12
    assert f.overlap.area > 0
