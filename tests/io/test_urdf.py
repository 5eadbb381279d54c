"""URDF import: pybullet_data's URDFs and a generated cabinet with a door and a drawer."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from cgplus.errors import InputError
from cgplus.examples.cabinet_urdf import CARCASS, DRAWER, cabinet_urdf
from cgplus.io import load_goal, load_scene
from cgplus.io.urdf import import_urdf, urdf_scene
from cgplus.rules import check_plan, check_scene

pybullet_data = pytest.importorskip("pybullet_data")
pytest.importorskip("yourdfpy")
DATA = Path(pybullet_data.getDataPath())

SHIPPED = [
    "table/table.urdf",
    "tray/traybox.urdf",
    "objects/mug.urdf",
    "lego/lego.urdf",
    "cube_small.urdf",
    "duck_vhacd.urdf",
    "jenga/jenga.urdf",
    "r2d2.urdf",
    "kuka_iiwa/model.urdf",
    "franka_panda/panda.urdf",
    *[f"random_urdfs/{k:03d}/{k:03d}.urdf" for k in range(0, 1000, 83)],
]


def _load(res, out_dir):
    return load_scene(copy.deepcopy(res.doc), base_dir=out_dir)


@pytest.mark.parametrize("name", SHIPPED)
def test_pybullet_data_urdfs_import_as_valid_scenes(name, tmp_path):
    res = urdf_scene(DATA / name, out_dir=tmp_path)
    g = _load(res, tmp_path)
    assert check_scene(g) == [], res.notes
    assert set(g.nodes) == {o["id"] for o in res.doc["objects"]}
    for o in res.doc["objects"]:  # the asset's own meshes where they are; parts decomposed from them beside the scene
        for p in (p["path"] for p in o["geometry"] if p["type"] == "mesh"):
            assert Path(p).is_absolute() or (p.startswith("parts/") and (tmp_path / p).is_file()), p


def test_table_is_a_fixture_with_its_collision_box_where_the_urdf_puts_it(tmp_path):
    (table,) = import_urdf(DATA / "table/table.urdf").doc["objects"]
    assert (table["id"], table["movable"], table["surfaces"]) == ("baseLink", False, "auto")  # mass 0: static
    assert table["geometry"] == [
        {"type": "box", "size": [1.5, 1.0, 0.05], "pose": {"xyz": [0.0, 0.0, 0.6], "quat": [0.0, 0.0, 0.0, 1.0]}}
    ]


def test_tray_keeps_its_tilted_walls(tmp_path):
    (tray,) = import_urdf(DATA / "tray/traybox.urdf").doc["objects"]
    assert [p["type"] for p in tray["geometry"]] == ["box"] * 5
    q = np.array(tray["geometry"][1]["pose"]["quat"])
    assert np.degrees(2 * np.arccos(abs(q[3]))) == pytest.approx(np.degrees(0.575469961), abs=1e-6)


def test_random_object_is_a_movable_mesh_with_its_scale_on_the_ground(tmp_path):
    res = urdf_scene(DATA / "random_urdfs/000/000.urdf", out_dir=tmp_path)
    (o,) = res.doc["objects"]
    assert o["movable"] and o["mass"] == 0.1
    # the file's five connected pieces, each its own convex part (scaled) in the cache
    assert len(o["geometry"]) == 5 and all(p["type"] == "mesh" and "scale" not in p for p in o["geometry"])
    g = _load(res, tmp_path)
    assert g.world_aabb("random_obj_000")[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert any("resting face" in n for n in res.notes)


def test_arm_links_that_overlap_are_one_fixture_and_frozen_joints_are_noted():
    res = import_urdf(DATA / "kuka_iiwa/model.urdf")
    assert [o["id"] for o in res.doc["objects"]] == ["lbr_iiwa_link_0"]
    assert sum("frozen" in n for n in res.notes) == 7


def test_links_joined_by_fixed_joints_are_one_object(tmp_path):
    urdf = tmp_path / "desk.urdf"
    urdf.write_text(
        """<robot name="desk">
  <link name="top"><collision><origin xyz="0 0 0.74"/><geometry><box size="1 0.6 0.02"/></geometry></collision></link>
  <link name="leg 1"><collision><origin xyz="0 0 0.365"/><geometry><cylinder radius="0.02" length="0.73"/></geometry></collision></link>
  <link name="world"/>
  <joint name="w" type="fixed"><parent link="world"/><child link="top"/></joint>
  <joint name="a" type="fixed"><parent link="top"/><child link="leg 1"/><origin xyz="0.4 0.2 0"/></joint>
