"""Drawings of a contact graph+ (paper Fig. 2a) and of a plan's graph edits (Fig. 5a).

The parse tree is drawn top-down from the root ``scene`` with a tidy-tree
layout (leaves side by side, each parent centred over its children, children
ordered left to right as they stand in the world). Fixtures are squares,
movable objects circles (ellipses around their label). Supporting relations
are solid arrows from parent to child labelled with the parent's surface;
proximal relations (paper II-A, ``E``) are dashed arcs. Containers with a
status are shaded dark when closed and light when opened. Each node lists the
surfaces it offers (its supporting attribute) in small type underneath.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from .._optional import require
from ..graph import ROOT, ContactGraph, ContainerStatus
from .palette import scene_colors


def agg_figure(size, dpi: float | None = None):
    """A matplotlib Figure on an Agg canvas (no display, no pyplot state); needs the ``viz`` extra."""
    Figure = require("matplotlib.figure", extra="viz").Figure
    FigureCanvasAgg = require("matplotlib.backends.backend_agg", extra="viz").FigureCanvasAgg
    fig = Figure(figsize=size) if dpi is None else Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


PROXIMAL_GAP = 0.01
"""Objects whose world boxes are closer than this (m) are drawn as proximal."""

MAX_LISTED_SURFACES = 4
CLOSED_FILL = "#3b4252"
OPENED_FILL = "#e8f1fb"
FIXTURE_FILL = "#e4e4e6"
ROOT_FILL = "#ffffff"
DELETED = "#d62728"
INSERTED = "#2ca02c"
STATUS_CHANGED = "#9467bd"
HIGHLIGHT = "#ff7f0e"


# -- layout -----------------------------------------------------------------------
def tree_layout(g: ContactGraph) -> dict[str, tuple[float, float]]:
    """Tidy top-down layout: ``{id: (x, y)}`` with the root at (., 0) and depth d at y = -d.

    Leaves take consecutive unit slots in depth-first order; a parent sits midway
    between its first and last child. Children are ordered by their world x, so
    the drawing reads left to right like the scene. Held objects (no parent)
    hang as extra roots to the right at depth 1.
    """
    pos: dict[str, tuple[float, float]] = {}
    next_slot = [0.0]

    def order(children):
        return sorted(children, key=lambda c: (float(g.pose[c][0, 3]), c))

    def place(node: str, depth: int) -> float:
        kids = order(g.children(node))
        if not kids:
            x = next_slot[0]
            next_slot[0] += 1.0
        else:
            xs = [place(c, depth + 1) for c in kids]
            x = (xs[0] + xs[-1]) / 2
        pos[node] = (x, -float(depth))
        return x

    place(ROOT, 0)
    for h in sorted(g.held()):
        place(h, 1)
    return pos


def proximal_pairs(g: ContactGraph, gap: float = PROXIMAL_GAP) -> list[tuple[str, str]]:
    """Pairs of objects whose world AABBs overlap or lie within ``gap``, supporting relations excluded.

    A broad phase over ``g.world_aabb`` (paper II-A's proximal relations ``E``).
    Pairs where one object is an ancestor of the other (parent/child, and
    e.g. a cup in a drawer in a wardrobe, which always lies in the wardrobe's
    box) are left out, as are held objects.
    """
    held = g.in_hand()
    ids = [o for o in g.nodes if o not in held]
    if len(ids) < 2:
        return []
    boxes = np.stack([g.world_aabb(o) for o in ids])  # (n, 2, 3)
    lo, hi = boxes[:, 0], boxes[:, 1]
    near = np.all((lo[:, None] <= hi[None] + gap) & (hi[:, None] >= lo[None] - gap), axis=2)
    i, j = np.nonzero(np.triu(near, k=1))
    out = []
    for a, b in zip(i.tolist(), j.tolist()):
        u, v = ids[a], ids[b]
        if not (g.is_ancestor(u, v) or g.is_ancestor(v, u)):
            out.append((u, v))
    return out


def surface_lines(g: ContactGraph, obj: str) -> list[str]:
    """Small-type lines naming the surfaces ``obj`` offers (its supporting attribute ``a^s``)."""
    if obj == ROOT:
        return ["ground (support)"]
    surfaces = g.surfaces_of(obj)
    if not surfaces:
        return ["no surfaces"]
    auto = [s for s in surfaces if "type" not in s.spec]
    given = [s for s in surfaces if "type" in s.spec]
    lines = [f"{s.name} ({s.type})" for s in given]
    if len(auto) > MAX_LISTED_SURFACES:
        lines.append(f"{len(auto)} surfaces (auto)")
    else:
        lines += [f"{s.name} ({s.type})" for s in auto]
    return lines


# -- drawing ----------------------------------------------------------------------
def _node_style(g: ContactGraph, obj: str, colors: Mapping) -> tuple[str, str, str]:
    """(boxstyle, fill, text colour) of a node; ``colors`` are the scene's (:func:`.palette.scene_colors`)."""
    if obj == ROOT:
        return "round,pad=0.4", ROOT_FILL, "black"
    node = g.nodes[obj]
    status = g.status.get(obj)
    if status == ContainerStatus.CLOSED:
        fill, ink = CLOSED_FILL, "white"
    elif status == ContainerStatus.OPENED:
        fill, ink = OPENED_FILL, "black"
    elif node.movable:
        r, gr, b = colors[obj]
        fill, ink = (0.55 + 0.45 * r, 0.55 + 0.45 * gr, 0.55 + 0.45 * b), "black"
    else:
        fill, ink = FIXTURE_FILL, "black"
    return ("ellipse,pad=0.25" if node.movable else "square,pad=0.45"), fill, ink


def _label(g: ContactGraph, obj: str) -> str:
    if obj == ROOT:
        return "scene"
    node = g.nodes[obj]
    text = obj if node.cls == obj else f"{obj}\n({node.cls})"
    status = g.status.get(obj)
    return f"{text}\n[{status}]" if status else text


def _highlights(highlight) -> dict[str, str]:
    if highlight is None:
        return {}
    if isinstance(highlight, Mapping):
        return dict(highlight)
    if isinstance(highlight, str):
        return {highlight: HIGHLIGHT}
    if isinstance(highlight, Iterable):
        return {o: HIGHLIGHT for o in highlight}
    raise ValueError(f"highlight must be ids or a mapping of id to colour, got {type(highlight).__name__}")


def draw_contact_graph(
    g: ContactGraph,
    ax=None,
    highlight=None,
    title: str | None = None,
    *,
    node_highlight=None,
    fontsize: float = 8.0,
    legend: bool = True,
):
    """Draw the cg+ ``g`` as a top-down tree on the matplotlib axes ``ax``.

    Parameters
    ----------
    g : ContactGraph
    ax : matplotlib Axes, optional
        Drawn into; a new Agg figure is made when absent.
    highlight : iterable of str, or mapping of str to colour, optional
        Objects whose supporting edge (arrow from the parent, and its label) is
        drawn thick in that colour (orange for a plain list).
    title : str, optional
    node_highlight : mapping of str to colour, optional
        Objects whose node outline is drawn thick in that colour.
    fontsize : float
        Size of the node labels; surfaces are written smaller.
    legend : bool
        Explain the shapes and line styles under the drawing.

    Returns
    -------
    matplotlib Axes
    """
    if ax is None:
        fig = agg_figure(figure_size(g))
        ax = fig.add_subplot()
    edge_colors = _highlights(highlight)
    outline = dict(node_highlight or {})
    pos = tree_layout(g)
    colors = scene_colors(g)
    texts = {}
    for obj, (x, y) in pos.items():
        style, fill, ink = _node_style(g, obj, colors)
        color = outline.get(obj)
        texts[obj] = ax.text(
            x,
            y,
            _label(g, obj),
            ha="center",
            va="center",
            fontsize=fontsize,
            color=ink,
            zorder=3,
            bbox=dict(boxstyle=style, fc=fill, ec=color or "black", lw=2.6 if color else 1.0),
        )
        ax.annotate(
            "\n".join(surface_lines(g, obj)),
            (x, y),
            xytext=(0, -2.9 * fontsize),
            textcoords="offset points",
            ha="center",
            va="top",
            fontsize=fontsize * 0.7,
            color="#555555",
            zorder=3,
            linespacing=1.1,
            bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.85),
        )
    for obj in pos:
        par = g.parent.get(obj)
        if obj == ROOT or par is None:
            continue
        color = edge_colors.get(obj, "black")
        lw = 2.4 if obj in edge_colors else 1.0
        ax.annotate(
            "",
            xy=pos[obj],
            xytext=pos[par],
            zorder=2,
            arrowprops=dict(
                arrowstyle="-|>",
                color=color,
                lw=lw,
                shrinkA=0,
                shrinkB=0,
                patchA=texts[par].get_bbox_patch(),
                patchB=texts[obj].get_bbox_patch(),
            ),
        )
        (x0, y0), (x1, y1) = pos[par], pos[obj]
        # the label sits on the lower part of the arrow, clear of the parent's surface list
        t = 0.62
        ax.text(
            x0 + t * (x1 - x0),
            y0 + t * (y1 - y0),
            g.surface[obj],
            ha="center",
            va="center",
            fontsize=fontsize * 0.75,
            color=color if obj in edge_colors else "#1f3b73",
            zorder=4,
            style="italic",
            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.9),
        )
    for u, v in proximal_pairs(g):
        ax.annotate(
            "",
            xy=pos[v],
            xytext=pos[u],
            zorder=1,
            arrowprops=dict(
                arrowstyle="-",
                color="#7f7f7f",
                lw=1.0,
                ls=(0, (4, 3)),
                connectionstyle="arc3,rad=-0.25",
                shrinkA=0,
                shrinkB=0,
                patchA=texts[u].get_bbox_patch(),
                patchB=texts[v].get_bbox_patch(),
            ),
        )
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    ax.set_xlim(min(xs) - 0.6, max(xs) + 0.6)
    ax.set_ylim(min(ys) - 0.75, max(ys) + 0.35)
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=fontsize * 1.3)
    if legend:
        _legend(ax, fontsize)
    return ax


