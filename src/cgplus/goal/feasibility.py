"""Quick proofs that a rough goal admits no configuration, before any search.

Each test is a necessary condition; when one fails the goal is infeasible and
the message names the proof (``proof (cycle): ...``) and says what to change.
Passing them all proves nothing.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..geometry import transforms as tf
from ..graph import ROOT
from ..problem import RelationKind
from ..tolerances import TOL
from .problem import SynthesisProblem


def _slots_under(sp: SynthesisProblem, t: str) -> list[tuple[str, str]]:
    """Fixed slots of ``t`` and of the fixtures below it; for a movable ``t``, all its surfaces."""
    g0 = sp.g0
    if t == ROOT:
        return [(ROOT, "ground")]
    if g0.nodes[t].movable:
        return [(t, s) for f in sp.faces(t) for s in sp.usable.get((t, f), [])]
    below = [t, *[d for d in g0.descendants(t) if not g0.nodes[d].movable]]
    return [(p, s) for (p, s) in sp.fixture_slots if p in below]


def _fits_somewhere(sp: SynthesisProblem, o: str, slots) -> bool:
    return any(sp.may_fit(o, f, slot) for f in sp.faces(o) for slot in slots)


def _smallest(sp: SynthesisProblem, o: str) -> str:
    f = min(sp.faces(o), key=lambda f: sp.fp_area[o, f])
    a, b = sp.fp_dims[o, f]
    return f"{a:.3f} x {b:.3f} m footprint, {sp.height[o, f]:.3f} m tall"


def infeasibility_reason(sp: SynthesisProblem) -> str | None:
    """A reason a person can act on if the goal is certainly infeasible, else ``None``."""
    g0, goal = sp.g0, sp.goal
    on_target: dict[str, str] = {}
    edges: dict[str, set[str]] = {}
    for r in goal.relations:
        o, t = r.object, r.target
        if o == t:
            return f"proof (goal): relation '{r}' asks {o} to be {r.kind} itself"
        if not g0.nodes[o].movable and not r.holds(g0):
            return f"proof (fixture): {o} is a fixture (movable: false) and cannot be moved, but the goal asks '{r}'"
        if r.kind == RelationKind.ON and on_target.setdefault(o, t) != t:
            return f"proof (goal): contradictory goal: {o} cannot be on both {on_target[o]} and {t}"
        edges.setdefault(o, set()).add(t)
        if g0.nodes[o].movable and not g0.nodes[o].resting_faces and not r.holds(g0):
            return f"proof (resting faces): {o} has no face it can rest on (a sphere?), so it cannot be placed anywhere"
    for o, a in on_target.items():
        # on a fixture, the object's ancestors are that fixture's: every "in" must be among them
        if a != ROOT and not g0.nodes[a].movable:
            above = {a, *g0.ancestors(a)}
            for r in goal.relations:
                if r.object == o and r.kind == RelationKind.IN and r.target != ROOT and r.target not in above:
                    return (
                        f"proof (goal): contradictory goal: {o} must be on {a}, which is not in {r.target}, "
                        f"so {o} cannot be in {r.target}"
                    )
    cycle = _find_cycle(edges)
    if cycle:
        return "proof (cycle): the goal relations form a cycle: " + " in ".join(cycle)
    for r in goal.relations:
        o, t = r.object, r.target
        if not g0.nodes[o].movable or r.holds(g0):
            continue
        if t != ROOT and not g0.nodes[t].surfaces and (r.kind == RelationKind.ON or not _slots_under(sp, t)):
            return f"proof (surfaces): {t} has no supporting surface (type none), so {o} cannot be {r.kind} it"
        slots = (
            [(t, s) for (p, s) in _slots_under(sp, t) if p == t] if r.kind == RelationKind.ON else _slots_under(sp, t)
        )
        if _fits_somewhere(sp, o, slots):
            continue
        enclosed = all(np.isfinite(sp.slot_height[slot]) for slot in slots)
        if r.kind == RelationKind.IN and not enclosed:
            # maybe on another movable object that itself rests on t
            # any movable object may be the host, not only those the search moves: this is a proof
            hosts = [m for m in sp.every_movable() if m != o and _fits_somewhere(sp, m, _slots_under(sp, t))]
            if any(_fits_somewhere(sp, o, _slots_under(sp, m)) for m in hosts):
                continue
        where = "on" if r.kind == RelationKind.ON else "in"
        return (
            f"proof (size): {o} ({_smallest(sp, o)} at its smallest) fits {where} no surface of {t}; "
            f"use a larger {t} or a smaller {o}"
        )
    return _shut_in_reason(sp) or _height_reason(sp) or _capacity_reason(sp) or _packing_reason(sp)


def _shut_in_reason(sp: SynthesisProblem) -> str | None:
    """R3: a container that must end opened cannot end inside one that must end closed (unless it already is).

    Closing ``c`` needs every container with a status inside it closed, and
    opening ``x`` needs every container it is inside opened; so ``x`` can end
    opened inside a closed ``c`` only when it stands so from the start and
    neither is touched. It must leave ``c`` otherwise, which it cannot when
    it is a fixture of ``c`` or the goal puts it in ``c``.
    """
    g0, goal = sp.g0, sp.goal
    for x in sorted({*goal.status, *g0.status}):  # an unnamed container keeps its status (formats.md)
        if sp.end_status(x) != "opened" or x not in g0.nodes:
            continue
        stays_in = set(g0.containers_of(x)) if not g0.nodes[x].movable else set()
        for r in goal.relations:
            t = r.target
            if r.object != x or t == ROOT:
                continue
            # x ends in t's subtree: inside t when t offers only contain surfaces, and inside what a fixture t is in
            if g0.nodes[t].surfaces and all(f.is_contain for f in g0.nodes[t].surfaces):
                stays_in.add(t)
            if not g0.nodes[t].movable:
                stays_in.update(g0.containers_of(t))
        for c in sorted(stays_in):
            if not g0.nodes[c].has_status or sp.end_status(c) != "closed":
                continue
            if g0.status.get(x) == "opened" and g0.status.get(c) == "closed":
                continue  # it may stand so already: no proof
            return (
                f"proof (R3, access): {x} must end opened but stays inside {c}, which must end closed; closing {c} "
                f"needs {x} closed, and opening {x} needs {c} opened"
            )
    return None


def _find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``edges`` as a closed path, or ``None``; a depth-first search on an explicit stack."""
    color: dict[str, int] = {}
    for u in sorted(edges):
        if color.get(u) is not None:
            continue
        color[u] = 1
        path, todo = [u], [iter(sorted(edges.get(u, ())))]
        while todo:
            v = next(todo[-1], None)
            if v is None:
                color[path.pop()] = 2
                todo.pop()
            elif color.get(v) == 1:
                return path[path.index(v) :] + [v]
            elif color.get(v) is None:
                color[v] = 1
                path.append(v)
                todo.append(iter(sorted(edges.get(v, ()))))
    return None


