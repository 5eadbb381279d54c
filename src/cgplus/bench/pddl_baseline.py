"""The classical-planner baseline of ``cgplus bench`` (paper section V-A).

The paper compares cg+ with PDDLStream on plate stacking. This module is the
baseline a TAMP user without cg+ would write: the task as a PDDL problem
solved by Fast Downward (``lama-first``) through unified-planning, with the
geometry the planner cannot reason about made discrete beforehand, and the
time spent doing so counted.

What the PDDL model contains
----------------------------
Types ``support > {fixture, movable}`` and ``spot``.

- *Locations.* Every movable object resting on a fixture's upward support
  surface gives a spot at its initial pose; each such surface also gets free
  spots (``spots_per_object`` per movable object at most), picked greedily on a
  grid so that the largest object fits at each of them without touching
  another free spot or any object's initial footprint. Every movable object
  with an upward support surface offers one "top slot", centred on its
  highest such surface.
- *Static facts*, computed with cgplus geometry: ``fits(x, y)``, x's resting
  footprint centred on y's top surface lies inside that surface's polygon (the
  size constraint, e.g. smaller plate on larger); ``spot_ok(x, s)``, x's
  footprint at spot s lies on the surface and x penetrates no fixture there
  (coal); ``collides(x, s, z, t)``, x at s and z at t overlap (xy silhouettes,
  shapely; spots on one surface only).
- *Fluents.* ``handempty``, ``holding(x)``, ``at(x, s)``, ``on(x, p)``
  (parent p), ``clear(y)`` (nothing on y's top slot: it holds one object at
  most) and ``above(x, p)``, kept transitive by the actions.
- *Actions.* ``pick_from_spot``, ``pick_from_object`` (the object must be
  clear), ``place_on_spot`` (no object standing at a spot that collides),
  ``place_on_object`` (fits and clear; the placed object becomes above the
  target and everything the target is above, by conditional effects).
- *Goal.* ``on x p`` is ``on(x, p)``; ``in``/``above`` ``x p`` is
  ``above(x, p)``, exact for support chains because only clear objects move.

What it omits
-------------
Poses are not continuous: an object can only be where a spot or slot is, and
the candidates are fixed before the search, so a problem that needs other
poses (two objects side by side on a third, an off-centre placement) is
reported unsolvable. Objects keep the resting face they start on (no
re-orientation) and stacked objects are centred. Stability is reduced to
``fits``; the centre of mass of a stack is not checked. Collisions are tested
only between objects standing on the same surface and between an object and
the fixtures; an object on a top slot is assumed to be clear of everything
(true when it fits inside its support). Containers, their statuses and
open/close actions are not modelled: such scenes are ``unsupported``.
Fast Downward runs its default ``lama-first``, a satisficing search: plans
are valid but not minimal (the ``above`` goals reward partial stacks that must
be taken apart again).

Timing follows the cgplus planner: ``preparation`` is the geometry and the
building of the unified-planning problem; ``search`` is the planner call,
which writes the PDDL files and runs Fast Downward (translator and search);
``total`` is the whole call, including the mapping of the plan back to cgplus
actions. The time limit covers the whole call; the Fast Downward subprocess
gets what is left of it (unified-planning's PDDL writing before it, under a
second for ten plates, is not interrupted). unified-planning's one-off engine
discovery, about a second the first time in a process, is done before the
clock starts.
"""

from __future__ import annotations

import os
import re
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.affinity import affine_transform, translate
from shapely.geometry import Polygon

from .._optional import require
from ..errors import Status
from ..geometry import transforms as tf
from ..geometry.collision import DistanceQuery, aabb
from ..graph import ROOT, ContactGraph, RestingFace, Surface
from ..problem import Action, ActionType, Goal, Plan, RelationKind, apply_action
from ..tolerances import TOL

SPOT_CLEARANCE = 0.005
"""Gap (m) kept between a free spot's largest footprint and every other one."""


