"""The planner's stability margin: moved objects go down on faces whose real contact carries them."""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.errors import Status
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.goal import synthesize_goal
from cgplus.goal.problem import SynthesisProblem, face_steadiness
from cgplus.graph import ObjectNode
from cgplus.graph.surfaces import auto_surfaces
from cgplus.problem import Goal, Relation
from cgplus.rules import check_scene
from cgplus.rules.physics import contact_stability

from .scenes import build, on_top, table


def _wedge_scene():
    """A box with an off-centre mass on a table, and a second table to move it to.

    Standing on its -z face its centre of mass is 2 mm from the edge of the
    contact (R4 accepts it); on its -x face it is deep inside.
    """
    prim = P.box([0.1, 0.06, 0.04])
    node = ObjectNode(
        "wedge", "wedge", (prim,), movable=True, mass=0.3, com=[0.048, 0.0, 0.0], surfaces=tuple(auto_surfaces((prim,)))
    )
    t = table((0.6, 0.6, 0.75))
    t2 = table((0.6, 0.6, 0.75), name="table_2")
    Tt, Tt2 = tf.translation([0, 0, 0.375]), tf.translation([1.0, 0, 0.375])
    rows = [(t, "scene", "ground", Tt), (t2, "scene", "ground", Tt2)]
    rows.append((node, "table", "top", on_top(rows, node, t, Tt, "top", 0.0, 0.0)))
    return build(rows)


def test_face_steadiness_measures_the_real_contact():
    g = _wedge_scene()
    node = g.nodes["wedge"]
    depths = {f.name: face_steadiness(node, f)[0] for f in node.resting_faces}
    assert depths["0:-z"] == pytest.approx(0.002, abs=2e-4)
    assert depths["0:-x"] > 0.02
    d, area = contact_stability(g, "wedge")
    assert d == pytest.approx(0.002, abs=2e-4) and area == pytest.approx(0.1 * 0.06, rel=1e-3)


def test_a_margin_keeps_moved_objects_off_faces_they_barely_stand_on():
    g = _wedge_scene()
    goal = Goal((Relation("wedge", "on", "table_2"),))
    sp = SynthesisProblem.build(g, goal, margin=0.005)
    names = [f.name for f in g.nodes["wedge"].resting_faces]
    assert names.index("0:-z") not in sp.steady["wedge"]
    res = synthesize_goal(g, goal, seed=0, time_limit=30, margin=0.005)
    assert res.status is Status.SOLVED, res.reason
    gg = res.goal_scene
    assert check_scene(gg) == []
    depth, _ = contact_stability(gg, "wedge")
    assert depth >= 0.005
    # without a margin the cheapest move keeps the face it stands on
    plain = synthesize_goal(g, goal, seed=0, time_limit=30, margin=0.0).goal_scene
    assert contact_stability(plain, "wedge")[0] < 0.005


@pytest.mark.parametrize("bad", [-0.001, 0.5, float("nan"), "1cm"])
def test_a_margin_out_of_range_is_refused(bad):
    g = _wedge_scene()
    with pytest.raises(ValueError, match="margin"):
        synthesize_goal(g, Goal((Relation("wedge", "on", "table_2"),)), margin=bad)


def test_an_object_without_a_steady_face_may_still_move_on_its_steadiest():
    g = _wedge_scene()
    sp = SynthesisProblem.build(g, Goal(), margin=0.09)
    node = g.nodes["wedge"]
    best = int(np.argmax([face_steadiness(node, f)[0] for f in node.resting_faces]))
    assert sp.steady["wedge"] == frozenset([best])
