"""``cgplus bench replan``: re-planning after a perturbed execution against planning from scratch.

For each size and seed a stacking instance (or a built-in example) is
planned once, untimed; then for each kind of perturbation
(:mod:`cgplus.examples.perturbed`: an object pushed, a placement slid, an
object fallen, a new box) one perturbed execution is drawn, and the rest is
planned twice from the observed scene, in this process: by
:func:`cgplus.replan` and by :func:`cgplus.plan` from scratch. Both plans
are checked from the observed scene outside the timed region; the table
gives medians per kind, the ratio and the tiers the re-planner used.
"""

from __future__ import annotations

import csv
import io as _io
import statistics
import time
from dataclasses import dataclass

import numpy as np

from ..errors import Status

COLUMNS = ["example", "n", "seed", "kind", "done", "tier", "replan_s", "scratch_s", "replan_ok", "scratch_ok",
           "replan_cpu_s", "scratch_cpu_s"]  # fmt: skip


@dataclass
class ReplanRow:
    example: str
    n: int | None
    seed: int
    kind: str
    done: int
    tier: str
    replan_s: float
    scratch_s: float
    replan_ok: bool
    scratch_ok: bool
    replan_cpu_s: float = 0.0
    scratch_cpu_s: float = 0.0

    def csv(self) -> dict:
        d = dict(self.__dict__)
        d["n"] = "" if self.n is None else self.n
        for k in ("replan_s", "scratch_s", "replan_cpu_s", "scratch_cpu_s"):
            d[k] = f"{getattr(self, k):.6f}"
        d["replan_ok"] = "true" if self.replan_ok else "false"
        d["scratch_ok"] = "true" if self.scratch_ok else "false"
        return d


def run_replan(
    example: str, sizes: list[int | None], repeats: int, seed: int, kinds, time_limit: float, progress=None
) -> list[ReplanRow]:
    from .. import load_example
    from ..examples.perturbed import perturb
    from ..pipeline import plan
    from ..replanning import replan
    from ..rules import check_plan

    rows = []
    warm = load_example("stacking", n=2, seed=0)
    plan(*warm, seed=0)  # imports and first-call caches out of the timed runs
    for n in sizes:
        for r in range(repeats):
            s = seed + r
            scene, goal = load_example(example, n=n, seed=s) if n is not None else load_example(example)
            p = plan(scene, goal, seed=s, time_limit=time_limit)
            if p.status is not Status.SOLVED:
                continue
            rng = np.random.default_rng([s, 23])
            for kind in kinds:
                pt = None
                for _ in range(5):
                    pt = perturb(scene, p, kind, rng)
                    if pt is not None:
                        break
                if pt is None:
                    continue
                t, c = time.perf_counter(), time.process_time()
                q = replan(scene, p, pt.done, pt.observed, goal, seed=s, time_limit=time_limit)
                t_re, c_re = time.perf_counter() - t, time.process_time() - c
                t, c = time.perf_counter(), time.process_time()
                f = plan(pt.observed, goal, seed=s, time_limit=time_limit)
                t_scratch, c_scratch = time.perf_counter() - t, time.process_time() - c
                ok_re = q.status is Status.SOLVED and not check_plan(pt.observed, q, goal)
                ok_scratch = f.status is Status.SOLVED and not check_plan(pt.observed, f, goal)
                tier = q.stats.get("replan", {}).get("tier", "")
                row = ReplanRow(example, n, s, kind, pt.done, tier, t_re, t_scratch, ok_re, ok_scratch, c_re, c_scratch)
                rows.append(row)
                if progress:
                    progress(row, pt.what)
    return rows


def summary(rows: list[ReplanRow]) -> list[dict]:
    groups: dict = {}
    for r in rows:
        groups.setdefault((r.n, r.kind), []).append(r)
        groups.setdefault((r.n, "all"), []).append(r)
    out = []
    order = {k: i for i, k in enumerate([*dict.fromkeys(r.kind for r in rows), "all"])}
    for (n, kind), rs in sorted(groups.items(), key=lambda kv: (str(kv[0][0]), order[kv[0][1]])):
        re_ = statistics.median(r.replan_s for r in rs)
        sc = statistics.median(r.scratch_s for r in rs)
        tiers: dict[str, int] = {}
        for r in rs:
            tiers[r.tier] = tiers.get(r.tier, 0) + 1
        out.append(
            {
                "n": n,
                "kind": kind,
                "runs": len(rs),
                "replan_ok": sum(r.replan_ok for r in rs),
                "scratch_ok": sum(r.scratch_ok for r in rs),
                "replan_med": re_,
                "replan_max": max(r.replan_s for r in rs),
                "scratch_med": sc,
                "speedup": sc / re_ if re_ > 0 else float("inf"),
                "replan_cpu": statistics.median(r.replan_cpu_s for r in rs),
                "scratch_cpu": statistics.median(r.scratch_cpu_s for r in rs),
                "tiers": ", ".join(f"{k} {v}" for k, v in sorted(tiers.items())),
            }
        )
    return out


def run_bench_replan(args) -> int:
    from rich.console import Console
    from rich.table import Table

    from .machine import machine

    kinds = [k.strip() for k in args.kinds.split(",") if k.strip()]
    sizes = list(args.sizes) if args.example in ("stacking", "blocksworld") else [None]
    print(f"machine: {machine()}", flush=True)

    def echo(r: ReplanRow, what: str) -> None:
        print(
            f"  {r.example} n={r.n} seed={r.seed} {what}: replan {r.tier} {r.replan_s * 1000:.1f} ms "
            f"({'ok' if r.replan_ok else 'FAILED'}), from scratch {r.scratch_s * 1000:.1f} ms",
            flush=True,
        )

    rows = run_replan(args.example, sizes, args.repeats, args.seed, kinds, args.time_limit, echo)
    if args.csv:
        from ..io import atomic_write_text

        buf = _io.StringIO()
        w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow(r.csv())
        atomic_write_text(args.csv, buf.getvalue())
        print(f"CSV written to {args.csv}")
    table = Table(title=f"replan: {args.example}, in-process seconds (replan vs plan from scratch)")
    for c in ("n", "kind", "runs", "replan ok", "scratch ok", "replan median", "replan max", "scratch median",
              "scratch / replan", "CPU: replan", "CPU: scratch", "tiers"):  # fmt: skip
        table.add_column(c, justify="left" if c in ("kind", "tiers") else "right")
    for s in summary(rows):
        table.add_row(
            "" if s["n"] is None else str(s["n"]), s["kind"], str(s["runs"]), str(s["replan_ok"]),
            str(s["scratch_ok"]), f"{s['replan_med']:.4f}", f"{s['replan_max']:.4f}", f"{s['scratch_med']:.4f}",
            f"{s['speedup']:.1f}x", f"{s['replan_cpu']:.4f}", f"{s['scratch_cpu']:.4f}", s["tiers"],
        )  # fmt: skip
    import sys

    Console(highlight=False, width=None if sys.stdout.isatty() else 200).print(table)
    bad = [r for r in rows if not r.replan_ok]
    if bad:
        print(f"{len(bad)} re-planned plan(s) failed cgplus check")
        return 1
    return 0
