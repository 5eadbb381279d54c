"""Valid scenes: what load_scene builds, and the save/load round trip."""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from io_docs import SCENE

from cgplus.geometry import primitives as prim
from cgplus.geometry import transforms as tf
from cgplus.graph import ContactGraph, ObjectNode
from cgplus.graph.surfaces import support_surface
from cgplus.io import load_scene, save_scene, scene_to_doc
from cgplus.io.models import Pose
from cgplus.io.scene import DEFAULT_DENSITY, pose_doc

SPEC_EXAMPLE = {  # formats.md, "Scene file"
    "format": "cgplus-scene/1",
    "name": "wardrobe",
    "swap": ["table"],
    "objects": [
        {
            "id": "table",
            "class": "table",
            "movable": False,
            "pose": {"xyz": [0, 0, 0.375]},
            "geometry": [{"type": "box", "size": [1.2, 0.8, 0.75]}],
            "surfaces": [
                {
                    "name": "top",
                    "type": "support",
                    "z": 0.375,
                    "polygon": [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]],
                }
            ],
        },
        {
            "id": "cup",
            "class": "cup",
            "parent": "table",
            "surface": "top",
            "pose": {"xyz": [0.1, 0.0, 0.80]},
            "geometry": [{"type": "cylinder", "radius": 0.04, "height": 0.10}],
            "mass": 0.2,
        },
    ],
}


def assert_same_scene(a: ContactGraph, b: ContactGraph) -> None:
    """Same objects, tree, poses (to the 1e-9 of the file), statuses and node data."""
    assert list(a.nodes) == list(b.nodes)
    assert a.parent == b.parent
    assert a.surface == b.surface
    assert a.status == b.status
    assert a.swap == b.swap
    assert a.name == b.name
    for i in a.nodes:
        np.testing.assert_allclose(a.pose[i], b.pose[i], atol=1e-8)
        na, nb = a.nodes[i], b.nodes[i]
        assert (na.cls, na.movable, na.has_status) == (nb.cls, nb.movable, nb.has_status)
        assert na.mass == pytest.approx(nb.mass)
        np.testing.assert_allclose(na.com, nb.com, atol=1e-8)
        assert [s.name for s in na.surfaces] == [s.name for s in nb.surfaces]
        assert [p.kind for p in na.primitives] == [p.kind for p in nb.primitives]
        for pa, pb in zip(na.primitives, nb.primitives):
            np.testing.assert_allclose(pa.frame, pb.frame, atol=1e-8)
            assert pa.volume == pytest.approx(pb.volume)


@pytest.fixture
def kitchen(tmp_path) -> Path:
    f = tmp_path / "kitchen.json"
    f.write_text(json.dumps(SCENE))
    return f


def test_base_scene(kitchen):
    g = load_scene(kitchen)
    assert list(g.nodes) == ["cabinet", "table", "cup", "block", "ball", "lamp"]
    assert g.parent == {
        "cabinet": "scene",
        "table": "scene",
        "cup": "table",
        "block": "cabinet",
        "ball": "cabinet",
        "lamp": "table",
    }
    assert g.surface["block"] == "inside" and g.surface["cup"] == "0:+z"
    assert g.status == {"cabinet": "closed"}
    assert g.name == "kitchen"
    assert g.nodes["table"].cls == "table" and g.nodes["cup"].cls == "cup"
    assert not g.nodes["table"].movable and g.nodes["cup"].movable
    assert g.nodes["cabinet"].has_status and not g.nodes["table"].has_status
    assert g.swap == ("cabinet", "table")  # default: fixtures with a support surface


def test_rpy_and_quat_poses(kitchen):
    g = load_scene(kitchen)
    np.testing.assert_allclose(g.pose["table"], tf.from_rpy([0, 0, 0.375], [0, 0, 0.1]))
    rz = tf.from_rpy([0, 0, 0], [0, 0, np.pi / 4])
    np.testing.assert_allclose(g.pose["block"][:3, :3], rz[:3, :3], atol=1e-6)
    np.testing.assert_allclose(g.pose["cup"], tf.translation([0.1, 0, 0.8]))


def test_quaternion_is_normalised(scene_doc):
    scene_doc["objects"][2]["pose"] = {"quat": [0, 0, 2, 0]}  # half a turn about z, not unit
    g = load_scene(scene_doc)
    np.testing.assert_allclose(g.pose["cup"][:3, :3], np.diag([-1.0, -1.0, 1.0]), atol=1e-12)


def test_missing_pose_is_identity(scene_doc):
    del scene_doc["objects"][2]["pose"]
    scene_doc["objects"][3]["pose"] = {"rpy": [0, 0, 0]}
    g = load_scene(scene_doc)
    np.testing.assert_allclose(g.pose["cup"], np.eye(4))
    np.testing.assert_allclose(g.pose["block"], np.eye(4))


