"""Do plans stand?  Random problems with pybullet_data meshes, planned with a stability margin, replayed in PyBullet.

Plans that pass R4 (2 mm contact band, 1 mm centre-of-mass slack)
can still topple in simulation (a teddy on a hull face that touches 1.5 cm2).
Each problem puts 2-4 meshes (teddy, duck, mug, lego, random_urdfs) on one
table, each on its steadiest face at a random spot and yaw, with a movable
block on a second table; the goal sends every object to the second table,
one of them onto the block, and in half the problems with a mug the block
onto the mug's rim. Every plan is checked (``cgplus check``'s rules),
then replayed by ``cgplus simulate``; an object *moves* when it drifts past
the simulator's tolerance (1 cm, 5 degrees) after the initial settling.

Run: ``python benchmarks/bench_margin_sim.py [--problems 200] [--margin 0.005] [--seed 0]``
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import time

import numpy as np

from cgplus import Status
from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.goal import DEFAULT_MARGIN
from cgplus.goal.problem import face_steadiness
from cgplus.graph import ContactGraph, ObjectNode
from cgplus.graph.surfaces import auto_surfaces, support_surface
from cgplus.pipeline import plan
from cgplus.problem import Goal, Relation
from cgplus.rules import check_plan, check_scene

MESHES = [
    ("teddy2_VHACD_CHs.obj", 0.1),
    ("duck_vhacd.obj", 0.05),
    ("objects/mug.obj", 1.0),
    ("lego/lego.obj", 0.1),
    *[(f"random_urdfs/{k:03d}/{k:03d}.obj", 0.015) for k in range(12)],
]


@functools.cache
def _mesh(name: str, scale: float) -> P.Primitive:
    import pybullet_data
    import trimesh

    m = trimesh.load(os.path.join(pybullet_data.getDataPath(), name), force="mesh")
    m.apply_scale(scale)
    return P.mesh(m, source={"path": name, "scale": scale})


def _node(oid: str, prims, surfaces, movable=True) -> ObjectNode:
    v = np.array([p.volume for p in prims])
    c = np.array([tf.apply(p.frame, p.centroid[None])[0] for p in prims])
    com = (v[:, None] * c).sum(axis=0) / v.sum()
    return ObjectNode(oid, oid, tuple(prims), movable=movable, mass=500.0 * v.sum(), com=com, surfaces=tuple(surfaces))


def _table(oid: str) -> ObjectNode:
    top = [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]]
    return _node(oid, [P.box([1.2, 0.8, 0.75])], [support_surface("top", 0.375, top)], movable=False)


def problem(seed: int) -> tuple[ContactGraph, Goal]:
    """One random problem (see the module docstring)."""
    rng = np.random.default_rng(seed)
    nodes, parent, surface, pose = {}, {}, {}, {}

    def put(n: ObjectNode, T, p, s):
        nodes[n.id], pose[n.id], parent[n.id], surface[n.id] = n, T, p, s

    a, b = _table("table_a"), _table("table_b")
    put(a, tf.translation([0, 0, 0.375]), "scene", "ground")
    put(b, tf.translation([1.5, 0, 0.375]), "scene", "ground")
    block = _node("block", [P.box([0.14, 0.14, 0.05])], auto_surfaces((P.box([0.14, 0.14, 0.05]),)))
    top_b = pose["table_b"] @ b.surface("top").frame
    put(block, top_b @ tf.planar(0.35, 0.2, 0.0) @ block.resting_faces[0].rest, "table_b", "top")
    top_a = pose["table_a"] @ a.surface("top").frame
    spots: list[tuple[np.ndarray, float]] = []
    names = []
    for k in range(int(rng.integers(2, 5))):
        while True:
            name, scale = MESHES[int(rng.integers(len(MESHES)))]
            prim = _mesh(name, scale)
            n = _node(f"obj_{k}", [prim], auto_surfaces((prim,)))
            faces = n.resting_faces
            f = max(range(len(faces)), key=lambda i: face_steadiness(n, faces[i])[0])
            if face_steadiness(n, faces[f])[0] >= DEFAULT_MARGIN:
                break  # a mesh that stands on no face at all cannot take part (see unsteady())
        r = float(np.linalg.norm(prim.points[:, :2], axis=1).max()) + 0.01
        for _ in range(200):
            xy = rng.uniform([-0.6 + r, -0.4 + r], [0.6 - r, 0.4 - r])
            if all(np.linalg.norm(xy - q) > r + rq for q, rq in spots):
                break
        spots.append((xy, r))
        put(n, top_a @ tf.planar(xy[0], xy[1], float(rng.uniform(-np.pi, np.pi))) @ faces[f].rest, "table_a", "top")
        names.append(n.id)
    on_block = names[int(rng.integers(len(names)))]
    rels = [Relation(o, "on", "block" if o == on_block else "table_b") for o in names]
    mugs = [o for o in names if nodes[o].primitives[0].source["path"] == "objects/mug.obj" and o != on_block]
    if mugs and rng.random() < 0.5:
        rels.append(Relation("block", "on", mugs[0]))  # the block balanced on a mug's rim
    return ContactGraph(nodes, parent, surface, pose), Goal(tuple(rels))


def unsteady() -> list[str]:
    """The meshes of :data:`MESHES` without a face whose flat contact keeps the centre of mass the default margin deep."""
    out = []
    for name, scale in MESHES:
        n = _node("o", [_mesh(name, scale)], [])
        if max(face_steadiness(n, f)[0] for f in n.resting_faces) < DEFAULT_MARGIN:
            out.append(name)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=200)
    ap.add_argument("--margin", type=float, default=None, help="metres (default: the planner's default)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    from cgplus.sim import simulate

    print("meshes left out (no steady face):", ", ".join(unsteady()) or "none", flush=True)
    solved = moved_objects = objects = problems_with_motion = skipped = 0
    times = []
    for k in range(args.problems):
        scene, goal = problem(args.seed + k)
        if check_scene(scene):
            skipped += 1
            continue
        t = time.perf_counter()
        result = plan(scene, goal, seed=k, time_limit=30, margin=args.margin)
        times.append(time.perf_counter() - t)
        if result.status is not Status.SOLVED:
            print(f"problem {k}: {result.status}: {result.reason}", flush=True)
            continue
        assert check_plan(scene, result, goal) == [], k
        solved += 1
        report = simulate(scene, result)
        moving = {d.object for d in report.drifts if d.action_index >= 0}
        objects += len(scene.nodes)
        moved_objects += len(moving)
        problems_with_motion += bool(moving)
        if moving:
            print(f"problem {k}: moved in simulation: {sorted(moving)}", flush=True)
    print(
        f"margin {args.margin}: {solved}/{args.problems - skipped} solved (skipped {skipped} invalid scenes), "
        f"{moved_objects} of {objects} objects moved in {problems_with_motion} problems; "
        f"plan time median {statistics.median(times):.3f} s"
    )


if __name__ == "__main__":
    main()