@dataclass
class BaselineResult:
    """Outcome of :func:`solve_with_pddl`.

    Attributes
    ----------
    success : bool
        A plan was found.
    status : str
        ``solved``, ``timeout``, ``unsolvable`` (Fast Downward found no plan in
        the discrete model), ``unsupported`` (the scene or goal is outside the
        model) or ``error`` (the planner failed).
    reason : str or None
        Why it did not succeed.
    timings : dict
        ``preparation``, ``search`` and ``total`` in seconds.
    actions : list of Action
        The plan as cgplus actions with poses, checkable by
        :func:`cgplus.rules.check_plan`.
    plan_length : int
        Number of actions.
    steps : list of str
        The plan as the planner's action instances, e.g. ``pick_from_spot(plate_2, init_plate_2, table)``.
    stats : dict
        Size of the discrete model: ``objects``, ``spots``, ``slots``, ``fits``,
        ``spot_ok``, ``collides`` facts.
    """

    success: bool
    status: str
    reason: str | None = None
    timings: dict = field(default_factory=dict)
    actions: list[Action] = field(default_factory=list)
    plan_length: int = 0
    steps: list[str] = field(default_factory=list)
    stats: dict = field(default_factory=dict)

    def to_plan(self) -> Plan:
        """The result as a cgplus :class:`~cgplus.problem.Plan` (for ``check_plan`` and the plan writer)."""
        # "unsolvable" holds over the discrete poses only, not the continuous problem: no proof
        status = {"solved": Status.SOLVED, "timeout": Status.TIMEOUT, "error": Status.ERROR}.get(
            self.status, Status.GAVE_UP
        )
        return Plan(status, list(self.actions), reason=self.reason, timings=dict(self.timings), stats=dict(self.stats))


class _Unsupported(Exception):
    """The scene or goal is outside the discrete model (becomes status ``unsupported``)."""


@dataclass(frozen=True)
class _Spot:
    """A discrete location on a fixture's support surface: planar ``(x, y, yaw)`` in the surface frame."""

    name: str
    fixture: str
    surface: str
    x: float
    y: float
    yaw: float

    def planar(self) -> np.ndarray:
        return tf.planar(self.x, self.y, self.yaw)


@dataclass(frozen=True)
class _Slot:
    """The "top of y" location: y's highest upward support surface and that surface's centroid."""

    surface: Surface
    x: float
    y: float


@dataclass
class _Model:
    """The discrete geometry: faces, spots, slots and the static facts over them."""

    movables: list[str]
    fixtures: list[str]
    face: dict[str, RestingFace]
    spots: list[_Spot]
    slots: dict[str, _Slot]
    init_at: dict[str, str]
    fits: set[tuple[str, str]]
    spot_ok: set[tuple[str, str]]
    collides: set[tuple[str, str, str, str]]


# -- geometry made discrete ------------------------------------------------------
class _Names:
    """PDDL object names: readable, unique, and never an object id used for something else."""

    def __init__(self, taken):
        self.taken = set(taken)

    def new(self, base: str) -> str:
        base = re.sub(r"[^A-Za-z0-9_]", "_", base)
        name, k = base, 1
        while name in self.taken:
            name, k = f"{base}_{k}", k + 1
        self.taken.add(name)
        return name


def _on_surface(poly: Polygon, spot: _Spot) -> Polygon:
    """A rest-frame polygon moved to ``spot`` (surface frame)."""
    M = spot.planar()
    return affine_transform(poly, [M[0, 0], M[0, 1], M[1, 0], M[1, 1], M[0, 3], M[1, 3]])


def _upward(T: np.ndarray) -> bool:
    return float(T[2, 2]) >= TOL.cos_angle


def _resting(g: ContactGraph, obj: str) -> tuple[RestingFace, tuple[float, float, float]]:
    """The resting face ``obj`` stands on and its planar ``(x, y, yaw)`` on its parent's surface."""
    M = tf.inverse(g.surface_frame(g.parent[obj], g.surface[obj])) @ g.pose[obj]
    for f in g.nodes[obj].resting_faces:
        P = M @ tf.inverse(f.rest)
        if _upward(P) and abs(P[2, 3]) <= TOL.contact:
            return f, tf.planar_of(P)
    raise _Unsupported(f"{obj} does not stand on one of its resting faces")


