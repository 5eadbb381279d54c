"""R6 over the sweep of doors and drawers, R5 of an opened drawer (motion.md), through ``cgplus check``'s replay."""

from __future__ import annotations

import pytest

from cgplus.errors import Status
from cgplus.examples.articulated import door_scene, drawer_scene
from cgplus.geometry import transforms as tf
from cgplus.io import load_scene
from cgplus.problem import Action, Goal, Plan, Relation
from cgplus.rules import check_plan, check_scene

CUP_IN = tf.translation([0.0, 0.0, 0.47])


def _plan(*actions):
    return Plan(Status.SOLVED, list(actions))


def _cup_in_cabinet():
    return [
        Action("open", "cabinet"),
        Action("pick", "cup", source="table"),
        Action("place", "cup", target="cabinet", surface="inside", pose=CUP_IN),
        Action("close", "cabinet"),
    ]


GOAL = Goal((Relation("cup", "in", "cabinet"),), {"cabinet": "closed"})


def test_door_opened_through_a_box_is_r6_with_where_in_the_sweep():
    g = load_scene(door_scene(box_xy=(0.45, 0.0)))
    v = check_plan(g, _plan(*_cup_in_cabinet()), GOAL)
    r6 = [x for x in v if x.rule == "R6"]
    assert [x.action for x in r6] == [0, 3]
    assert r6[0].objects == ("cabinet", "box")
    assert "open cabinet" in r6[0].message and "passes through box" in r6[0].message
    assert "% of the sweep" in r6[0].message
    assert "close cabinet" in r6[1].message


def test_clear_swing_is_valid_and_moving_the_box_first_fixes_it():
    assert check_plan(load_scene(door_scene(box_xy=None)), _plan(*_cup_in_cabinet()), GOAL) == []
    g = load_scene(door_scene(box_xy=(0.45, 0.0)))
    aside = [
        Action("pick", "box", source="table"),
        Action("place", "box", target="table", surface="0:+z", pose=tf.translation([-0.5, -0.3, 0.45])),
    ]
    assert check_plan(g, _plan(*aside, *_cup_in_cabinet()), GOAL) == []


def test_box_where_the_opened_door_ends_is_hit_late_in_the_sweep():
    # the opened door lies along y = -0.19 from x = 0.22 to 0.62
    g = load_scene(door_scene(box_xy=(0.45, -0.24)))
    v = check_plan(g, _plan(Action("open", "cabinet")), Goal())
    assert [x.rule for x in v] == ["R6"]
    assert "at 90% of the sweep" in v[0].message or "in the opened configuration" in v[0].message


def test_scene_with_opened_door_through_a_box_is_r6():
    g = load_scene(door_scene(box_xy=(0.45, -0.2), status="opened"))
    v = check_scene(g)
    assert any(x.rule == "R6" and set(x.objects) == {"cabinet", "box"} for x in v)
    assert check_scene(load_scene(door_scene(box_xy=(0.45, -0.2), status="closed"))) == []


def test_drawer_sweeps_with_its_load_and_r5_while_opened():
    g = load_scene(drawer_scene(box_xy=(0.45, 0.0)))
    v = check_plan(g, _plan(Action("open", "drawer")), Goal())
    assert [(x.rule, x.objects) for x in v] == [("R6", ("drawer", "box"))]
    g = load_scene(drawer_scene(box_xy=None))
    assert check_plan(g, _plan(Action("open", "drawer")), Goal()) == []
    # an opened drawer is not held to its carcass's box; its load is held to the drawer's
    h = g.copy()
    h.set_status("drawer", "opened")
    assert check_scene(h) == []
    T = h.pose["cup"] @ tf.translation([0.0, 0.0, 0.15])
    bad = _plan(
        Action("open", "drawer"),
        Action("pick", "cup", source="drawer"),
        Action("place", "cup", target="drawer", surface="tray", pose=T),
    )
    assert any(x.rule in ("R4", "R5") for x in check_plan(g, bad, Goal()))


def test_closing_an_opened_drawer_is_valid_and_brings_its_load_back():
    g = load_scene(drawer_scene(status="opened", box_xy=None))
    assert check_plan(g, _plan(Action("close", "drawer")), Goal()) == []


@pytest.mark.parametrize("kind", ["open", "close"])
def test_sweep_is_not_checked_when_nothing_moves(kind):
    g = load_scene(door_scene(box_xy=(0.45, 0.0), status="closed" if kind == "close" else "opened"))
    v = check_plan(g, _plan(Action(kind, "cabinet")), Goal(), check_initial=False)
    assert [x.rule for x in v] == ["R3"]


def _one_configuration_at_a_time(g, obj, kind):
    """R6 over a sweep the slow way: the scene moved to each configuration, then every pair checked."""
    from cgplus.graph import articulation
    from cgplus.rules.physics import penetrations

    j = g.nodes[obj].joint
    a, b = (0.0, j.opened) if kind == "open" else (j.opened, 0.0)
    riding = set(articulation.riding(g, obj))
    fractions = [*(articulation.sweep_fraction(k) for k in range(articulation.SWEEP_STEPS)), 1.0]
    first: dict[str, float] = {}
    for f in fractions:
        h = g.copy()
        articulation.set_joint(h, obj, a + (b - a) * f)
        for x, y, _ in penetrations(h, sorted(riding)):
            other = y if x in riding else x
            if other not in riding:
                first.setdefault(other, f)
    return first


@pytest.mark.parametrize(
    "doc, obj",
    [
        (door_scene(box_xy=(0.45, 0.0)), "cabinet"),
        (door_scene(box_xy=(0.45, -0.24)), "cabinet"),
        (door_scene(box_xy=(0.45, -0.2), status="opened"), "cabinet"),
        (drawer_scene(box_xy=(0.45, 0.0)), "drawer"),
        (drawer_scene(status="opened", box_xy=(0.6, 0.3)), "drawer"),
    ],
)
def test_the_batched_sweep_finds_what_each_configuration_finds_on_its_own(doc, obj):
    """All configurations' boxes at once and a broad phase over the whole sweep miss nothing."""
    from cgplus.rules.physics import sweep_penetrations

    g = load_scene(doc)
    kind = "open" if g.status[obj] == "closed" else "close"
    fast = {o: f for o, f, sd in sweep_penetrations(g, obj, kind) if sd < 0}
    assert fast == _one_configuration_at_a_time(g, obj, kind)