</robot>""",
        encoding="utf-8",
    )
    res = urdf_scene(urdf, out_dir=tmp_path)
    (desk,) = res.doc["objects"]
    assert desk["id"] == "top" and not desk["movable"]
    assert desk["pose"]["xyz"] == [0.0, 0.0, 0.0]  # its lowest point, the leg's foot, is on the ground
    assert desk["geometry"][1] == {
        "type": "cylinder",
        "radius": 0.02,
        "height": 0.73,
        "pose": {"xyz": [0.4, 0.2, 0.365], "quat": [0.0, 0.0, 0.0, 1.0]},
    }
    assert check_scene(_load(res, tmp_path)) == []


def test_floating_joint_children_are_movable_objects(tmp_path):
    box = DATA / "cube_small.urdf"
    urdf = tmp_path / "scene.urdf"
    urdf.write_text(
        f"""<robot name="s">
  <link name="world"/>
  <link name="table"><collision><origin xyz="0 0 0.35"/><geometry><box size="1 1 0.7"/></geometry></collision></link>
  <link name="cup"><inertial><mass value="0.2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><geometry><mesh filename="{DATA / "objects/mug_col.obj"}"/></geometry></collision></link>
  <joint name="t" type="fixed"><parent link="world"/><child link="table"/></joint>
  <joint name="c" type="floating"><parent link="world"/><child link="cup"/><origin xyz="0.1 0 0.8"/></joint>