def _silhouette(g: ContactGraph, obj: str, face: RestingFace) -> Polygon:
    """xy projection (convex) of ``obj`` resting on ``face``, in the rest frame."""
    pts = np.vstack([tf.apply(face.rest @ p.frame, p.points) for p in g.nodes[obj].primitives])
    return shapely.convex_hull(shapely.multipoints(pts[:, :2]))


def _top_slot(g: ContactGraph, obj: str, face: RestingFace) -> _Slot | None:
    """The highest support surface of ``obj`` facing up when it rests on ``face``, or ``None``."""
    best, best_z = None, -np.inf
    for s in g.nodes[obj].surfaces:
        if s.is_contain or s.region.polygon is None:
            continue
        T = face.rest @ s.frame
        if _upward(T) and T[2, 3] > best_z:
            best, best_z = s, float(T[2, 3])
    if best is None:
        return None
    c = best.region.polygon.centroid
    return _Slot(best, float(c.x), float(c.y))


def _fixture_surfaces(g: ContactGraph) -> list[tuple[str, Surface]]:
    """Upward, bounded support surfaces of the fixtures: where spots may be."""
    out = []
    for oid, node in g.nodes.items():
        if node.movable:
            continue
        for s in node.surfaces:
            if not s.is_contain and s.region.polygon is not None and _upward(g.surface_frame(oid, s.name)):
                out.append((oid, s))
    return out


def _free_spots(
    fixture: str, surface: Surface, radius: float, blocked: list[Polygon], limit: int, names: _Names
) -> list[_Spot]:
    """Up to ``limit`` spots where a disc of ``radius`` fits on the surface, clear of ``blocked`` and of each other."""
    poly = surface.region.polygon
    usable = poly.buffer(-radius - TOL.footprint_buffer)
    if blocked:
        usable = usable.difference(shapely.union_all(blocked).buffer(radius + SPOT_CLEARANCE))
    if usable.is_empty or limit <= 0:
        return []
    x0, y0, x1, y1 = usable.bounds
    step = max(radius / 2.0, 1e-3)
    xs, ys = np.meshgrid(np.arange(x0, x1 + step / 2, step), np.arange(y0, y1 + step / 2, step))
    cand = np.column_stack([xs.ravel(), ys.ravel()])
    cand = cand[shapely.contains_xy(usable, cand[:, 0], cand[:, 1])]
    pitch = 2.0 * radius + SPOT_CLEARANCE
    chosen: list[np.ndarray] = []
    for c in cand:  # greedy row-major packing; at most `limit` accepted points
        if all(np.hypot(*(c - a)) >= pitch for a in chosen):
            chosen.append(c)
            if len(chosen) == limit:
                break
    return [
        _Spot(names.new(f"spot_{fixture}_{k}"), fixture, surface.name, float(x), float(y), 0.0)
        for k, (x, y) in enumerate(chosen)
    ]


def _penetrates_fixture(g: ContactGraph, obj: str, T: np.ndarray, fixtures: list[str], query: DistanceQuery) -> bool:
    """Whether ``obj`` at world pose ``T`` penetrates a fixture by more than the R6 tolerance."""
    for p in g.nodes[obj].primitives:
        M = T @ p.frame
        box = aabb(p, M)
        for f in fixtures:
            for q in g.nodes[f].primitives:
                N = g.pose[f] @ q.frame
                b = aabb(q, N)
                if np.any(box[0] > b[1] - TOL.penetration) or np.any(b[0] > box[1] - TOL.penetration):
                    continue
                if query(p, M, q, N) < -TOL.penetration:
                    return True
    return False


