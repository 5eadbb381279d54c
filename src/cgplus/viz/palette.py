"""Colours shared by the scene renders and the graph drawings.

An object named after a colour takes that colour: a CSS / matplotlib colour
name among the words of its id, else of its class (``purple_box``,
``LightBlueCup``, ``light_blue``; the basic names ``red``, ``blue``, ...
map to matplotlib's tab10 shades, which read better in a render than pure
CSS ``#ff0000``). Any other movable object takes the colour of its class (a
stable CRC of the name, not Python's salted ``hash``), so the same class
looks the same in every picture and across runs; fixtures are greys.
Within one scene, movable objects that would share a colour get different
lightnesses, in the order of their ids (:func:`scene_colors`).
"""

from __future__ import annotations

import colorsys
import re
import zlib
from functools import lru_cache

# matplotlib's tab10 without its grey, as RGB in [0, 1]
PALETTE = (
    (0.122, 0.467, 0.706),
    (1.000, 0.498, 0.055),
    (0.173, 0.627, 0.173),
    (0.839, 0.153, 0.157),
    (0.580, 0.404, 0.741),
    (0.549, 0.337, 0.294),
    (0.890, 0.467, 0.761),
    (0.737, 0.741, 0.133),
    (0.090, 0.745, 0.812),
)
# fixtures: greys of a few lightnesses, so a drawer stands out from its wardrobe
FIXTURES = ((0.62, 0.62, 0.64), (0.50, 0.50, 0.53), (0.74, 0.74, 0.75), (0.56, 0.55, 0.58))
GROUND = (0.86, 0.84, 0.80)

TABLEAU_NAMES = ("blue", "orange", "green", "red", "purple", "brown", "pink", "gray", "olive", "cyan")
"""Colour words drawn in matplotlib's ``tab:`` shade rather than the CSS one."""

LIGHTNESS_STEPS = (0.0, 0.18, -0.16, 0.32, -0.28, 0.09, -0.08, 0.25, -0.22)
"""HLS lightness offsets given in turn to objects that would otherwise share a colour."""

_MAX_WORDS = 3  # "light_sea_green"


@lru_cache(maxsize=1)
def _named_colors() -> dict[str, tuple[float, float, float]]:
    from .._optional import require

    mcolors = require("matplotlib.colors", extra="viz")

    named = {k: mcolors.to_rgb(v) for k, v in mcolors.CSS4_COLORS.items()}
    for word in TABLEAU_NAMES:
        named[word] = mcolors.to_rgb(f"tab:{word}")
    named["grey"] = named["gray"]
    return named


def _words(name: str) -> list[str]:
    """Lower-case words of an identifier: ``purple_box``, ``PurpleBox`` and ``purple-box2`` give purple, box."""
    return [w.lower() for w in re.findall(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])", name)]


def color_in_name(name: str) -> tuple[float, float, float] | None:
    """RGB in [0, 1] of a colour named by the words of ``name``, or None when it names none.

    Runs of adjacent words are tried longest first, so ``light_blue_cup`` is
    light blue, not blue.

    >>> color_in_name("purple_box") == color_in_name("PurpleBox") != None
    True
    >>> color_in_name("box_3") is None
    True
    """
    words = _words(name)
    named = _named_colors()
    for n in range(min(_MAX_WORDS, len(words)), 0, -1):
        for i in range(len(words) - n + 1):
            rgb = named.get("".join(words[i : i + n]))
            if rgb is not None:
                return rgb
    return None


def class_color(cls: str) -> tuple[float, float, float]:
    """RGB in [0, 1] of a movable object of class ``cls`` (its colour name, or the class palette)."""
    named = color_in_name(cls)
    return named if named is not None else PALETTE[zlib.crc32(cls.encode("utf-8")) % len(PALETTE)]


def node_color(node) -> tuple[float, float, float]:
    """RGB of an :class:`~cgplus.graph.ObjectNode` on its own.

    A colour named in its id or class; else grey for a fixture, or its class colour.
    """
    for name in (node.id, node.cls):
        named = color_in_name(name)
        if named is not None:
            return named
    if node.movable:
        return class_color(node.cls)
    return FIXTURES[zlib.crc32(node.cls.encode("utf-8")) % len(FIXTURES)]


def shade(rgb, offset: float) -> tuple[float, float, float]:
    """``rgb`` with its HLS lightness moved by ``offset`` (kept within [0.12, 0.9])."""
    h, light, s = colorsys.rgb_to_hls(*rgb)
    return tuple(round(c, 3) for c in colorsys.hls_to_rgb(h, min(max(light + offset, 0.12), 0.9), s))


def scene_colors(g) -> dict[str, tuple[float, float, float]]:
    """RGB of every object of the contact graph ``g``: :func:`node_color`, with same-coloured movables told apart.

    Movable objects with the same colour (two cups, two ``red_box``) get the
    lightness offsets :data:`LIGHTNESS_STEPS` in the order of their ids; the
    first keeps the plain colour.
    """
    out = {o: node_color(n) for o, n in g.nodes.items()}
    groups: dict[tuple, list[str]] = {}
    for o in sorted(g.nodes):
        if g.nodes[o].movable:
            groups.setdefault(out[o], []).append(o)
    for rgb, ids in groups.items():
        for k, o in enumerate(ids[1:], start=1):
            out[o] = shade(rgb, LIGHTNESS_STEPS[1 + (k - 1) % (len(LIGHTNESS_STEPS) - 1)])
    return out
