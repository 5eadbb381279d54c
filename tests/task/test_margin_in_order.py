"""The planner's stability margin holds in every intermediate state, not only in the goal."""

from __future__ import annotations

import cgplus
from cgplus.errors import Status
from cgplus.goal import DEFAULT_MARGIN
from cgplus.problem import ActionType, apply_action
from cgplus.rules.physics import contact_stability


def _loaded_support_depths(scene, plan):
    """Depth of the centre of mass inside its real contact, for every movable support right after it is loaded."""
    g = scene.copy()
    out = []
    for a in plan.actions:
        apply_action(g, a)
        if a.type == ActionType.PLACE:
            for s in [g.parent[a.object], *g.ancestors(g.parent[a.object])]:
                if s in g.nodes and g.nodes[s].movable:
                    out.append((str(a), s, contact_stability(g, s)[0]))
    return out


def test_four_objects_loads_the_disk_only_with_the_margin_to_spare():
    # the disk overhangs a 5 cm pedestal: loading it off-centre first passes R4 by 1.7 mm and topples in physics
    scene, goal = cgplus.load_example("four-objects")
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60)
    assert plan.status is Status.SOLVED, plan.reason
    assert cgplus.check(scene, plan, goal) == []
    assert plan.stats["margin"] == DEFAULT_MARGIN
    depths = _loaded_support_depths(scene, plan)
    assert depths, "the tower loads the disk"
    assert all(d >= DEFAULT_MARGIN - 1e-9 for _, _, d in depths), depths


def test_a_margin_no_order_can_keep_falls_back_to_r4():
    # 9 cm is more than the pedestal's half width: no order keeps it, yet the problem stays solved
    scene, goal = cgplus.load_example("four-objects")
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60, margin=0.0)
    assert plan.status is Status.SOLVED, plan.reason
    from cgplus.task import plan_task

    again = plan_task(scene, plan.goal_scene, goal, seed=0, margin=0.09)
    assert again.status is Status.SOLVED, again.reason
    assert again.stats["margin"] == 0.0
    assert cgplus.check(scene, again, goal) == []
