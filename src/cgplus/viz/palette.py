"""Colours shared by the scene renders and the graph drawings.

An object's colour depends only on its class (a stable CRC of the name, not
Python's salted ``hash``), so the same class looks the same in every picture
and across runs; fixtures are greys.
"""

from __future__ import annotations

import zlib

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


def class_color(cls: str) -> tuple[float, float, float]:
    """RGB in [0, 1] of a movable object of class ``cls``."""
    return PALETTE[zlib.crc32(cls.encode("utf-8")) % len(PALETTE)]


def node_color(node) -> tuple[float, float, float]:
    """RGB of an :class:`~cgplus.graph.ObjectNode`: grey for fixtures, else by class."""
    if node.movable:
        return class_color(node.cls)
    return FIXTURES[zlib.crc32(node.cls.encode("utf-8")) % len(FIXTURES)]
