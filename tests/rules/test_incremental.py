"""The shortcuts of the scene check: R4 for many objects at once, and checking only what changed.

Both must agree with the exact rules: ``proven_stable`` may leave an object
to the exact test but never vouches for one that R4 rejects, and
``check_changes`` reports what ``check_scene`` reports on a scene edited from
a valid one.
"""

from __future__ import annotations

import numpy as np
import pytest

from cgplus.examples import get_example
from cgplus.geometry import transforms as tf
from cgplus.graph import ROOT
from cgplus.io import load_scene
from cgplus.rules import check_changes, check_scene, stability_violation
from cgplus.rules.physics import proven_stable

EXAMPLES = ["wardrobe", "two-boxes-cabinet", "motivation", "four-objects", "door-blocked", "blocksworld"]


def _scenes():
    for name in EXAMPLES:
        yield name, load_scene(get_example(name)[0])
    yield "stacking", load_scene(get_example("stacking", n=6, seed=1)[0])
    for seed in range(3):
        yield f"random-{seed}", load_scene(get_example("random", n=60, seed=seed)[0])


def _perturbed(g, rng, k):
    """``g`` with ``k`` movable objects nudged: lifted, sunk, slid off their support, tilted or turned."""
    g = g.copy()
    movable = [o for o in g.nodes if g.nodes[o].movable and g.parent.get(o) is not None]
    for o in rng.choice(movable, size=min(k, len(movable)), replace=False):
        T = g.pose[o]
        match int(rng.integers(5)):
            case 0:
                D = tf.translation([0.0, 0.0, rng.uniform(-4e-3, 4e-3)])
            case 1:
                D = tf.translation([*rng.uniform(-0.3, 0.3, 2), 0.0])
            case 2:
                D = tf.make(tf.axis_angle_to_matrix([1.0, 0.0, 0.0], rng.uniform(-0.05, 0.05)))
            case 3:
                D = tf.make(tf.axis_angle_to_matrix([0.0, 1.0, 0.0], rng.choice([1e-7, 1e-5, 1e-3, 0.5])))
            case _:
                D = tf.make(tf.axis_angle_to_matrix([0.0, 0.0, 1.0], rng.uniform(-np.pi, np.pi)))
        c = T[:3, 3]
        g.move_subtree(o, g.parent[o], g.surface[o], tf.translation(c) @ D @ tf.translation(-c) @ T)
    return g


@pytest.mark.parametrize("name, g", list(_scenes()), ids=lambda x: x if isinstance(x, str) else "")
def test_proven_stable_never_vouches_for_an_unstable_object(name, g):
    rng = np.random.default_rng(len(name))
    shown = 0
    for trial in range(6):
        h = g if trial == 0 else _perturbed(g, rng, 1 + len(g.nodes) // 3)
        objs = [o for o in h.nodes if h.parent.get(o) is not None]
        proven = proven_stable(h, objs)
        wrong = [o for o in proven if stability_violation(h, o)]
        assert not wrong, f"{name}: proven stable but R4 says: {stability_violation(h, wrong[0])}"
        shown += len(proven)
    assert shown > 0 or name in ("wardrobe", "door-blocked")  # every scene but meshes and doors has a plain case


def test_proven_stable_covers_a_random_scene():
    g = load_scene(get_example("random", n=200, seed=4)[0])
    movable = [o for o in g.nodes if g.nodes[o].movable]
    assert proven_stable(g, movable) == {o for o in movable if not stability_violation(g, o)} == set(movable)


@pytest.mark.parametrize("seed", range(4))
def test_check_changes_equals_a_full_check_of_an_edited_scene(seed):
    g0 = load_scene(get_example("random", n=80, seed=seed)[0])
    assert not check_scene(g0)
    rng = np.random.default_rng(seed)
    broken = 0
    for _ in range(6):
        g = _perturbed(g0, rng, 3)
        # and one object moved onto another's top, or onto the ground
        movable = [o for o in g.nodes if g.nodes[o].movable]
        o, t = rng.choice(movable, size=2, replace=False)
        if t not in g.subtree(o) and g.nodes[t].surfaces:
            s = g.nodes[t].surfaces[0].name
            T = g.surface_frame(t, s) @ g.nodes[o].resting_faces[0].rest
            g.move_subtree(o, t, s, T)
        else:
            g.move_subtree(o, ROOT, "ground", tf.translation([50.0, 50.0, 0.0]) @ g.nodes[o].resting_faces[0].rest)
        full = {(v.rule, v.objects) for v in check_scene(g)}
        assert {(v.rule, v.objects) for v in check_changes(g0, g)} == full
        broken += bool(full)
    assert broken, "the edits should break something to compare"


def test_check_changes_of_an_unchanged_copy_is_empty():
    g0 = load_scene(get_example("random", n=40, seed=1)[0])
    assert check_changes(g0, g0.copy()) == []