def test_default_mass_and_com():
    doc = {
        "format": "cgplus-scene/1",
        "objects": [
            {
                "id": "dumbbell",
                "parent": "scene",
                "surface": "ground",
                "geometry": [
                    {"type": "box", "size": [1, 1, 1]},
                    {"type": "box", "size": [1, 1, 1], "pose": {"xyz": [3, 0, 0]}},
                    {"type": "box", "size": [2, 1, 1], "pose": {"xyz": [0, 6, 0]}},
                ],
            },
            {
                "id": "cone",
                "parent": "scene",
                "surface": "ground",
                "geometry": [{"type": "cone", "radius": 1, "height": 1, "pose": {"xyz": [0, 0, 1]}}],
            },
            {
                "id": "ball",
                "parent": "scene",
                "surface": "ground",
                "geometry": [{"type": "sphere", "radius": 0.5}],
                "mass": 2.0,
                "com": [0.1, 0, 0],
            },
        ],
    }
    g = load_scene(doc)
    d = g.nodes["dumbbell"]
    assert d.mass == pytest.approx(DEFAULT_DENSITY * 4.0)
    np.testing.assert_allclose(d.com, [0.75, 3.0, 0.0])  # volume-weighted: (0 + 3 + 2*0) / 4, (2*6) / 4
    c = g.nodes["cone"]
    assert c.mass == pytest.approx(DEFAULT_DENSITY * np.pi / 3)
    np.testing.assert_allclose(c.com, [0, 0, 0.75])  # a cone's centroid is a quarter up from its base
    assert g.nodes["ball"].mass == 2.0
    np.testing.assert_allclose(g.nodes["ball"].com, [0.1, 0, 0])


def test_auto_and_explicit_surfaces(kitchen):
    g = load_scene(kitchen)
    table = g.nodes["table"]
    assert [s.name for s in table.surfaces] == ["0:+x", "0:-x", "0:+y", "0:-y", "0:+z", "0:-z"]
    np.testing.assert_allclose(table.surface("0:+z").frame[:3, 3], [0, 0, 0.375])
    lamp = g.nodes["lamp"]
    assert [s.name for s in lamp.surfaces] == ["0:+z", "0:-z"]  # a cone supports nothing
    assert [s.name for s in g.nodes["ball"].surfaces] == []
    cab = g.nodes["cabinet"]
    assert [(s.name, s.type) for s in cab.surfaces] == [("top", "support"), ("inside", "contain")]
    np.testing.assert_allclose(cab.surface("inside").box, [[-0.28, -0.18, -0.38], [0.28, 0.18, 0.38]])
    np.testing.assert_allclose(cab.surface("top").frame[:3, 3], [0, 0, 0.4])


def test_empty_surfaces_list(scene_doc):
    scene_doc["objects"][1]["surfaces"] = []
    for o in scene_doc["objects"]:
        if o.get("parent") == "table":
            o["parent"], o["surface"] = "scene", "ground"
    g = load_scene(scene_doc)
    assert g.nodes["table"].surfaces == ()
    assert g.swap == ("cabinet",)


def test_swap_and_status(scene_doc):
    scene_doc["swap"] = ["cabinet", "cup"]
    scene_doc["objects"][0]["status"] = "opened"
    g = load_scene(scene_doc)
    assert g.swap == ("cabinet", "cup")
    assert g.status == {"cabinet": "opened"}
    doc = scene_to_doc(g)
    assert doc["swap"] == ["cabinet", "cup"]
    assert doc["objects"][0]["status"] == "opened"


def test_spec_example_with_explicit_parent():
    doc = copy.deepcopy(SPEC_EXAMPLE)
    doc["objects"][0]["parent"] = "scene"  # no surface: a parent of scene rests on ground
    g = load_scene(doc)
    assert g.parent == {"table": "scene", "cup": "table"}
    assert g.surface == {"table": "ground", "cup": "top"}
    assert g.nodes["table"].mass == pytest.approx(DEFAULT_DENSITY * 1.2 * 0.8 * 0.75)
    assert g.nodes["cup"].mass == 0.2
    assert g.swap == ("table",)
    assert "swap" not in scene_to_doc(g)  # the default, so not written


def test_spec_example_inferred():
    g = load_scene(copy.deepcopy(SPEC_EXAMPLE))
    assert g.parent == {"table": "scene", "cup": "table"}
    assert g.surface == {"table": "ground", "cup": "top"}