def _legend(ax, fontsize: float) -> None:
    Line2D = require("matplotlib.lines", extra="viz").Line2D
    Patch = require("matplotlib.patches", extra="viz").Patch

    handles = [
        Line2D([], [], marker="s", ls="", mfc=FIXTURE_FILL, mec="black", ms=8, label="fixture"),
        Line2D([], [], marker="o", ls="", mfc="#d8e6f3", mec="black", ms=8, label="movable"),
        Patch(fc=CLOSED_FILL, ec="black", label="closed"),
        Patch(fc=OPENED_FILL, ec="black", label="opened"),
        Line2D([], [], color="black", label="supports (surface)"),
        Line2D([], [], color="#7f7f7f", ls=(0, (4, 3)), label="proximal"),
    ]
    ax.legend(
        handles=handles,
        loc="lower left",
        fontsize=fontsize * 0.75,
        frameon=False,
        ncol=3,
        bbox_to_anchor=(0.0, -0.08),
        handlelength=1.8,
        columnspacing=1.0,
    )


MAX_FIGURE_INCHES = 16.0
"""Largest side of a contact-graph drawing (inches); bigger trees are drawn smaller."""


def figure_size(g: ContactGraph) -> tuple[float, float]:
    """A figure size (inches) at which the tree of ``g`` reads comfortably."""
    pos = tree_layout(g)
    width = max(p[0] for p in pos.values()) + 1
    depth = -min(p[1] for p in pos.values()) + 1
    w, h = max(4.0, 1.35 * width), max(3.0, 1.45 * depth)
    # a stack of hundreds would ask for a picture of a billion pixels: shrink it to fit instead
    shrink = min(1.0, MAX_FIGURE_INCHES / max(w, h))
    return (w * shrink, h * shrink)


