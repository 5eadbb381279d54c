"""``infeasible`` only with a proof.

Each feasible goal here is feasible by construction and would be answered
``infeasible`` by one unsound shortcut (axis-aligned fit tests, volumes with
overlaps counted twice, closed containers taken as the end of the road); each
infeasible one must be proven at once, with a reason naming objects and numbers.
"""

from __future__ import annotations

import pytest

from cgplus.errors import Status
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.goal import synthesize_goal
from cgplus.goal.fit import cannot_fit, fitting_yaws
from cgplus.graph import ObjectNode
from cgplus.graph.surfaces import contain_surface, support_surface
from cgplus.problem import Goal, Relation
from cgplus.rules import check_scene

from .scenes import build, movable, on_top, open_box, rect, table


def _table_rows():
    t = table((1.2, 0.8, 0.75))
    Tt = tf.translation([0, 0, 0.375])
    return t, Tt, [(t, "scene", "ground", Tt)]


def _in_cabinet_scene(objects, inner):
    """``objects`` on a table beside an open-fronted cabinet with interior ``inner``."""
    t, Tt, rows = _table_rows()
    cab = open_box("cabinet", inner=inner)
    top = Tt @ t.surface("top").frame
    rows.append((cab, "table", "top", top @ tf.translation([0.3, 0, -cab.primitives[0].frame[2, 3] + 0.01])))
    for k, node in enumerate(objects):
        rows.append((node, "table", "top", on_top(rows, node, t, Tt, "top", -0.45 + 0.2 * k, -0.25)))
    return build(rows, swap=("table",))


def _shelf_scene(objects, clearance):
    """A fixture shelf: a 0.4 x 0.3 board with another board ``clearance`` above it."""
    t, Tt, rows = _table_rows()
    board = 0.02
    shelf = ObjectNode(
        "shelf",
        "shelf",
        (
            P.box([0.4, 0.3, board], tf.translation([0, 0, board / 2])),
            P.box([0.4, 0.3, board], tf.translation([0, 0, board + clearance + board / 2])),
            P.box([0.02, 0.3, clearance], tf.translation([-0.21, 0, board + clearance / 2])),
        ),
        movable=False,
        mass=10.0,
        surfaces=(support_surface("board", board, rect(0.2, 0.15)),),
    )
    top = Tt @ t.surface("top").frame
    rows.append((shelf, "table", "top", top @ tf.translation([0.3, 0, 0])))
    for k, node in enumerate(objects):
        rows.append((node, "table", "top", on_top(rows, node, t, Tt, "top", -0.45 + 0.2 * k, -0.25)))
    return build(rows, swap=("table",))


def _solved(g, goal):
    res = synthesize_goal(g, goal, seed=0, time_limit=30)
    assert res.status is Status.SOLVED, res.reason
    assert check_scene(res.goal_scene) == []
    assert all(r.holds(res.goal_scene) for r in goal.relations)
    return res


def _proven(g, goal, *words):
    res = synthesize_goal(g, goal, seed=0, time_limit=30)
    assert res.status is Status.INFEASIBLE, res.reason
    assert res.stats["generations"] == 0, "a proof comes before any search"
    for w in words:
        assert w in res.reason
    return res


# -- the fit test over all yaws ------------------------------------------------------


def test_fit_over_yaw_finds_the_diagonal_and_proves_what_fits_nowhere():
    stick = [[-0.15, -0.01], [0.15, -0.01], [0.15, 0.01], [-0.15, 0.01]]
    assert len(fitting_yaws(stick, 0.28, 0.18)) > 0
    assert not cannot_fit(stick, 0.28, 0.18)
    assert len(fitting_yaws(stick, 0.2, 0.18)) == 0  # diagonal 0.269 < 0.30
    assert cannot_fit(stick, 0.2, 0.18)


def test_a_stick_longer_than_the_tray_lies_diagonally():
    stick = movable("stick", P.box([0.30, 0.02, 0.02]))
    g = _in_cabinet_scene([stick], inner=(0.28, 0.18, 0.10))
    res = _solved(g, Goal((Relation("stick", "in", "cabinet"),)))
    R = res.goal_scene.pose["stick"][:3, :3]
    assert abs(R[0, 0]) < 0.99, "it can only fit turned"


def test_a_stick_longer_than_the_diagonal_is_proven_not_to_fit():
    stick = movable("stick", P.box([0.36, 0.02, 0.02]))
    g = _in_cabinet_scene([stick], inner=(0.28, 0.18, 0.10))
    _proven(g, Goal((Relation("stick", "in", "cabinet"),)), "stick", "cabinet")


# -- volume bounds on the union of primitives ---------------------------------------


def _overlapping_boxes(name):
    # what a convex decomposition produces: three boxes over the same space (summed volume 3x the union)
    prims = tuple(P.box([0.16, 0.16, 0.08], tf.translation([0, 0, 0.001 * k])) for k in range(3))
    return ObjectNode(name, name, prims, movable=True, mass=0.5, com=[0, 0, 0.001], surfaces=())


def test_overlapping_primitives_are_not_counted_twice():
    g = _in_cabinet_scene([_overlapping_boxes("blob")], inner=(0.18, 0.18, 0.18))
    _solved(g, Goal((Relation("blob", "in", "cabinet"),), {}))


