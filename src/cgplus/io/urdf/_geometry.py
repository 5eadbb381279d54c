"""A link's collision elements as convex pieces in the upright asset frame, each bad element a note."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...geometry import primitives as prim
from ...geometry import transforms as tf
from ...geometry.collision import aabb
from ...geometry.meshes import BIG_FILE_BYTES, THIN_THICKNESS, convex_parts, reduce_mesh_file
from ._read import link_path, origin, quiet, require


@dataclass
class Piece:
    """One convex primitive of a link: its document (no pose), its pose in the asset frame, its AABB there."""

    link: str
    doc: dict
    T: np.ndarray
    box: np.ndarray
    where: str
    points: np.ndarray | None = None  # a mesh part's vertices in its own frame (scaled)

    def surface_points(self, spacing: float = 0.01) -> np.ndarray:
        """Points on the piece's surface (asset frame), at most ``spacing`` apart on a face, and its corners.

        Interiors are grown against these rather than against AABBs: a
        convex part of a decomposed carcass is seldom axis-aligned.
        """
        import trimesh

        t = self.doc["type"]
        if self.points is not None:
            try:
                m = trimesh.Trimesh(self.points).convex_hull
            except Exception:  # qhull: a flat set; its corners only
                return tf.apply(self.T, self.points)
        elif t == "box":
            m = trimesh.creation.box(self.doc["size"])
        elif t == "cylinder":
            m = trimesh.creation.cylinder(self.doc["radius"], self.doc["height"], sections=32)
        else:
            m = trimesh.creation.icosphere(2, self.doc["radius"])
        # area-weighted samples, about three per spacing square, and the corners
        n = int(min(6000, max(16, 3.0 * m.area / spacing**2)))
        v = np.vstack([m.vertices, trimesh.sample.sample_surface(m, n, seed=0)[0]])
        return tf.apply(self.T, np.asarray(v, float))

    def box_like(self) -> bool:
        """Whether the piece fills its AABB (an axis-aligned board): then the AABB is the obstacle itself."""
        if not hasattr(self, "_box_like"):
            self._box_like = self._fills_box()
        return self._box_like

    def _fills_box(self) -> bool:
        if self.points is None:
            t = self.doc["type"]
            return t == "box" and np.allclose(np.abs(self.T[:3, :3]), np.round(np.abs(self.T[:3, :3])), atol=1e-6)
        from scipy.spatial import ConvexHull

        try:
            vol = ConvexHull(tf.apply(self.T, self.points)).volume
        except Exception:  # qhull: flat
            return False
        return bool(vol >= 0.92 * float(np.prod(np.ptp(self.box, axis=0))))

    def hull_equations(self) -> np.ndarray | None:
        """The piece's hull as half-spaces ``(k, 4)`` in the asset frame (``n . x + d <= 0`` inside), or None."""
        from scipy.spatial import ConvexHull

        if self.points is not None:
            pts = tf.apply(self.T, self.points)
        else:
            pts = self.surface_points(spacing=1.0)
        try:
            return ConvexHull(pts).equations
        except Exception:  # qhull: flat
            return None

    def moved(self, A: np.ndarray) -> Piece:
        """The piece after the rigid motion ``A`` of the asset frame (its box recomputed)."""
        T = A @ self.T
        return Piece(self.link, self.doc, T, _box(self.doc, T, self.points), self.where, self.points)


class _Skip(Exception):
    pass


def _box(doc: dict, T: np.ndarray, points: np.ndarray | None) -> np.ndarray:
    if points is not None:
        v = tf.apply(T, points)
        return np.vstack([v.min(axis=0), v.max(axis=0)])
    t = doc["type"]
    p = (
        prim.box(doc["size"])
        if t == "box"
        else prim.cylinder(doc["radius"], doc["height"])
        if t == "cylinder"
        else prim.sphere(doc["radius"])
    )
    return aabb(p, T)


def resolve(name: str, urdf_dir: Path) -> Path | None:
    """A mesh file name as URDFs write it: relative, ``file://`` or ``package://PKG/...``.

    ``package://`` is looked up as PyBullet does, from the URDF's folder and
    its parents, with and without the package's own name.
    """
    yourdfpy = require()
    with quiet("yourdfpy"):
        first = Path(yourdfpy.filename_handler_magic(name, dir=str(urdf_dir)))
    if first.is_absolute() and first.is_file():
        return first.resolve()
    rest = re.sub(r"^(package|file)://", "", name)
    tails = [Path(rest)]
    if name.startswith("package://") and "/" in rest:
        tails.append(Path(rest.split("/", 1)[1]))
    for d in [urdf_dir, *list(urdf_dir.parents)[:3]]:
        for t in tails:
            if (d / t).is_file():
                return (d / t).resolve()
    return None


def _positive(values, where: str) -> None:
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise _Skip(f"{where}: must be finite and greater than zero, got {list(values)}")


def _primitive(g, where: str) -> dict:
    if g.box is not None:
        size = [float(v) for v in g.box.size]
        _positive(size, where + "/geometry/box/@size")
        return {"type": "box", "size": size}
    if g.cylinder is not None:
        r, h = float(g.cylinder.radius), float(g.cylinder.length)
        _positive([r, h], where + "/geometry/cylinder")
        return {"type": "cylinder", "radius": r, "height": h}
    if g.sphere is not None:
        r = float(g.sphere.radius)
        _positive([r], where + "/geometry/sphere/@radius")
        return {"type": "sphere", "radius": r}
    raise _Skip(f"{where}/geometry: collision geometry of an unsupported kind")


