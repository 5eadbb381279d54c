"""Large mesh files reduced to what collision needs: a small convex hull, computed once per file content.

A mesh collides as its convex hull (formats.md), so a scanned object of a
million triangles needs only its hull for every rule; reading, merging and
hulling the whole file costs a minute and gigabytes. For a file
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


# -- convex parts -----------------------------------------------------------
#
# A mesh collides as its convex hull, so a concave carcass (a cabinet's walls
# in one file) must become several convex meshes before it can hold anything.
# :func:`convex_parts` splits a file into its connected pieces; a flat piece
# (a glass pane, a shelf of two triangles) is thickened to THIN_THICKNESS, a
# degenerate one (a line, a point) dropped; a piece whose hull strays from its
# surface by more than CONCAVE_GAP is decomposed with CoACD. Files that are
# already convex decompositions (``*_vhacd``, ``*_convex``, ``*.convex.*``,
# ``*_coacd``) are only split. The parts are written once per file content
# (and scale) as OBJ files in the cache, ``parts-v<N>-<hash>/<k>.obj``.

PARTS_VERSION = 6
THIN_THICKNESS = 0.0016
"""A flat piece becomes a slab this thick (m), centred on its plane: within R6's 1 mm on either side."""
CONCAVE_GAP = 0.015
"""A piece whose hull lies farther than this (m) from its surface, and farther than :data:`CONCAVE_SHARE` of
its size, is decomposed (a carcass, a drawer, a microwave's shell; only carcasses and their doors and drawers are)."""
CONCAVE_SHARE = 0.06
MAX_PIECES = 64
"""Pieces kept from one file (the largest): a file of thousands of loose triangles is hulled whole."""
ERODE = 0.008
"""CoACD's parts are moved in by this much (m) face by face: their hulls overshoot the mesh by a few mm, which
R6 would count as penetration between a carcass and the drawer in it. At most a third of a part's width."""
SHIPPED_CONVEX = ("_vhacd", "_convex", ".convex", "_coacd", "-convex", "_cvx")


@dataclass(frozen=True)
class ConvexParts:
    """What :func:`convex_parts` made of one mesh file: part files and what was done to get them."""

    paths: tuple[Path, ...]
    vertices: tuple[np.ndarray, ...]
    thickened: int = 0
    dropped: int = 0
    decomposed: int = 0
    shipped: bool = False


def is_shipped_convex(path: Path) -> bool:
    """Whether a file's name says it holds convex parts already (an asset's own decomposition)."""
    name = path.name.lower()
    return any(tag in name for tag in SHIPPED_CONVEX)


def _pieces(mesh, split: bool):
    """The connected pieces of ``mesh`` (or the mesh itself), largest first, at most :data:`MAX_PIECES`."""
    if not split:
        return [mesh]
    try:
        pieces = mesh.split(only_watertight=False)
    except Exception:  # networkx / scipy refuse some inputs: keep the mesh whole
        pieces = [mesh]
    if len(pieces) == 0:
        return [mesh]
    if len(pieces) > MAX_PIECES:  # a soup of loose triangles: not parts, one body
        return [mesh]
    return sorted(pieces, key=lambda m: -float(np.prod(np.ptp(m.vertices, axis=0) + 1e-9)))


def _flat_slab(points: np.ndarray) -> np.ndarray | None:
    """The vertices of a slab :data:`THIN_THICKNESS` thick around flat ``points`` (the points moved half of it
    either way along their plane's normal), or None if they are not a surface (a line, a point)."""
    c = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - c, full_matrices=False)
    if len(s) < 3 or s[1] < 1e-6:  # a line or a point
        return None
    local = (points - c) @ vt.T
    if np.ptp(local[:, 0]) < 1e-3 or np.ptp(local[:, 1]) < 1e-3:
        return None
    n = vt[2]
    half = max(THIN_THICKNESS, float(np.ptp(local[:, 2]))) / 2.0
    mid = c + n * float(local[:, 2].min() + local[:, 2].max()) / 2.0
    flat = points - np.outer((points - mid) @ n, n)  # onto the mid plane
    return np.vstack([flat + half * n, flat - half * n])