def _stack_needs(sp: SynthesisProblem) -> dict[str, tuple[float, str | None]]:
    """For each movable object, a lower bound on the height of its stack and the next object of the chain attaining it.

    The stack of ``x`` carries every movable object the goal puts on or in it;
    on its best face ``x`` is ``height`` tall, and what must be above it starts
    no lower than the lowest usable surface of that face. Objects the goal
    does not name can be taken off, so they do not count. Riders are done
    before what carries them by an explicit stack (a goal may chain thousands
    of objects), and each chain is kept as a link to its next object.
    """
    g0 = sp.g0
    above: dict[str, set[str]] = {}
    for r in sp.goal.relations:
        if r.target in sp.face0 and g0.nodes[r.object].movable:
            above.setdefault(r.target, set()).add(r.object)
    memo: dict[str, tuple[float, str | None]] = {}  # object -> (height, next object of its chain)
    started: set[str] = set()

    def need(x: str) -> None:
        best: tuple[float, str | None] = (np.inf, None)
        # the goal's cycles are rejected before; a rider still open only guards against one
        riders = [(memo[d][0] if d in memo else 0.0, d) for d in sorted(above.get(x, ()))]
        for f in sp.faces(x):
            h, nxt = sp.height[x, f], None
            zs = [sp.surface_z[x, f, s] for s in sp.usable.get((x, f), [])]
            for rh, d in riders:
                top = (min(zs) + rh) if zs else np.inf
                if top > h:
                    h, nxt = top, d
            if h < best[0]:
                best = (h, nxt)
        memo[x] = best

    for o in sp.face0:
        stack = [(o, False)]
        while stack:
            x, ready = stack.pop()
            if ready:
                need(x)
            elif x not in started:
                started.add(x)
                stack.append((x, True))
                stack.extend((d, False) for d in sorted(above.get(x, ()), reverse=True) if d not in started)
    return memo


