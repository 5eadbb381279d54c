"""Large meshes reduced to a small hull, computed once per file content and read from the cache after."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from cgplus.geometry import meshes
from cgplus.io import load_scene
from cgplus.io import scene as scene_io


def test_support_points_of_a_cube_are_its_corners():
    c = trimesh.creation.box(extents=[1, 2, 3])
    inner = np.random.default_rng(0).uniform(-0.4, 0.4, (500, 3))
    pts = meshes.support_points(np.vstack([inner, c.vertices]), k=200)
    assert {tuple(p) for p in np.round(pts, 9)} == {tuple(p) for p in np.round(c.vertices, 9)}


def test_reduced_hull_is_close_to_the_true_one():
    ball = trimesh.creation.icosphere(subdivisions=4, radius=0.1)
    pts = meshes.support_points(np.asarray(ball.vertices), k=500)
    assert len(pts) <= 500
    r = np.linalg.norm(pts, axis=1)
    assert np.allclose(r, 0.1)  # hull vertices, nothing invented
    assert trimesh.Trimesh(pts).convex_hull.volume > 0.98 * ball.convex_hull.volume  # 500 directions: ~1 % inside


def _scene(path: str, scale=None) -> dict:
    g = {"type": "mesh", "path": path}
    if scale is not None:
        g["scale"] = scale
    return {
        "format": "cgplus-scene/1",
        "objects": [
            {"id": "ball", "pose": {"xyz": [0, 0, 1.0]}, "geometry": [g], "parent": "scene", "surface": "ground"}
        ],
    }


def test_a_big_mesh_is_reduced_once_and_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("CGPLUS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(scene_io, "BIG_FILE_BYTES", 1000)
    monkeypatch.setattr(meshes, "HULL_POINTS", 300)
    ball = trimesh.creation.icosphere(subdivisions=4, radius=0.1)
    ball.export(tmp_path / "ball.stl")
    doc = _scene("ball.stl", scale=2.0)
    (tmp_path / "s.json").write_text(json.dumps(doc))
    g = load_scene(tmp_path / "s.json")
    p = g.nodes["ball"].primitives[0]
    assert len(p.mesh.vertices) <= 300
    assert p.volume == pytest.approx(8 * ball.volume, rel=1e-6)  # the mesh's own volume, scaled
    np.testing.assert_allclose(p.mesh.extents, 2 * ball.extents, rtol=1e-2)  # 300 directions
    assert len(list((tmp_path / "cache").glob("hull-*.npz"))) == 1

    def no_load(*a, **kw):
        raise AssertionError("the cached hull should have been used")

    monkeypatch.setattr(trimesh, "load", no_load)
    again = load_scene(tmp_path / "s.json").nodes["ball"].primitives[0]
    np.testing.assert_allclose(again.mesh.vertices, p.mesh.vertices)
    assert again.volume == p.volume
