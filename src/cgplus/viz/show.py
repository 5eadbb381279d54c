"""One-picture summaries for ``cgplus show``: the graph next to the scene, and a plan.

Everything draws through matplotlib's object-oriented API on an Agg canvas
(no display, no global pyplot state) and PNGs are written atomically.
"""

from __future__ import annotations

import os
import tempfile
import textwrap

from ..graph import ContactGraph
from ..problem import Plan, apply_action
from .graph_plot import draw_contact_graph, draw_plan_graphs, figure_size
from .render import render_scene

DPI = 110


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig, out_png: str) -> None:
    """Write ``fig`` to ``out_png`` atomically (temp file in the same directory, then rename)."""
    directory = os.path.dirname(os.path.abspath(out_png))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".png", dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=DPI)
        os.replace(tmp, out_png)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _image(ax, rgb, title: str) -> None:
    ax.imshow(rgb)
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)


def show_scene(g: ContactGraph, out_png: str) -> None:
    """Draw the contact graph of ``g`` and a rendered picture of the scene side by side into ``out_png``."""
    gw, gh = figure_size(g)
    h = max(gh, 4.2)
    fig = _figure((gw + h * 4 / 3, h))
    grid = fig.add_gridspec(1, 2, width_ratios=[gw, h * 4 / 3], left=0.02, right=0.99, top=0.92, bottom=0.06,
                            wspace=0.03)
    draw_contact_graph(g, fig.add_subplot(grid[0, 0]), title=f"contact graph+{': ' + g.name if g.name else ''}")
    _image(fig.add_subplot(grid[0, 1]), render_scene(g, 640, 480), "scene")
    save_png(fig, out_png)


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
    """Initial and goal graphs (edits highlighted), renders of both scenes and the action list, into ``out_png``."""
    goal = goal_graph(initial, plan)
    w0, h0 = figure_size(initial)
    w1, h1 = figure_size(goal)
    gh = max(h0, h1, 3.5)
    text_w = 3.2
    fig = _figure((w0 + w1 + text_w, gh + 3.6))
    grid = fig.add_gridspec(2, 3, width_ratios=[w0, w1, text_w], height_ratios=[gh, 3.6], left=0.01,
                            right=0.99, top=0.95, bottom=0.02, wspace=0.04, hspace=0.12)
    draw_plan_graphs(initial, goal, (fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])))
    _image(fig.add_subplot(grid[1, 0]), render_scene(initial, 480, 360), "initial scene")
    _image(fig.add_subplot(grid[1, 1]), render_scene(goal, 480, 360), "goal scene")
    ax = fig.add_subplot(grid[:, 2])
    ax.set_axis_off()
    ax.set_title("plan", fontsize=11)
    ax.text(0.0, 1.0, "\n".join(action_lines(plan)), transform=ax.transAxes, va="top", ha="left",
            fontsize=8.5, family="monospace", linespacing=1.35)
    save_png(fig, out_png)