def _chain(needs: dict[str, tuple[float, str | None]], o: str) -> list[str]:
    """The chain of objects that attains ``o``'s stack height in :func:`_stack_needs`, ``o`` first."""
    chain, x, seen = [o], needs[o][1], {o}
    while x is not None and x not in seen:
        chain.append(x)
        seen.add(x)
        x = needs[x][1]
    return chain


def _clearance(sp: SynthesisProblem, slot: tuple[str, str]) -> float:
    """An upper bound on the free height above ``slot``: its box for a contain slot; under fixtures for a support one.

    A support slot of a fixture counts as covered when fixed geometry above it
    hides its whole region (a shelf board); the bound is the highest flat
    bottom (or top, for a primitive that is not a level box) of what covers it.
    """
    h = sp.slot_height[slot]
    if np.isfinite(h) or slot[0] == ROOT:
        return h
    g0 = sp.g0
    p, s = slot
    region = g0.node_surface(p, s).region
    if region.unbounded:
        return np.inf
    Finv = tf.inverse(g0.surface_frame(p, s))
    shadows, top = [], 0.0
    for o, node in g0.nodes.items():
        if node.movable:
            continue
        for prim in node.primitives:
            pts = tf.apply(Finv @ g0.pose[o] @ prim.frame, prim.points)
            if pts[:, 2].min() <= 1e-6:
                continue  # not above the surface (the board itself, the walls beside it)
            shadow = shapely.convex_hull(shapely.multipoints(pts[:, :2]))
            if not shadow.intersects(region.polygon):
                continue
            M = Finv @ g0.pose[o] @ prim.frame
            level = prim.kind == "box" and abs(abs(M[2, 2]) - 1.0) < 1e-9
            shadows.append(shadow)
            top = max(top, float(pts[:, 2].min() if level else pts[:, 2].max()))
    if not shadows or not shapely.union_all(shadows).buffer(1e-9).contains(region.polygon):
        return np.inf
    return top


def _height_reason(sp: SynthesisProblem) -> str | None:
    """Stacks the goal asks for must fit the height of the container or shelf they must be in or on."""
    g0 = sp.g0
    needs = _stack_needs(sp)
    for r in sp.goal.relations:
        o, t = r.object, r.target
        if t == ROOT or not g0.nodes[o].movable or g0.nodes[t].movable or r.holds(g0):
            continue
        slots = (
            [(t, s) for (p, s) in _slots_under(sp, t) if p == t] if r.kind == RelationKind.ON else _slots_under(sp, t)
        )
        if not slots:
            continue
        room = max(_clearance(sp, slot) for slot in slots)
        h = needs[o][0]
        if h > room + 2 * TOL.contain:
            chain = _chain(needs, o)
            what = f"{o} with {', '.join(chain[1:])} stacked on it" if len(chain) > 1 else o
            return (
                f"proof (height): {what} needs at least {h:.3f} m of height, but the most {t} offers is {room:.3f} m; "
                f"use a taller {t} or ask for fewer objects above {o}"
            )
    return None