</robot>""",
        encoding="utf-8",
    )
    assert box.is_file()
    res = urdf_scene(urdf, out_dir=tmp_path)
    objs = {o["id"]: o for o in res.doc["objects"]}
    assert objs["cup"]["movable"] and not objs["table"]["movable"]
    assert objs["cup"]["pose"]["xyz"] == [0.1, 0.0, 0.8]


# -- the cabinet ------------------------------------------------------------------------


@pytest.fixture
def cabinet(tmp_path):
    return cabinet_urdf(tmp_path / "cabinet.urdf")


def test_cabinet_door_is_a_part_of_the_carcass_and_the_drawer_its_own_object(cabinet, tmp_path):
    res = import_urdf(cabinet, out_dir=tmp_path)
    assert res.notes == []
    cab, drawer = res.doc["objects"]
    assert (cab["id"], drawer["id"]) == ("cabinet", "drawer")
    assert cab["status"] == drawer["status"] == "closed"
    assert len(cab["geometry"]) == len(CARCASS) + 1 and len(drawer["geometry"]) == len(DRAWER)
    assert cab["joint"] == {
        "type": "revolute",
        "part": [len(CARCASS)],
        "axis": [0.0, 0.0, 1.0],
        "origin": [0.31, -0.39, 0.595],
        "opened": -1.57,
        "handle": {"xyz": [0.33, 0.234, 0.595]},
    }
    surfaces = {s["name"]: s for s in cab["surfaces"]}
    # the free box behind the door: between the side walls, the back panel, the shelf and the top, 2 mm in
    assert surfaces["inside"]["box"] == {"min": [-0.278, -0.378, 0.41], "max": [0.298, 0.378, 0.778]}
    assert surfaces["1:+z"]["z"] == 0.8  # the top of the cabinet still holds things
    assert surfaces["drawer_bay"]["z"] == 0.022
    assert drawer["joint"] == {
        "type": "prismatic",
        "part": "all",
        "axis": [1.0, 0.0, 0.0],
        "opened": 0.4,
        "handle": {"xyz": [0.285, 0.0, 0.14]},
    }
    assert drawer["surfaces"] == [
        {"name": "inside", "type": "contain", "box": {"min": [-0.253, -0.338, 0.01], "max": [0.253, 0.338, 0.278]}}
    ]
    assert (drawer["parent"], drawer["surface"]) == ("cabinet", "drawer_bay")
    assert drawer["pose"]["xyz"] == [0.025, 0.0, 0.022]


def test_a_door_that_opens_the_other_way_and_a_joint_without_limits(tmp_path):
    res = import_urdf(cabinet_urdf(tmp_path / "c.urdf", door_limit=1.2))
    assert res.doc["objects"][0]["joint"]["opened"] == 1.2
    text = (tmp_path / "c.urdf").read_text().replace('type="prismatic"', 'type="continuous"')
    (tmp_path / "d.urdf").write_text(text)
    res = import_urdf(tmp_path / "d.urdf")
    (cab,) = res.doc["objects"]  # a frozen joint's links are part of the object they hang from
    assert len(cab["geometry"]) == len(CARCASS) + 1 + len(DRAWER) and cab["joint"]["type"] == "revolute"
    assert any("drawer_slide (continuous) frozen" in n for n in res.notes)


def _cabinet_scene(cabinet, tmp_path):
    """The imported cabinet with a box behind its door and another on its top."""
    doc = copy.deepcopy(urdf_scene(cabinet, out_dir=tmp_path).doc)
    for oid, xyz in (("box", [0.0, 0.0, 0.46]), ("box2", [0.0, 0.2, 0.85])):
        doc["objects"].append({"id": oid, "pose": {"xyz": xyz}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}]})
    return load_scene(doc, base_dir=tmp_path)


def _plan_check_simulate(scene, goal_doc):
    import cgplus
    from cgplus.sim import simulate

    goal = load_goal({"format": "cgplus-goal/1", **goal_doc}, scene)
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60)
    assert plan.solved, plan.reason
    assert check_plan(scene, plan, goal) == []
    assert simulate(scene, plan).drifts == []
    return plan


@pytest.mark.slow
def test_imported_cabinet_door_checks_plans_and_simulates(cabinet, tmp_path):
    scene = _cabinet_scene(cabinet, tmp_path)
    assert check_scene(scene) == []
    assert (scene.parent["box"], scene.surface["box"]) == ("cabinet", "inside")
    assert (scene.parent["box2"], scene.surface["box2"]) == ("cabinet", "1:+z")
    plan = _plan_check_simulate(
        scene,
        {
            "relations": [{"object": "box2", "on": "cabinet"}, {"object": "box", "on": "box2"}],
            "status": {"cabinet": "closed"},
        },
    )
    assert [a.type for a in plan.actions] == ["open", "pick", "place", "close"]


@pytest.mark.slow
def test_imported_cabinet_drawer_plans_and_simulates(cabinet, tmp_path):
    scene = _cabinet_scene(cabinet, tmp_path)
    plan = _plan_check_simulate(
        scene, {"relations": [{"object": "box", "in": "drawer"}], "status": {"cabinet": "closed", "drawer": "closed"}}
    )
    assert {"open", "close"} <= {a.type for a in plan.actions}


CHEST = """<robot name="chest">
  <link name="chest">
    <collision><origin xyz="0 0 0.01"/><geometry><box size="0.5 0.3 0.02"/></geometry></collision>
    <collision><origin xyz="0 -0.14 0.15"/><geometry><box size="0.5 0.02 0.26"/></geometry></collision>
    <collision><origin xyz="0 0.14 0.15"/><geometry><box size="0.5 0.02 0.26"/></geometry></collision>
    <collision><origin xyz="-0.24 0 0.15"/><geometry><box size="0.02 0.26 0.26"/></geometry></collision>
    <collision><origin xyz="0.24 0 0.15"/><geometry><box size="0.02 0.26 0.26"/></geometry></collision>
  </link>
  <link name="lid"><collision><origin xyz="0 0.15 0.01"/><geometry><box size="0.5 0.3 0.02"/></geometry></collision></link>
  <joint name="hinge" type="revolute"><parent link="chest"/><child link="lid"/><origin xyz="0 -0.15 0.28"/><axis xyz="1 0 0"/><limit lower="0" upper="1.9"/></joint>