def _concave(piece, hull) -> bool:
    """Whether ``piece``'s hull strays from its surface by more than the gap (sampled on the hull)."""
    import trimesh
    from scipy.spatial import cKDTree

    size = float(np.min(np.ptp(hull.vertices, axis=0)))
    gap = max(CONCAVE_GAP, CONCAVE_SHARE * float(np.max(np.ptp(hull.vertices, axis=0))))
    if piece.is_watertight and piece.volume > 0 and hull.volume > 0 and piece.volume / hull.volume > 0.9:
        return False
    if size < gap:  # thinner than the gap everywhere: the hull cannot stray by more
        return False
    rng = np.random.default_rng(0)
    on_mesh = trimesh.sample.sample_surface(piece, 4000, seed=rng)[0] if len(piece.faces) else piece.vertices
    on_mesh = np.vstack([on_mesh, piece.vertices])
    on_hull = trimesh.sample.sample_surface(hull, 600, seed=rng)[0]
    d, _ = cKDTree(on_mesh).query(on_hull)
    return bool(np.quantile(d, 0.98) > gap)


DECOMPOSE_SECONDS = 90.0
"""CoACD gets this long for one piece (a non-manifold soup can take it many minutes); then the hull stays."""


def _decompose(piece, seed: int = 0, seconds: float = DECOMPOSE_SECONDS) -> list[np.ndarray]:
    """CoACD's convex parts of ``piece`` (vertex arrays), in a child process given ``seconds``; [] when CoACD
    is missing, fails or runs out of time."""
    import multiprocessing as mp

    try:
        ctx = mp.get_context("fork")
    except ValueError:  # no fork (Windows, macOS' default): in this process, without a limit
        return _coacd(piece, seed)
    recv, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_coacd_child, args=(piece.vertices, piece.faces, seed, send), daemon=True)
    child.start()
    send.close()
    out: list[np.ndarray] = []
    if recv.poll(seconds):
        try:
            out = recv.recv()
        except (EOFError, OSError):
            out = []
    if child.is_alive():
        child.kill()
    child.join()
    return out


def _coacd_child(vertices, faces, seed, conn) -> None:
    import trimesh

    try:
        conn.send(_coacd(trimesh.Trimesh(vertices, faces, process=False), seed))
    finally:
        conn.close()


def _coacd(piece, seed: int = 0) -> list[np.ndarray]:
    try:
        import coacd
    except ImportError:
        return []
    try:
        coacd.set_log_level("error")
        m = coacd.Mesh(np.asarray(piece.vertices, float), np.asarray(piece.faces, np.int32))
        out = coacd.run_coacd(
            m,
            threshold=0.03,
            max_convex_hull=32,
            preprocess_mode="auto",
            mcts_iterations=100,
            mcts_max_depth=3,
            seed=seed,
        )
    except Exception:  # CoACD raises RuntimeError on meshes it cannot repair
        return []
    return [_erode(np.asarray(v, float)) for v, _f in out if len(v) >= 4]


def _erode(points: np.ndarray, depth: float = ERODE) -> np.ndarray:
    """The vertices of the hull of ``points`` with every face moved in by ``depth`` (less for a thin part)."""
    from scipy.spatial import ConvexHull, HalfspaceIntersection

    try:
        hull = ConvexHull(points)
        eq = hull.equations.copy()  # n . x + d <= 0 inside
        centre = points[hull.vertices].mean(axis=0)
        width = float(np.min(-(eq[:, :3] @ centre + eq[:, 3])))  # the centre's distance to the nearest face
        d = min(depth, width / 3.0)
        if d <= 0:
            return points
        eq[:, 3] += d
        return np.asarray(HalfspaceIntersection(eq, centre).intersections, float)
    except Exception:  # qhull: degenerate; keep the part as it is
        return points


