"""Real assets (issue 22): import each URDF, check it, and for every container a 5 cm box planned in and closed.

The assets are not shipped (their licences): fetch them under a folder and
run ``python benchmarks/real_assets.py LIST.txt OUT.csv``, LIST one URDF path
a line (``PATH [up]``). One row per URDF: imported (a valid scene), the
containers found, and how many took the box and closed with a plan that
``check`` accepts and ``simulate`` replays.
"""

from __future__ import annotations

import copy
import csv
import sys
import tempfile
import time
from pathlib import Path


def box_in_and_close(doc, base, container, time_limit=40.0):
    import cgplus
    from cgplus.io import load_goal, load_scene
    from cgplus.rules import check_plan
    from cgplus.sim import simulate

    doc = copy.deepcopy(doc)
    for o in doc["objects"]:  # only its interior may take it (``in`` would also hold on its top)
        if o["id"] == container and isinstance(o["surfaces"], list):
            o["surfaces"] = [s for s in o["surfaces"] if s["type"] == "contain" or s["name"].endswith("_bay")]
    g0 = load_scene(copy.deepcopy(doc), base_dir=base)
    lo, hi = g0.world_aabb(container) if False else (None, None)
    xmax = max(float(g0.world_aabb(o)[1, 0]) for o in g0.nodes)
    doc["objects"].append(
        {"id": "box5", "pose": {"xyz": [xmax + 0.3, 0.0, 0.025]}, "geometry": [{"type": "box", "size": [0.05] * 3}]}
    )
    g = load_scene(doc, base_dir=base)
    status = {o["id"]: "closed" for o in doc["objects"] if "status" in o}
    goal = load_goal(
        {"format": "cgplus-goal/1", "relations": [{"object": "box5", "in": container}], "status": status}, g
    )
    plan = cgplus.plan(g, goal, seed=0, time_limit=time_limit)
    if not plan.solved:
        return "plan: " + str(plan.status.value) + ": " + (plan.reason or "")[:120]
    bad = check_plan(g, plan, goal)
    if bad:
        return f"check: {bad[0]}"
    drifts = simulate(g, plan).drifts
    if drifts:
        return f"simulate: {drifts[0]}"
    return "ok"


def main(list_file: str, out_csv: str) -> None:
    from cgplus.compose import import_asset
    from cgplus.io import load_scene
    from cgplus.rules import check_scene

    rows = []
    for line in Path(list_file).read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        parts = line.split()
        urdf, up = Path(parts[0]), (parts[1] if len(parts) > 1 else "z")
        out = tempfile.mkdtemp()
        t = time.perf_counter()
        row = {
            "urdf": str(urdf),
            "imported": False,
            "valid": False,
            "containers": 0,
            "box_in_closed": 0,
            "import_s": 0.0,
            "why": "",
        }
        try:
            res = import_asset(urdf, out_dir=out, up=up)
            row["import_s"] = round(time.perf_counter() - t, 2)
            row["imported"] = True
            g = load_scene(copy.deepcopy(res.doc), base_dir=out)
            bad = check_scene(g)
            row["valid"] = not bad
            if bad:
                row["why"] = str(bad[0])[:160]
            containers = [o["id"] for o in res.doc["objects"] if "joint" in o]
            row["containers"] = len(containers)
            whys = []
            for c in containers if not bad else []:
                r = box_in_and_close(res.doc, out, c)
                if r == "ok":
                    row["box_in_closed"] += 1
                else:
                    whys.append(f"{c}: {r}"[:200])
            if whys:
                row["why"] = " | ".join(whys)
        except Exception as exc:  # a benchmark row, not a crash
            row["why"] = f"{type(exc).__name__}: {exc}"[:200]
        rows.append(row)
        print(row, flush=True)
    with open(out_csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    n = len(rows)
    print(
        f"{n} URDFs: {sum(r['valid'] for r in rows)} valid scenes, {sum(r['containers'] > 0 for r in rows)} with a"
        f" container, {sum(r['box_in_closed'] > 0 for r in rows)} with a box-in-and-close plan (check + simulate)"
    )


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