def edit_highlights(initial: ContactGraph, goal: ContactGraph) -> tuple[dict, dict, dict]:
    """Edits between two graphs: (deleted edges, inserted edges, status changes) as {id: colour}.

    An edge is edited when the object's parent or surface differs (paper IV-A:
    a deleted and an inserted supporting relation, i.e. a pick and a place).
    """
    moved = [
        o
        for o in initial.nodes
        if o in goal.nodes
        and (initial.parent.get(o), initial.surface.get(o)) != (goal.parent.get(o), goal.surface.get(o))
    ]
    status = [o for o in initial.nodes if initial.status.get(o) != goal.status.get(o)]
    return ({o: DELETED for o in moved}, {o: INSERTED for o in moved}, {o: STATUS_CHANGED for o in status})


def draw_plan_graphs(initial: ContactGraph, goal: ContactGraph, ax_pair, *, fontsize: float = 8.0):
    """Initial and goal cg+ side by side with the graph edits highlighted (paper Fig. 5a).

    Edges whose parent or surface changes are red on the left (deleted) and
    green on the right (inserted); containers whose status changes are
    outlined purple on both.

    Parameters
    ----------
    initial, goal : ContactGraph
    ax_pair : (Axes, Axes)
        Left and right axes.

    Returns
    -------
    (Axes, Axes)
    """
    left, right = ax_pair
    deleted, inserted, status = edit_highlights(initial, goal)
    draw_contact_graph(
        initial, left, highlight=deleted, node_highlight=status, title="initial (red: deleted edges)", fontsize=fontsize
    )
    draw_contact_graph(
        goal,
        right,
        highlight=inserted,
        node_highlight=status,
        title="goal (green: inserted edges)",
        fontsize=fontsize,
        legend=False,
    )
    # one vertical scale for both, so a level is as tall on the left as on the right
    lo = min(left.get_ylim()[0], right.get_ylim()[0])
    hi = max(left.get_ylim()[1], right.get_ylim()[1])
    left.set_ylim(lo, hi)
    right.set_ylim(lo, hi)
    return left, right
