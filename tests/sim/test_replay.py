"""Physics replay: stable plans report nothing, unstable placements report the object that fell."""

import math

import numpy as np
import pytest
import trimesh

from cgplus.errors import Status
from cgplus.geometry import primitives as prim
from cgplus.geometry import transforms as tf
from cgplus.graph import ContactGraph
from cgplus.problem import Action, Plan
from cgplus.sim import simulate
from cgplus.sim.bullet import BulletScene

from . import scenes
from .scenes import TABLE_TOP, at


def test_restack_plan_does_not_drift():
    g = scenes.table_scene()
    report = simulate(g, scenes.restack_plan())
    assert report.ok, report.lines()
    assert set(report.final_poses) == set(g.nodes)
    # c ends where the plan put it, on a
    dt, dr = tf.pose_distance(report.final_poses["c"], scenes.restack_plan().actions[1].pose)
    assert dt < 3e-3 and dr < math.radians(1)


def test_centre_beyond_the_edge_drifts():
    # a is 0.1 wide: c's centre 7 cm from a's centre lies 2 cm beyond a's edge
    report = simulate(scenes.table_scene(), scenes.restack_plan(offset=0.07))
    assert not report.ok
    assert [(d.action_index, d.object) for d in report.drifts] == [(1, "c")]
    assert report.drifts[0].translation > 0.01
    assert "c moved" in report.lines()[0]


def test_scene_is_not_modified():
    g = scenes.table_scene()
    before = {o: T.copy() for o, T in g.pose.items()}
    simulate(g, scenes.restack_plan(offset=0.07))
    assert g.parent["c"] == "b"
    assert all(np.array_equal(before[o], g.pose[o]) for o in g.nodes)


def _with(g: ContactGraph, node, parent, surface, pose) -> ContactGraph:
    return ContactGraph(
        {**g.nodes, node.id: node},
        {**g.parent, node.id: parent},
        {**g.surface, node.id: surface},
        {**g.pose, node.id: pose},
    )


def test_long_box_laid_on_its_side_stays():
    g = _with(
        scenes.table_scene(),
        scenes.movable("post", [prim.box([0.05, 0.05, 0.2])]),
        "table",
        "top",
        at(0.0, 0.2, TABLE_TOP + 0.1),
    )
    lying = at(0.0, -0.2, TABLE_TOP + 0.025) @ tf.make(
        tf.rotation_between(np.array([0, 0, 1.0]), np.array([0, 1.0, 0]))
    )
    plan = Plan(
        Status.SOLVED,
        [Action("pick", "post", source="table"), Action("place", "post", target="table", surface="top", pose=lying)],
    )
    report = simulate(g, plan)
    assert report.ok, report.lines()


@pytest.mark.parametrize(
    "shape",
    [
        prim.cylinder(0.04, 0.1),
        prim.cone(0.05, 0.1),
        prim.sphere(0.04),
        prim.mesh(trimesh.creation.box([0.06, 0.06, 0.06])),
    ],
    ids=lambda p: p.kind,
)
def test_primitives_rest_on_the_table(shape):
    low = float(shape.support(np.array([[0, 0, -1.0]]))[0])
    g = _with(scenes.table_scene(), scenes.movable("thing", [shape]), "table", "top", at(0.0, 0.2, TABLE_TOP + low))
    report = simulate(g, Plan(Status.SOLVED), settle_steps=120)
    assert report.ok, report.lines()
    # convex hulls float by at most bullet's collision margin
    assert abs(report.final_poses["thing"][2, 3] - (TABLE_TOP + low)) < 3e-3


def test_off_centre_com_is_the_inertial_frame():
    # the body's frame must come back exactly, whatever its centre of mass
    g = scenes.table_scene()
    node = scenes.movable("lopsided", [prim.box([0.1, 0.1, 0.1])], com=[0.03, 0.01, -0.02])
    T = at(0.1, 0.1, 2.0, yaw=0.7)
    with BulletScene(_with(g, node, "table", "top", T), visual=False) as world:
        assert np.allclose(world.pose("lopsided"), T, atol=1e-6)
        world.set_pose("lopsided", at(0.2, 0.0, 1.5, yaw=-0.3))
        assert np.allclose(world.pose("lopsided"), at(0.2, 0.0, 1.5, yaw=-0.3), atol=1e-6)


def test_wardrobe_plan_with_containers_does_not_drift():
    report = simulate(scenes.wardrobe_scene(), scenes.wardrobe_plan(), settle_steps=120)
    assert report.ok, report.lines()
    assert report.final_poses["cup"][2, 3] == pytest.approx(0.96, abs=3e-3)


def test_negative_settle_steps_is_an_error():
    with pytest.raises(ValueError, match="settle_steps"):
        simulate(scenes.table_scene(), scenes.restack_plan(), settle_steps=-1)