def convex_parts(path: Path, scale=1.0, fail=ValueError, decompose: bool = True) -> ConvexParts:
    """The convex parts of mesh file ``path`` at ``scale`` (a number or 3), as OBJ files in the cache.

    Without ``decompose`` a concave piece is kept whole (it collides as its hull).

    ``fail(message)`` builds the exception for a file that cannot be read or
    holds nothing with a surface.
    """
    import hashlib

    data = path.read_bytes()
    s = np.broadcast_to(np.asarray(scale, float), (3,))
    shipped = is_shipped_convex(path)
    h = hashlib.blake2b(data, digest_size=20)
    h.update(np.asarray(s, float).tobytes() + bytes([shipped, decompose]))
    where = cache_dir() / f"parts-v{PARTS_VERSION}-{h.hexdigest()}"
    done = where / "parts.json"
    try:
        import json

        info = json.loads(done.read_text())
        paths = tuple(where / f"{k}.obj" for k in range(info["n"]))
        with np.load(where / "vertices.npz") as z:
            verts = tuple(np.asarray(z[f"v{k}"], float) for k in range(info["n"]))
        return ConvexParts(paths, verts, info["thickened"], info["dropped"], info["decomposed"], shipped)
    except (OSError, ValueError, KeyError):
        pass
    import trimesh

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(str(path), process=False)
        if isinstance(loaded, trimesh.Scene):
            geoms = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)] if loaded.geometry else []
            mesh = trimesh.util.concatenate(geoms) if geoms else None
        else:
            geoms, mesh = [loaded], loaded
    except Exception as exc:  # trimesh raises many kinds for a corrupt file
        raise fail(f"cannot read mesh file: {' '.join(str(exc).split()) or type(exc).__name__}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.vertices) == 0:
        raise fail("mesh file holds no triangles (empty or corrupt)")
    v = np.asarray(mesh.vertices, float)
    if not np.all(np.isfinite(v)):
        raise fail("mesh file holds vertices that are not numbers")
    if shipped:  # an asset's own decomposition: each object of the file, or each connected piece of it
        pieces = [trimesh.Trimesh(np.asarray(g.vertices, float) * s, np.asarray(g.faces), process=False) for g in geoms]
        if len(pieces) == 1:
            pieces = _pieces(pieces[0], split=True)
    else:
        pieces = _pieces(trimesh.Trimesh(v * s, np.asarray(mesh.faces), process=True), split=True)
    parts: list[np.ndarray] = []
    thickened = dropped = decomposed = 0
    for piece in pieces:
        pts = np.asarray(piece.vertices, float)
        if len(pts) < 3:
            dropped += 1
            continue
        try:
            hull = trimesh.Trimesh(pts).convex_hull
            solid = hull.volume > 1e-12 and float(np.min(_extents(pts))) > THIN_THICKNESS / 2
        except Exception:  # qhull refuses flat point sets
            solid = False
        if not solid:
            slab = _flat_slab(pts)
            if slab is None:
                dropped += 1
            else:
                parts.append(slab)
                thickened += 1
            continue
        if decompose and not shipped and _concave(piece, hull):
            sub = _decompose(piece)
            if sub:
                parts.extend(sub)
                decomposed += 1
                continue
        parts.append(np.asarray(hull.vertices, float))
    if not parts:
        raise fail("mesh has no surface (every piece is a line or a point)")
    try:
        import json

        where.mkdir(parents=True, exist_ok=True)
        paths, verts = [], []
        for k, p in enumerate(parts):
            out = where / f"{k}.obj"
            h = trimesh.Trimesh(p).convex_hull
            h.export(str(out))
            paths.append(out)
            verts.append(np.asarray(h.vertices, float))
        np.savez(where / "vertices.npz", **{f"v{k}": v for k, v in enumerate(verts)})
        done.write_text(
            json.dumps({"n": len(parts), "thickened": thickened, "dropped": dropped, "decomposed": decomposed})
        )
    except OSError as exc:
        raise fail(f"cannot write the convex parts to the cache {where}: {exc}") from None
    return ConvexParts(tuple(paths), tuple(verts), thickened, dropped, decomposed, shipped)


def _extents(points: np.ndarray) -> np.ndarray:
    """Extents of ``points`` along their principal axes (the thickness of a slab is the last)."""
    c = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    local = c @ vt.T
    return np.ptp(local, axis=0)
