"""The Fast Downward baseline of ``cgplus bench`` on hand-built plate-stacking scenes (paper V-A)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cgplus.bench.pddl_baseline import BaselineResult, _discretise, solve_with_pddl
from cgplus.errors import Status
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT, ContactGraph, ObjectNode
from cgplus.graph.surfaces import auto_surfaces, support_surface
from cgplus.problem import Goal, Relation
from cgplus.rules import check_plan

TABLE = (1.5, 1.5, 0.75)
PLATE_H = 0.02
RADII = (0.20, 0.18, 0.16)
XY = ((-0.4, -0.4), (0.4, -0.4), (0.0, 0.4))


def stacking_scene(radii=RADII, xy=XY) -> ContactGraph:
    """A fixture table and plates ``plate_1`` (largest) ... standing on its ``top``."""
    hx, hy, hz = (s / 2.0 for s in TABLE)
    top = support_surface("top", hz, [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)])
    nodes = {"table": ObjectNode("table", "table", (P.box(TABLE),), movable=False, mass=50.0, surfaces=(top,))}
    parent, surface, pose = {"table": ROOT}, {"table": "ground"}, {"table": tf.translation([0.0, 0.0, hz])}
    for i, (r, (x, y)) in enumerate(zip(radii, xy), start=1):
        prims = (P.cylinder(r, PLATE_H),)
        o = f"plate_{i}"
        nodes[o] = ObjectNode(o, "plate", prims, mass=0.5, surfaces=tuple(auto_surfaces(prims)))
        parent[o], surface[o] = "table", "top"
        pose[o] = tf.translation([x, y, TABLE[2] + PLATE_H / 2.0])
    return ContactGraph(nodes, parent, surface, pose)


def smaller_in_larger(n: int) -> Goal:
    """The paper's pair-wise size constraint: every smaller plate above every larger one."""
    return Goal(tuple(Relation(f"plate_{j}", "in", f"plate_{i}") for i in range(1, n + 1) for j in range(i + 1, n + 1)))


def assert_checked(scene: ContactGraph, res: BaselineResult, goal: Goal) -> None:
    assert res.success, res.reason
    assert res.plan_length == len(res.actions) == len(res.steps)
    assert check_plan(scene, res.to_plan(), goal) == []


def test_three_plates_stack_in_four_actions():
    scene, goal = stacking_scene(), smaller_in_larger(3)
    res = solve_with_pddl(scene, goal)
    assert res.status == "solved" and res.reason is None
    assert res.to_plan().status is Status.SOLVED
    assert res.plan_length == 2 * (3 - 1)  # plate_1 stays put: pick and place plate_2, then plate_3
    assert all(a.object != "plate_1" for a in res.actions)
    assert_checked(scene, res, goal)
    assert set(res.timings) == {"preparation", "search", "total"}
    assert 0 < res.timings["preparation"] <= res.timings["total"]
    assert 0 < res.timings["search"] <= res.timings["total"]


def test_placed_poses_are_centred_on_the_plate_below():
    scene, goal = stacking_scene(), smaller_in_larger(3)
    res = solve_with_pddl(scene, goal)
    places = [a for a in res.actions if a.type == "place"]
    assert [(a.object, a.target) for a in places] == [("plate_2", "plate_1"), ("plate_3", "plate_2")]
    for k, a in enumerate(places, start=1):
        expect = scene.pose["plate_1"][:3, 3] + [0.0, 0.0, k * PLATE_H]
        np.testing.assert_allclose(a.pose[:3, 3], expect, atol=1e-9)


def test_wrong_order_stack_uses_a_free_spot():
    # the largest plate starts on the smallest: it must go to a free table spot first
    scene = stacking_scene()
    x, y = XY[2]
    scene.move_subtree("plate_1", "plate_3", "0:+z", tf.translation([x, y, TABLE[2] + 1.5 * PLATE_H]))
    assert check_plan(scene, BaselineResult(True, "solved").to_plan(), Goal()) == []  # a valid start
    goal = smaller_in_larger(3)
    res = solve_with_pddl(scene, goal)
    assert res.steps[0] == "pick_from_object(plate_1, plate_3)"
    assert res.steps[1].startswith("place_on_spot(plate_1, spot_table_")
    assert res.plan_length == 6
    assert_checked(scene, res, goal)


def test_on_relations_and_goals_that_hold_already():
    scene = stacking_scene()
    res = solve_with_pddl(scene, Goal((Relation("plate_3", "on", "plate_1"),)))
    assert res.steps == ["pick_from_spot(plate_3, init_plate_3, table)", "place_on_object(plate_3, plate_1)"]
    res = solve_with_pddl(scene, Goal((Relation("plate_1", "on", "table"), Relation("plate_2", "in", ROOT))))
    assert res.success and res.actions == [] and res.plan_length == 0


