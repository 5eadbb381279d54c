"""``cgplus demo``: the paper's wardrobe task (section V-B, Fig. 5) end to end, then the arm.

Plans, checks the plan by rules R1-R7, replays it in PyBullet, draws the
contact graphs and the scene, and animates the plan, all into one folder;
then a Franka Panda carries out the ``tabletop-panda`` task (plan, arm
trajectories checked by M1-M5, the arm replayed in physics, an animation of
the arm) into its ``arm/`` subfolder.
"""

from __future__ import annotations

import time
from pathlib import Path

from .errors import Status


def run_demo(output: str = "cgplus-demo", seed: int = 0, example: str = "wardrobe", arm: bool = True) -> int:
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
    arm_ok = True
    if arm:
        arm_ok = run_arm_demo(out / "arm", seed=seed, console=console)
    console.print(f"\noutput written to [bold]{out.resolve()}[/bold]:")
    for f in ("scene.json", "goal.json", "plan.json", "scene.png", "plan.png", "plan.gif"):
        console.print(f"  {out / f}")
    if arm:
        for f in ("scene.json", "goal.json", "plan.json", "trajectory.json", "arm.gif"):
            console.print(f"  {out / 'arm' / f}")
    return 0 if not violations and report.ok and arm_ok else 1


def run_arm_demo(out: Path, seed: int = 0, console=None, example: str = "tabletop-panda") -> bool:
    """The arm stage: plan and execute ``tabletop-panda`` with the Panda, check M1-M5, replay it, animate the arm."""
    from rich.console import Console

    from . import load_example
    from .examples import get_example
    from .io import save_plan, save_trajectory
    from .io.files import write_document
    from .pipeline import plan_and_execute
    from .rules import check_plan
    from .rules.motion import check_trajectory
    from .sim.arm import simulate_arm
    from .viz.animation import animate_trajectory

    console = console or Console(highlight=False)
    out.mkdir(parents=True, exist_ok=True)
    scene_doc, goal_doc = get_example(example)
    write_document(out / "scene.json", scene_doc)
    write_document(out / "goal.json", goal_doc)
    scene, goal = load_example(example)
    console.print(f"\n[bold]the arm[/bold]: {example}, a Franka Panda carries out the plan")
    t = time.perf_counter()
    result, traj = plan_and_execute(scene, goal, seed=seed, time_limit=120)
    took = time.perf_counter() - t
    save_plan(result, out / "plan.json")
    if traj is None or not traj.solved:
        console.print(
            f"arm: {result.status.value if traj is None else traj.status.value}: "
            f"{result.reason if traj is None else traj.reason}"
        )
        return False
    save_trajectory(traj, out / "trajectory.json")
    bad = check_plan(scene, result, goal) + check_trajectory(scene, result, traj)
    report = simulate_arm(scene, result, traj)
    animate_trajectory(scene, result, traj, str(out / "arm.gif"))
    console.print(
        f"arm: {len(result.actions)} actions, {len(traj.segments)} segments, "
        f"{traj.duration():.1f} s of robot time, planned and executed in {took:.1f} s"
    )
    console.print(f"check (R1-R7, M1-M5): {'valid' if not bad else f'{len(bad)} violation(s)'}")
    for v in bad:
        console.print(f"  {v}")
    console.print(f"arm in physics: {'nothing slid, toppled or fell' if report.ok else 'drift seen'}")
    for line in report.lines():
        console.print(f"  {line}")
    return not bad and report.ok
