"""``cgplus bench motion``: the executor on random reachable tabletop problems, beside pybullet-planning.

Each problem is a Panda at a table with ``blocks`` 4 cm blocks at random
positions within its reach and a plan moving every block to a free random
target within reach (``2 * blocks`` actions). The executor's success, time
per action (IK and motion planning), total time and joint path length are
recorded. The transit queries it solved (start and goal configurations in the
scene as it was) are then solved again, in a child process (pybullet-planning
talks to PyBullet's client 0 only), by pybullet-planning's
``plan_joint_motion`` (its bidirectional RRT with smoothing) and by cgplus'
:func:`cgplus.motion.planning.plan_joint_path` (OMPL RRT-Connect and
shortcuts), with the same collision world, for a side-by-side per-query time,
reported apart for straight-line queries (the straight line is free: both
planners only check it) and searched ones (random free configurations whose
straight line is blocked are added to each scene, since the executor's own
tabletop transits are nearly all straight).
"""

from __future__ import annotations

import csv
import statistics
import time

import numpy as np

from ..utils import rng as make_rng

BASE = (-0.15, 0.0)
R_IN, R_OUT = 0.38, 0.68
SPACING = 0.09


def random_problem(blocks: int, seed: int) -> tuple[dict, dict]:
    """Scene and plan documents of one random reachable tabletop problem."""
    from ..examples._docs import table_object
    from ..examples.robot_scenes import TABLE_TOP, _block, panda

    rng = make_rng(seed)
    pts: list[np.ndarray] = []
    while len(pts) < 2 * blocks:
        r, th = rng.uniform(R_IN, R_OUT), rng.uniform(-1.2, 1.2)
        x = np.array([BASE[0] + r * np.cos(th), BASE[1] + r * np.sin(th)])
        if all(np.linalg.norm(x - q) >= SPACING for q in pts):
            pts.append(x)
    objects = [table_object((1.1, 1.6, TABLE_TOP), "table", (0.3, 0.0))]
    actions = []
    for k in range(blocks):
        objects.append(_block(f"b{k}", 0.04, tuple(pts[k]), yaw=float(rng.uniform(-0.7, 0.7))))
        x, y = pts[blocks + k]
        actions.append({"type": "pick", "object": f"b{k}", "from": "table"})
        actions.append(
            {
                "type": "place",
                "object": f"b{k}",
                "on": "table",
                "surface": "top",
                "pose": {"xyz": [float(x), float(y), TABLE_TOP + 0.02]},
            }
        )
    scene = {
        "format": "cgplus-scene/1",
        "name": f"bench-motion-{seed}",
        "objects": objects,
        "robot": panda([(BASE[0], BASE[1], TABLE_TOP, 0.0)]),
    }
    plan = {"format": "cgplus-plan/1", "status": "solved", "actions": actions}
    return scene, plan


SEARCHED_EXTRA = 4
"""Per recorded scene, random pairs of free configurations whose straight line is blocked (searched queries)."""


def _queries_child(queries, time_limit: float, seed: int, extra: int = SEARCHED_EXTRA) -> list[dict]:
    """Solve transit queries with pybullet-planning and with cgplus' planner (run in a fresh process).

    Each row says whether the query is ``straight`` (the straight line between
    its ends is free: both planners only check it) or needs a search. The
    executor's tabletop transits are nearly all straight, so for each distinct
    scene ``extra`` searched queries are added: random free configurations whose
    straight line is blocked (seeded from ``seed``).
    """
    from ..sim.bullet import _pybullet

    _pybullet()  # imported quietly first: pybullet's banner would corrupt the output
    from pybullet_planning import plan_joint_motion

    from ..motion.planning import CHECK_STEP, _edge_free, first_invalid, plan_joint_path
    from ..motion.world import RobotWorld

    out = []
    rng = make_rng(seed)
    seen: set[int] = set()
    for g, base, a, b in queries:
        with RobotWorld(g, g.robot) as world:
            if world.cid != 0:
                raise RuntimeError("pybullet-planning needs PyBullet client 0")
            world.set_base(base)
            world.set_gripper(g.robot.max_width)
            obstacles = [*world.scene.body.values(), world.scene.ground]
            lo, hi = world.robot.limits

            def valid(q, world=world) -> bool:
                world.set_q(q)
                return not any(c.distance < 0.0 for c in world.contacts(0.0))

            todo = [(a, b, "executor")]
            if id(g.nodes) not in seen:  # one scene per problem: add searched queries in it
                seen.add(id(g.nodes))
                for _ in range(200 * extra):
                    if len(todo) > extra:
                        break
                    qa, qb = rng.uniform(lo, hi), rng.uniform(lo, hi)
                    if valid(qa) and valid(qb) and not _edge_free(qa, qb, valid, CHECK_STEP):
                        todo.append((qa, qb, "random"))
            for qa, qb, source in todo:
                row = {"source": source, "straight": _edge_free(qa, qb, valid, CHECK_STEP)}
                t0 = time.perf_counter()
                try:
                    path = plan_joint_path(valid, qa, qb, lo, hi, rng=rng, time_limit=time_limit)
                    row["cgplus_s"], row["cgplus_ok"] = time.perf_counter() - t0, first_invalid(path, valid) is None
                    row["cgplus_len"] = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
                except Exception:
                    row["cgplus_s"], row["cgplus_ok"], row["cgplus_len"] = time.perf_counter() - t0, False, float("nan")
                world.set_q(qa)
                t0 = time.perf_counter()
                path = plan_joint_motion(
                    world.body,
                    world.arm,
                    list(map(float, qb)),
                    obstacles=obstacles,
                    self_collisions=False,
                    max_time=time_limit,
                )
                row["pbp_s"] = time.perf_counter() - t0
                row["pbp_ok"] = path is not None
                row["pbp_len"] = (
                    float(np.linalg.norm(np.diff(np.asarray(path), axis=0), axis=1).sum())
                    if path is not None
                    else float("nan")
                )
                out.append(row)
    return out