</robot>
"""


@pytest.mark.slow
def test_a_chest_lid_is_a_door_about_a_horizontal_hinge(tmp_path):
    urdf = tmp_path / "chest.urdf"
    urdf.write_text(CHEST, encoding="utf-8")
    (chest,) = urdf_scene(urdf, out_dir=tmp_path).doc["objects"]
    assert chest["joint"]["part"] == [5] and chest["joint"]["axis"] == [1.0, 0.0, 0.0]
    assert chest["joint"]["handle"] == {"xyz": [0.0, 0.09, 0.31]}  # 1 cm above the lid, near its free edge
    inside = next(s for s in chest["surfaces"] if s["name"] == "inside")
    assert inside["box"] == {"min": [-0.228, -0.128, 0.02], "max": [0.228, 0.128, 0.278]}  # 2 mm in
    cube = {"id": "cube", "pose": {"xyz": [0.6, 0, 0.05]}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}]}
    scene = load_scene({"format": "cgplus-scene/1", "objects": [chest, cube]}, base_dir=tmp_path)
    plan = _plan_check_simulate(
        scene, {"relations": [{"object": "cube", "in": "chest"}], "status": {"chest": "closed"}}
    )
    assert [a.type for a in plan.actions] == ["open", "pick", "place", "close"]


@pytest.mark.slow
def test_table_tray_and_objects_plan_and_simulate(tmp_path):
    from cgplus import plan as make_plan
    from cgplus.sim import simulate

    table = urdf_scene(DATA / "table/table.urdf", out_dir=tmp_path, on_ground=False).doc["objects"][0]
    tray = urdf_scene(DATA / "tray/traybox.urdf", out_dir=tmp_path, on_ground=False).doc["objects"][0]
    tray["id"] = "tray"
    low = load_scene({"format": "cgplus-scene/1", "objects": [tray]}).world_aabb("tray")[0, 2]  # its walls dip below
    tray["pose"]["xyz"] = [0.35, 0.0, 0.625 - low]  # on the table top (0.625)
    objects = [table, tray]
    for k, name in enumerate(["lego/lego.urdf", "cube_small.urdf", "random_urdfs/000/000.urdf"]):
        (o,) = urdf_scene(DATA / name, out_dir=tmp_path).doc["objects"]
        o["id"] = f"thing_{k}"
        o["pose"]["xyz"][0] -= 0.4 - 0.15 * k
        o["pose"]["xyz"][2] += 0.625
        objects.append(o)
    doc = {"format": "cgplus-scene/1", "objects": objects}
    scene = load_scene(doc, base_dir=tmp_path)
    assert check_scene(scene) == []
    assert {scene.parent[f"thing_{k}"] for k in range(3)} == {"baseLink"}
    goal = load_goal(
        {"format": "cgplus-goal/1", "relations": [{"object": f"thing_{k}", "on": "tray"} for k in range(2)]}, scene
    )
    plan = make_plan(scene, goal, seed=0, time_limit=60)
    assert plan.solved, plan.reason
    assert check_plan(scene, plan, goal) == []
    assert simulate(scene, plan).drifts == []


# -- bad input --------------------------------------------------------------------------

BAD = {
    "not xml": ("this is not XML <", "/robot"),
    "sdf": ("<sdf version='1.6'><model name='m'/></sdf>", "not a URDF: the root element is <sdf>"),
    "no collision": ("<robot name='r'><link name='a'/></robot>", "no link has collision geometry"),
    "zero box": (
        "<robot name='r'><link name='a'><collision><geometry><box size='0 1 1'/></geometry></collision></link></robot>",
        "/robot/link[@name='a']/collision[0]/geometry/box/@size",
    ),
    "missing mesh": (
        "<robot name='r'><link name='a'><collision><geometry><mesh filename='nowhere.obj'/></geometry></collision></link></robot>",
        "mesh file not found: nowhere.obj",
    ),
    "zero axis": (
        "<robot name='r'><link name='a'><collision><geometry><sphere radius='0.1'/></geometry></collision></link><link name='b'/>"
        "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 0'/><limit lower='0' upper='1'/></joint></robot>",
        "/robot/joint[@name='j']/axis",
    ),
    "two parents": (
        "<robot name='r'><link name='a'><collision><geometry><sphere radius='0.1'/></geometry></collision></link>"
        "<link name='b'/><link name='c'/>"
        "<joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint>"
        "<joint name='k' type='fixed'><parent link='c'/><child link='b'/></joint></robot>",
        "link 'b' is the child of two joints",
    ),
    "cycle": (
        "<robot name='r'><link name='a'><collision><geometry><sphere radius='0.1'/></geometry></collision></link>"
        "<link name='b'/><link name='c'/>"
        "<joint name='j' type='fixed'><parent link='b'/><child link='c'/></joint>"
        "<joint name='k' type='fixed'><parent link='c'/><child link='b'/></joint></robot>",
        "/robot",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_is_one_input_error(case, tmp_path):
    text, expected = BAD[case]
    f = tmp_path / "bad.urdf"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as err:
        import_urdf(f)
    line = str(err.value)
    assert "\n" not in line and str(f) in line and expected in line


def test_missing_urdf_file(tmp_path):
    with pytest.raises(InputError, match="no such URDF file"):
        import_urdf(tmp_path / "nope.urdf")


def test_import_is_json_serialisable(cabinet, tmp_path):
    json.dumps(import_urdf(cabinet, out_dir=tmp_path).doc)


@pytest.mark.slow
def test_noisy_scene_of_imported_meshes_snaps_back(tmp_path):
    from cgplus.examples.noise import perception_noise
    from cgplus.graph.snap import snap_scene

    objects = [
        urdf_scene(DATA / "table/table.urdf", out_dir=tmp_path, on_ground=False).doc["objects"][0]
    ]  # a slab at 0.6
    for k, n in enumerate([0, 7, 58, 99]):
        (o,) = urdf_scene(DATA / f"random_urdfs/{n:03d}/{n:03d}.urdf", out_dir=tmp_path).doc["objects"]
        o["id"] = f"thing_{n}"
        o["pose"]["xyz"][0] += -0.6 + 0.3 * k
        o["pose"]["xyz"][2] += 0.625
        objects.append(o)
    clean = load_scene({"format": "cgplus-scene/1", "objects": objects}, base_dir=tmp_path)
    assert check_scene(clean) == []
    for seed in range(2):
        noisy = load_scene(perception_noise({"format": "cgplus-scene/1", "objects": objects}, seed), base_dir=tmp_path)
        assert check_scene(noisy)
        # the hanging table is only levelled, so its own height error adds to each object's: 2 x 3 mm
        report = snap_scene(noisy, 0.008)
        assert check_scene(report.scene) == [] and report.unassigned == []
        assert {o: report.scene.parent[o] for o in clean.nodes} == clean.parent
        assert any(not c.rests and c.object == "baseLink" for c in report.corrections)


def test_an_object_without_a_resting_face_is_said_so(tmp_path):
    res = urdf_scene(DATA / "random_urdfs/178/178.urdf", out_dir=tmp_path)  # a blob whose hull faces are all small
    assert any("no resting face" in n for n in res.notes)
    assert [v.rule for v in check_scene(_load(res, tmp_path))] == ["R4"]


def test_a_mesh_of_nan_vertices_is_bad_input(tmp_path):
    with pytest.raises(InputError, match="vertices that are not numbers"):
        import_urdf(DATA / "random_urdfs/168/168.urdf")  # shipped with "v nan nan nan"


def test_a_mesh_beside_the_scene_gets_a_relative_path(tmp_path):
    import shutil

    shutil.copy(DATA / "objects/mug_col.obj", tmp_path / "mug_col.obj")
    urdf = tmp_path / "urdf" / "mug.urdf"
    urdf.parent.mkdir()
    urdf.write_text(
        """<robot name="m"><link name="mug"><inertial><mass value="0.3"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  <collision><geometry><mesh filename="../mug_col.obj" scale="1 1 1"/></geometry></collision></link></robot>""",
        encoding="utf-8",
    )
    res = urdf_scene(urdf, out_dir=tmp_path)
    assert res.doc["objects"][0]["geometry"] == [{"type": "mesh", "path": "mug_col.obj"}]  # scale 1 is the default
    out = tmp_path / "scene.json"
    out.write_text(json.dumps(res.doc), encoding="utf-8")
    assert check_scene(load_scene(out)) == []
