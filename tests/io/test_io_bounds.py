"""Every number in a physical range, reported with its field; mesh paths that cannot be opened.

A radius of 1e308 or a position of 1e300 used to overflow deep in the
geometry (or be judged valid); a size of 1e-300 to underflow with numpy
warnings. Each is now one ``InputError`` naming the field.
"""

from __future__ import annotations

import copy
import json
import os
import warnings

import pytest
import trimesh
from io_docs import SCENE

from cgplus.errors import InputError
from cgplus.io import load_scene
from cgplus.io.models import MAX_COORDINATE, MAX_LENGTH, MAX_MASS, MIN_LENGTH, MIN_MASS
from cgplus.rules import check_scene

O = "$.objects"
CUP = 2  # a cylinder on the table
FIELDS = [  # (keys into the scene document, JSON path)
    (("objects", CUP, "geometry", 0, "radius"), f"{O}[{CUP}].geometry[0].radius"),
    (("objects", CUP, "geometry", 0, "height"), f"{O}[{CUP}].geometry[0].height"),
    (("objects", 1, "geometry", 0, "size", 0), f"{O}[1].geometry[0].size[0]"),
    (("objects", 4, "geometry", 0, "radius"), f"{O}[4].geometry[0].radius"),  # the ball
]
POSITIONS = [
    (("objects", CUP, "pose", "xyz", 0), f"{O}[{CUP}].pose.xyz[0]"),
    (("objects", 0, "surfaces", 0, "z"), f"{O}[0].surfaces[0].z"),
    (("objects", 0, "surfaces", 0, "polygon", 1, 0), f"{O}[0].surfaces[0].polygon[1][0]"),
    (("objects", 0, "surfaces", 1, "box", "max", 2), f"{O}[0].surfaces[1].box.max[2]"),
]


def _set(doc, keys, value):
    for k in keys[:-1]:
        doc = doc[k]
    doc[keys[-1]] = value


def _load(tmp_path, doc):
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(doc))  # NaN and Infinity are written literally
    return f, lambda: load_scene(f)


@pytest.mark.parametrize("keys, path", FIELDS, ids=[p for _, p in FIELDS])
@pytest.mark.parametrize(
    "value, words",
    [
        (1e308, ["at most 1000"]),
        (MAX_LENGTH * 1.001, ["at most"]),
        (1e-300, ["at least 0.0001"]),
        (5e-324, ["at least"]),
        (0, ["> 0"]),
        (-1e308, ["> 0"]),
        (float("nan"), ["finite"]),
        (float("inf"), ["finite"]),
    ],
)
def test_sizes_outside_the_physical_range_name_the_field(tmp_path, keys, path, value, words):
    doc = copy.deepcopy(SCENE)
    _set(doc, keys, value)
    f, load = _load(tmp_path, doc)
    with pytest.raises(InputError) as info:
        load()
    assert info.value.path == path and str(f) in str(info.value)
    for w in words:
        assert w in info.value.message, info.value.message


@pytest.mark.parametrize("keys, path", POSITIONS, ids=[p for _, p in POSITIONS])
@pytest.mark.parametrize("value", [1e300, -1e300, MAX_COORDINATE * 1.01, float("inf"), float("nan")])
def test_positions_outside_the_physical_range_name_the_field(tmp_path, keys, path, value):
    doc = copy.deepcopy(SCENE)
    _set(doc, keys, value)
    _, load = _load(tmp_path, doc)
    with pytest.raises(InputError) as info:
        load()
    assert info.value.path == path


@pytest.mark.parametrize("mass, ok", [(MIN_MASS, True), (MAX_MASS, True), (1e-9, False), (1e9, False)])
def test_masses_are_bounded(tmp_path, mass, ok):
    doc = copy.deepcopy(SCENE)
    doc["objects"][CUP]["mass"] = mass
    _, load = _load(tmp_path, doc)
    if ok:
        load()
    else:
        with pytest.raises(InputError, match=r"\$\.objects\[2\]\.mass"):
            load()


@pytest.mark.parametrize("value", [MIN_LENGTH, MAX_LENGTH])
def test_sizes_at_the_bounds_load_and_are_judged_without_numpy_warnings(tmp_path, value):
    doc = copy.deepcopy(SCENE)
    doc["objects"][4]["geometry"][0]["radius"] = value  # the ball on the cabinet
    _, load = _load(tmp_path, doc)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning (overflow, underflow, divide) fails the test
        g = load()
        verdict = check_scene(g)
    assert isinstance(verdict, list)
    if value == MAX_LENGTH:  # a 1 km ball on a cabinet is not valid, whatever the arithmetic
        assert verdict


def test_huge_quaternion_components_are_refused_not_overflowed(tmp_path):
    doc = copy.deepcopy(SCENE)
    doc["objects"][CUP]["pose"]["quat"] = [1e200, 1e200, 0, 0]
    _, load = _load(tmp_path, doc)
    with pytest.raises(InputError, match=r"pose\.quat\[0\]: must be at most"):
        load()


# -- meshes -----------------------------------------------------------------------


def _with_mesh(tmp_path, **geometry):
    doc = copy.deepcopy(SCENE)
    doc["objects"].append(
        {"id": "mug", "parent": "table", "surface": "0:+z", "pose": {"xyz": [0.3, 0, 0.8]}, "geometry": [geometry]}
    )
    return _load(tmp_path, doc)


def test_a_mesh_path_that_is_a_symlink_loop_names_the_path(tmp_path):
    os.symlink(tmp_path / "b.obj", tmp_path / "a.obj")
    os.symlink(tmp_path / "a.obj", tmp_path / "b.obj")
    _, load = _with_mesh(tmp_path, type="mesh", path="a.obj")
    with pytest.raises(InputError) as info:
        load()
    assert info.value.path == "$.objects[6].geometry[0].path" and "symlink loop" in info.value.message


@pytest.mark.parametrize("path", ["x" * 5000 + ".obj", "bad\x00name.obj"])
def test_a_mesh_path_that_cannot_be_opened_names_the_path(tmp_path, path):
    _, load = _with_mesh(tmp_path, type="mesh", path=path)
    with pytest.raises(InputError) as info:
        load()
    assert info.value.path == "$.objects[6].geometry[0].path"


@pytest.mark.parametrize("scale, words", [(1e5, "at most"), (1e-5, "less than"), ([1, 1, 1e6], "at most")])
def test_a_mesh_scaled_out_of_range_names_its_scale(tmp_path, scale, words):
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(tmp_path / "box.obj")
    _, load = _with_mesh(tmp_path, type="mesh", path="box.obj", scale=scale)
    with pytest.raises(InputError) as info:
        load()
    assert info.value.path == "$.objects[6].geometry[0].scale" and words in info.value.message


def test_a_mesh_file_with_huge_coordinates_names_its_path(tmp_path):
    (tmp_path / "far.obj").write_text(
        "v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nv 0 0 1e300\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n"
    )
    _, load = _with_mesh(tmp_path, type="mesh", path="far.obj")
    with pytest.raises(InputError) as info:
        load()
    assert info.value.path == "$.objects[6].geometry[0].path"


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999", "-1e999"])
def test_non_finite_json_numbers_are_reported_at_their_field(tmp_path, literal):
    text = json.dumps(SCENE).replace('"radius": 0.04', f'"radius": {literal}', 1)
    f = tmp_path / "scene.json"
    f.write_text(text)
    with pytest.raises(InputError) as info:
        load_scene(f)
    assert info.value.path == f"{O}[{CUP}].geometry[0].radius" and "line 1" not in str(info.value)
