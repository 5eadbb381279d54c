"""Proximal relations E: the AABB broad phase agrees with brute force; signed distances and collisions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from graph_scenes import REAL_MESHES, Scene, at, node, real_mesh
from scipy.spatial.transform import Rotation

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.geometry.collision import DistanceQuery
from cgplus.graph import ROOT, ContactGraph, proximal
from cgplus.graph.proximal import (
    candidates_near,
    collisions,
    min_signed_distance,
    overlapping_pairs,
    penetrating_pairs,
    proximal_pairs,
)
from cgplus.tolerances import TOL
from cgplus.utils import rng


def _random_shape(r) -> list:
    kind = r.integers(4)
    if kind == 0:
        return [P.box(r.uniform(0.05, 0.3, 3))]
    if kind == 1:
        return [P.cylinder(r.uniform(0.02, 0.15), r.uniform(0.02, 0.3))]
    if kind == 2:
        return [P.sphere(r.uniform(0.02, 0.15))]
    # two primitives, the second offset
    return [P.box(r.uniform(0.05, 0.2, 3)), P.cone(0.05, 0.1, tf.translation(r.uniform(-0.1, 0.1, 3)))]


def random_scene(n: int, seed: int, side: float = 1.5) -> ContactGraph:
    r = rng(seed)
    sc = Scene()
    for k in range(n):
        T = tf.make(Rotation.random(random_state=int(r.integers(1 << 30))).as_matrix(), r.uniform(0, side, 3))
        sc.add(node(f"o{k}", _random_shape(r)), T, ROOT, "ground")
    return sc.graph()


def _brute_pairs(g: ContactGraph, margin: float) -> list[tuple[str, str]]:
    boxes = {o: g.world_aabb(o) for o in g.nodes}
    out = []
    for a, b in itertools.combinations(list(g.nodes), 2):
        A, B = boxes[a], boxes[b]
        if np.all(A[0] <= B[1] + margin) and np.all(B[0] <= A[1] + margin):
            out.append((a, b))
    return out


@pytest.mark.parametrize("n, seed, margin", [(2, 0, 0.0), (30, 1, 0.0), (60, 2, 0.05), (120, 3, 0.0), (120, 4, 0.1)])
def test_pairs_agree_with_brute_force(n, seed, margin):
    g = random_scene(n, seed)
    expect = _brute_pairs(g, margin)
    assert proximal_pairs(g, margin) == expect
    assert g.spatial_index().object_pairs(margin) == expect


@pytest.mark.parametrize("seed, margin", [(5, 0.0), (6, 0.05)])
def test_sort_and_sweep_agrees_with_all_pairs(monkeypatch, seed, margin):
    g = random_scene(80, seed)
    expect = proximal_pairs(g, margin)
    monkeypatch.setattr(proximal, "_SWEEP_ABOVE", 0)
    assert proximal_pairs(g, margin) == expect


def test_pairs_among_some_objects_and_without_supporting_pairs():
    sc = Scene()
    sc.add(node("table", [P.box([1.0, 1.0, 0.1])], movable=False), at(0, 0, 0.05), ROOT, "ground")
    sc.add(node("a", [P.box([0.1, 0.1, 0.1])]), at(0.0, 0, 0.15), "table", "0:+z")
    sc.add(node("b", [P.box([0.1, 0.1, 0.1])]), at(0.1, 0, 0.15), "table", "0:+z")
    sc.add(node("far", [P.box([0.1, 0.1, 0.1])]), at(3.0, 0, 0.05), ROOT, "ground")
    g = sc.graph()
    assert proximal_pairs(g) == [("table", "a"), ("table", "b"), ("a", "b")]
    assert proximal_pairs(g, supporting=False) == [("a", "b")]
    assert proximal_pairs(g, objects=["b", "a", "far"]) == [("a", "b")]


def test_candidates_near_and_index_queries():
    g = random_scene(50, 7)
    idx = g.spatial_index()
    r = rng(8)
    ids = list(g.nodes)
    for _ in range(20):
        c = r.uniform(0, 1.5, 3)
        box = np.vstack([c - 0.1, c + 0.1])
        brute = [
            o
            for o in ids
            if np.all(g.world_aabb(o)[0] <= box[1] + 0.02) and np.all(g.world_aabb(o)[1] >= box[0] - 0.02)
        ]
        assert candidates_near(g, ids, box, 0.02) == brute
        assert idx.objects_near(box, 0.02) == brute
        assert idx.objects_near(box, 0.02, exclude=brute[:1]) == brute[1:]


def test_index_follows_pose_writes_of_the_graph_and_its_copies():
    g = random_scene(20, 9)
    idx = g.spatial_index()
    far = np.array([[9.9] * 3, [10.1] * 3])
    h = g.copy()
    h.pose["o3"] = tf.translation([10.0, 10.0, 10.0])
    assert h.spatial_index() is idx  # shared, brought in step with h
    np.testing.assert_allclose(idx.object_box("o3"), h.world_aabb("o3"))
    assert idx.objects_near(far) == ["o3"]
    assert g.spatial_index().objects_near(far) == []  # back in step with g, which did not move o3
    np.testing.assert_allclose(idx.object_box("o3"), g.world_aabb("o3"))
    k = h.copy()  # a copy of h sees h's pose
    assert k.spatial_index().objects_near(far) == ["o3"]
    h.move_subtree("o3", ROOT, "ground", tf.translation([20.0, 0, 0]))
    assert h.spatial_index().objects_near(far) == [] and k.spatial_index().objects_near(far) == ["o3"]


def test_pose_arrays_are_read_only():
    g = random_scene(3, 1)
    with pytest.raises(ValueError):
        g.pose["o0"][0, 3] = 1.0
    g.move_subtree("o0", ROOT, "ground", tf.translation([1.0, 2.0, 3.0]))
    assert "o0" in g.pose.dirty  # the broad phase will recompute it
    g.spatial_index()
    assert not g.pose.dirty


@pytest.mark.parametrize("seed, margin", [(0, 0.0), (1, -0.001), (2, 0.03)])
def test_sweep_agrees_with_all_pairs_in_chunks(monkeypatch, seed, margin):
    r = rng(seed)
    c = r.uniform(0, 3, (900, 3))
    boxes = np.stack([c - r.uniform(0.01, 0.2, (900, 3)), c + r.uniform(0.01, 0.2, (900, 3))], axis=1)
    lo, hi = boxes[:, 0], boxes[:, 1]
    m = np.all((lo[:, None] <= hi[None] + margin) & (hi[:, None] >= lo[None] - margin), axis=2)
    expect = np.nonzero(np.triu(m, 1))
    monkeypatch.setattr(proximal, "_PAIR_CHUNK", 97)  # many chunks, some split inside one box's range
    got = overlapping_pairs(boxes, margin)
    assert np.array_equal(got[0], expect[0]) and np.array_equal(got[1], expect[1])


def test_penetrating_pairs_few_and_many_focus_agree(monkeypatch):
    g = random_scene(60, 13)
    ids = list(g.nodes)
    everything = penetrating_pairs(g, ids)
    monkeypatch.setattr(proximal, "_FEW_FOCUS", 10**9)
    assert penetrating_pairs(g, ids) == everything
    assert penetrating_pairs(g, ids, exclude=ids[:30]) == [p for p in everything if not {*p[:2]} & {*ids[:30]}]


def _two_boxes(dx: float, dy: float = 0.0, yaw: float = 0.0) -> ContactGraph:
    sc = Scene()
    sc.add(node("a", [P.box([0.2, 0.2, 0.2])]), at(0, 0, 0.1), ROOT, "ground")
    sc.add(node("b", [P.box([0.2, 0.2, 0.2])]), at(dx, dy, 0.1, yaw), ROOT, "ground")
    return sc.graph()


@pytest.mark.parametrize("dx, expect", [(0.5, 0.3), (0.25, 0.05), (0.2, 0.0), (0.19, -0.01), (0.1, -0.1)])
def test_min_signed_distance_boxes(dx, expect):
    g = _two_boxes(dx)
    assert min_signed_distance(g, "a", "b") == pytest.approx(expect, abs=1e-6)
    assert min_signed_distance(g, "b", "a", DistanceQuery()) == pytest.approx(expect, abs=1e-6)


def test_min_signed_distance_takes_the_nearest_primitive_pair():
    sc = Scene()
    prims = [P.box([0.1, 0.1, 0.1]), P.box([0.1, 0.1, 0.1], tf.translation([1.0, 0, 0]))]
    sc.add(node("dumbbell", prims), at(0, 0, 0.05), ROOT, "ground")
    sc.add(node("ball", [P.sphere(0.05)]), at(1.2, 0, 0.05), ROOT, "ground")
    g = sc.graph()
    assert min_signed_distance(g, "dumbbell", "ball") == pytest.approx(0.1, abs=1e-6)


@pytest.mark.parametrize("dx, hit", [(0.5, False), (0.2, False), (0.1995, False), (0.198, True), (0.1, True)])
def test_collisions_threshold(dx, hit):
    g = _two_boxes(dx)
    got = collisions(g, ["a"])
    assert bool(got) == hit
    if hit:
        ((a, b, d),) = got
        assert (a, b) == ("a", "b") and d == pytest.approx(dx - 0.2, abs=1e-6) and d < -TOL.penetration


@pytest.mark.parametrize("seed", [10, 11, 12])
def test_collisions_agree_with_brute_force(seed):
    g = random_scene(40, seed)
    q = DistanceQuery()
    ids = list(g.nodes)
    brute = {(a, b) for a, b in itertools.combinations(ids, 2) if min_signed_distance(g, a, b, q) < -TOL.penetration}
    got = collisions(g, ids, query=q)
    assert {(a, b) if ids.index(a) < ids.index(b) else (b, a) for a, b, _ in got} == brute
    assert len(got) == len(brute)  # each pair once
    one = collisions(g, ["o0"])
    assert {b for _, b, _ in one} == {b if a == "o0" else a for a, b in brute if "o0" in (a, b)}
    few = collisions(g, ["o0"], against=ids[20:])
    assert all(b in ids[20:] for _, b, _ in few)


@pytest.mark.parametrize("i, j", [(0, 1), (2, 3), (4, 5), (0, 6)])
def test_real_meshes_signed_distance_matches_coal_collision(i, j):
    import coal

    (na, sa), (nb, sb) = REAL_MESHES[i], REAL_MESHES[j]
    pa, pb = real_mesh(na, sa), real_mesh(nb, sb)
    q = DistanceQuery()
    ca, cb = pa.hull.centroid, pb.hull.centroid
    reach = float(np.linalg.norm(pa.hull.extents) + np.linalg.norm(pb.hull.extents))
    r = rng(i * 10 + j)
    for t in np.linspace(0.0, 1.0, 12):
        Rb = Rotation.random(random_state=int(r.integers(1 << 30))).as_matrix()
        Ta = tf.translation(-ca)
        Tb = tf.make(Rb, -Rb @ cb + [t * reach, 0.0, 0.0])
        sd = q(pa, Ta, pb, Tb)
        req, res = coal.CollisionRequest(), coal.CollisionResult()
        hit = (
            coal.collide(
                pa.collision_geometry,
                coal.Transform3s(Ta[:3, :3], Ta[:3, 3]),
                pb.collision_geometry,
                coal.Transform3s(Tb[:3, :3], Tb[:3, 3]),
                req,
                res,
            )
            > 0
        )
        if abs(sd) > 1e-6:
            assert (sd < 0) == hit, (t, sd, hit)
    # far apart: positive, near the gap between the hulls' boxes along x at least
    assert q(pa, tf.translation(-ca), pb, tf.translation(-cb + [reach, 0, 0])) > 0
    assert q(pa, tf.translation(-ca), pb, tf.translation(-cb)) < 0


def _grid_of_objects(r, n: int) -> np.ndarray:
    """Boxes laid out like a table's objects (a jittered grid, some cells empty), a table and a few large ones."""
    side = int(np.ceil(np.sqrt(2 * n)))
    cells = r.choice(side * side, size=n, replace=False)
    c = np.stack([cells // side, cells % side, np.zeros(n)], axis=1) * [0.14, 0.14, 0.0] + r.uniform(
        -0.01, 0.01, (n, 3)
    )
    half = r.uniform(0.02, 0.075, (n, 3))
    boxes = np.stack([c - half, c + half], axis=1)
    table = np.array([[[-0.1, -0.1, -0.8], [side * 0.14, side * 0.14, -0.05]]])
    large = np.array([[[0.5, 0.5, 0.0], [2.0, 1.0, 1.0]], [[1.0, 0.0, -0.2], [1.3, 3.0, 0.3]]])
    return np.concatenate([table, boxes, large])


@pytest.mark.parametrize("seed, margin", [(0, 0.0), (1, -0.001), (2, 0.03), (3, 0.2)])
def test_grid_agrees_with_all_pairs(seed, margin):
    r = rng(seed)
    boxes = _grid_of_objects(r, 700)
    c = r.uniform(0, 3, (200, 3))  # and some boxes anywhere
    boxes = np.concatenate([boxes, np.stack([c - 0.05, c + r.uniform(0.0, 0.2, (200, 3))], axis=1)])
    lo, hi = boxes[:, 0], boxes[:, 1]
    m = np.all((lo[:, None] <= hi[None] + margin) & (hi[:, None] >= lo[None] - margin), axis=2)
    expect = np.nonzero(np.triu(m, 1))
    got = proximal._grid_pairs(boxes, margin)
    assert got is not None and len(expect[0]) > 300
    assert np.array_equal(got[0], expect[0]) and np.array_equal(got[1], expect[1])


def test_grid_declines_many_large_boxes():
    r = rng(4)
    c = r.uniform(0, 3, (300, 3))
    sizes = np.where(np.arange(300)[:, None] < 200, 0.01, 1.0)
    boxes = np.stack([c - sizes, c + sizes], axis=1)
    assert proximal._grid_pairs(boxes, 0.0) is None  # 100 boxes larger than a cell: the sweep does it