def _discretise(g: ContactGraph, spots_per_object: int = 2, extra_spots=()) -> _Model:
    """Compute the discrete locations and static facts of the PDDL model (module docstring).

    Raises
    ------
    _Unsupported
        An object is held, inside a container, or not resting on a face.
    """
    movables = [o for o, n in g.nodes.items() if n.movable]
    fixtures = [o for o, n in g.nodes.items() if not n.movable]
    if g.held():
        raise _Unsupported(f"{', '.join(g.held())} held at the start")
    surfaces = _fixture_surfaces(g)
    on_surface = {(f, s.name) for f, s in surfaces}
    names = _Names(g.nodes)
    face, init_at, spots = {}, {}, []
    for o in movables:
        p = g.parent[o]
        if p == ROOT or g.parent_surface(o).is_contain:
            raise _Unsupported(f"{o} rests on {p}:{g.surface[o]}, which the model has no location for")
        face[o], (x, y, yaw) = _resting(g, o)
        if g.nodes[p].movable:
            continue  # stacked: on(o, p) in the initial state, no spot
        if (p, g.surface[o]) in on_surface:
            spot = _Spot(names.new(f"init_{o}"), p, g.surface[o], x, y, yaw)
            spots.append(spot)
            init_at[o] = spot.name
        else:
            raise _Unsupported(f"{o} rests on {p}:{g.surface[o]}, which does not face up")
    sil = {o: _silhouette(g, o, face[o]) for o in movables}
    radius = max((float(np.max(np.hypot(*np.asarray(sil[o].exterior.coords).T))) for o in movables), default=0.0)
    start = {sp.name: sp for sp in spots}
    for f, s in surfaces:
        blocked = [
            _on_surface(sil[o], start[sn])
            for o, sn in init_at.items()
            if (start[sn].fixture, start[sn].surface) == (f, s.name)
        ]
        spots += _free_spots(f, s, radius, blocked, spots_per_object * len(movables), names)
    spots += [
        _Spot(names.new(f"cell_{f}_{k}"), f, s, float(x), float(y), 0.0) for k, (f, s, x, y) in enumerate(extra_spots)
    ]

    slots = {o: sl for o in movables if (sl := _top_slot(g, o, face[o])) is not None}
    fits = set()
    for y, sl in slots.items():
        # the footprint is buffered by 1 mm: allow as much, so a block fits on a block of its size
        region = sl.surface.region.polygon.buffer(TOL.footprint_buffer + 1e-6, join_style="mitre")
        for x in movables:
            if x != y and region.contains(translate(face[x].footprint, sl.x, sl.y)):
                fits.add((x, y))

    query = DistanceQuery()
    spot_ok, placed = set(), []
    surf_poly = {(f, s.name): s.region.polygon for f, s in surfaces}
    for sp in spots:
        region = surf_poly[(sp.fixture, sp.surface)]
        F = g.surface_frame(sp.fixture, sp.surface) @ sp.planar()
        for o in movables:
            if init_at.get(o) != sp.name:
                if not region.contains(_on_surface(face[o].footprint, sp)):
                    continue
                if _penetrates_fixture(g, o, F @ face[o].rest, fixtures, query):
                    continue
            spot_ok.add((o, sp.name))
            placed.append((o, sp, _on_surface(sil[o], sp).buffer(-TOL.penetration / 2.0)))
    collides = set()
    if placed:
        tree = shapely.STRtree([p for _, _, p in placed])
        left, right = tree.query([p for _, _, p in placed], predicate="intersects")
        for i, j in zip(left, right):
            (a, sa, _), (b, sb, _) = placed[i], placed[j]
            if a != b and (sa.fixture, sa.surface) == (sb.fixture, sb.surface):
                collides.add((a, sa.name, b, sb.name))
    return _Model(movables, fixtures, face, spots, slots, init_at, fits, spot_ok, collides)