def test_larger_on_smaller_is_unsolvable():
    res = solve_with_pddl(stacking_scene(), Goal((Relation("plate_1", "on", "plate_2"),)))
    assert (res.success, res.status) == (False, "unsolvable")
    # unsolvable over the discrete poses is no proof for the continuous problem
    assert res.to_plan().status is Status.GAVE_UP and res.reason


@pytest.mark.parametrize(
    "goal, words",
    [
        (Goal((Relation("plate_1", "on", ROOT),)), "ground"),
        (Goal((Relation("table", "on", "plate_1"),)), "movable"),
    ],
)
def test_goals_outside_the_model_are_unsupported(goal, words):
    res = solve_with_pddl(stacking_scene(), goal)
    assert (res.success, res.status) == (False, "unsupported")
    assert words in res.reason


def test_time_limit_spent_in_preparation_is_a_timeout():
    res = solve_with_pddl(stacking_scene(), smaller_in_larger(3), time_limit=1e-6)
    assert (res.success, res.status, res.actions) == (False, "timeout", [])
    assert res.to_plan().status is Status.TIMEOUT


@pytest.mark.parametrize("kwargs", [{"time_limit": 0.0}, {"time_limit": -1.0}, {"spots_per_object": -1}])
def test_bad_arguments(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        solve_with_pddl(stacking_scene(), smaller_in_larger(3), **kwargs)


def test_static_facts_follow_the_geometry():
    scene = stacking_scene()
    m = _discretise(scene, spots_per_object=2)
    radius = dict(zip(["plate_1", "plate_2", "plate_3"], RADII))
    # fits is the size constraint: strictly smaller on larger
    assert m.fits == {(a, b) for a, b in itertools.permutations(radius, 2) if radius[a] < radius[b]}
    assert set(m.slots) == set(radius) and all(s.surface.name == "0:+z" for s in m.slots.values())
    assert m.init_at == {o: f"init_{o}" for o in radius}
    free = [s for s in m.spots if s.name.startswith("spot_")]
    assert 0 < len(free) <= 2 * len(radius)
    # collisions are symmetric, every object collides with anything at its own spot ...
    assert all((b, sb, a, sa) in m.collides for a, sa, b, sb in m.collides)
    for (a, sa), (b, sb) in itertools.permutations(sorted(m.spot_ok), 2):
        if a != b and sa == sb:
            assert (a, sa, b, sb) in m.collides
    # ... but free spots are clear of each other and of where the plates start
    for _a, sa, b, sb in m.collides:
        if sa != sb:
            assert not (sa.startswith("spot_") and sb.startswith("spot_"))
            assert not (sa.startswith("spot_") and sb == f"init_{b}")


@pytest.mark.slow
@pytest.mark.parametrize("n", [2, 4, 6, 8])
def test_generated_stacking_scales(n):
    """The benchmark's own instances (paper V-A), once per size; prints the times."""
    from cgplus.examples.stacking import stacking
    from cgplus.io import load_goal, load_scene

    scene_doc, goal_doc = stacking(n, seed=0)
    scene = load_scene(scene_doc)
    goal = load_goal(goal_doc, scene)
    res = solve_with_pddl(scene, goal, time_limit=120.0)
    assert_checked(scene, res, goal)
    assert res.plan_length >= 2 * (n - 1)
    t = res.timings
    print(
        f"\nN={n}: preparation {t['preparation']:.3f} s, search {t['search']:.3f} s, "
        f"total {t['total']:.3f} s, {res.plan_length} actions, {res.stats}"
    )


@pytest.mark.slow
def test_search_timeout():
    from cgplus.examples.stacking import stacking
    from cgplus.io import load_goal, load_scene

    scene_doc, goal_doc = stacking(10, seed=0)  # about 100 s of search with lama-first
    scene = load_scene(scene_doc)
    res = solve_with_pddl(scene, load_goal(goal_doc, scene), time_limit=2.0)
    assert (res.success, res.status) == (False, "timeout")
    assert res.timings["search"] > 0 and res.timings["total"] < 10.0


def test_leaves_nothing_in_the_working_directory(tmp_path, monkeypatch):
    # Fast Downward writes output.sas to the current directory unless told otherwise
    monkeypatch.chdir(tmp_path)
    assert solve_with_pddl(stacking_scene(), smaller_in_larger(3)).success
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_blocksworld_on_a_tight_table_needs_the_cells_as_spots():
    import cgplus
    from cgplus.examples.blocksworld import cell_centres

    scene, goal = cgplus.load_example("blocksworld", n=4, seed=1)
    # automatically, no free spot fits on the tight table; with its cells (and a block on a block of its size) it solves
    assert _discretise(scene).fits
    res = solve_with_pddl(scene, goal, time_limit=60, extra_spots=[("table", "top", x, y) for x, y in cell_centres(4)])
    assert res.success, res.reason
    assert [str(v) for v in check_plan(scene, res.to_plan(), goal)] == []
