"""Real-asset conventions without the assets (issue 22): URDFs generated the way PartNet-Mobility, SAPIEN and
habitat write theirs, imported, placed, composed, and each container planned into and closed."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from cgplus.errors import InputError
from cgplus.examples.cabinet_urdf import partnet_cabinet
from cgplus.io import load_goal, load_scene
from cgplus.rules import check_plan, check_scene

pytest.importorskip("yourdfpy")
pytest.importorskip("coacd")


@pytest.fixture(scope="module")
def assets(tmp_path_factory):
    root = tmp_path_factory.mktemp("assets")
    return {v: partnet_cabinet(root / v, variant=v) for v in ("door+drawer", "sliding", "chain")}


def _import(urdf, **kw):
    from cgplus.compose import import_asset

    return import_asset(urdf, out_dir=urdf.parent, **kw)


def _as(res) -> dict[str, str]:
    return {j["joint"]: j["as"] for j in res.joints}


def test_a_y_up_cabinet_with_a_concave_carcass_a_glass_pane_and_a_knob(assets):
    res = _import(assets["door+drawer"])
    g = load_scene(copy.deepcopy(res.doc), base_dir=assets["door+drawer"].parent)
    assert check_scene(g) == []
    assert _as(res)["joint_1"] == "door"
    assert _as(res)["joint_2"] == "frozen" and _as(res)["joint_3"] == "frozen"  # the knob, the button
    notes = "\n".join(res.notes)
    assert "/robot/link[@name='link_1']/collision[1]: original-13.obj: 1 flat piece(s) thickened" in notes
    assert "joint joint_2 (revolute) frozen at 0: semantics.txt calls it a knob: it opens nothing" in notes
    (cab,) = [o for o in res.doc["objects"] if o["id"] == "link_0"]
    assert cab["class"] == "storage_furniture" and cab["status"] == "closed"
    inside = next(s for s in cab["surfaces"] if s["name"] == "inside")["box"]
    # the upper bay in the world's frame (z up): above the shelf (0.31), below the top (0.68), 2 mm in
    assert 0.25 < inside["min"][2] < 0.33 and 0.6 < inside["max"][2] < 0.7
    assert inside["max"][0] - inside["min"][0] > 0.4 and inside["max"][1] - inside["min"][1] > 0.45
    # the carcass is one concave mesh: it collides as convex parts, not as its hull
    assert len(cab["geometry"]) > 5


def test_sliding_doors_one_is_the_joint_the_other_frozen_with_why(assets):
    res = _import(assets["sliding"])
    assert _as(res) == {"joint_1": "sliding door", "joint_2": "frozen"}
    assert any("one joint per object" in n for n in res.notes)
    (cab,) = res.doc["objects"]
    assert cab["joint"]["type"] == "prismatic" and cab["joint"]["part"] != "all"
    assert check_scene(load_scene(copy.deepcopy(res.doc), base_dir=assets["sliding"].parent)) == []


def test_walls_on_fixed_links_under_an_empty_link_are_one_object_and_its_hinge_a_door(assets):
    res = _import(assets["chain"])
    (cab,) = res.doc["objects"]
    assert len(cab["geometry"]) >= 6 and cab["joint"]["type"] == "revolute"
    assert res.notes == []


def test_y_up_asset_turned_upright_and_placed(assets, tmp_path):
    text = assets["chain"].read_text()
    # the same cabinet with its root frame y-up (as habitat writes it): z -> y
    yup = tmp_path / "yup.urdf"
    rot = '<joint name="to_frame" type="fixed"><origin rpy="-1.5707963267948966 0 0"/>'
    yup.write_text(text.replace('<joint name="to_frame" type="fixed">', rot), encoding="utf-8")
    import shutil

    shutil.copytree(assets["chain"].parent / "textured_objs", tmp_path / "textured_objs")
    flat = _import(yup)  # read as z-up it lies on its back: its door faces the sky, no interior holds a box upright
    res = _import(yup, up="y", pose=(1.0, 2.0, 0.3, math.pi / 2))
    (cab,) = res.doc["objects"]
    g = load_scene(copy.deepcopy(res.doc), base_dir=tmp_path)
    box = g.world_aabb(cab["id"])
    assert box[0, 2] == pytest.approx(0.3, abs=1e-6)  # its lowest point at z
    assert box[1, 2] - box[0, 2] == pytest.approx(0.7, abs=0.01)  # upright: 0.7 tall
    flat_cab = flat.doc["objects"][0]
    assert load_scene(copy.deepcopy(flat.doc), base_dir=tmp_path).world_aabb(flat_cab["id"])[1, 2] < 0.65


def test_nothing_may_reach_below_the_ground_once_placed(assets):
    res = _import(assets["chain"], on_ground=False, pose=(0, 0, -0.2, 0))
    g = load_scene(copy.deepcopy(res.doc), base_dir=assets["chain"].parent)
    assert {v.rule for v in check_scene(g)} == {"R6"}


def test_compose_a_scene_of_assets_and_primitives(assets):
    from cgplus.compose import compose

    recipe = {
        "name": "room",
        "assets": [
            {"id": "cab", "urdf": str(assets["chain"]), "pose": [0, 0, 0, 0]},
            {"id": "table", "box": [0.6, 0.6, 0.5], "movable": False, "pose": [1.2, 0, 0]},
            {"id": "cube", "box": [0.05, 0.05, 0.05], "on": "table", "at": [1.3, 0.1]},
            {"id": "can", "cylinder": [0.03, 0.1], "on": "cab.wall_bottom"},
        ],
    }
    res = compose(recipe, out_dir=assets["chain"].parent)
    assert res.violations == []
    parents = {o["id"]: o["parent"] for o in res.doc["objects"]}
    assert parents["cube"] == "table" and parents["can"] == "cab.wall_bottom"
    cube = next(o for o in res.doc["objects"] if o["id"] == "cube")
    assert cube["pose"]["xyz"] == pytest.approx([1.3, 0.1, 0.525], abs=1e-6)


@pytest.mark.parametrize(
    ("asset", "where"),
    [
        ({"box": [1, 1, 1], "colour": "red"}, "$.assets[0]"),
        ({"box": [1, 0, 1]}, "$.assets[0]"),
        ({"box": [1, 1, 1], "on": "nothing"}, "$.assets[0].on"),
        ({"urdf": "x.urdf", "up": "w"}, "$.assets[0].up"),
    ],
)
def test_bad_recipes_name_the_field(asset, where):
    from cgplus.compose import compose

    with pytest.raises(InputError) as err:
        compose({"assets": [asset]})
    assert f": {where}" in str(err.value) and "\n" not in str(err.value)


def _box_in_and_close(doc, base, container, tmp_path):
    """A 5 cm box on the ground beside the asset, planned into ``container``'s interior and the container closed."""
    import cgplus
    from cgplus.sim import simulate

    doc = copy.deepcopy(doc)
    for o in doc["objects"]:  # only the interior may take it (``in`` would also hold on the carcass's top)
        if o["id"] == container and isinstance(o["surfaces"], list):
            o["surfaces"] = [s for s in o["surfaces"] if s["type"] == "contain" or s["name"].endswith("_bay")]
    doc["objects"].append(
        {"id": "box5", "pose": {"xyz": [1.2, 0.0, 0.025]}, "geometry": [{"type": "box", "size": [0.05, 0.05, 0.05]}]}
    )
    g = load_scene(doc, base_dir=base)
    assert check_scene(g) == []
    status = {o["id"]: "closed" for o in doc["objects"] if "status" in o}
    goal = load_goal(
        {"format": "cgplus-goal/1", "relations": [{"object": "box5", "in": container}], "status": status}, g
    )
    plan = cgplus.plan(g, goal, seed=0, time_limit=60)
    assert plan.solved, plan.reason
    assert check_plan(g, plan, goal) == []
    assert simulate(g, plan).drifts == []
    assert plan.goal_scene.parent["box5"] in (container,) or container in plan.goal_scene.ancestors("box5")
    return plan


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["door+drawer", "sliding", "chain"])
def test_every_container_found_takes_a_box_and_closes(assets, variant, tmp_path):
    res = _import(assets[variant])
    containers = [o["id"] for o in res.doc["objects"] if "joint" in o]
    assert containers
    for c in containers:
        plan = _box_in_and_close(res.doc, assets[variant].parent, c, tmp_path)
        kinds = [a.type.value for a in plan.actions]
        assert kinds[0] == "open" and kinds[-1] == "close", kinds