# -- the PDDL problem --------------------------------------------------------------
def _build_problem(g: ContactGraph, goal: Goal, m: _Model, env):
    """The unified-planning problem of the module docstring, and a map from UP object names to ids."""
    upm = require("unified_planning.model", extra="baselines")
    Fluent, InstantaneousAction, Object, Problem, Variable = (
        upm.Fluent,
        upm.InstantaneousAction,
        upm.Object,
        upm.Problem,
        upm.Variable,
    )

    types, em = env.type_manager, env.expression_manager
    Support = types.UserType("support")
    Fixture = types.UserType("fixture", Support)
    Movable = types.UserType("movable", Support)
    Spot = types.UserType("spot")
    B = types.BoolType()

    handempty = Fluent("handempty", B, environment=env)
    holding = Fluent("holding", B, x=Movable, environment=env)
    at = Fluent("at", B, x=Movable, s=Spot, environment=env)
    on = Fluent("on", B, x=Movable, p=Support, environment=env)
    clear = Fluent("clear", B, y=Movable, environment=env)
    above = Fluent("above", B, x=Movable, p=Support, environment=env)
    fits = Fluent("fits", B, x=Movable, y=Movable, environment=env)
    spot_of = Fluent("spot_of", B, s=Spot, f=Fixture, environment=env)
    spot_ok = Fluent("spot_ok", B, x=Movable, s=Spot, environment=env)
    collides = Fluent("collides", B, x=Movable, s=Spot, z=Movable, t=Spot, environment=env)

    pick_spot = InstantaneousAction("pick_from_spot", x=Movable, s=Spot, f=Fixture, _env=env)
    x, s, f = pick_spot.parameters
    pick_spot.add_precondition(handempty())
    pick_spot.add_precondition(at(x, s))
    pick_spot.add_precondition(on(x, f))
    pick_spot.add_precondition(clear(x))
    pick_spot.add_effect(handempty(), False)
    pick_spot.add_effect(holding(x), True)
    pick_spot.add_effect(at(x, s), False)
    pick_spot.add_effect(on(x, f), False)
    pv = Variable("pv", Support, env)
    pick_spot.add_effect(above(x, pv), False, forall=[pv])

    pick_obj = InstantaneousAction("pick_from_object", x=Movable, y=Movable, _env=env)
    x, y = pick_obj.parameters
    pick_obj.add_precondition(handempty())
    pick_obj.add_precondition(on(x, y))
    pick_obj.add_precondition(clear(x))
    pick_obj.add_effect(handempty(), False)
    pick_obj.add_effect(holding(x), True)
    pick_obj.add_effect(on(x, y), False)
    pick_obj.add_effect(clear(y), True)
    pick_obj.add_effect(above(x, pv), False, forall=[pv])

    place_spot = InstantaneousAction("place_on_spot", x=Movable, s=Spot, f=Fixture, _env=env)
    x, s, f = place_spot.parameters
    zv, tv = Variable("zv", Movable, env), Variable("tv", Spot, env)
    place_spot.add_precondition(holding(x))
    place_spot.add_precondition(spot_of(s, f))
    place_spot.add_precondition(spot_ok(x, s))
    place_spot.add_precondition(em.Forall(em.Not(em.And(at(zv, tv), collides(x, s, zv, tv))), zv, tv))
    place_spot.add_effect(holding(x), False)
    place_spot.add_effect(handempty(), True)
    place_spot.add_effect(at(x, s), True)
    place_spot.add_effect(on(x, f), True)
    place_spot.add_effect(above(x, f), True)

    place_obj = InstantaneousAction("place_on_object", x=Movable, y=Movable, _env=env)
    x, y = place_obj.parameters
    place_obj.add_precondition(holding(x))
    place_obj.add_precondition(clear(y))
    place_obj.add_precondition(fits(x, y))
    place_obj.add_effect(holding(x), False)
    place_obj.add_effect(handempty(), True)
    place_obj.add_effect(on(x, y), True)
    place_obj.add_effect(clear(y), False)
    place_obj.add_effect(above(x, y), True)
    # above is transitive: x is now above whatever y is above (x carries nothing, it was clear)
    place_obj.add_effect(above(x, pv), True, condition=above(y, pv), forall=[pv])

    problem = Problem("cgplus_stacking", environment=env)
    for fl in (handempty, holding, at, on, clear, above, fits, spot_of, spot_ok, collides):
        problem.add_fluent(fl, default_initial_value=False)
    for a in (pick_spot, pick_obj, place_spot, place_obj):
        problem.add_action(a)

    names = _Names(())
    obj: dict[str, Object] = {}
    ids: dict[str, str] = {}
    for oid in m.fixtures:
        obj[oid] = Object(names.new(oid), Fixture, env)
    for oid in m.movables:
        obj[oid] = Object(names.new(oid), Movable, env)
    spot = {sp.name: Object(names.new(sp.name), Spot, env) for sp in m.spots}
    for oid, o in obj.items():
        ids[o.name] = oid
    for sp in m.spots:
        ids[spot[sp.name].name] = sp.name
    problem.add_objects([*obj.values(), *spot.values()])

    problem.set_initial_value(handempty(), True)
    for o in m.movables:
        if not g.children(o):
            problem.set_initial_value(clear(obj[o]), True)
        for a in g.ancestors(o):
            problem.set_initial_value(above(obj[o], obj[a]), True)
        problem.set_initial_value(on(obj[o], obj[g.parent[o]]), True)
    for o, sn in m.init_at.items():
        problem.set_initial_value(at(obj[o], spot[sn]), True)
    for sp in m.spots:
        problem.set_initial_value(spot_of(spot[sp.name], obj[sp.fixture]), True)
    for a, b in m.fits:
        problem.set_initial_value(fits(obj[a], obj[b]), True)
    for a, sn in m.spot_ok:
        problem.set_initial_value(spot_ok(obj[a], spot[sn]), True)
    for a, sa, b, sb in m.collides:
        problem.set_initial_value(collides(obj[a], spot[sa], obj[b], spot[sb]), True)

    for r in goal.relations:
        if r.target == ROOT:
            if r.kind == RelationKind.ON:
                raise _Unsupported(f"goal '{r}': nothing rests on the ground in the model")
            continue  # everything is in the scene
        if r.target not in obj or r.object not in m.movables:
            raise _Unsupported(f"goal '{r}': {r.object} must be movable and {r.target} an object of the scene")
        fl = on if r.kind == RelationKind.ON else above
        problem.add_goal(fl(obj[r.object], obj[r.target]))
    problem.add_goal(handempty())
    return problem, ids


