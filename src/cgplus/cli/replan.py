"""``cgplus replan SCENE PLAN OBSERVED --done K -o NEW``: the rest of a plan from the scene as now observed.

After the first ``K`` actions of PLAN (made from SCENE) the robot looks and
sees OBSERVED (objects moved, a placement slid, an object fell, a new
obstacle): the command writes the plan of what is left to do from OBSERVED,
keeping the goal configuration where it still holds and repairing it where
not (:func:`cgplus.replan`). ``cgplus check OBSERVED --plan NEW --goal GOAL``
accepts what it writes. Poses from perception: ``--snap TOL`` snaps OBSERVED
onto its supports first and writes the snapped scene (``--snapped``, default
NEW.scene.json), the one the new plan starts from.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from . import options
from .output import DOCUMENT_SUFFIXES, check_output, check_suffix, out, print_plan
from .process import load_frozen

FAST_EXIT = True


def add_parser(command) -> None:
    s = command(
        "replan",
        "re-plan the rest of a plan from the scene as observed after its first K actions",
        "0 solved, 1 infeasible, timeout or gave up (NEW still written, with its reason), 2 bad input",
    )
    s.add_argument("scene", help="scene file the plan was made from")
    s.add_argument("plan", help="plan file (solved, with its goal scene)")
    s.add_argument("observed", help="scene file as observed now (valid: R4-R6)")
    s.add_argument("--done", type=options.seed, required=True, metavar="K", help="actions of PLAN carried out")
    s.add_argument("--goal", help="goal file of the plan (default: every object on its support in the goal scene)")
    s.add_argument("-o", "--output", required=True, metavar="NEW", help="plan file to write, from OBSERVED")
    s.add_argument("--seed", type=options.seed, default=0, help=options.SEED_HELP)
    s.add_argument("--time-limit", type=options.seconds, default=60.0, metavar="S", help="seconds; inf: no limit")
    s.add_argument(
        "--margin", type=options.margin, default=None, metavar="M", help="stability margin in metres (as for plan)"
    )
    options.add_snap_options(s, snapped=True)  # OBSERVED from perception: snapped onto its supports first
    s.set_defaults(func=run)


def run(args) -> int:
    from ..io import load_goal, load_plan, load_scene, save_plan
    from ..replanning import replan
    from .inputs import load_snapped
    from .plan import plan_exit, save_snapped

    check_output(args.output, args.scene, args.plan, args.observed, *([args.goal] if args.goal else []))
    check_suffix(args.output, DOCUMENT_SUFFIXES, "a plan")
    scene = load_frozen(load_scene, args.scene)
    plan = load_frozen(load_plan, args.plan, scene)
    snapped_out = None
    if args.snap is not None:
        snapped_out = args.snapped or str(Path(args.output).with_suffix("")) + ".scene.json"
        check_output(snapped_out, args.scene, args.plan, args.observed)
    observed, snapped = load_snapped(args.observed, args.snap)
    if snapped is not None:
        save_snapped(observed, snapped, snapped_out, args.observed)
    goal = load_goal(args.goal, scene) if args.goal else None  # written for the plan's scene
    if plan.goal_scene is None or plan.status.value != "solved":
        raise InputError("the plan must be solved, with its goal scene", path="$.status", file=args.plan)
    if args.done > len(plan.actions):
        raise InputError(
            f"--done {args.done}: the plan has {len(plan.actions)} actions", path="$.actions", file=args.plan
        )
    try:
        result = replan(
            scene, plan, args.done, observed, goal, seed=args.seed, time_limit=options.time_limit(args),
            margin=args.margin,
        )  # fmt: skip
    except InputError as exc:  # the observed scene breaks R4-R6
        raise exc.with_file(args.observed) from None
    save_plan(result, args.output)
    info = result.stats.get("replan", {})
    print_plan(result)
    moved = ", ".join(info.get("moved", [])) or "nothing"
    added = ", ".join(info.get("added", []))
    if "held" in info:
        out(f"action {args.done - 1} picked {info['held']}, which OBSERVED shows resting: the pick is done again")
    tried = info.get("tried") or []
    how = info.get("tier") + (f"; tried {', '.join(tried)}" if tried else "")
    out(
        f"re-planned after {info.get('done', args.done)} actions ({how}) in "
        f"{result.timings.get('replan', 0.0):.3f} s: moved {moved}" + (f"; new {added}" if added else "")
    )
    out(f"plan written to {args.output}")
    return plan_exit(result.status)
