"""The parts of goal synthesis on their own: nogoods, the structure stream (III-A), Algorithm 1 (III-B)."""

from __future__ import annotations

import numpy as np

from cgplus.goal import GAParams
from cgplus.goal.nogoods import Nogoods
from cgplus.goal.poses import synthesize_poses
from cgplus.goal.problem import SynthesisProblem
from cgplus.goal.structure import StructureSearch, evaluate, initial_genome
from cgplus.problem import Goal, Relation
from cgplus.rules import check_scene
from cgplus.utils import Deadline

from .scenes import plates


def _problem(n: int = 3):
    g = plates(n, seed=0)
    rels = tuple(Relation(f"plate_{j}", "in", f"plate_{i}") for i in range(1, n + 1) for j in range(i + 1, n + 1))
    return SynthesisProblem.build(g, Goal(rels))


def test_a_nogood_rules_out_its_supersets_and_bumps_the_version():
    sp = _problem()
    genome = initial_genome(sp)
    ng = Nogoods()
    groups = {("table", "top"): ["plate_1", "plate_2", "plate_3"]}
    assert ng.count(genome, groups) == 0
    ng.add(genome, "table", "top", ["plate_1", "plate_2"])
    assert ng.version == 1 and len(ng) == 1
    assert ng.count(genome, groups) == 1
    assert ng.count(genome, {("table", "top"): ["plate_1", "plate_3"]}) == 0


def test_the_fitness_counts_a_nogood_as_an_infeasible_slot():
    sp = _problem()
    genome = initial_genome(sp)
    ng = Nogoods()
    before = evaluate(sp, genome, GAParams(), ng)
    ng.add(genome, "table", "top", list(genome))
    after = evaluate(sp, genome, GAParams(), ng)
    assert after.infeasible == before.infeasible + 1
    assert after.cost > before.cost


def test_the_search_yields_each_valid_structure_once_and_rescores_after_a_nogood():
    sp = _problem()
    ng = Nogoods()
    search = StructureSearch(sp, GAParams(generations=60), ng, np.random.default_rng(0), Deadline(30))
    seen = []
    for genome in search:
        assert evaluate(sp, genome, GAParams()).valid
        assert genome.key() not in seen
        seen.append(genome.key())
        # pretend every surface failed: the same structure must never come back
        for p, s in {genome[o][:2] for o in genome}:
            ng.add(genome, p, s, [o for o in genome if genome[o][:2] == (p, s)])
        if len(seen) == 3:
            break
    assert len(seen) >= 1
    assert search.generations >= 1 and search.evaluations >= 1


def test_algorithm_1_places_the_first_structure_of_the_search():
    sp = _problem(4)
    search = StructureSearch(sp, GAParams(), Nogoods(), np.random.default_rng(1), Deadline(30))
    genome = next(iter(search))
    out = synthesize_poses(sp, genome, np.random.default_rng(1), Deadline(30))
    assert out.reason is None and out.failed is None
    assert check_scene(out.scene) == []
    assert all(out.scene.parent[o] == genome[o][0] for o in genome)


def test_piling_objects_too_tall_for_a_container_is_no_cheaper_than_standing_them_side_by_side():
    """Each rider above the ceiling counts, as each object too tall on its own does (the wardrobe's
    GA settled for 100+ generations on the upright purple box and bottle piled on the brown box)."""
    import cgplus
    from cgplus.goal.structure import Genome, _unhappy

    scene, goal = cgplus.load_example("wardrobe")
    sp = SynthesisProblem.build(scene, goal, margin=0.005)
    rest = {"brown_box": ("drawer", "inside", 0), "cup": ("drawer", "inside", 0), "cylinder": ("drawer", "inside", 0)}
    side = Genome({**rest, "purple_box": ("drawer", "inside", 0), "bottle": ("drawer", "inside", 0)})
    piled = Genome({**rest, "purple_box": ("brown_box", "top", 0), "bottle": ("purple_box", "0:+z", 0)})
    a, b = evaluate(sp, side, GAParams()), evaluate(sp, piled, GAParams())
    assert a.unmet == b.unmet == 0
    assert a.infeasible == b.infeasible == 2
    assert {"purple_box", "bottle"} <= set(_unhappy(sp, piled)), "what sticks out is worth moving"
    # the paper's: lying down, the purple box carries the upright cup and cylinder under the ceiling
    low = Genome({**rest, "purple_box": ("drawer", "inside", 1), "bottle": ("drawer", "inside", 2)})
    low["cup"] = low["cylinder"] = ("purple_box", "0:-x", 0)
    assert evaluate(sp, low, GAParams()).valid


def _cube_on_a_table_loading(support_xy, heavy_xy, heavy_mass=2.0):
    """A free cube on a 0.6 m square table top whose weight a movable support below must carry.

    The support (a 4 cm square at ``support_xy`` in the world, standing level) already carries
    ``heavy_mass`` kg centred at ``heavy_xy``: where the cube goes decides whether it tips.
    """
    from shapely.geometry import box as shapely_box

    from cgplus.geometry import primitives as P
    from cgplus.geometry import transforms as tf
    from cgplus.geometry.collision import DistanceQuery
    from cgplus.goal.poses import PoseParams, SupportLoads, SurfaceProblem

    from .scenes import build, movable, on_top, table

    t = table((0.6, 0.6, 0.75))
    Tt = tf.translation([0, 0, 0.375])
    cube = movable("cube", P.box([0.05, 0.05, 0.05]), mass=0.5)
    rows = [(t, "scene", "ground", Tt)]
    rows.append((cube, "table", "top", on_top(rows, cube, t, Tt, "top", 0.0, 0.0)))
    g = build(rows)
    x, y = support_xy
    post = shapely_box(x - 0.02, y - 0.02, x + 0.02, y + 0.02)
    params = PoseParams()
    load = SupportLoads.of(
        [("post", np.eye(4), post, heavy_mass, heavy_mass * np.array([*heavy_xy, 0.8]))], params.com_margin
    )
    faces = {"cube": g.nodes["cube"].resting_faces[0]}
    return SurfaceProblem(g, "table", "top", ["cube"], [], ["table"], faces, params, DistanceQuery(), load)


def test_a_load_no_pose_can_balance_fails_at_once_and_one_that_can_is_searched():
    """Pose synthesis proves a tipped support instead of restarting (four-objects' slow seeds)."""
    from cgplus.utils import Deadline

    # 2 kg at x = 0.9 over a post at x = 0.6: the cube (0.5 kg, x <= 0.3) cannot pull the centre back onto the post
    far = _cube_on_a_table_loading((0.6, 0.0), (0.9, 0.0))
    assert far._loads_out_of_reach()
    T, iterations = far.solve(np.random.default_rng(0), {}, Deadline(10))
    assert T is None and iterations <= far.params.iterations, "no restart after the first try"
    # 2 kg at x = 0.05 over a post at x = 0: the cube between x = -0.27 and -0.11 balances it; nothing is proven
    near = _cube_on_a_table_loading((0.0, 0.0), (0.05, 0.0))
    assert not near._loads_out_of_reach()
    T, _ = near.solve(np.random.default_rng(0), {}, Deadline(10))
    assert T is not None
    com = (2.0 * np.array([0.05, 0.0]) + 0.5 * T["cube"][:2, 3]) / 2.5
    assert np.all(np.abs(com) <= 0.02)
