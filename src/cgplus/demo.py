"""``cgplus demo``: the paper's wardrobe task (section V-B, Fig. 5) end to end.

Plans, checks the plan by rules R1-R7, replays it in PyBullet, draws the
contact graphs and the scene, and animates the plan, all into one folder.
"""

from __future__ import annotations

import time
from pathlib import Path

from .errors import Status


def run_demo(output: str = "cgplus-demo", seed: int = 0, example: str = "wardrobe") -> int:
    """Run the demo into ``output``; returns the exit status (0 when every step succeeded)."""
    from rich.console import Console
    from rich.table import Table

    from . import load_example
    from .examples import get_example
    from .io import save_plan
    from .io.files import write_document
    from .pipeline import plan
    from .rules import check_plan
    from .viz import animate_plan, show_plan, show_scene

    console = Console(highlight=False)
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    scene_doc, goal_doc = get_example(example)
    write_document(out / "scene.json", scene_doc)
    write_document(out / "goal.json", goal_doc)
    scene, goal = load_example(example)
    console.print(f"[bold]cgplus demo[/bold]: the {example} task, seed {seed}")

    steps = {}
    t = time.perf_counter()
    result = plan(scene, goal, seed=seed, time_limit=120)
    steps["plan"] = time.perf_counter() - t
    save_plan(result, out / "plan.json")
    if result.status is not Status.SOLVED:
        console.print(f"{result.status.value}: {result.reason}")
        return 1

    t = time.perf_counter()
    violations = check_plan(scene, result, goal)
    steps["check"] = time.perf_counter() - t
    t = time.perf_counter()
    show_scene(scene, str(out / "scene.png"))
    show_plan(scene, result, str(out / "plan.png"))
    steps["pictures"] = time.perf_counter() - t
    t = time.perf_counter()
    report = animate_plan(scene, result, out / "plan.gif")
    steps["simulate + animation"] = time.perf_counter() - t

    table = Table(title=f"plan: {len(result.actions)} actions")
    table.add_column("#", justify="right")
    table.add_column("action")
    for i, a in enumerate(result.actions):
        table.add_row(str(i), str(a))
    console.print(table)
    timing = Table(title="timings")
    timing.add_column("phase")
    timing.add_column("seconds", justify="right")
    for k in ("structure", "poses", "planning", "total"):
        timing.add_row(f"plan: {k}", f"{result.timings.get(k, 0.0):.3f}")
    for k, v in steps.items():
        if k != "plan":
            timing.add_row(k, f"{v:.3f}")
    console.print(timing)
    console.print(f"check (R1-R7): {'valid' if not violations else f'{len(violations)} violation(s)'}")
    for v in violations:
        console.print(f"  {v}")
    console.print(f"simulation: {'nothing slid, toppled or fell' if report.ok else 'drift seen'}")
    for line in report.lines():
        console.print(f"  {line}")
    console.print(f"\noutput written to [bold]{out.resolve()}[/bold]:")
    for f in ("scene.json", "goal.json", "plan.json", "scene.png", "plan.png", "plan.gif"):
        console.print(f"  {out / f}")
    return 0 if not violations and report.ok else 1
