"""The contact graph's own conventions: read-only poses, the objects in the hand."""

from __future__ import annotations

import numpy as np
import pytest
from graph_scenes import at, node, plate, table

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT, ContactGraph, ObjectNode


def _stack() -> ContactGraph:
    t, Tt = table()
    box = node("box", [P.box((0.2, 0.2, 0.1))])
    nodes = {"table": t, "box": box, "plate": plate("plate")}
    parent = {"table": ROOT, "box": "table", "plate": "box"}
    surface = {"table": "ground", "box": "top", "plate": "0:+z"}
    pose = {"table": Tt, "box": at(z=0.80), "plate": at(z=0.86)}
    return ContactGraph(nodes, parent, surface, pose)


def _all_read_only(g: ContactGraph) -> bool:
    return all(not T.flags.writeable for T in g.pose.values())


def test_poses_are_read_only_from_construction_edits_and_assignment():
    g = _stack()
    assert _all_read_only(g)
    with pytest.raises(ValueError, match="read-only"):
        g.pose["box"][0, 3] = 1.0
    g.move_subtree("box", "table", "top", at(0.1, z=0.8))
    assert _all_read_only(g)
    g.pose["plate"] = at(0.1, z=0.86)
    g.pose.update({"box": at(0.1, z=0.8)})
    assert _all_read_only(g)


def test_a_view_is_copied_so_its_base_cannot_change_the_pose():
    g = _stack()
    base = np.stack([at(z=0.8), at(z=0.9)])
    g.pose["box"] = base[1]
    base[1, 0, 3] = 5.0  # the caller's array stays writable and the pose does not change
    assert g.pose["box"][0, 3] == 0.0 and not g.pose["box"].flags.writeable


def test_copies_share_the_pose_arrays_and_replace_them_independently():
    g = _stack()
    h = g.copy()
    assert all(h.pose[o] is g.pose[o] for o in g.nodes)
    h.pose["box"] = at(0.2, z=0.8)
    assert g.pose["box"][0, 3] == 0.0 and h.pose["box"][0, 3] == 0.2


def test_in_hand_is_the_held_objects_with_what_they_carry():
    g = _stack()
    assert g.in_hand() == set()
    g.detach("box")
    assert g.held() == ["box"] and g.in_hand() == {"box", "plate"}


def _random_forest(n: int, seed: int) -> ContactGraph:
    """Objects without geometry under random parents, masses from 1 mg to 1000 t, random poses and centres."""
    rng = np.random.default_rng(seed)
    nodes, parent, surface, pose = {}, {}, {}, {}
    for i in range(n):
        oid = f"o{i}"
        mass = float(10 ** rng.uniform(-6, 6))
        nodes[oid] = ObjectNode(oid, "thing", (), mass=mass, com=rng.normal(size=3) * 0.1)
        parent[oid] = ROOT if i == 0 or rng.random() < 0.1 else f"o{int(rng.integers(i))}"
        surface[oid] = "top"
        pose[oid] = tf.planar(*rng.uniform(-5, 5, 2), rng.uniform(-3, 3)) @ tf.translation([0, 0, rng.uniform(0, 2)])
    return ContactGraph(nodes, parent, surface, pose)


@pytest.mark.parametrize("seed", [0, 1])
def test_subtree_centres_of_mass_equal_the_sum_over_each_subtree(seed):
    g = _random_forest(300, seed)
    objs = [f"o{i}" for i in np.random.default_rng(seed).permutation(300)[:120]]
    got = g.subtree_coms(objs)
    assert list(got) == objs
    for o in objs:
        ids = g.subtree(o)
        m = np.array([g.nodes[i].mass for i in ids])
        c = np.array([tf.apply(g.pose[i], np.asarray(g.nodes[i].com)[None])[0] for i in ids])
        com, mass = got[o]
        np.testing.assert_allclose(mass, m.sum(), rtol=1e-12)
        # plain sums, no differences of running totals: a 1 mg leaf under 1000 t objects keeps its own centre
        np.testing.assert_allclose(com, (m[:, None] * c).sum(axis=0) / m.sum(), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(g.subtree_com(o)[0], com, rtol=1e-12, atol=1e-12)
