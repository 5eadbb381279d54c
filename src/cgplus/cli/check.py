"""``cgplus check SCENE [--goal G] [--plan P] [--trajectory T]``: rules R1-R7 (and M1-M5 of a trajectory)."""

from __future__ import annotations

from dataclasses import replace

from ..errors import InputError, Status
from . import options
from .inputs import load_snapped
from .options import UsageError
from .output import out
from .process import EXIT_NO, EXIT_OK, load_frozen

FAST_EXIT = True


def add_parser(command) -> None:
    s = command(
        "check",
        "check a scene, and a plan against rules R1-R7",
        "0 valid, 1 invalid (each violation printed), 2 bad input",
    )
    s.add_argument("scene", help="scene file (the initial scene of the plan)")
    s.add_argument("--goal", help="goal file: R7 checks the end of the plan (or the scene) against it")
    s.add_argument("--plan", help="plan file to replay against R1-R7 (needs --goal)")
    s.add_argument("--trajectory", help="also check an arm trajectory of the plan (rules M1-M5, docs/rules.md)")
    options.add_snap_options(s)
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_goal, load_plan
    from ..rules import check_plan, check_scene

    scene, _ = load_snapped(args.scene, args.snap)
    if args.plan and not args.goal:
        raise UsageError("check", "--plan needs --goal (R7 checks the plan against the goal)")
    goal = load_goal(args.goal, scene) if args.goal else None
    if args.trajectory and not args.plan:
        raise UsageError("check", "--trajectory needs --plan (the trajectory executes a plan)")
    if args.plan:
        plan = load_frozen(load_plan, args.plan, scene)
        violations = check_plan(scene, plan, goal)
        what = f"plan {args.plan} ({len(plan.actions)} actions, status {plan.status.value})"
        if args.trajectory:
            violations = violations + _check_trajectory(args, scene, plan)
            what += f" and trajectory {args.trajectory}"
    else:
        violations = check_scene(scene)
        if goal is not None:
            # R7 of the scene itself: reported at "scene", there is no plan to end
            violations += [
                replace(v, at_end=False) for v in check_plan(scene, _empty_plan(), goal, check_initial=False)
            ]
        what = f"scene {args.scene}"
    for v in violations:
        out(str(v))
    _hint_unassigned(scene, violations)
    if violations:
        out(f"{what}: invalid, {len(violations)} violation(s)")
        return EXIT_NO
    out(f"{what}: valid")
    return EXIT_OK


def _hint_unassigned(scene, violations) -> None:
    """For an object that fails R4 on the ground it was put on for want of a support: what is nearest."""
    from ..graph import ROOT
    from ..graph.snap import unassigned_report

    far = [
        v.objects[0]
        for v in violations
        if v.action is None and v.rule == "R4" and scene.parent.get(v.objects[0]) == ROOT
    ]
    for u in unassigned_report(scene, list(dict.fromkeys(far))):
        if u.parent != ROOT:
            out(f"hint: {u} (poses from perception? try --snap)")


def _check_trajectory(args, scene, plan) -> list:
    from ..io import load_trajectory
    from ..rules.motion import check_trajectory

    if scene.robot is None:
        raise InputError("the scene has no robot to check a trajectory against", path="$.robot", file=args.scene)
    traj = load_trajectory(args.trajectory, scene, plan)
    try:
        return check_trajectory(scene, plan, traj)
    except InputError as exc:  # the robot's URDF cannot be read (a collision mesh missing)
        raise exc.with_file(args.scene) from None


def _empty_plan():
    from ..problem import Plan

    return Plan(Status.SOLVED)
