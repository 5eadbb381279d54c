"""What pose synthesis could not do, remembered for structure synthesis (paper III-A <- III-B).

When Algorithm 1 finds no poses for the children of one surface, that set of
children on that surface (with the resting faces they and the surface's owner
take) is a *nogood*: every structure that puts the same children, or more, on
the same surface fails the same way. The fitness penalises such structures;
:attr:`Nogoods.version` changes on every addition, so whatever caches scores
keys them by it instead of being cleared by hand.
"""

from __future__ import annotations

from collections.abc import Iterable

Where = tuple[str, str, int | None]  # (parent, surface, the parent's resting face or None for a fixture)
What = frozenset  # of (child, face)


def slot_key(genome: dict, p: str, s: str, kids: Iterable[str]) -> tuple[Where, What]:
    """What pose synthesis of one surface depends on: (the surface and its owner's face, the children's faces)."""
    pface = genome[p][2] if p in genome else None
    return (p, s, pface), frozenset((k, genome[k][2]) for k in kids)


class Nogoods:
    """Per surface, the sets of children that pose synthesis could not place there."""

    def __init__(self) -> None:
        self._sets: dict[Where, list[What]] = {}
        self._structures: dict[tuple, list[frozenset]] = {}  # by one of their edges
        self.version = 0

    def __len__(self) -> int:
        return sum(len(v) for v in self._sets.values())

    def __bool__(self) -> bool:
        return bool(self._sets or self._structures)

    def exclude(self, edges: Iterable[tuple[str, str, str]]) -> None:
        """Rule out every structure that holds all ``edges`` ``(child, parent, surface)`` (the task planner's nogood).

        An empty set rules out nothing (it would rule out everything, which only a proof may do).
        """
        edges = frozenset(edges)
        if edges:
            self._structures.setdefault(min(edges), []).append(edges)
            self.version += 1

    def excluded(self, genome: dict) -> int:
        """How many excluded structures ``genome`` ``{child: (parent, surface, face)}`` holds every edge of."""
        n = 0
        for (o, p, s), sets in self._structures.items():
            g = genome.get(o)
            if g is None or g[0] != p or g[1] != s:
                continue
            n += sum(all(genome.get(c, (None, None))[:2] == (q, t) for c, q, t in e) for e in sets)
        return n

    def add(self, genome: dict, parent: str, surface: str, kids: Iterable[str]) -> None:
        """Remember that ``kids`` (with their faces in ``genome``) found no poses on ``parent:surface``."""
        where, what = slot_key(genome, parent, surface, kids)
        self._sets.setdefault(where, []).append(what)
        self.version += 1

    def count(self, genome: dict, groups: dict[tuple[str, str], list[str]]) -> int:
        """How many surfaces of ``genome`` (children grouped by ``(parent, surface)``) hold a known nogood.

        A superset of children that could not be placed cannot be placed either.
        """
        n = self.excluded(genome) if self._structures else 0
        if not self._sets:
            return n
        for (p, s), kids in groups.items():
            where, have = slot_key(genome, p, s, kids)
            n += any(ng <= have for ng in self._sets.get(where, ()))
        return n
