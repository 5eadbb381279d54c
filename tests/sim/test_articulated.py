"""Doors and drawers as PyBullet multi-bodies: the joint is driven on open / close (motion.md)."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.errors import Status
from cgplus.examples.articulated import door_scene, drawer_scene
from cgplus.geometry import transforms as tf
from cgplus.io import load_scene
from cgplus.problem import Action, Plan
from cgplus.sim import simulate
from cgplus.sim.bullet import BulletScene


def _plan(*actions):
    return Plan(Status.SOLVED, list(actions))


def test_bodies_start_in_the_current_configuration():
    for doc, obj in ((door_scene(status="opened", box_xy=None), "cabinet"), (drawer_scene(status="opened"), "drawer")):
        g = load_scene(doc)
        with BulletScene(g, visual=False) as w:
            assert w.joint_value(obj) == pytest.approx(g.q[obj])
            assert np.allclose(w.pose(obj), g.pose[obj], atol=1e-6)


def test_door_swept_through_a_box_knocks_it_and_the_drift_is_reported():
    g = load_scene(door_scene(box_xy=(0.45, 0.0)))
    rep = simulate(g, _plan(Action("open", "cabinet")), settle_steps=120)
    assert [(d.action_index, d.object) for d in rep.drifts] == [(0, "box")]


def test_clear_door_swings_open_and_shut_without_drift():
    g = load_scene(door_scene(box_xy=None))
    rep = simulate(g, _plan(Action("open", "cabinet"), Action("close", "cabinet")), settle_steps=120)
    assert rep.ok, rep.lines()


def test_drawer_slides_out_with_its_load_and_back():
    g = load_scene(drawer_scene(box_xy=None))
    rep = simulate(g, _plan(Action("open", "drawer")), settle_steps=120)
    assert rep.ok, rep.lines()
    assert rep.final_poses["drawer"][0, 3] == pytest.approx(0.31, abs=5e-3)
    assert rep.final_poses["cup"][0, 3] == pytest.approx(0.30, abs=1e-2)
    rep = simulate(g, _plan(Action("open", "drawer"), Action("close", "drawer")), settle_steps=120)
    assert rep.ok, rep.lines()
    assert rep.final_poses["cup"][0, 3] == pytest.approx(0.0, abs=1e-2)


def test_a_load_put_into_the_opened_drawer_rides_back_in():
    g = load_scene(drawer_scene(status="opened", box_xy=None))
    T = g.pose["cup"] @ tf.translation([0.0, 0.08, 0.0])
    plan = _plan(
        Action("pick", "cup", source="drawer"),
        Action("place", "cup", target="drawer", surface="tray", pose=T),
        Action("close", "drawer"),
    )
    rep = simulate(g, plan, settle_steps=120)
    assert rep.ok, rep.lines()
