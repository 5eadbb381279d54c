"""Space that goal objects must leave free: the sweep of doors and drawers the plan uses (motion.md).

A goal object standing in the swing of a door that ends opened, or that has
to be opened to reach the goal, would make the goal configuration invalid
or the plan impossible (R6 over the sweep). Pose synthesis (paper III-B,
Alg. 1) takes the moving part at the configurations of the sweep as extra
static geometry, as it takes the objects already placed.
"""

from __future__ import annotations

import numpy as np

from ..graph import ContactGraph
from ..graph.articulation import moving_primitives, primitive_frames, swept_frames
from ..problem import Goal


def swept_by_goal(g0: ContactGraph, goal: Goal) -> list[str]:
    """Articulated containers that the plan for ``goal`` may open or close, or that end opened.

    Their status changes, they end opened, or a goal relation reaches into
    them (its object or its target is inside, or is the container itself).
    """
    touched = set()
    for r in goal.relations:
        for o in (r.object, r.target):
            if o in g0.nodes:
                touched.add(o)
                touched.update(g0.containers_of(o))
    out = []
    for c, node in g0.nodes.items():
        if node.joint is None:
            continue
        end = goal.status.get(c, g0.status.get(c))
        if end == "opened" or end != g0.status.get(c) or c in touched:
            out.append(c)
    return out


def keep_out(g0: ContactGraph, containers: list[str]) -> dict[str, list[tuple[str, object, np.ndarray]]]:
    """For each container, ``(owner, primitive, world frame)`` of its moving part through its whole sweep."""
    out = {}
    for c in containers:
        prims = g0.nodes[c].primitives
        idx = moving_primitives(g0, c)
        kind = "open" if g0.status.get(c) == "closed" else "close"
        out[c] = [(c, prims[k], M) for _, frames in swept_frames(g0, c, kind) for k, M in zip(idx, frames)]
    return out


def final_parts(g0: ContactGraph, goal: Goal) -> dict[str, list[tuple[str, object, np.ndarray]]]:
    """For each door or drawer that ends opened, ``(owner, primitive, world frame)`` of its part where it ends.

    Only the end of a swing is an obstacle for goal poses: a pose inside the
    sweep is ordered after the ``open`` (the door ends opened) or after the
    ``close`` (it ends closed) by the task planner (:func:`cgplus.task.sweeps.sweep_edges`),
    as an object that leaves the sweep is ordered before it.
    """
    out = {}
    for c, node in g0.nodes.items():
        if node.joint is None:
            continue
        if goal.status.get(c, g0.status.get(c)) != "opened":
            continue  # closed, the part is where pose synthesis sees it anyway (primitives in the closed configuration)
        end = "opened"
        idx = moving_primitives(g0, c)
        frames = primitive_frames(g0, c, node.joint.value(end))[list(idx)]
        prims = node.primitives
        out[c] = [(c, prims[k], M) for k, M in zip(idx, frames)]
    return out


def keep_out_for(g: ContactGraph, parent: str, zones: dict[str, list]) -> list:
    """The keep-out geometry that applies to children put on ``parent``: not a drawer's own, for its load."""
    riding = {parent, *g.ancestors(parent)} if parent in g.nodes else set()
    return [z for c, zs in zones.items() if c not in riding for z in zs]
