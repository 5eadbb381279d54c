"""Articulated containers in the contact graph (motion.md): configurations, moving geometry, cheap edits."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.examples.articulated import door_scene, drawer_scene
from cgplus.graph import articulation as art
from cgplus.io import load_scene
from cgplus.io.scene import scene_to_doc


def test_joint_transform_revolute_and_prismatic():
    g = load_scene(door_scene())
    j = g.nodes["cabinet"].joint
    assert j.type is art.JointType.REVOLUTE and j.part == (5,)
    T = art.joint_transform(j, j.opened)
    # the hinge point is fixed, the door's far edge swings out to +x
    assert np.allclose(T @ [0.22, -0.2, 0.0, 1.0], [0.22, -0.2, 0.0, 1.0])
    far = T @ [0.22, 0.2, 0.0, 1.0]
    assert far[0] == pytest.approx(0.62, abs=1e-3) and far[1] == pytest.approx(-0.2, abs=1e-3)
    d = load_scene(drawer_scene()).nodes["drawer"].joint
    assert np.allclose(art.joint_transform(d, 0.2)[:3, 3], [0.2, 0, 0])
    assert np.allclose(art.joint_transform(d, 0.0), np.eye(4))


def test_door_opens_its_part_only_and_copies_stay_independent():
    g = load_scene(door_scene())
    closed_box = g.world_aabb("cabinet").copy()
    h = g.copy()
    h.set_status("cabinet", "opened")
    assert g.q["cabinet"] == 0.0 and h.q["cabinet"] == pytest.approx(-1.57)
    assert np.allclose(g.world_aabb("cabinet"), closed_box)
    assert h.world_aabb("cabinet")[1, 0] > 0.6  # the door sticks out along +x
    assert np.allclose(h.pose["cabinet"], g.pose["cabinet"])  # a door leaves the object frame where it is
    assert h.nodes is g.nodes  # no geometry copied
    assert np.allclose(art.handle_world(h, "cabinet"), [0.22 + 0.35, -0.2 - 0.01, 0.6], atol=2e-3)
    assert np.allclose(art.handle_world(g, "cabinet"), [0.23, 0.15, 0.6])
    # the vectorised AABB table follows the configuration
    owners, slices, boxes, _ = h.primitive_aabbs()
    door = boxes[slices["cabinet"].start + 5]
    assert door[1, 0] > 0.6
    h.set_status("cabinet", "closed")
    owners, slices, boxes, _ = h.primitive_aabbs()
    assert boxes[slices["cabinet"].start + 5][1, 0] < 0.23


def test_drawer_carries_its_load_and_file_keeps_closed_poses():
    g = load_scene(drawer_scene(status="opened"))
    assert g.parent["cup"] == "drawer"  # inferred in the (closed) file configuration
    assert g.pose["drawer"][0, 3] == pytest.approx(0.31)
    assert g.pose["cup"][0, 3] == pytest.approx(0.3)
    assert np.allclose(art.closed_pose(g, "drawer")[:3, 3], [0.01, 0, 0.42])
    doc = scene_to_doc(g)
    by_id = {o["id"]: o for o in doc["objects"]}
    assert by_id["drawer"]["pose"]["xyz"] == [0.01, 0.0, 0.42] and by_id["drawer"]["status"] == "opened"
    assert by_id["cup"]["pose"]["xyz"] == [0.0, 0.0, 0.48]
    assert by_id["drawer"]["joint"]["part"] == "all"
    again = load_scene(doc)
    assert np.allclose(again.pose["cup"], g.pose["cup"])
    g.set_status("drawer", "closed")
    assert g.pose["cup"][0, 3] == pytest.approx(0.0)


def test_sweep_frames_span_the_motion():
    g = load_scene(door_scene())
    frames = art.swept_frames(g, "cabinet", "open")
    assert len(frames) == art.SWEEP_STEPS + 2
    assert [f for f, _ in frames][:2] == [0.0, 0.1]
    assert art.sweep_values(g, "cabinet", "close")[0] == pytest.approx(-1.57 * 0.9)


def _without_parents(doc):
    for o in doc["objects"]:
        o.pop("parent", None)
        o.pop("surface", None)
    return doc


def test_inference_puts_an_opened_drawers_load_in_the_drawer():
    g = load_scene(_without_parents(drawer_scene(status="opened")))
    assert g.parent["drawer"] == "carcass" and g.parent["cup"] == "drawer"
    assert g.nodes["drawer"].joint is not None and g.status["drawer"] == "opened"


def test_an_object_written_where_it_stands_in_the_opened_drawer_joins_it():
    doc = _without_parents(drawer_scene(status="opened"))
    doc["objects"].append(
        {
            "id": "mug",
            "pose": {"xyz": [0.3, 0.1, 0.48]},
            "geometry": [{"type": "cylinder", "radius": 0.03, "height": 0.1}],
        }
    )
    g = load_scene(doc)
    assert g.parent["mug"] == "drawer"
    assert np.allclose(g.pose["mug"][:3, 3], [0.3, 0.1, 0.48])  # where it was written, in the world
    assert np.allclose(art.closed_pose(g, "drawer")[:3, 3], [0.01, 0.0, 0.42])
    assert scene_to_doc(g)["objects"][-1]["pose"]["xyz"] == [0.0, 0.1, 0.48]  # the file is closed