def test_round_trip(kitchen, tmp_path):
    g = load_scene(kitchen)
    out = tmp_path / "out" / "kitchen.json"
    out.parent.mkdir()
    save_scene(g, out)
    g2 = load_scene(out)
    assert_same_scene(g, g2)
    assert scene_to_doc(g2) == scene_to_doc(g)  # writing is a fixed point
    doc = json.loads(out.read_text())
    for o in doc["objects"]:  # a complete scene: every object placed, poses as xyz + quat
        assert {"id", "class", "movable", "parent", "surface", "pose", "geometry", "surfaces"} <= set(o)
        assert set(o["pose"]) == {"xyz", "quat"}
    lamp = doc["objects"][5]
    assert lamp["com"] == [0.0, 0.0, 0.02] and "mass" not in lamp
    assert lamp["description"] == "a lamp on a plate"
    assert set(lamp["geometry"][1]["pose"]) == {"xyz", "quat"}
    assert doc["objects"][1]["surfaces"] == "auto"
    assert doc["objects"][2]["mass"] == 0.2 and "com" not in doc["objects"][2]
    assert "status" not in doc["objects"][2] and doc["objects"][0]["status"] == "closed"


def test_round_trip_after_an_edit(kitchen, tmp_path):
    g = load_scene(kitchen)
    T = tf.from_rpy([0.9, 0.05, 0.07], [0, 0, 0.3])
    g.move_subtree("cup", "cabinet", "inside", T)
    g.set_status("cabinet", "opened")
    save_scene(g, tmp_path / "edited.json")
    g2 = load_scene(tmp_path / "edited.json")
    assert g2.parent["cup"] == "cabinet" and g2.surface["cup"] == "inside"
    assert g2.status == {"cabinet": "opened"}
    np.testing.assert_allclose(g2.pose["cup"], T, atol=1e-8)


def test_yaml_scene(tmp_path, kitchen):
    f = tmp_path / "kitchen.yaml"
    f.write_text(yaml.safe_dump(SCENE))
    assert_same_scene(load_scene(f), load_scene(kitchen))
    save_scene(load_scene(f), tmp_path / "again.yml")
    assert_same_scene(load_scene(tmp_path / "again.yml"), load_scene(kitchen))


def _mesh_scene(path: str, **extra) -> dict:
    return {
        "format": "cgplus-scene/1",
        "objects": [
            {
                "id": "table",
                "movable": False,
                "parent": "scene",
                "surface": "ground",
                "pose": {"xyz": [0, 0, 0.5]},
                "geometry": [{"type": "box", "size": [1, 1, 1]}],
            },
            {
                "id": "thing",
                "parent": "table",
                "surface": "0:+z",
                "pose": {"xyz": [0, 0, 1.05]},
                "geometry": [{"type": "mesh", "path": path, **extra}],
            },
        ],
    }


def test_mesh_by_relative_path(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "scenes").mkdir()
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(tmp_path / "meshes" / "box.obj")
    f = tmp_path / "scenes" / "s.json"
    f.write_text(json.dumps(_mesh_scene("../meshes/box.obj", scale=[1, 2, 1])))
    g = load_scene(f)
    p = g.nodes["thing"].primitives[0]
    assert p.kind == "mesh"
    assert p.volume == pytest.approx(0.1 * 0.2 * 0.1)
    np.testing.assert_allclose(p.mesh.extents, [0.1, 0.2, 0.1])
    assert p.source["path"] == "../meshes/box.obj"
    assert Path(p.source["file"]) == (tmp_path / "meshes" / "box.obj").resolve()
    assert g.nodes["thing"].mass == pytest.approx(DEFAULT_DENSITY * 0.002)
    assert sorted(s.name for s in g.nodes["thing"].surfaces) == [f"0:f{i}" for i in range(6)]

    save_scene(g, tmp_path / "scenes" / "same_dir.json")  # the path is kept as written
    assert json.loads((tmp_path / "scenes" / "same_dir.json").read_text())["objects"][1]["geometry"][0] == {
        "type": "mesh",
        "path": "../meshes/box.obj",
        "scale": [1.0, 2.0, 1.0],
    }
    save_scene(g, tmp_path / "moved.json")  # relative to the new file
    assert json.loads((tmp_path / "moved.json").read_text())["objects"][1]["geometry"][0]["path"] == "meshes/box.obj"
    assert_same_scene(load_scene(tmp_path / "moved.json"), g)
    # an in-memory document has absolute paths, so it loads from anywhere
    doc = scene_to_doc(g)
    assert os.path.isabs(doc["objects"][1]["geometry"][0]["path"])
    assert_same_scene(load_scene(doc), g)