# -- the plan, back in cgplus terms ---------------------------------------------------
def _to_actions(g: ContactGraph, m: _Model, steps: list[tuple[str, list[str]]]) -> list[Action]:
    """cgplus actions with poses for the planner's steps, replayed on a copy of ``g``."""
    spots = {sp.name: sp for sp in m.spots}
    g = g.copy()
    out = []
    for name, args in steps:
        if name == "pick_from_spot":
            a = Action(ActionType.PICK, args[0], source=args[2])
        elif name == "pick_from_object":
            a = Action(ActionType.PICK, args[0], source=args[1])
        elif name == "place_on_spot":
            x, sp = args[0], spots[args[1]]
            T = g.surface_frame(sp.fixture, sp.surface) @ sp.planar() @ m.face[x].rest
            a = Action(ActionType.PLACE, x, target=sp.fixture, surface=sp.surface, pose=T)
        elif name == "place_on_object":
            x, y = args
            sl = m.slots[y]
            T = g.placement(y, sl.surface.name, m.face[x], sl.x, sl.y, 0.0)
            a = Action(ActionType.PLACE, x, target=y, surface=sl.surface.name, pose=T)
        else:  # pragma: no cover - the problem has no other action
            raise ValueError(f"unknown planner action {name!r}")
        apply_action(g, a)
        out.append(a)
    return out


_UP_STATUS = {
    "SOLVED_SATISFICING": "solved",
    "SOLVED_OPTIMALLY": "solved",
    "UNSOLVABLE_PROVEN": "unsolvable",
    "UNSOLVABLE_INCOMPLETELY": "unsolvable",
    "TIMEOUT": "timeout",
}


def _environment():
    """A private unified-planning environment with the credits silenced (its engine factory ready)."""
    Environment = require("unified_planning.environment", extra="baselines").Environment
    require("up_fast_downward", extra="baselines")  # the engine, found by unified-planning's factory

    env = Environment()
    env.credits_stream = None
    env.factory  # noqa: B018 - engine discovery, before the clock starts
    return env


def _private_sas_file(planner) -> None:
    """Make Fast Downward write its translator output next to the plan file, in unified-planning's temp dir.

    By default it writes ``output.sas`` in the current directory, so runs in
    one directory would overwrite each other's and a killed run leaves it there.
    """
    get_cmd = planner._get_cmd

    def cmd(domain_filename: str, problem_filename: str, plan_filename: str) -> list[str]:
        out = get_cmd(domain_filename, problem_filename, plan_filename)
        sas = os.path.join(os.path.dirname(plan_filename), "output.sas")
        return [*out[:2], "--sas-file", sas, *out[2:]]  # driver options go before the PDDL files

    planner._get_cmd = cmd