def test_more_volume_than_a_closed_interior_holds_is_proven():
    t, Tt, rows = _table_rows()
    crate = ObjectNode(
        "crate",
        "crate",
        (P.box([0.3, 0.3, 0.02], tf.translation([0, 0, 0.01])),),
        movable=False,
        mass=5.0,
        surfaces=(contain_surface("inside", [-0.15, -0.15, 0.02], [0.15, 0.15, 0.1]),),
    )
    rows.append((crate, "table", "top", Tt @ t.surface("top").frame @ tf.translation([0.3, 0, 0])))
    cubes = [movable(f"cube_{k}", P.box([0.1, 0.1, 0.08])) for k in range(10)]
    for k, c in enumerate(cubes):
        rows.append((c, "table", "top", on_top(rows, c, t, Tt, "top", -0.5 + 0.11 * (k % 5), -0.3 + 0.15 * (k // 5))))
    g = build(rows, swap=("table",))
    _proven(g, Goal(tuple(Relation(c.id, "in", "crate") for c in cubes)), "crate", "L")


# -- height bounds for stacks in containers and under shelves ------------------------


@pytest.mark.parametrize("height,feasible", [(0.095, True), (0.105, False)])
def test_a_stack_in_a_cabinet_fits_its_height_or_is_proven_not_to(height, feasible):
    a = movable("a", P.box([0.15, 0.15, height]))
    b = movable("b", P.box([0.15, 0.15, height]))
    g = _in_cabinet_scene([a, b], inner=(0.2, 0.2, 0.20))
    goal = Goal((Relation("a", "in", "cabinet"), Relation("b", "on", "a")))
    if feasible:
        _solved(g, goal)
    else:
        _proven(g, goal, "a", "b", "0.210", "0.200")


@pytest.mark.parametrize("height,feasible", [(0.095, True), (0.105, False)])
def test_a_stack_under_a_shelf_board_fits_its_clearance_or_is_proven_not_to(height, feasible):
    a = movable("a", P.box([0.12, 0.12, height]))
    b = movable("b", P.box([0.12, 0.12, height]))
    g = _shelf_scene([a, b], clearance=0.20)
    goal = Goal((Relation("a", "on", "shelf"), Relation("b", "on", "a")))
    if feasible:
        _solved(g, goal)
    else:
        _proven(g, goal, "a", "b", "shelf", "0.210")


# -- a movable container inside a closed one ----------------------------------------


def _lunchbox():
    w = 0.01
    walls = (
        P.box([0.22, 0.17, w], tf.translation([0, 0, -0.045])),
        P.box([w, 0.17, 0.1], tf.translation([-0.105, 0, 0])),
        P.box([w, 0.17, 0.1], tf.translation([0.105, 0, 0])),
        P.box([0.22, w, 0.1], tf.translation([0, -0.08, 0])),
        P.box([0.22, w, 0.1], tf.translation([0, 0.08, 0])),
    )
    inside = contain_surface("inside", [-0.1, -0.075, -0.04], [0.1, 0.075, 0.05])
    return ObjectNode("lunchbox", "lunchbox", walls, movable=True, mass=0.3, surfaces=(inside,), has_status=True)


def test_a_goal_in_a_movable_container_inside_a_closed_cabinet_is_not_infeasible():
    t, Tt, rows = _table_rows()
    cab = open_box("cabinet", inner=(0.3, 0.3, 0.13), status="closed")
    Tc = Tt @ t.surface("top").frame @ tf.translation([0.35, 0, -cab.primitives[0].frame[2, 3] + 0.01])
    rows.append((cab, "table", "top", Tc))
    lb = _lunchbox()
    rows.append((lb, "cabinet", "inside", Tc @ cab.surface("inside").frame @ lb.resting_faces[0].rest))
    apple = movable("apple", P.box([0.06, 0.06, 0.06]))
    rows.append((apple, "table", "top", on_top(rows, apple, t, Tt, "top", -0.4, 0.1)))
    g = build(rows, status={"cabinet": "closed", "lunchbox": "closed"}, swap=("table",))
    for goal in (
        Goal((Relation("apple", "in", "lunchbox"),), {"cabinet": "closed"}),
        Goal((Relation("apple", "in", "lunchbox"), Relation("lunchbox", "on", "table")), {"cabinet": "closed"}),
    ):
        _solved(g, goal)


def test_a_rider_that_does_not_fit_under_the_ceiling_is_taken_off():
    t, Tt, rows = _table_rows()
    cab = open_box("cabinet", inner=(0.3, 0.3, 0.16))
    top = Tt @ t.surface("top").frame
    rows.append((cab, "table", "top", top @ tf.translation([0.3, 0, -cab.primitives[0].frame[2, 3] + 0.01])))
    box = movable("box", P.box([0.15, 0.15, 0.1]))
    cup = movable("cup", P.cylinder(0.03, 0.08), surfaces=[])
    rows.append((box, "table", "top", on_top(rows, box, t, Tt, "top", -0.35, -0.2)))
    rows.append((cup, "box", "0:+z", on_top(rows, cup, box, rows[-1][3], "0:+z", 0.0, 0.0)))
    g = build(rows, swap=("table",))
    assert check_scene(g) == []
    res = _solved(g, Goal((Relation("box", "in", "cabinet"),)))
    assert res.goal_scene.parent["cup"] != "box", "0.18 m of box and cup do not fit under 0.16 m"
