"""Large mesh files reduced to what collision needs: a small convex hull, computed once per file content.

A mesh collides as its convex hull (formats.md), so a scanned object of a
million triangles needs only its hull for every rule; reading, merging and
hulling the whole file costs a minute and gigabytes (issue 13). For a file
above :data:`BIG_FILE_BYTES` the hull is computed once, reduced to at most
:data:`HULL_POINTS` vertices (the hull's support points along evenly spread
directions: an inner approximation whose gap shrinks with the angular spacing,
under 0.1 % of the object's size at 2,000 directions), and stored with the
mesh's volume and centroid in a cache keyed by the file's content hash:
``$CGPLUS_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/cgplus`` or
``~/.cache/cgplus``. Every later load reads a few kilobytes.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

BIG_FILE_BYTES = 2 * 1024 * 1024
"""Mesh files larger than this are reduced to their hull (smaller ones are read whole, as before)."""
HULL_POINTS = 2000
"""Directions whose support points make the reduced hull (so at most this many vertices)."""
CACHE_VERSION = 1


@dataclass(frozen=True)
class ReducedMesh:
    """A mesh file reduced to ``hull_vertices`` ``(k, 3)``, with the mesh's own ``volume`` (m3) and ``centroid`` (3,)."""

    hull_vertices: np.ndarray
    volume: float
    centroid: np.ndarray
    key: str


def cache_dir() -> Path:
    """Where reduced meshes are kept (see the module docstring)."""
    env = os.environ.get("CGPLUS_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME")
    return (Path(base) if base else Path.home() / ".cache") / "cgplus"


def _directions(k: int) -> np.ndarray:
    """``k`` unit vectors spread evenly over the sphere (Fibonacci lattice)."""
    i = np.arange(k) + 0.5
    phi = np.arccos(1.0 - 2.0 * i / k)
    theta = np.pi * (1.0 + 5.0**0.5) * i
    return np.column_stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)])


def support_points(points: np.ndarray, k: int | None = None) -> np.ndarray:
    """The distinct points of ``points`` ``(n, 3)`` that are extreme along ``k`` spread directions (default
    :data:`HULL_POINTS`)."""
    k = HULL_POINTS if k is None else k
    D = _directions(k)
    best = np.full(k, -np.inf)
    arg = np.zeros(k, dtype=np.intp)
    step = max(1, (1 << 22) // k)  # bounded memory: about 32 MB per block
    rows = np.arange(k)
    for s in range(0, len(points), step):
        P = D @ points[s : s + step].T  # (k, block): each direction's scores contiguous for argmax
        a = P.argmax(axis=1)
        val = P[rows, a]
        up = val > best
        best[up] = val[up]
        arg[up] = a[up] + s
    return points[np.unique(arg)]


def reduce_mesh_file(path: Path, fail) -> ReducedMesh:
    """The reduced mesh of file ``path``, from the cache or computed and stored there.

    ``fail(message)`` builds the exception for a file that is not a solid mesh.
    """
    data = path.read_bytes()
    import hashlib  # only a scene with meshes pays for it

    key = hashlib.blake2b(data, digest_size=20).hexdigest()
    where = cache_dir() / f"hull-v{CACHE_VERSION}-{key}.npz"
    try:
        with np.load(where) as z:
            return ReducedMesh(np.asarray(z["hull"], float), float(z["volume"]), np.asarray(z["centroid"], float), key)
    except (OSError, KeyError, ValueError):
        pass  # not cached yet (or unreadable): compute it
    import trimesh

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many kinds for a corrupt file
        raise fail(f"cannot read mesh file: {' '.join(str(exc).split()) or type(exc).__name__}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise fail("mesh file holds no triangles (empty or corrupt)")
    # no hull of the whole mesh: the support points along spread directions are hull vertices already
    pts = support_points(np.asarray(mesh.vertices, float))
    try:
        reduced = trimesh.Trimesh(pts).convex_hull
    except Exception:  # qhull refuses flat or degenerate point sets
        raise fail("mesh has no volume (flat or degenerate)") from None
    if not reduced.volume > 0.0:
        raise fail("mesh has no volume (flat or degenerate)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        volume, centroid = float(mesh.volume), np.asarray(mesh.center_mass, float)
    # a closed, outward mesh has a positive volume within its hull's (the reduced hull is a little smaller)
    if not (np.isfinite(volume) and 0.0 < volume <= 1.02 * reduced.volume) or not np.all(np.isfinite(centroid)):
        volume, centroid = float(reduced.volume), np.asarray(reduced.center_mass, float)
    out = ReducedMesh(np.asarray(reduced.vertices, float), volume, centroid, key)
    try:
        where.parent.mkdir(parents=True, exist_ok=True)
        tmp = where.with_name(f".{where.name}.{os.getpid()}.tmp.npz")
        np.savez(tmp, hull=out.hull_vertices, volume=out.volume, centroid=out.centroid)
        os.replace(tmp, where)
    except OSError:
        pass  # a read-only cache only costs the next run the same time again
    return out