def _volume_lower_bound(node, cells: int = 60) -> float:
    """A lower bound (m3) on the volume of the union of ``node``'s primitives, overlaps counted once.

    Each primitive is taken as the hull of its boundary samples (inscribed in
    the true shape), shrunk by half R6's penetration tolerance ``r`` so that
    objects allowed to touch are disjoint. A primitive whose box overlaps no
    other's counts ``volume - r * area`` (what shrinking a convex body can
    lose at most); overlapping ones are measured together on a grid, where a
    cell counts when its eight corners lie in one shrunk hull (then the whole
    cell does: hulls are convex).
    """
    from scipy.spatial import ConvexHull  # only when the plain sum already exceeds a capacity

    erode = TOL.penetration / 2
    hulls = [ConvexHull(tf.apply(prim.frame, prim.points)) for prim in node.primitives]
    boxes = [(h.points.min(axis=0), h.points.max(axis=0)) for h in hulls]
    # groups of primitives whose boxes overlap (union-find)
    group = list(range(len(hulls)))

    def root(i: int) -> int:
        while group[i] != i:
            i = group[i]
        return i

    for i in range(len(hulls)):
        for j in range(i + 1, len(hulls)):
            if np.all(boxes[i][0] <= boxes[j][1]) and np.all(boxes[j][0] <= boxes[i][1]):
                group[root(i)] = root(j)
    members: dict[int, list[int]] = {}
    for i in range(len(hulls)):
        members.setdefault(root(i), []).append(i)
    total = 0.0
    for idx in members.values():
        if len(idx) == 1:
            h = hulls[idx[0]]
            total += max(0.0, h.volume - erode * h.area)
        else:
            total += _grid_volume([hulls[i] for i in idx], erode, cells)
    return total