def run_motion(args) -> int:
    """The ``cgplus bench motion`` command: prints a summary, writes ``--csv`` (one row per problem)."""
    import multiprocessing as mp

    from ..io import load_plan, load_scene
    from ..motion.executor import execute
    from ..rules.motion import check_trajectory
    from .machine import machine

    problems = int(args.repeats)
    sizes = args.sizes
    if isinstance(sizes, str):
        sizes = [int(t) for t in sizes.split(",") if t.strip()]
    # the stacking sizes are the default of --sizes: then problems of 20 actions
    blocks = 10 if not sizes or list(sizes) == [2, 4, 6, 8, 10] else int(sizes[0])
    print(f"machine: {machine()}", flush=True)
    print(f"motion: {problems} random tabletop problems, {blocks} blocks ({2 * blocks} actions) each", flush=True)
    rows, queries = [], []
    for k in range(problems):
        scene_doc, plan_doc = random_problem(blocks, args.seed + k)
        scene = load_scene(scene_doc)
        plan = load_plan(plan_doc, scene)
        record: list = []
        t0, c0 = time.perf_counter(), time.process_time()
        traj = execute(scene, plan, seed=args.seed + k, time_limit=args.time_limit, record=record)
        total, cpu = time.perf_counter() - t0, time.process_time() - c0
        checked = traj.solved and not check_trajectory(scene, plan, traj)
        rows.append(
            {
                "problem": k,
                "seed": args.seed + k,
                "actions": len(plan.actions),
                "success": traj.solved,
                "checked": checked,
                "total_s": total,
                "cpu_s": cpu,
                "ik_s": traj.timings.get("ik", 0.0),
                "motion_s": traj.timings.get("motion", 0.0),
                "per_action_s": total / len(plan.actions),
                "check_s": traj.timings.get("check", 0.0),
                "without_check_s": total - traj.timings.get("check", 0.0),
                "path_rad": traj.length(),
                "reason": traj.reason or "",
            }
        )
        queries += [(q, k) for q in record]
        r = rows[-1]
        print(
            f"  problem {k}: {'ok' if r['success'] else 'FAILED'}{'' if checked or not r['success'] else ' (check failed)'}"
            f" {total:.2f} s ({cpu:.2f} s CPU), ik {r['ik_s']:.2f} s, motion {r['motion_s']:.2f} s, {r['path_rad']:.1f} rad"
            + (f" ({r['reason']})" if r["reason"] else ""),
            flush=True,
        )
    base_rows: list[dict] = []
    if args.baseline != "none" and queries:
        ctx = mp.get_context("spawn")
        with ctx.Pool(1) as pool:
            base_rows = pool.apply(_queries_child, ([q for q, _ in queries], 5.0, args.seed))
    ok = [r for r in rows if r["success"]]
    med = lambda xs: statistics.median(xs) if xs else float("nan")  # noqa: E731
    print(f"success: {len(ok)}/{len(rows)} solved, {sum(r['checked'] for r in rows)}/{len(rows)} pass M1-M5")
    print(
        f"median per problem: total {med([r['total_s'] for r in ok]):.2f} s "
        f"({med([r['cpu_s'] for r in ok]):.2f} s CPU), "
        f"per action {med([r['per_action_s'] for r in ok]):.3f} s, IK {med([r['ik_s'] for r in ok]):.2f} s, "
        f"motion {med([r['motion_s'] for r in ok]):.2f} s, path {med([r['path_rad'] for r in ok]):.1f} rad"
    )
    print(
        f"  of which the executor's proof of its result (check M1-M5): {med([r['check_s'] for r in ok]):.2f} s; "
        f"without it {med([r['without_check_s'] for r in ok]):.2f} s"
    )
    if base_rows:
        print(f"transit queries: {len(base_rows)} (the same start, goal and world for both planners, one run)")
        for label, rs in (
            ("straight-line", [r for r in base_rows if r["straight"]]),
            ("searched", [r for r in base_rows if not r["straight"]]),
        ):
            if not rs:
                print(f"  {label}: none")
                continue
            n = len(rs)
            c_ok = [r for r in rs if r["cgplus_ok"]]
            p_ok = [r for r in rs if r["pbp_ok"]]
            c_med, p_med = med([r["cgplus_s"] for r in rs]), med([r["pbp_s"] for r in rs])
            print(f"  {label}: {n} queries ({sum(r['source'] == 'executor' for r in rs)} from the executor)")
            print(
                f"    cgplus plan_joint_path (OMPL RRT-Connect + shortcuts): {len(c_ok)}/{n} solved, "
                f"median {c_med * 1000:.1f} ms, path {med([r['cgplus_len'] for r in c_ok]):.2f} rad"
            )
            print(
                f"    pybullet-planning plan_joint_motion (birrt + smoothing): {len(p_ok)}/{n} solved, "
                f"median {p_med * 1000:.1f} ms, path {med([r['pbp_len'] for r in p_ok]):.2f} rad"
            )
            print(f"    cgplus / pybullet-planning median time: {c_med / p_med:.2f}")
    if args.csv:
        with open(args.csv, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        print(f"CSV written to {args.csv}")
        if base_rows:
            qpath = str(args.csv).rsplit(".", 1)[0] + "-queries.csv"
            with open(qpath, "w", newline="", encoding="utf-8") as f:
                w = csv.DictWriter(f, fieldnames=list(base_rows[0]))
                w.writeheader()
                w.writerows(base_rows)
            print(f"CSV written to {qpath}")
    return 0 if len(ok) == len(rows) else 1