def test_one_mesh_file_scaled_per_use(tmp_path):
    trimesh.creation.icosphere(radius=0.05).export(tmp_path / "ball.stl")
    doc = _mesh_scene("ball.stl", scale=2)
    doc["objects"].append(
        {
            "id": "other",
            "parent": "table",
            "surface": "0:+z",
            "pose": {"xyz": [0.3, 0, 1.1]},
            "geometry": [{"type": "mesh", "path": "ball.stl"}],
        }
    )
    g = load_scene(doc, base_dir=tmp_path)
    big, small = g.nodes["thing"].primitives[0], g.nodes["other"].primitives[0]
    assert big.volume == pytest.approx(8 * small.volume)


def test_pybullet_duck(tmp_path):
    pybullet_data = pytest.importorskip("pybullet_data")
    duck = Path(pybullet_data.getDataPath()) / "duck.obj"
    if not duck.is_file():
        pytest.skip("pybullet_data has no duck.obj")
    f = tmp_path / "duck_scene.json"
    f.write_text(json.dumps(_mesh_scene(os.path.relpath(duck, tmp_path), scale=0.05)))
    g = load_scene(f)
    p = g.nodes["thing"].primitives[0]
    np.testing.assert_allclose(p.mesh.extents, trimesh.load(duck, force="mesh").extents * 0.05)
    assert g.nodes["thing"].mass > 0
    assert all(s.name.startswith("0:f") for s in g.nodes["thing"].surfaces)
    (tmp_path / "sub").mkdir()
    save_scene(g, tmp_path / "sub" / "x.json")
    assert_same_scene(load_scene(tmp_path / "sub" / "x.json"), g)


def test_graph_built_in_code_writes_its_mass_properties(tmp_path):
    frame = tf.from_rpy([0, 0, 0.1], [0, 0, np.pi / 2])
    top = support_surface("top", 0.15, [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    node = ObjectNode(
        "crate",
        "crate",
        (prim.box([0.2, 0.2, 0.3], frame), prim.sphere(0.01)),
        movable=True,
        mass=3.0,
        com=np.array([0, 0, 0.1]),
        surfaces=(top,),
    )
    g = ContactGraph({"crate": node}, {"crate": "scene"}, {"crate": "ground"}, {"crate": tf.translation([1, 2, 0.15])})
    f = tmp_path / "code.json"
    save_scene(g, f)
    doc = json.loads(f.read_text())["objects"][0]
    assert doc["mass"] == 3.0 and doc["com"] == [0.0, 0.0, 0.1]
    assert doc["surfaces"][0]["name"] == "top" and doc["surfaces"][0]["type"] == "support"
    assert "pose" not in doc["geometry"][1]
    assert_same_scene(load_scene(f), g)


def test_held_object_is_not_a_scene(kitchen):
    g = load_scene(kitchen)
    g.detach("cup")
    with pytest.raises(ValueError, match="held"):
        scene_to_doc(g)


quats = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 1e-3)
points = st.lists(st.floats(-10, 10), min_size=3, max_size=3)


@settings(max_examples=60, deadline=None)
@given(xyz=points, quat=quats)
def test_pose_doc_round_trip(xyz, quat):
    T = Pose(xyz=xyz, quat=quat).matrix()
    doc = pose_doc(T)
    np.testing.assert_allclose(Pose(**doc).matrix(), T, atol=1e-8)
    assert doc["quat"][3] >= 0


@settings(max_examples=30, deadline=None)
@given(rpy=st.lists(st.floats(-3.1, 3.1), min_size=3, max_size=3))
def test_rpy_equals_its_quaternion(rpy):
    T = Pose(rpy=rpy).matrix()
    np.testing.assert_allclose(Pose(**pose_doc(T)).matrix(), T, atol=1e-8)


def test_inferred_parents_and_surfaces(scene_doc):
    cup = scene_doc["objects"][2]
    del cup["parent"], cup["surface"]
    del scene_doc["objects"][4]["surface"]  # the ball's parent is given, its surface is not
    g = load_scene(scene_doc)
    assert (g.parent["cup"], g.surface["cup"]) == ("table", "0:+z")
    assert (g.parent["ball"], g.surface["ball"]) == ("cabinet", "top")
    # every object is placed in the written scene
    doc = scene_to_doc(g)
    assert doc["objects"][2]["parent"] == "table" and doc["objects"][2]["surface"] == "0:+z"


def test_inference_falls_back_to_the_ground():
    doc = {
        "format": "cgplus-scene/1",
        "objects": [
            {"id": "box", "pose": {"xyz": [0, 0, 0.05]}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}]}
        ],
    }
    g = load_scene(doc)
    assert (g.parent["box"], g.surface["box"]) == ("scene", "ground")
