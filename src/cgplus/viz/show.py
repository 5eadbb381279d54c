"""One-picture summaries for ``cgplus show``: the graph next to the scene, and a plan.

When movable objects lie inside containers, a cutaway close-up of the deepest
such container (:func:`.render.interior_views`) is drawn next to each scene
render, since the containers' panels hide their contents in the full view.

Everything draws through matplotlib's object-oriented API on an Agg canvas
(no display, no global pyplot state) and PNGs are written atomically.
"""

from __future__ import annotations

import io
import os
import textwrap

from ..graph import ContactGraph
from ..io.files import atomic_write_bytes
from ..problem import Plan, apply_action
from .graph_plot import agg_figure, draw_contact_graph, draw_plan_graphs, figure_size
from .render import InteriorView, interior_view, interior_views, render_interior, render_scene

DPI = 110


def _figure(size):
    return agg_figure(size, dpi=DPI)


def save_figure(fig, out: str, dpi: float = DPI) -> None:
    """Write ``fig`` to ``out`` atomically, in the format its extension names (PNG without one).

    Raises
    ------
    ValueError
        When matplotlib cannot write that format (e.g. ``.jpg`` without Pillow).
    """
    suffix = os.path.splitext(os.fspath(out))[1].lower().lstrip(".") or "png"
    kinds = fig.canvas.get_supported_filetypes()
    if suffix not in kinds or suffix in ("raw", "rgba"):
        known = ", ".join(sorted(f".{k}" for k in kinds if k not in ("raw", "rgba")))
        raise ValueError(f"out: cannot write a {suffix!r} picture; known: {known}")
    buf = io.BytesIO()
    fig.savefig(buf, format=suffix, dpi=dpi)
    atomic_write_bytes(out, buf.getvalue())


def _image(ax, rgb, title: str) -> None:
    ax.imshow(rgb)
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)


def show_scene(g: ContactGraph, out_png: str) -> None:
    """Draw the contact graph of ``g`` and a rendered picture of the scene side by side into ``out_png``.

    A third panel shows the inside of the deepest container holding movable objects, if any.
    """
    views = interior_views(g)
    gw, gh = figure_size(g)
    h = max(gh, 4.2)
    pictures = 2 if views else 1
    fig = _figure((gw + pictures * h * 4 / 3, h))
    grid = fig.add_gridspec(
        1,
        1 + pictures,
        width_ratios=[gw] + [h * 4 / 3] * pictures,
        left=0.02,
        right=0.99,
        top=0.92,
        bottom=0.06,
        wspace=0.03,
    )
    draw_contact_graph(g, fig.add_subplot(grid[0, 0]), title=f"contact graph+{': ' + g.name if g.name else ''}")
    _image(fig.add_subplot(grid[0, 1]), render_scene(g, 640, 480), "scene")
    if views:
        _image(fig.add_subplot(grid[0, 2]), render_interior(g, views[0], 640, 480), views[0].title)
    save_figure(fig, out_png)


def plan_interiors(initial: ContactGraph, goal: ContactGraph) -> list[InteriorView]:
    """Close-ups of one container in the initial and the goal scene, in that order.

    The container is the goal's deepest one with movable objects in it (else
    the initial scene's); an empty list when neither scene has objects in a container.
    """
    for g in (goal, initial):
        views = interior_views(g)
        if views and views[0].container in initial.nodes and views[0].container in goal.nodes:
            c = views[0].container
            return [interior_view(initial, c), interior_view(goal, c)]
    return []


def goal_graph(initial: ContactGraph, plan: Plan) -> ContactGraph:
    """The scene after ``plan``: its ``goal_scene`` when it has one, else ``initial`` with the actions applied."""
    if plan.goal_scene is not None:
        return plan.goal_scene
    g = initial.copy()
    for a in plan.actions:
        apply_action(g, a)
    return g


def action_lines(plan: Plan, width: int = 38) -> list[str]:
    """The plan as numbered lines (wrapped at ``width``), or its status and reason."""
    if not plan.actions:
        head = f"status: {plan.status.value}"
        return [head, *textwrap.wrap(plan.reason or "no actions", width)]
    out = [f"status: {plan.status.value}", ""]
    for i, a in enumerate(plan.actions):
        wrapped = textwrap.wrap(str(a), width - 4) or [""]
        out.append(f"{i:>2}. {wrapped[0]}")
        out += [f"    {w}" for w in wrapped[1:]]
    return out


def show_plan(initial: ContactGraph, plan: Plan, out_png: str) -> None:
    """Initial and goal graphs (edits highlighted), renders of both scenes and the action list, into ``out_png``.

    Under each graph: the scene, and beside it a cutaway of the container the plan fills (:func:`plan_interiors`).
    """
    goal = goal_graph(initial, plan)
    interiors = plan_interiors(initial, goal)
    w0, h0 = figure_size(initial)
    w1, h1 = figure_size(goal)
    gh = max(h0, h1, 3.5)
    text_w = 3.2
    fig = _figure((w0 + w1 + text_w, gh + 3.6))
    grid = fig.add_gridspec(
        2,
        3,
        width_ratios=[w0, w1, text_w],
        height_ratios=[gh, 3.6],
        left=0.01,
        right=0.99,
        top=0.95,
        bottom=0.02,
        wspace=0.04,
        hspace=0.12,
    )
    draw_plan_graphs(initial, goal, (fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])))
    for col, (g, name) in enumerate(((initial, "initial"), (goal, "goal"))):
        if not interiors:
            _image(fig.add_subplot(grid[1, col]), render_scene(g, 480, 360), f"{name} scene")
            continue
        cell = grid[1, col].subgridspec(1, 2, wspace=0.03)
        view = interiors[col]
        _image(fig.add_subplot(cell[0, 0]), render_scene(g, 480, 360), f"{name} scene")
        _image(fig.add_subplot(cell[0, 1]), render_interior(g, view, 480, 360), f"{name}: {view.title}")
    ax = fig.add_subplot(grid[:, 2])
    ax.set_axis_off()
    ax.set_title("plan", fontsize=11)
    ax.text(
        0.0,
        1.0,
        "\n".join(action_lines(plan)),
        transform=ax.transAxes,
        va="top",
        ha="left",
        fontsize=8.5,
        family="monospace",
        linespacing=1.35,
    )
    save_figure(fig, out_png)
