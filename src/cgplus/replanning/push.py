"""A push mid-plan and the recovery: ``cgplus simulate --push OBJ:DX,DY@K``.

The plan's first ``K`` actions are replayed in PyBullet; then ``OBJ`` (with
what it carries) is pushed ``(DX, DY)`` metres across its surface, the robot
"looks" (the scene the plan expected after ``K`` actions, with the push),
re-plans the rest with :func:`cgplus.replan`, and the new actions are
replayed in PyBullet from the pushed scene. The report says what the rest
of the old plan would have done from there (``cgplus check``'s violations),
how the re-planner recovered (its tier and time) and whether the recovered
plan holds up in simulation.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..errors import InputError
from ..geometry import transforms as tf
from ..graph import ContactGraph
from ..problem import ActionType, Goal, Plan
from ..sim.replay import SimReport, simulate

PUSH = re.compile(r"^(?P<obj>[^:@]+):(?P<dx>[-+0-9.eE]+),(?P<dy>[-+0-9.eE]+)@(?P<k>[0-9]+)$")


@dataclass(frozen=True)
class Push:
    """``obj`` pushed by ``(dx, dy)`` m (world x, y) after the first ``after`` actions."""

    obj: str
    dx: float
    dy: float
    after: int

    @classmethod
    def parse(cls, text: str) -> Push:
        m = PUSH.match(text.strip())
        if m is None:
            raise ValueError(f"expected OBJ:DX,DY@K (e.g. plate_1:0.05,0@4), got {text!r}")
        try:
            return cls(m["obj"], float(m["dx"]), float(m["dy"]), int(m["k"]))
        except ValueError:
            raise ValueError(f"expected OBJ:DX,DY@K with numbers DX, DY (metres), got {text!r}") from None


@dataclass
class Recovery:
    """What :func:`simulate_push` saw: the replay before the push, the re-plan, the replay after it."""

    push: Push
    before: SimReport
    observed: ContactGraph
    stale: list = field(default_factory=list)  # violations of the rest of the old plan from the pushed scene
    replanned: Plan | None = None
    valid: list = field(default_factory=list)  # violations of the re-planned plan (none, or a bug)
    after: SimReport | None = None

    @property
    def drifts(self) -> list:
        return [*self.before.drifts, *(self.after.drifts if self.after else [])]

    @property
    def recovered(self) -> bool:
        return self.replanned is not None and self.replanned.solved and not self.valid

    def lines(self) -> list[str]:
        p, out = self.push, []
        out += [f"before the push: {line}" for line in self.before.lines()]
        out.append(f"after action {p.after}: {p.obj} pushed by ({p.dx:+.3f}, {p.dy:+.3f}) m")
        out.append(
            f"the rest of the old plan from there: {len(self.stale)} violation(s)"
            + (f", first: {self.stale[0]}" if self.stale else "")
        )
        r = self.replanned
        info = r.stats.get("replan", {}) if r is not None else {}
        out.append(
            f"re-planned ({info.get('tier')}) in {r.timings.get('replan', 0.0) * 1000:.1f} ms: "
            f"{r.status.value}, {len(r.actions)} actions, cgplus check: "
            + ("valid" if not self.valid else f"{len(self.valid)} violation(s)")
        )
        for i, a in enumerate(r.actions if r is not None else []):
            out.append(f"  {i}  {a}")
        if self.after is not None:
            out += [f"after the push: {line}" for line in self.after.lines()]
        return out


def simulate_push(scene: ContactGraph, plan: Plan, push: Push, goal: Goal | None = None, seed: int = 0) -> Recovery:
    """Replay ``plan`` up to the push, push, re-plan from the pushed scene, replay the new plan (see the module)."""
    from ..examples.perturbed import shifted
    from ..rules import check_plan
    from . import expected_scene, goal_of_configuration, replan

    n = len(plan.actions)
    if not 0 <= push.after <= n:
        raise InputError(f"--push after action {push.after}: the plan has {n} actions", path="$.actions")
    if push.after and plan.actions[push.after - 1].type == ActionType.PICK:
        raise InputError(
            f"--push after action {push.after}: the hand holds {plan.actions[push.after - 1].object} then",
            path=f"$.actions[{push.after - 1}]",
        )
    expected = expected_scene(scene, plan, push.after)
    if push.obj not in expected.nodes or not expected.nodes[push.obj].movable:
        raise InputError(f"--push: {push.obj!r} is no movable object of the scene", path="$.objects")
    before = simulate(scene, Plan(plan.status, plan.actions[: push.after]))
    # the push moves it (and what it carries) across the surface it rests on, in the world's x and y
    F = expected.surface_frame(expected.parent[push.obj], expected.surface[push.obj])
    d = tf.inverse(F)[:3, :3] @ [push.dx, push.dy, 0.0]
    observed = shifted(expected, push.obj, float(d[0]), float(d[1]))
    if observed is None:
        raise InputError(
            f"--push: {push.obj} pushed by ({push.dx:g}, {push.dy:g}) m collides, tips or leaves its surface",
            path="$",
        )
    rec = Recovery(push, before, observed)
    judge = goal if goal is not None else goal_of_configuration(plan.goal_scene)
    rec.stale = check_plan(observed, Plan(plan.status, plan.actions[push.after :]), judge, check_initial=False)
    rec.replanned = replan(scene, plan, push.after, observed, goal, seed=seed)
    if rec.replanned.solved:
        rec.valid = check_plan(observed, rec.replanned, judge)
        rec.after = simulate(observed, rec.replanned)
    return rec
