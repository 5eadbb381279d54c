"""Task planning in tight space: free space, blocks as each other's temporary space.

Every plan returned is replayed by ``cgplus check``; a search that cannot
find room is answered ``timeout`` ("gave up"), never ``infeasible``.
"""

from __future__ import annotations

import numpy as np
import pytest
import task_scenes as S

import cgplus
from cgplus.errors import Status
from cgplus.examples.blocksworld import CUBE, blocksworld, table_cells
from cgplus.rules import check_plan, check_scene, penetrations, stability_violation
from cgplus.task import NoFreePose, find_free_pose, plan_task
from cgplus.task.intermediate import free_candidates, free_region, temporary_tops


def _solved(g0, gg, goal, **kw):
    assert check_scene(g0) == [] and check_scene(gg) == []
    plan = plan_task(g0, gg, goal, **kw)
    assert plan.status is Status.SOLVED, plan.reason
    assert [str(v) for v in check_plan(g0, plan, goal)] == []
    return plan


# -- free space ------------------------------------------------------------------
def test_a_narrow_pocket_is_found_without_a_single_sample():
    g = S.pocket()
    T = find_free_pose(g, "p", "table", "top", rng=0, tries=0)
    g.move_subtree("p", "table", "top", T)
    assert penetrations(g, ["p"]) == [] and stability_violation(g, "p") is None
    assert abs(T[0, 3] - 0.1) < 0.003  # in the pocket


def test_free_region_is_the_pocket_and_its_candidates_lie_in_it():
    g = S.pocket()
    free = free_region(g, "p", "table", "top", 0.0)
    lo_x, lo_y, hi_x, hi_y = free.bounds
    assert 0.097 < lo_x <= hi_x < 0.103 and hi_y - lo_y <= 0.0101  # 4.5 mm of play less 2 x 2 mm of clearance
    pts = free_candidates(free)
    assert len(pts) and np.all(np.abs(pts[:, 0] - 0.1) < 0.003)


def test_a_free_region_is_remembered_per_configuration_and_never_stale():
    """The repair loop asks for the same aside again; a neighbour moved away is a new question."""
    from cgplus.geometry import transforms as tf

    g = S.pocket(gap=0.045)
    assert free_region(g, "p", "table", "top", 0.0).is_empty
    assert free_region(g, "p", "table", "top", 0.0) is free_region(g, "p", "table", "top", 0.0)
    h = g.copy()
    h.move_subtree("w0", "table", "top", tf.translation([1.5, 0.0, 0.775]))  # off the table: a gap opens
    assert not free_region(h, "p", "table", "top", 0.0).is_empty
    assert free_region(g, "p", "table", "top", 0.0).is_empty
    g.move_subtree("w0", "table", "top", tf.translation([1.5, 0.0, 0.775]))  # in place
    assert not free_region(g, "p", "table", "top", 0.0).is_empty


def test_no_room_at_all_gives_an_empty_region():
    g = S.pocket(gap=0.045)  # narrower than the cube
    assert free_region(g, "p", "table", "top", 0.0).is_empty
    assert free_region(g, "p", "table", "top", np.pi / 4).is_empty


def test_tops_of_movable_objects_ranked_by_when_they_move():
    g0, _, _ = S.occupied_swap()
    g = g0.copy()
    g.detach("b")
    tops = temporary_tops(g, {"b"}, [{"a"}])
    assert tops == [("c", "top"), ("a", "top")]  # no fixture: the table is the swap surface, listed apart
    assert temporary_tops(g, {"b", "c"}, []) == [("a", "top")]


# -- ordering and temporary space ------------------------------------------------
def test_goal_poses_occupied_at_the_start_are_ordered_with_a_top_as_temporary_space():
    plan = _solved(*S.occupied_swap())
    places = [(a.object, a.target) for a in plan.actions if a.type == "place"]
    assert ("a", "c") in places or ("b", "c") in places  # one waits on c: the table has no free cell
    assert len(places) == 3


def test_no_temporary_space_is_no_proof():
    plan = plan_task(*S.two_cell_swap())
    assert plan.status is Status.GAVE_UP and not plan.actions
    assert "gave up" in plan.reason and "no proof" in plan.reason


# -- blocksworld on a tight table ------------------------------------------------
def test_blocksworld_generator_is_tight_seeded_and_valid():
    for n in (1, 2, 5, 9):
        scene, goal = blocksworld(n, seed=3)
        assert (scene, goal) == blocksworld(n, seed=3)
        g = cgplus.load_scene(scene)
        assert check_scene(g) == []
        rows, cols = table_cells(n)
        assert rows * cols <= max(3, n // 2 + 2)  # room for about half the blocks
        lo, hi = g.world_aabb("table")
        assert (hi[0] - lo[0]) * (hi[1] - lo[1]) < (rows * cols + 1) * (CUBE + 0.01) ** 2
        on = {r["object"]: r["on"] for r in goal["relations"]}
        assert sorted(on) == sorted(o for o in g.nodes if o != "table")
        assert sum(v == "table" for v in on.values()) <= rows * cols - 1


def _blocksworld(n, seed):
    scene, goal = cgplus.load_example("blocksworld", n=n, seed=seed)
    plan = cgplus.plan(scene, goal, seed=seed, time_limit=60)
    assert plan.status is not Status.INFEASIBLE, plan.reason  # solvable by construction
    assert plan.status is Status.SOLVED, plan.reason
    assert [str(v) for v in check_plan(scene, plan, goal)] == []
    return plan


@pytest.mark.parametrize("n,seed", [(4, s) for s in range(6)] + [(5, 3), (5, 4), (6, 1), (6, 5), (8, 1)])
def test_blocksworld_plans_pass_check(n, seed):
    _blocksworld(n, seed)


@pytest.mark.slow
@pytest.mark.parametrize("n,seed", [(6, 0), (6, 2), (8, 2), (8, 3), (10, 0), (10, 3)])
def test_blocksworld_larger_plans_pass_check(n, seed):
    _blocksworld(n, seed)


@pytest.mark.parametrize("seed", range(6))
def test_random_crowded_tables_free_poses_pass_the_rules(seed):
    rng = np.random.default_rng(seed)
    b = S.Builder(("table",))
    b.fixture_at(S.slab("table", [0.4, 0.3, 0.75]), S.tf.translation([0, 0, 0.375]))
    placed = 0
    for k in range(30):  # boxes of random sizes and yaws wherever they fit, until the table is crowded
        size = rng.uniform(0.03, 0.12, size=3)
        x, y, yaw = rng.uniform(-0.2, 0.2), rng.uniform(-0.15, 0.15), rng.uniform(-np.pi, np.pi)
        b.on(S.block(f"o{k}", size), "table", "top", x, y, yaw)
        g = b.graph()
        if check_scene(g):
            del b.nodes[f"o{k}"], b.parent[f"o{k}"], b.surface[f"o{k}"], b.pose[f"o{k}"]
        else:
            placed += 1
    b.on(S.cube("p"), "table", "top", 1.0)
    g = b.graph()
    g.detach("p")
    free = [free_region(g, "p", "table", "top", yaw) for yaw in (0.0, np.pi / 4)]
    try:
        T = find_free_pose(g, "p", "table", "top", rng=seed, tries=0)
    except NoFreePose:
        assert all(f.is_empty for f in free), "a candidate of a non-empty free region passes the rules"
        return
    g.move_subtree("p", "table", "top", T)
    assert penetrations(g, ["p"]) == [] and stability_violation(g, "p") is None
    assert placed >= 5
