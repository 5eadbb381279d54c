"""The "auto" supporting surfaces of formats.md: names, areas, frames on the faces."""

from __future__ import annotations

import numpy as np
import pytest
from graph_scenes import REAL_MESHES, real_mesh
from scipy.spatial.transform import Rotation

from cgplus.geometry import primitives as P
from cgplus.geometry import transforms as tf
from cgplus.graph.surfaces import GROUND, auto_surfaces, contain_surface, support_surface
from cgplus.tolerances import TOL


def _on_its_face(prim: P.Primitive, s) -> None:
    """The frame's +z is an outward normal and its origin lies on the support plane along it."""
    n_obj = s.frame[:3, 2]
    R, t = prim.frame[:3, :3], prim.frame[:3, 3]
    n = R.T @ n_obj
    plane = float(prim.support(n[None])[0] + t @ n_obj)
    assert float(s.frame[:3, 3] @ n_obj) == pytest.approx(plane, abs=1e-9)


def test_box_six_faces():
    size = [0.1, 0.2, 0.3]
    prim = P.box(size)
    surfs = auto_surfaces((prim,))
    assert [s.name for s in surfs] == ["0:+x", "0:-x", "0:+y", "0:-y", "0:+z", "0:-z"]
    np.testing.assert_allclose([s.region.area for s in surfs], [0.06, 0.06, 0.03, 0.03, 0.02, 0.02])
    for s, n in zip(surfs, [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]):
        np.testing.assert_allclose(s.frame[:3, 2], n, atol=1e-12)
        _on_its_face(prim, s)
        assert s.type == "support" and not s.is_contain


def test_primitive_index_and_frame():
    R = Rotation.from_euler("z", 30, degrees=True).as_matrix()
    prims = (P.sphere(0.1), P.box([0.2, 0.2, 0.2], tf.make(R, [1, 2, 3])), P.cylinder(0.1, 0.1))
    surfs = auto_surfaces(prims)
    assert [s.name for s in surfs] == [f"1:{a}" for a in ("+x", "-x", "+y", "-y", "+z", "-z")] + ["2:+z", "2:-z"]
    top = surfs[4]
    np.testing.assert_allclose(top.frame[:3, 3], [1, 2, 3.1], atol=1e-12)
    for s in surfs[:6]:
        _on_its_face(prims[1], s)
    # the +x face normal turns with the box
    np.testing.assert_allclose(surfs[0].frame[:3, 2], R[:, 0], atol=1e-12)


@pytest.mark.parametrize("r, h", [(0.05, 0.2), (0.2, 0.02)])
def test_cylinder_caps(r, h):
    prim = P.cylinder(r, h)
    surfs = auto_surfaces((prim,))
    assert [s.name for s in surfs] == ["0:+z", "0:-z"]
    for s in surfs:
        assert s.region.area == pytest.approx(np.pi * r * r, rel=2e-3)
        _on_its_face(prim, s)


@pytest.mark.parametrize("prim", [P.sphere(0.1), P.cone(0.1, 0.2)])
def test_spheres_and_cones_support_nothing(prim):
    assert auto_surfaces((prim,)) == []


@pytest.mark.parametrize("name, scale", REAL_MESHES)
def test_real_mesh_facets_sorted_by_area(name, scale):
    prim = real_mesh(name, scale)
    surfs = auto_surfaces((prim, P.box([0.1, 0.1, 0.1])))
    mesh_s = [s for s in surfs if s.name.startswith("0:")]
    assert [s.name for s in mesh_s] == [f"0:f{i}" for i in range(len(mesh_s))]
    assert [s.name for s in surfs[len(mesh_s) :]][0] == "1:+x"
    areas = np.array([s.region.area for s in mesh_s])
    assert np.all(areas > TOL.face_area * 0.999)
    assert np.all(np.diff(areas) <= 1e-9 + 1e-6 * areas[:-1])
    m = prim.mesh
    for s in mesh_s[:10]:
        n = s.frame[:3, 2]
        # the frame stands on faces of the mesh with that normal, in their plane
        same = np.flatnonzero(np.asarray(m.face_normals) @ n > 1 - 1e-4)
        assert len(same) > 0
        d = (np.asarray(m.vertices)[m.faces[same]] - s.frame[:3, 3]) @ n
        assert np.min(np.abs(d).max(axis=1)) < 2e-4  # trimesh facets are coplanar to its tolerance


def test_user_surfaces_and_ground():
    s = support_surface("top", 0.375, [[-0.6, -0.4], [0.6, -0.4], [0.6, 0.4], [-0.6, 0.4]])
    assert s.region.area == pytest.approx(0.96) and s.frame[2, 3] == 0.375
    c = contain_surface("inside", [-0.1, -0.2, 0.05], [0.1, 0.2, 0.3])
    assert c.is_contain and c.frame[2, 3] == 0.05 and c.region.area == pytest.approx(0.08)
    np.testing.assert_allclose(c.box, [[-0.1, -0.2, 0.05], [0.1, 0.2, 0.3]])
    assert GROUND.region.unbounded and GROUND.name == "ground"
