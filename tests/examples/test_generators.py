"""The stacking and random-problem generators: valid, seeded, solvable by construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cgplus.examples.random_scenes import FILL, ON_MARGIN, random_problem
from cgplus.examples.stacking import stacking

from ._checks import GAP, check_initial_scene
from ._geometry import SceneGeometry

# --------------------------------------------------------------------------
# stacking (paper V-A)


def _plates(scene: dict) -> list[dict]:
    return [o for o in scene["objects"] if o["id"] != "table"]


@pytest.mark.parametrize("n", [1, 2, 4, 6, 8, 10, 20, 50, 100])
def test_stacking_plates(n):
    scene, goal = stacking(n, seed=n)
    plates = _plates(scene)
    assert [p["id"] for p in plates] == [f"plate_{i}" for i in range(1, n + 1)]
    radii = np.array([p["geometry"][0]["radius"] for p in plates])
    heights = {p["geometry"][0]["height"] for p in plates}
    if n <= 10:
        np.testing.assert_allclose(radii, 0.20 - 0.02 * np.arange(n), atol=1e-9)
    else:
        np.testing.assert_allclose(radii, np.linspace(0.20, 0.03, n), atol=1e-6)
    assert np.all(np.diff(radii) < 0)  # distinct, plate_1 the largest
    (h,) = heights
    assert h == 0.02 if n <= 50 else n * h <= 1.0 + 1e-9
    table = SceneGeometry(scene).objects["table"]
    side = table["geometry"][0]["size"][0]
    if n <= 10:
        assert side == 1.5  # the demo's table
    assert math.pi * np.sum(radii**2) <= 0.25 * side * side + 1e-9


@pytest.mark.parametrize("n", [2, 10, 100])
@pytest.mark.parametrize("seed", [0, 1])
def test_stacking_plates_do_not_overlap(n, seed):
    scene, _ = stacking(n, seed)
    plates = _plates(scene)
    xy = np.array([p["pose"]["xyz"][:2] for p in plates])
    r = np.array([p["geometry"][0]["radius"] for p in plates])
    d = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
    need = r[:, None] + r[None] + GAP
    off = ~np.eye(n, dtype=bool)
    assert np.all(d[off] >= need[off] - 1e-6)
    half = SceneGeometry(scene).objects["table"]["geometry"][0]["size"][0] / 2
    assert np.all(np.abs(xy) + r[:, None] <= half)


@pytest.mark.parametrize("n", [1, 3, 10, 20])
def test_stacking_scene_is_valid(n):
    check_initial_scene(*stacking(n, seed=7))


@pytest.mark.parametrize("n", [1, 2, 5, 100])
def test_stacking_goal_orders_every_pair(n):
    _, goal = stacking(n)
    rel = goal["relations"]
    assert len(rel) == n * (n - 1) // 2
    pairs = {(r["object"], r["above"]) for r in rel}
    assert pairs == {(f"plate_{j}", f"plate_{i}") for i in range(1, n + 1) for j in range(i + 1, n + 1)}
    assert "status" not in goal


def test_stacking_is_seeded():
    assert stacking(6, seed=3) == stacking(6, seed=3)
    assert stacking(6, seed=3) != stacking(6, seed=4)
    assert stacking(6) == stacking(6, seed=0)


@pytest.mark.parametrize("n", [0, -1, 2.5, True, "3"])
def test_stacking_rejects_bad_n(n):
    with pytest.raises(ValueError, match="n"):
        stacking(n)


# --------------------------------------------------------------------------
# random problems


def _extents(o: dict) -> tuple[float, float, float]:
    """Footprint sides (short, long) and height of a generated object, standing."""
    (p,) = o["geometry"]
    if p["type"] == "box":
        a, b = sorted(p["size"][:2])
        return a, b, p["size"][2]
    return 2 * p["radius"], 2 * p["radius"], p["height"]


def check_solvable_by_construction(scene: dict, goal: dict) -> None:
    """The promises of random_scenes: roomy containers, boxes big enough, one role each."""
    objs = {o["id"]: o for o in scene["objects"]}
    movable = [k for k, o in objs.items() if o.get("movable", True)]
    roles = [r["object"] for r in goal["relations"]] + [r["on"] for r in goal["relations"] if "on" in r]
    assert len(roles) == len(set(roles)), "an object plays two roles"
    for c in ("bin", "cabinet", "drawer"):
        if c not in objs:
            continue
        box = objs[c]["surfaces"][0]["box"]
        w, d, h = np.subtract(box["max"], box["min"])
        inside = [objs[r["object"]] for r in goal["relations"] if r.get("in") == c]
        area = sum(a * b for a, b, _ in map(_extents, inside))
        assert area <= FILL * w * d + 1e-9
        for o in inside:
            a, b, height = _extents(o)
            assert height < h and math.hypot(a, b) < min(w, d)
        assert ("status" in objs[c]) == (c != "bin")
        assert ("joint" in objs[c]) == (c != "bin")
        assert [s["type"] for s in objs[c]["surfaces"]] == ["contain"]
    if "drawer" in objs:
        assert objs["drawer"]["parent"] == "chest" and objs["drawer"]["joint"]["part"] == "all"
        assert [s["type"] for s in objs["chest"]["surfaces"]] == ["contain"] and "status" not in objs["chest"]
    for r in goal["relations"]:
        if "on" in r:
            base = objs[r["on"]]
            assert base["geometry"][0]["type"] == "box" and base.get("movable", True)
            a, b, _ = _extents(objs[r["object"]])
            p, q, _ = _extents(base)
            assert a + 2 * ON_MARGIN <= p and b + 2 * ON_MARGIN <= q
        else:
            assert r["in"] in ("bin", "cabinet", "drawer") and r["object"] in movable
    assert 1 <= sum("in" in r for r in goal["relations"]) <= max(1, len(movable) // 3)
    assert set(goal.get("status", {})) <= {"cabinet", "drawer"}


@pytest.mark.parametrize("size", [1, 2, 3, 5, 8, 13])
@pytest.mark.parametrize("seed", range(4))
def test_random_scene_is_valid(size, seed):
    scene, goal = random_problem(size, seed)
    check_initial_scene(scene, goal)
    assert sum(o.get("movable", True) for o in scene["objects"]) == size


@pytest.mark.parametrize("size", [1, 4, 12, 40])
def test_random_problems_are_solvable_by_construction(size):
    for seed in range(50):
        check_solvable_by_construction(*random_problem(size, seed))


def test_random_problems_vary():
    docs = [random_problem(6, seed) for seed in range(30)]
    containers = {tuple(o["id"] for o in s["objects"] if o["id"] in ("bin", "cabinet", "drawer")) for s, _ in docs}
    assert {("bin",), ("cabinet",), ("drawer",), ("bin", "cabinet"), ("bin", "drawer")} <= containers
    assert any(any("on" in r for r in g["relations"]) for _, g in docs)
    assert {g.get("status", {}).get("cabinet") for _, g in docs} >= {None, "closed", "opened"}


def test_random_problem_is_seeded():
    assert random_problem(7, 11) == random_problem(7, 11)
    assert random_problem(7, 11) != random_problem(7, 12)


def test_random_problem_scales():
    scene, goal = random_problem(200, 0)
    assert sum(o.get("movable", True) for o in scene["objects"]) == 200
    check_solvable_by_construction(scene, goal)


@pytest.mark.parametrize("size", [0, -3, 1.5, False])
def test_random_problem_rejects_bad_size(size):
    with pytest.raises(ValueError, match="size"):
        random_problem(size, 0)


def test_random_doors_and_drawers_open_clear_of_everything():
    """The cabinet's door and the chest's drawer sweep nothing: R6 over every sweep holds in the initial scene."""
    from cgplus.io import load_scene
    from cgplus.rules.physics import sweep_penetrations

    seen = set()
    for seed in range(12):
        g = load_scene(random_problem(6, seed)[0])
        for c in ("cabinet", "drawer"):
            if c in g.nodes:
                seen.add(c)
                assert g.nodes[c].joint is not None
                assert sweep_penetrations(g, c, "open") == [], (seed, c)
    assert seen == {"cabinet", "drawer"}