def test_a_written_scene_reads_without_the_mesh_cache(tmp_path, monkeypatch):
    """Decomposed parts go beside the scene (``parts/``), not by absolute path into the cache."""
    import json
    import shutil

    from cgplus.compose import import_asset

    cache, out = tmp_path / "cache", tmp_path / "out"
    monkeypatch.setenv("CGPLUS_CACHE_DIR", str(cache))
    urdf = partnet_cabinet(tmp_path / "asset", variant="door+drawer")
    out.mkdir()
    res = import_asset(urdf, out_dir=out)
    (out / "scene.json").write_text(json.dumps(res.doc))
    paths = [g["path"] for o in res.doc["objects"] for g in o["geometry"] if g.get("type") == "mesh"]
    assert any(p.startswith("parts/") for p in paths)
    assert not any(str(cache) in p for p in paths)
    shutil.rmtree(cache)
    moved = shutil.move(str(out), str(tmp_path / "elsewhere"))
    assert check_scene(load_scene(f"{moved}/scene.json")) == []


def _box(xyz, size):
    x, s = " ".join(map(str, xyz)), " ".join(map(str, size))
    return f'<collision><origin xyz="{x}"/><geometry><box size="{s}"/></geometry></collision>'


@pytest.mark.parametrize("knob_x", [0.53, 0.3])
def test_a_door_is_taken_by_its_own_handle(tmp_path, knob_x):
    """A part standing out of the door's panel (a knob, a bar) is where the gripper takes the door."""
    from cgplus.compose import import_asset

    walls = [((0, 0.01, 0), (0.6, 0.02, 0.4)), ((0, 0.49, 0), (0.6, 0.02, 0.4)), ((-0.29, 0.25, 0), (0.02, 0.5, 0.4)),
             ((0.29, 0.25, 0), (0.02, 0.5, 0.4)), ((0, 0.25, -0.19), (0.6, 0.5, 0.02))]  # fmt: skip
    door = [((0.3, 0.25, 0.01), (0.6, 0.5, 0.02)), ((knob_x, 0.25, 0.04), (0.02, 0.1, 0.04))]
    urdf = tmp_path / "door.urdf"
    urdf.write_text(
        '<robot name="cab"><link name="base"/><link name="body">'
        + "".join(_box(*w) for w in walls)
        + '</link><joint name="fix" type="fixed"><parent link="base"/><child link="body"/></joint><link name="door">'
        + "".join(_box(*d) for d in door)
        + '</link><joint name="hinge" type="revolute"><parent link="body"/><child link="door"/>'
        '<origin xyz="-0.3 0 0.2"/><axis xyz="0 1 0"/><limit lower="0" upper="1.57" effort="1" velocity="1"/></joint>'
        "</robot>"
    )
    res = import_asset(urdf, out_dir=tmp_path, up="y", movable=False)
    (cab,) = [o for o in res.doc["objects"] if "joint" in o]
    knob = cab["geometry"][cab["joint"]["part"][-1]]
    assert knob["size"] == [0.02, 0.1, 0.04]
    assert np.allclose(cab["joint"]["handle"]["xyz"], knob["pose"]["xyz"], atol=1e-6)
    assert check_scene(load_scene(copy.deepcopy(res.doc), base_dir=tmp_path)) == []