def _grid_volume(hulls: list, erode: float, cells: int) -> float:
    """Volume of the grid cells that lie wholly inside one of the convex ``hulls`` shrunk by ``erode``."""
    lo = np.min([h.points.min(axis=0) for h in hulls], axis=0)
    hi = np.max([h.points.max(axis=0) for h in hulls], axis=0)
    step = float((hi - lo).max()) / cells
    axes = [np.arange(a, b + step, step) for a, b in zip(lo, hi)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    shape = grid.shape[:3]
    flat = grid.reshape(-1, 3)
    counted = np.zeros(tuple(n - 1 for n in shape), bool)
    for h in hulls:
        eq = h.equations
        inside = np.all(flat @ eq[:, :3].T + eq[:, 3] + erode <= 0, axis=1).reshape(shape)
        cell = inside[:-1, :-1, :-1].copy()
        for dx, dy, dz in np.ndindex(2, 2, 2):
            cell &= inside[dx : shape[0] - 1 + dx, dy : shape[1] - 1 + dy, dz : shape[2] - 1 + dz]
        counted |= cell
    return float(counted.sum()) * step**3


def _capacity_reason(sp: SynthesisProblem) -> str | None:
    """Objects that must go in a closed volume (a container with only contain surfaces) must fit its volume."""
    g0, goal = sp.g0, sp.goal
    for t in {r.target for r in goal.relations if r.kind == RelationKind.IN and r.target != ROOT}:
        node = g0.nodes[t]
        if not node.surfaces or any(not s.is_contain for s in node.surfaces):
            continue
        must = {r.object for r in goal.relations if r.kind == RelationKind.IN and r.target == t}
        # R5 lets geometry stick out 1 mm on each side of every box
        cap = sum(float(np.prod(s.box[1] - s.box[0] + 2 * TOL.contain)) for s in node.surfaces)
        if sum(sum(p.volume for p in g0.nodes[o].primitives) for o in must) <= cap:
            continue  # even counting overlaps twice it fits: no proof to look for
        vol = sum(_volume_lower_bound(g0.nodes[o]) for o in sorted(must))
        if vol > cap:
            return (
                f"proof (volume): the objects that must go in {t} ({', '.join(sorted(must))}) have at least {vol * 1000:.2f} L of "
                f"volume, more than its interior holds ({cap * 1000:.2f} L)"
            )
    return None


def _inscribed_radius(node) -> float:
    """A lower bound (m) on the radius of a ball centred at ``node``'s centre of mass inside its geometry.

    Each primitive holds the hull of its boundary samples (inscribed in the
    true shape), so the distance from the centre of mass to the nearest face
    plane of that hull, when the centre lies inside it, is such a radius; the
    largest over the primitives counts. A centre outside every primitive
    gives 0. The ball turns with the object: the bound holds at any pose.
    """
    from scipy.spatial import ConvexHull

    com = np.append(np.asarray(node.com, float), 1.0)
    best = 0.0
    for prim in node.primitives:
        try:
            eq = ConvexHull(tf.apply(prim.frame, prim.points)).equations
        except Exception:  # a flat or degenerate primitive holds no ball
            continue
        best = max(best, float(-(eq @ com).max()))
    return best


def _com_heights(node) -> tuple[float, float]:
    """The range of heights of ``node``'s centre of mass above a level plane it rests on by R4.

    It rests on one of its resting faces with its lowest point within 2 mm of
    the plane and tilted at most 1 degree; the tilt moves the centre by at
    most twice its distance to the farthest point times the sine of the angle.
    """
    com = np.asarray(node.com, float)
    zs = [float(tf.apply(f.rest, com[None])[0, 2]) for f in node.resting_faces]
    reach = max(float(np.linalg.norm(tf.apply(p.frame, p.points) - com, axis=1).max()) for p in node.primitives)
    slack = TOL.contact + 2 * reach * np.sin(TOL.angle) + 1e-9
    return min(zs) - slack, max(zs) + slack


def _apart(radius: dict, height: dict, i: str, j: str) -> float:
    """A lower bound on the distance in the plane between the centres of mass of ``i`` and ``j`` (R6)."""
    dh = max(height[i][1] - height[j][0], height[j][1] - height[i][0])
    return float(np.sqrt(max(0.0, (radius[i] + radius[j] - TOL.penetration) ** 2 - dh**2)))


def _counterweight_shift(sp: SynthesisProblem, k: str, others: list[str], weight: float) -> float:
    """How far (m) what may be stacked on ``k`` can move the centre of mass of its stack from its own.

    Nothing can be stacked on ``k`` when no other movable object fits on its
    surfaces: 0. Else what rests directly on ``k`` has its stack's centre of
    mass within 1 mm of one of ``k``'s surface polygons (R4), at most ``L``
    from ``k``'s own centre of mass, and so has all that is above ``k``; with
    at most ``weight`` kg above it the stack's centre moves at most
    ``weight / (mass + weight) * L``.
    """
    if not any(_fits_somewhere(sp, m, _slots_under(sp, k)) for m in others):
        return 0.0
    node = sp.g0.nodes[k]
    pts = []
    for surf in node.surfaces:
        if surf.region.unbounded:
            return np.inf
        xy = np.asarray(surf.region.polygon.exterior.coords)[:, :2]
        local = [np.column_stack([xy, np.zeros(len(xy))])]
        if surf.is_contain:
            lo, hi = surf.box
            local.append(np.array(np.meshgrid(*zip(lo, hi), indexing="ij")).reshape(3, -1).T)
        pts.extend(tf.apply(surf.frame, q) for q in local)
    if not pts:
        return 0.0
    reach = float(np.linalg.norm(np.vstack(pts) - np.asarray(node.com, float), axis=1).max()) + TOL.com_margin
    return weight / (node.mass + weight) * reach


_PACKING_MAX = 200
"""The most objects on one surface the packing proof compares pairwise."""


def _packing_reason(sp: SynthesisProblem) -> str | None:
    """R4 + R6: the objects the goal puts on one level fixture surface must have room for their centres of mass.

    Only movable objects the goal names ``on`` a fixture count, and only when
    they can rest on no other of its surfaces. R4 holds the centre of mass of
    each one's stack within 1 mm of the surface polygon ``P``, so its own
    centre lies within ``e`` of that (:func:`_counterweight_shift`: 0 when
    nothing can be stacked on it, small when what could is light). Each holds
    a ball of radius ``r`` about its centre of mass (:func:`_inscribed_radius`)
    and R6 keeps the balls apart to 1 mm, so two centres are at least
    ``D = sqrt((r_i + r_j - 1 mm)^2 - dh^2)`` apart in the plane, ``dh`` the
    largest difference of their heights (:func:`_com_heights`). Two centres
    farther apart than ``P``'s diameter plus their ``e``, or disks of radius
    ``min_j D_ij / 2`` (pairwise disjoint) with more area than ``P`` grown by
    the largest of them and the largest ``e``, prove the goal infeasible.
    """
    g0 = sp.g0
    groups: dict[str, list[str]] = {}
    for r in sp.goal.relations:
        o, t = r.object, r.target
        on_fixture = r.kind == RelationKind.ON and t != ROOT and g0.nodes[o].movable and not g0.nodes[t].movable
        if on_fixture and o not in groups.get(t, []):
            groups.setdefault(t, []).append(o)
    for t, kids in sorted(groups.items()):
        if not 2 <= len(kids) <= _PACKING_MAX:
            continue  # one fits where it fits (the size proof); many would cost more than a cheap proof may
        kids = sorted(kids)
        if any(g0.nodes[k].joint is not None or not g0.nodes[k].resting_faces for k in kids):
            continue
        slots = {(t, s) for (p, s) in _slots_under(sp, t) if p == t}
        used = {slot for k in kids for slot in slots if any(sp.may_fit(k, f, slot) for f in sp.faces(k))}
        if len(used) != 1:
            continue  # the objects may share several surfaces (or the size proof applies)
        slot = next(iter(used))
        surface = g0.node_surface(*slot)
        if surface.region.unbounded:
            continue
        frame = g0.surface_frame(*slot)
        if abs(frame[2, 2] - 1.0) > 1e-9:
            continue  # not level: gravity does not project onto the surface frame's plane
        others = [m for m in sp.every_movable() if m not in kids]
        weight = sum(g0.nodes[m].mass for m in others)
        shift = {k: _counterweight_shift(sp, k, others, weight) for k in kids}
        if not all(np.isfinite(e) for e in shift.values()):
            continue
        poly = surface.region.polygon.buffer(TOL.com_margin)
        radius = {k: _inscribed_radius(g0.nodes[k]) for k in kids}
        height = {k: _com_heights(g0.nodes[k]) for k in kids}

        hull = np.asarray(shapely.convex_hull(poly).exterior.coords)
        diameter = float(np.linalg.norm(hull[:, None] - hull[None], axis=-1).max())
        pairs = [(_apart(radius, height, i, j), i, j) for a, i in enumerate(kids) for j in kids[a + 1 :]]
        d, i, j = max(pairs, key=lambda p: p[0] - shift[p[1]] - shift[p[2]])
        if d > diameter + shift[i] + shift[j]:
            return (
                f"proof (packing): {i} and {j} must both be on {t}, whose surface {slot[1]} is at most "
                f"{diameter:.3f} m across, but their centres of mass must be {d:.3f} m apart (R4 holds each "
                f"centre over the surface, R6 keeps them apart); use a larger {t} or put one elsewhere"
            )
        disk = dict.fromkeys(kids, np.inf)
        for dist, a, b in pairs:
            disk[a], disk[b] = min(disk[a], dist / 2), min(disk[b], dist / 2)
        need = float(sum(np.pi * s**2 for s in disk.values()))
        room = float(poly.buffer(max(shift.values()) + max(disk.values())).area)
        if need > room:
            names = ", ".join(kids) if len(kids) <= 8 else f"{', '.join(kids[:6])} and {len(kids) - 6} more"
            return (
                f"proof (packing): {names} must all be on {t}; around their centres of mass they need "
                f"disjoint disks of {need:.4f} m2 in all, more than the {room:.4f} m2 of its surface {slot[1]} "
                f"grown by their largest radius (R4 holds each centre over the surface, R6 keeps them apart); "
                f"use a larger {t} or put some elsewhere"
            )
    return None