def _mesh(
    g, where: str, urdf_dir: Path, out_dir: Path | None, notes: list[str], decompose: bool
) -> list[tuple[dict, np.ndarray]]:
    """A mesh element as convex parts ``(document, vertices)``: the file itself when it is one convex piece."""
    name = g.mesh.filename
    file = resolve(name, urdf_dir)
    if file is None:
        raise _Skip(f"{where}/geometry/mesh/@filename: mesh file not found: {name}")
    scale = np.ones(3)
    if g.mesh.scale is not None:
        scale = np.broadcast_to(np.asarray(g.mesh.scale, float), (3,)).copy()
        _positive(list(scale), where + "/geometry/mesh/@scale")
    try:
        big = file.stat().st_size > BIG_FILE_BYTES
        if big:  # a scan: its reduced hull (geometry.meshes) is cheaper than splitting it
            hull = reduce_mesh_file(file, _Skip).hull_vertices
            return [(_mesh_doc(file, out_dir, scale), hull * scale)]
        parts = convex_parts(file, scale, fail=_Skip, decompose=decompose)
    except _Skip as exc:
        raise _Skip(f"{where}/geometry/mesh: {file.name}: {exc}") from None
    except OSError as exc:
        raise _Skip(f"{where}/geometry/mesh: cannot read {file}: {exc}") from None
    what = []
    if parts.thickened:
        what.append(f"{parts.thickened} flat piece(s) thickened to {THIN_THICKNESS * 1000:g} mm")
    if parts.dropped:
        what.append(f"{parts.dropped} degenerate piece(s) (lines, points) dropped")
    if what:
        notes.append(f"{where}: {file.name}: " + ", ".join(what))
    if len(parts.paths) == 1 and not parts.thickened and not parts.dropped and not parts.decomposed:
        v = parts.vertices[0] / scale  # the file is one convex piece: keep it, with its scale
        return [(_mesh_doc(file, out_dir, scale), v * scale)]
    paths = parts.paths if out_dir is None else _beside(parts.paths, out_dir)
    return [(_mesh_doc(p, out_dir, None), v) for p, v in zip(paths, parts.vertices)]


def _beside(paths: tuple[Path, ...], out_dir: Path) -> list[Path]:
    """The parts copied from the cache into ``out_dir/parts/`` (same folder names: content hashes), so that the
    scene written there reads without the cache, moved with its folder."""
    import shutil

    copies = []
    for p in paths:
        p = p.resolve()
        q = out_dir / "parts" / p.parent.name / p.name
        if not q.exists() or q.stat().st_size != p.stat().st_size:
            q.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(p, q)
        copies.append(q)
    return copies


def _mesh_doc(file: Path, out_dir: Path | None, scale) -> dict:
    file = file.resolve()
    path = (
        file.as_posix() if out_dir is None or not file.is_relative_to(out_dir) else file.relative_to(out_dir).as_posix()
    )
    d: dict[str, Any] = {"type": "mesh", "path": path}
    if scale is not None and not np.allclose(scale, 1.0):
        d["scale"] = float(scale[0]) if np.allclose(scale, scale[0]) else [float(v) for v in scale]
    return d


def link_pieces(
    link, T_link: np.ndarray, urdf_dir: Path, out_dir: Path | None, notes: list[str], decompose: bool = False
) -> list[Piece]:
    """The convex pieces of ``link`` at pose ``T_link`` (asset frame); its visuals when it has no collision.

    With ``decompose``, concave mesh pieces are decomposed into convex parts.
    The result is kept for the next import of the same link (an import that
    freezes a joint and goes again reads the same files).
    """
    key = (urdf_dir, out_dir, link.name, np.asarray(T_link, float).round(12).tobytes(), decompose, _signature(link))
    hit = _PIECES.get(key)
    if hit is not None:
        notes.extend(hit[1])
        return list(hit[0])
    mine: list[str] = []
    out = _link_pieces(link, T_link, urdf_dir, out_dir, mine, decompose)
    if len(_PIECES) > 4096:
        _PIECES.clear()
    _PIECES[key] = (out, mine)
    notes.extend(mine)
    return list(out)


_PIECES: dict = {}


def _signature(link) -> str:
    """What a link's pieces depend on besides its pose: its elements' geometry and origins."""
    parts = []
    for c in list(link.collisions) + list(link.visuals):
        g = c.geometry
        if g is None:
            what = None
        elif g.mesh is not None:
            what = (g.mesh.filename, None if g.mesh.scale is None else np.ravel(g.mesh.scale).tolist())
        elif g.box is not None:
            what = list(g.box.size)
        elif g.cylinder is not None:
            what = (g.cylinder.radius, g.cylinder.length)
        else:
            what = None if g.sphere is None else g.sphere.radius
        pose = None if c.origin is None else np.asarray(c.origin).round(12).tolist()
        parts.append(repr((what, pose)))
    return "|".join(parts)


def _link_pieces(
    link, T_link: np.ndarray, urdf_dir: Path, out_dir: Path | None, notes: list[str], decompose: bool
) -> list[Piece]:
    elements, kind = link.collisions, "collision"
    if not elements and link.visuals:
        elements, kind = link.visuals, "visual"
        notes.append(f"{link_path(link.name)}: no <collision>: its <visual> geometry collides")
    out: list[Piece] = []
    for k, c in enumerate(elements):
        where = f"{link_path(link.name)}/{kind}[{k}]"
        g = c.geometry
        T = T_link @ origin(c.origin)
        try:
            if g is None:
                raise _Skip(f"{where}: no <geometry>")
            if g.mesh is not None:
                for d, v in _mesh(g, where, urdf_dir, out_dir, notes, decompose):
                    out.append(Piece(link.name, d, T, _box(d, T, v), where, v))
            else:
                d = _primitive(g, where)
                out.append(Piece(link.name, d, T, _box(d, T, None), where))
        except _Skip as exc:
            notes.append(f"{exc}; skipped")
    return out