def solve_with_pddl(
    scene: ContactGraph, goal: Goal, *, time_limit: float = 120.0, spots_per_object: int = 2, extra_spots=()
) -> BaselineResult:
    """Solve a stacking-style problem as PDDL with Fast Downward (the paper's V-A baseline).

    The model and what it leaves out are described in the module docstring.

    Parameters
    ----------
    scene : ContactGraph
        Movable objects standing on fixtures' support surfaces, or stacked.
    goal : Goal
        ``on`` and ``in``/``above`` relations; statuses only if they hold already.
    time_limit : float, default 120
        Seconds for the whole call, preparation included; the planner gets
        what preparation left.
    spots_per_object : int, default 2
        Free table spots per movable object (fewer if the surface is full).
    extra_spots : sequence of (str, str, float, float), optional
        Further spots ``(fixture, surface, x, y)`` (surface frame, yaw 0)
        from the caller: a hand-made discretisation, e.g. the cells of a
        tight table, where the automatic one finds no free spot.

    Returns
    -------
    BaselineResult
        ``status`` is ``solved``, ``timeout``, ``unsolvable``, ``unsupported``
        or ``error``; never raises for a problem the model cannot express.

    Raises
    ------
    ValueError
        If ``time_limit`` is not positive or ``spots_per_object`` is negative.
    """
    if not time_limit > 0:
        raise ValueError(f"time_limit: expected a positive number of seconds, got {time_limit!r}")
    if spots_per_object < 0:
        raise ValueError(f"spots_per_object: expected a non-negative integer, got {spots_per_object!r}")
    env = _environment()
    t0 = time.perf_counter()
    timings = {"preparation": 0.0, "search": 0.0, "total": 0.0}

    def done(status: str, reason: str | None = None, **kw) -> BaselineResult:
        timings["total"] = time.perf_counter() - t0
        return BaselineResult(status == "solved", status, reason, timings, **kw)

    try:
        changed = [c for c, s in goal.status.items() if scene.status.get(c) != s]
        if changed:
            raise _Unsupported(f"goal statuses of {', '.join(changed)}: open/close is not modelled")
        model = _discretise(scene, spots_per_object, extra_spots)
        problem, ids = _build_problem(scene, goal, model, env)
    except _Unsupported as e:
        timings["preparation"] = time.perf_counter() - t0
        return done("unsupported", str(e))
    timings["preparation"] = time.perf_counter() - t0
    stats = {
        "objects": len(model.movables) + len(model.fixtures),
        "spots": len(model.spots),
        "slots": len(model.slots),
        "fits": len(model.fits),
        "spot_ok": len(model.spot_ok),
        "collides": len(model.collides),
    }
    remaining = time_limit - timings["preparation"]
    if remaining <= 0:
        why = f"preparation took {timings['preparation']:.3g} s of the {time_limit:g} s limit"
        return done("timeout", why, stats=stats)

    t1 = time.perf_counter()
    with env.factory.OneshotPlanner(name="fast-downward") as planner, warnings.catch_warnings():
        _private_sas_file(planner)
        # on timeout unified-planning kills Fast Downward's process group without waiting for it,
        # so Python warns that the Popen it drops is still running
        warnings.filterwarnings("ignore", category=ResourceWarning)
        res = planner.solve(problem, timeout=remaining)
    timings["search"] = time.perf_counter() - t1
    status = _UP_STATUS.get(res.status.name, "error")
    if status != "solved" or res.plan is None:
        if status == "solved":
            status = "error"
        reason = {
            "timeout": f"no plan within {time_limit:g} s",
            "unsolvable": "Fast Downward found no plan over the discrete poses",
        }.get(status, f"Fast Downward ended with {res.status.name}")
        return done(status, reason, stats=stats)
    steps = [(ai.action.name, [ids[p.object().name] for p in ai.actual_parameters]) for ai in res.plan.actions]
    actions = _to_actions(scene, model, steps)
    return done(
        "solved",
        actions=actions,
        plan_length=len(actions),
        steps=[f"{n}({', '.join(a)})" for n, a in steps],
        stats=stats,
    )
