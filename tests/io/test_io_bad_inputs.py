"""Bad input of every kind: each is one ``InputError`` line naming the file and the field.

Two tables: mutations of the valid documents of ``conftest.py`` (written to a
file before loading, so NaN and Infinity are written literally by Python's
json), and broken files kept in ``data/bad/``.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import trimesh
from io_docs import SCENE

from cgplus.errors import InputError
from cgplus.io import files, load_goal, load_plan, load_scene

DATA = Path(__file__).with_name("data") / "bad"


# -- mutation helpers -----------------------------------------------------------------


def _walk(doc, keys):
    for k in keys:
        doc = doc[k]
    return doc


def put(*keys_and_value):
    """Set ``doc[k0][k1]... = value``."""
    *keys, value = keys_and_value

    def mutate(doc):
        _walk(doc, keys[:-1])[keys[-1]] = value

    return mutate


def drop(*keys):
    """Delete ``doc[k0][k1]...``."""

    def mutate(doc):
        del _walk(doc, keys[:-1])[keys[-1]]

    return mutate


def add_object(obj):
    def mutate(doc):
        doc["objects"].append(obj)

    return mutate


def both(*mutations):
    def mutate(doc):
        for m in mutations:
            m(doc)

    return mutate


def mesh_object(**geometry):
    """A seventh object (index 6) with one mesh primitive."""
    return add_object(
        {
            "id": "mug",
            "parent": "table",
            "surface": "0:+z",
            "pose": {"xyz": [0.3, 0, 0.8]},
            "geometry": [{"type": "mesh", **geometry}],
        }
    )


G = ("objects", 2, "geometry", 0)  # the cup's cylinder
BOX = ("objects", 1, "geometry", 0)  # the table's box
POSE = ("objects", 2, "pose")
TOP = ("objects", 0, "surfaces", 0)  # the cabinet's support surface
INSIDE = ("objects", 0, "surfaces", 1)  # the cabinet's contain surface
O = "$.objects"

# (case id, document, mutation, expected JSON path, words the message must contain)
CASES = [
    # -- scene: top level
    ("scene-no-format", "scene", drop("format"), "$.format", ["format"]),
    ("scene-wrong-format", "scene", put("format", "cgplus-goal/1"), "$.format", ["cgplus-scene/1"]),
    ("scene-format-not-string", "scene", put("format", 1), "$.format", ["format"]),
    ("scene-no-objects", "scene", drop("objects"), "$.objects", ["missing"]),
    ("scene-objects-not-list", "scene", put("objects", {"id": "a"}), "$.objects", ["list"]),
    ("scene-unknown-top-field", "scene", put("objets", []), "$.objets", ["unknown field"]),
    ("scene-name-not-string", "scene", put("name", 7), "$.name", ["string"]),
    ("scene-swap-unknown", "scene", put("swap", ["table", "shelf"]), "$.swap[1]", ["unknown", "shelf"]),
    ("scene-swap-not-list", "scene", put("swap", "table"), "$.swap", ["list"]),
    # -- scene: ids and the parent tree
    ("object-not-object", "scene", put("objects", 2, "cup"), f"{O}[2]", ["object"]),
    ("object-no-id", "scene", drop("objects", 2, "id"), f"{O}[2].id", ["missing"]),
    ("object-id-bad-chars", "scene", put("objects", 2, "id", "my cup"), f"{O}[2].id", ["[A-Za-z0-9_.-]+"]),
    ("object-id-not-string", "scene", put("objects", 2, "id", 12), f"{O}[2].id", ["string"]),
    ("object-id-reserved", "scene", put("objects", 2, "id", "scene"), f"{O}[2].id", ["reserved"]),
    ("object-id-duplicate", "scene", put("objects", 3, "id", "cup"), f"{O}[3].id", ["duplicate", "cup"]),
    ("object-unknown-field", "scene", put("objects", 2, "colour", "red"), f"{O}[2].colour", ["unknown field"]),
    ("object-class-empty", "scene", put("objects", 2, "class", ""), f"{O}[2].class", ["empty"]),
    ("parent-unknown", "scene", put("objects", 2, "parent", "desk"), f"{O}[2].parent", ["unknown", "desk"]),
    ("parent-bad-chars", "scene", put("objects", 2, "parent", "de sk"), f"{O}[2].parent", ["identifier"]),
    (
        "parent-self",
        "scene",
        both(put("objects", 2, "parent", "cup"), put("objects", 2, "surface", "0:+z")),
        f"{O}[2].parent",
        ["itself"],
    ),
    (
        "parent-cycle",
        "scene",
        both(
            put("objects", 2, "parent", "block"),
            put("objects", 2, "surface", "0:+z"),
            put("objects", 3, "parent", "cup"),
            put("objects", 3, "surface", "0:+z"),
        ),
        f"{O}[2].parent",
        ["cycle", "cup", "block"],
    ),
    ("surface-parent-lacks", "scene", put("objects", 2, "surface", "shelf"), f"{O}[2].surface", ["table", "shelf"]),
    ("surface-ground-only", "scene", put("objects", 1, "surface", "top"), f"{O}[1].surface", ["scene", "top"]),
    ("surface-without-parent", "scene", drop("objects", 2, "parent"), f"{O}[2].surface", ["without parent"]),
    ("surface-empty-name", "scene", put("objects", 2, "surface", ""), f"{O}[2].surface", ["empty"]),
    (
        "fixture-on-movable",
        "scene",
        add_object(
            {
                "id": "shelf",
                "movable": False,
                "parent": "cup",
                "surface": "0:+z",
                "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}],
            }
        ),
        f"{O}[6].parent",
        ["fixture", "movable"],
    ),
    ("movable-not-bool", "scene", put("objects", 2, "movable", "yes"), f"{O}[2].movable", ["true or false"]),
    ("movable-int", "scene", put("objects", 2, "movable", 1), f"{O}[2].movable", ["true or false"]),
    # -- scene: geometry
    ("geometry-missing", "scene", drop("objects", 2, "geometry"), f"{O}[2].geometry", ["missing"]),
    ("geometry-empty", "scene", put("objects", 2, "geometry", []), f"{O}[2].geometry", ["at least 1"]),
    ("geometry-not-list", "scene", put("objects", 2, "geometry", {"type": "box"}), f"{O}[2].geometry", ["list"]),
    ("primitive-no-type", "scene", drop(*G, "type"), f"{O}[2].geometry[0].type", ["missing"]),
    ("primitive-unknown-type", "scene", put(*G, "type", "torus"), f"{O}[2].geometry[0].type", ["torus", "box"]),
    ("primitive-unknown-field", "scene", put(*G, "size", [1, 1, 1]), f"{O}[2].geometry[0].size", ["unknown field"]),
    ("box-size-two", "scene", put(*BOX, "size", [1.2, 0.8]), f"{O}[1].geometry[0].size", ["3 numbers > 0"]),
    ("box-size-number", "scene", put(*BOX, "size", 1.0), f"{O}[1].geometry[0].size", ["3 numbers > 0"]),
    ("box-size-negative", "scene", put(*BOX, "size", [1.2, -0.8, 0.75]), f"{O}[1].geometry[0].size[1]", ["> 0"]),
    ("box-size-zero", "scene", put(*BOX, "size", [1.2, 0.8, 0]), f"{O}[1].geometry[0].size[2]", ["> 0"]),
    ("box-size-string", "scene", put(*BOX, "size", [1.2, "0.8", 0.75]), f"{O}[1].geometry[0].size[1]", ["number"]),
    ("box-size-bool", "scene", put(*BOX, "size", [1.2, True, 0.75]), f"{O}[1].geometry[0].size[1]", ["number"]),
    ("box-size-inf", "scene", put(*BOX, "size", [float("inf"), 1, 1]), f"{O}[1].geometry[0].size[0]", ["finite"]),
    ("cylinder-radius-negative", "scene", put(*G, "radius", -0.04), f"{O}[2].geometry[0].radius", ["> 0"]),
    ("cylinder-radius-zero", "scene", put(*G, "radius", 0), f"{O}[2].geometry[0].radius", ["> 0"]),
    ("cylinder-height-zero", "scene", put(*G, "height", 0.0), f"{O}[2].geometry[0].height", ["> 0"]),
    ("cylinder-height-nan", "scene", put(*G, "height", float("nan")), f"{O}[2].geometry[0].height", ["finite"]),
    ("cylinder-no-height", "scene", drop(*G, "height"), f"{O}[2].geometry[0].height", ["missing"]),
    (
        "sphere-radius-string",
        "scene",
        put("objects", 4, "geometry", 0, "radius", "big"),
        f"{O}[4].geometry[0].radius",
        ["number"],
    ),
    ("cone-no-height", "scene", drop("objects", 5, "geometry", 1, "height"), f"{O}[5].geometry[1].height", ["missing"]),
    (
        "cone-radius-negative",
        "scene",
        put("objects", 5, "geometry", 1, "radius", -1),
        f"{O}[5].geometry[1].radius",
        ["> 0"],
    ),
    ("mesh-no-path", "scene", mesh_object(scale=1.0), f"{O}[6].geometry[0].path", ["missing"]),
    ("mesh-scale-negative", "scene", mesh_object(path="good.obj", scale=-2), f"{O}[6].geometry[0].scale", ["> 0"]),
    (
        "mesh-scale-zero-axis",
        "scene",
        mesh_object(path="good.obj", scale=[1, 0, 1]),
        f"{O}[6].geometry[0].scale[1]",
        ["> 0"],
    ),
    ("mesh-scale-two", "scene", mesh_object(path="good.obj", scale=[1, 1]), f"{O}[6].geometry[0].scale", ["3 numbers"]),
    (
        "mesh-file-missing",
        "scene",
        mesh_object(path="meshes/nowhere.obj"),
        f"{O}[6].geometry[0].path",
        ["not found", "nowhere.obj"],
    ),
    ("mesh-file-directory", "scene", mesh_object(path="."), f"{O}[6].geometry[0].path", ["directory"]),
    ("mesh-file-corrupt", "scene", mesh_object(path="corrupt.obj"), f"{O}[6].geometry[0].path", ["corrupt.obj"]),
    (
        "mesh-file-empty",
        "scene",
        mesh_object(path="empty.obj"),
        f"{O}[6].geometry[0].path",
        ["empty.obj", "no triangles"],
    ),
    ("mesh-file-flat", "scene", mesh_object(path="flat.obj"), f"{O}[6].geometry[0].path", ["no volume"]),
    (
        "mesh-file-truncated-stl",
        "scene",
        mesh_object(path="truncated.stl"),
        f"{O}[6].geometry[0].path",
        ["truncated.stl"],
    ),
    ("mesh-file-unknown-format", "scene", mesh_object(path="scene.json"), f"{O}[6].geometry[0].path", ["scene.json"]),
    # -- scene: poses
    (
        "pose-quat-and-rpy",
        "scene",
        put(*POSE, {"xyz": [0, 0, 0.8], "quat": [0, 0, 0, 1], "rpy": [0, 0, 0]}),
        f"{O}[2].pose",
        ["quat", "rpy", "not both"],
    ),
    ("pose-quat-zero", "scene", put(*POSE, "quat", [0, 0, 0, 0]), f"{O}[2].pose.quat", ["non-zero"]),
    ("pose-quat-three", "scene", put(*POSE, "quat", [0, 0, 1]), f"{O}[2].pose.quat", ["4 numbers"]),
    ("pose-quat-nan", "scene", put(*POSE, "quat", [0, 0, float("nan"), 1]), f"{O}[2].pose.quat[2]", ["finite"]),
    ("pose-quat-huge", "scene", put(*POSE, "quat", [1e308, 1e308, 0, 1]), f"{O}[2].pose.quat[0]", ["at most"]),
    ("pose-xyz-string", "scene", put(*POSE, "xyz", "0 0 0.8"), f"{O}[2].pose.xyz", ["3 numbers"]),
    ("pose-xyz-null-item", "scene", put(*POSE, "xyz", [0, None, 0.8]), f"{O}[2].pose.xyz[1]", ["number"]),
    ("pose-rpy-inf", "scene", put(*POSE, "rpy", [0, float("-inf"), 0]), f"{O}[2].pose.rpy[1]", ["finite"]),
    ("pose-unknown-field", "scene", put(*POSE, "position", [0, 0, 1]), f"{O}[2].pose.position", ["unknown field"]),
    ("pose-not-object", "scene", put(*POSE, [0, 0, 0.8]), f"{O}[2].pose", ["object"]),
    (
        "primitive-pose-quat-zero",
        "scene",
        put("objects", 5, "geometry", 1, "pose", {"quat": [0, 0, 0, 0]}),
        f"{O}[5].geometry[1].pose.quat",
        ["non-zero"],
    ),
    # -- scene: mass
    ("mass-zero", "scene", put("objects", 2, "mass", 0), f"{O}[2].mass", ["> 0"]),
    ("mass-negative", "scene", put("objects", 2, "mass", -1.5), f"{O}[2].mass", ["> 0"]),
    ("com-two", "scene", put("objects", 2, "com", [0, 0]), f"{O}[2].com", ["3 numbers"]),
    # -- scene: surfaces
    ("surfaces-not-list", "scene", put("objects", 1, "surfaces", 5), f"{O}[1].surfaces", ["auto"]),
    ("surfaces-other-string", "scene", put("objects", 1, "surfaces", "all"), f"{O}[1].surfaces", ["auto"]),
    ("surface-type-missing", "scene", drop(*TOP, "type"), f"{O}[0].surfaces[0].type", ["missing"]),
    ("surface-type-unknown", "scene", put(*TOP, "type", "shelf"), f"{O}[0].surfaces[0].type", ["shelf", "support"]),
    ("surface-no-name", "scene", drop(*TOP, "name"), f"{O}[0].surfaces[0].name", ["missing"]),
    ("surface-names-duplicate", "scene", put(*INSIDE, "name", "top"), f"{O}[0].surfaces[1].name", ["duplicate", "top"]),
    ("support-no-z", "scene", drop(*TOP, "z"), f"{O}[0].surfaces[0].z", ["missing"]),
    ("support-z-nan", "scene", put(*TOP, "z", float("nan")), f"{O}[0].surfaces[0].z", ["finite"]),
    ("polygon-empty", "scene", put(*TOP, "polygon", []), f"{O}[0].surfaces[0].polygon", ["at least 3"]),
    (
        "polygon-two-points",
        "scene",
        put(*TOP, "polygon", [[0, 0], [1, 0]]),
        f"{O}[0].surfaces[0].polygon",
        ["at least 3"],
    ),
    (
        "polygon-bowtie",
        "scene",
        put(*TOP, "polygon", [[0, 0], [1, 1], [1, 0], [0, 1]]),
        f"{O}[0].surfaces[0].polygon",
        ["crosses itself"],
    ),
    (
        "polygon-collinear",
        "scene",
        put(*TOP, "polygon", [[0, 0], [1, 0], [2, 0]]),
        f"{O}[0].surfaces[0].polygon",
        ["zero area"],
    ),
    (
        "polygon-point-3d",
        "scene",
        put(*TOP, "polygon", [[0, 0], [1, 0, 0], [1, 1]]),
        f"{O}[0].surfaces[0].polygon[1]",
        ["2 numbers"],
    ),
    (
        "polygon-point-nan",
        "scene",
        put(*TOP, "polygon", [[0, 0], [1, float("nan")], [1, 1]]),
        f"{O}[0].surfaces[0].polygon[1][1]",
        ["finite"],
    ),
    (
        "contain-box-max-below-min",
        "scene",
        put(*INSIDE, "box", {"min": [0, 0, 0], "max": [1, 1, 0]}),
        f"{O}[0].surfaces[1].box",
        ["max", "min"],
    ),
    (
        "contain-box-inverted",
        "scene",
        put(*INSIDE, "box", {"min": [1, 1, 1], "max": [0, 0, 0]}),
        f"{O}[0].surfaces[1].box",
        ["above"],
    ),
    ("contain-box-no-min", "scene", drop(*INSIDE, "box", "min"), f"{O}[0].surfaces[1].box.min", ["missing"]),
    ("contain-no-box", "scene", drop(*INSIDE, "box"), f"{O}[0].surfaces[1].box", ["missing"]),
    ("contain-with-z", "scene", put(*INSIDE, "z", 0.1), f"{O}[0].surfaces[1].z", ["unknown field"]),
    # -- scene: status
    ("status-on-non-container", "scene", put("objects", 2, "status", "opened"), f"{O}[2].status", ["contain"]),
    ("status-on-auto-surfaces", "scene", put("objects", 1, "status", "closed"), f"{O}[1].status", ["contain"]),
    ("status-invalid", "scene", put("objects", 0, "status", "open"), f"{O}[0].status", ["'opened'", "'open'"]),
    ("status-not-string", "scene", put("objects", 0, "status", True), f"{O}[0].status", ["opened"]),
    # -- goal
    ("goal-wrong-format", "goal", put("format", "cgplus-scene/1"), "$.format", ["cgplus-goal/1"]),
    ("goal-unknown-object", "goal", put("relations", 1, "object", "spoon"), "$.relations[1].object", ["spoon"]),
    ("goal-unknown-target", "goal", put("relations", 1, "on", "desk"), "$.relations[1].on", ["desk"]),
    ("goal-unknown-in-target", "goal", put("relations", 0, "in", "fridge"), "$.relations[0].in", ["fridge"]),
    ("goal-on-and-in", "goal", put("relations", 1, "in", "cabinet"), "$.relations[1]", ["exactly one"]),
    ("goal-in-and-above", "goal", put("relations", 0, "above", "table"), "$.relations[0]", ["exactly one"]),
    ("goal-no-target", "goal", drop("relations", 1, "on"), "$.relations[1]", ["exactly one"]),
    ("goal-self", "goal", put("relations", 1, "on", "block"), "$.relations[1].on", ["itself"]),
    ("goal-object-scene", "goal", put("relations", 1, "object", "scene"), "$.relations[1].object", ["root"]),
    ("goal-object-missing", "goal", drop("relations", 0, "object"), "$.relations[0].object", ["missing"]),
    (
        "goal-relation-unknown-field",
        "goal",
        put("relations", 0, "under", "x"),
        "$.relations[0].under",
        ["unknown field"],
    ),
    ("goal-relations-not-list", "goal", put("relations", {"object": "cup"}), "$.relations", ["list"]),
    ("goal-status-no-status", "goal", put("status", {"cup": "closed"}), "$.status.cup", ["no status"]),
    ("goal-status-unknown-object", "goal", put("status", {"fridge": "closed"}), "$.status.fridge", ["unknown"]),
    ("goal-status-invalid", "goal", put("status", {"cabinet": "shut"}), "$.status.cabinet", ["'closed'"]),
    ("goal-status-not-object", "goal", put("status", ["cabinet"]), "$.status", ["object"]),
    # -- plan
    ("plan-wrong-format", "plan", put("format", "cgplus-plan/2"), "$.format", ["cgplus-plan/1"]),
    ("plan-status-invalid", "plan", put("status", "done"), "$.status", ["'solved'"]),
    ("plan-status-missing", "plan", drop("status"), "$.status", ["missing"]),
    ("plan-infeasible-with-actions", "plan", put("status", "infeasible"), "$.actions", ["infeasible", "no actions"]),
    ("plan-unknown-action", "plan", put("actions", 0, "type", "push"), "$.actions[0].type", ["push", "pick"]),
    ("plan-action-no-type", "plan", drop("actions", 3, "type"), "$.actions[3].type", ["missing"]),
    ("plan-pick-no-from", "plan", drop("actions", 1, "from"), "$.actions[1].from", ["missing"]),
    ("plan-place-no-pose", "plan", drop("actions", 2, "pose"), "$.actions[2].pose", ["missing"]),
    ("plan-place-no-surface", "plan", drop("actions", 2, "surface"), "$.actions[2].surface", ["missing"]),
    (
        "plan-place-quat-zero",
        "plan",
        put("actions", 2, "pose", "quat", [0, 0, 0, 0]),
        "$.actions[2].pose.quat",
        ["non-zero"],
    ),
    ("plan-open-extra-field", "plan", put("actions", 0, "from", "table"), "$.actions[0].from", ["unknown field"]),
    (
        "plan-other-scene-object",
        "plan",
        put("actions", 1, "object", "mug"),
        "$.actions[1].object",
        ["mug", "another scene"],
    ),
    ("plan-other-scene-from", "plan", put("actions", 1, "from", "desk"), "$.actions[1].from", ["desk"]),
    ("plan-other-scene-on", "plan", put("actions", 2, "on", "fridge"), "$.actions[2].on", ["fridge"]),
    ("plan-other-scene-open", "plan", put("actions", 0, "object", "fridge"), "$.actions[0].object", ["fridge"]),
    ("plan-place-unknown-surface", "plan", put("actions", 2, "surface", "shelf"), "$.actions[2].surface", ["shelf"]),
    ("plan-seed-string", "plan", put("seed", "3"), "$.seed", ["integer"]),
    ("plan-timings-string", "plan", put("timings", "total", "1 s"), "$.timings.total", ["number"]),
    ("plan-reason-number", "plan", put("reason", 3), "$.reason", ["string"]),
    (
        "plan-goal-scene-broken",
        "plan",
        put("goal_scene", {"format": "cgplus-scene/1", "objects": [{"id": "a"}]}),
        "$.goal_scene.objects[0].geometry",
        ["missing"],
    ),
    (
        "plan-goal-scene-duplicate",
        "plan",
        put("goal_scene", {"format": "cgplus-scene/1", "objects": [SCENE["objects"][1], SCENE["objects"][1]]}),
        "$.goal_scene.objects[1].id",
        ["duplicate"],
    ),
    (
        "plan-goal-scene-mesh-missing",
        "plan",
        put(
            "goal_scene",
            {
                "format": "cgplus-scene/1",
                "objects": [
                    {
                        "id": "m",
                        "parent": "scene",
                        "surface": "ground",
                        "geometry": [{"type": "mesh", "path": "gone.stl"}],
                    }
                ],
            },
        ),
        "$.goal_scene.objects[0].geometry[0].path",
        ["gone.stl"],
    ),
]


def check_error(exc: InputError, file: Path, path: str, words: list[str]) -> None:
    """The error is one line naming the file, with the expected JSON path and words."""
    text = str(exc)
    assert "\n" not in text, text
    assert str(file) in text, text
    assert exc.path.startswith("$"), text
    assert exc.path == path, text
    assert text == f"{file}: {path}: {exc.message}"
    for w in words:
        assert w.lower() in exc.message.lower(), text


def _base(kind: str, scene_doc, goal_doc, plan_doc) -> dict:
    return {"scene": scene_doc, "goal": goal_doc, "plan": plan_doc}[kind]


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    """A directory holding the broken mesh files and a good one, ``good.obj``."""
    for f in DATA.iterdir():
        shutil.copy(f, tmp_path / f.name)
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(tmp_path / "good.obj")
    return tmp_path


def test_enough_cases():
    assert len(CASES) >= 45
    assert len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize("kind, mutate, path, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_document(kind, mutate, path, words, workdir, scene_doc, goal_doc, plan_doc):
    doc = _base(kind, scene_doc, goal_doc, plan_doc)
    mutate(doc)
    file = workdir / f"{kind}.json"
    file.write_text(json.dumps(doc))  # Python's json writes NaN and Infinity literally
    scene = load_scene(scene_doc_file(workdir)) if kind != "scene" else None
    loader = {
        "scene": lambda f: load_scene(f),
        "goal": lambda f: load_goal(f, scene),
        "plan": lambda f: load_plan(f, scene),
    }[kind]
    with pytest.raises(InputError) as info:
        loader(file)
    check_error(info.value, file, path, words)


def scene_doc_file(directory: Path) -> Path:
    f = directory / "base_scene.json"
    f.write_text(json.dumps(SCENE))
    return f


# -- broken files ---------------------------------------------------------------------

FILE_CASES = [
    ("nan_radius.json", "scene", "$.objects[0].geometry[0].radius", ["finite", "nan"]),
    ("infinity_xyz.json", "scene", "$.objects[0].pose.xyz[1]", ["finite", "inf"]),
    ("neg_infinity_quat.json", "scene", "$.objects[0].pose.quat[2]", ["finite"]),
    ("nan_goal_place.json", "plan", "$.actions[1].pose.xyz[1]", ["finite"]),
    ("trailing_comma.json", "scene", "$", ["invalid JSON", "line 4 column 2"]),
    ("list_document.json", "scene", "$", ["JSON object", "list"]),
    ("string_document.json", "goal", "$", ["JSON object", "str"]),
    ("empty.json", "scene", "$", ["invalid JSON", "line 1"]),
    ("wrong_version.json", "scene", "$.format", ["cgplus-scene/2"]),
    ("no_format.json", "plan", "$.format", ["missing", "cgplus-plan/1"]),
    ("duplicate_key.json", "scene", "$", ["duplicate key", "objects"]),
    ("not_utf8.json", "scene", "$", ["UTF-8"]),
    ("unclosed.yaml", "scene", "$", ["invalid YAML", "line"]),
    ("nan.yaml", "scene", "$.objects[0].geometry[0].size[1]", ["finite"]),
    ("goal_on_and_in.json", "goal", "$.relations[0]", ["exactly one"]),
    ("timeout_with_actions.json", "plan", "$.actions", ["timeout", "no actions"]),
    ("does_not_exist.json", "scene", "$", ["cannot read"]),
]

LOADERS = {"scene": load_scene, "goal": load_goal, "plan": load_plan}


@pytest.mark.parametrize("name, kind, path, words", FILE_CASES, ids=[c[0] for c in FILE_CASES])
def test_bad_file(name, kind, path, words):
    file = DATA / name
    with pytest.raises(InputError) as info:
        LOADERS[kind](file)
    check_error(info.value, file, path, words)


def test_directory_is_not_a_file(tmp_path):
    with pytest.raises(InputError) as info:
        load_scene(tmp_path)
    check_error(info.value, tmp_path, "$", ["directory"])


def test_huge_file(tmp_path, monkeypatch, scene_doc):
    file = tmp_path / "huge.json"
    file.write_text(json.dumps(scene_doc) + " " * 2000)
    monkeypatch.setattr(files, "MAX_FILE_BYTES", 1000)
    with pytest.raises(InputError) as info:
        load_scene(file)
    check_error(info.value, file, "$", ["MB", "limit"])


def test_dict_document_errors_name_the_given_file(scene_doc):
    scene_doc["objects"][2]["mass"] = -1
    with pytest.raises(InputError) as info:
        load_scene(scene_doc, file="kitchen.json")
    assert str(info.value) == "kitchen.json: $.objects[2].mass: must be > 0, got -1"


def test_dict_document_without_file(scene_doc):
    del scene_doc["objects"][2]["id"]
    with pytest.raises(InputError) as info:
        load_scene(scene_doc)
    assert str(info.value) == "$.objects[2].id: required field is missing"


def test_goal_without_scene_skips_id_checks(goal_doc):
    goal_doc["relations"][0]["object"] = "spoon"
    assert load_goal(goal_doc).relations[0].object == "spoon"


def test_error_message_is_one_line_for_multiline_input(scene_doc):
    scene_doc["objects"][2]["geometry"][0]["type"] = "to\nrus"
    with pytest.raises(InputError) as info:
        load_scene(scene_doc, file="s.json")
    assert "\n" not in str(info.value)
