"""R4 on many supports at once: the vectorised checks and the contact cache agree with one-by-one checks."""

from __future__ import annotations

import numpy as np
import pytest

import cgplus
from cgplus.errors import Status
from cgplus.geometry import transforms as tf
from cgplus.rules.physics import (
    ContactCache,
    contact_depths,
    contact_stability,
    shallow_supports,
    stability_violation,
    stability_violations,
)


@pytest.fixture(scope="module")
def stack():
    scene, goal = cgplus.load_example("stacking", n=6, seed=0)
    plan = cgplus.plan(scene, goal, seed=0, time_limit=60)
    assert plan.status is Status.SOLVED, plan.reason
    return plan.goal_scene


def _judge(g, cache=None):
    objs = [o for o in g.nodes if g.nodes[o].movable]
    coms = g.subtree_coms(objs)
    return objs, stability_violations(g, objs, coms, cache), contact_depths(g, objs, coms, cache)[0]


def _one_by_one(g):
    objs = [o for o in g.nodes if g.nodes[o].movable]
    unstable = {o: why for o in objs if (why := stability_violation(g, o))}
    return unstable, np.array([contact_stability(g, o)[0] for o in objs])


def _shifted(g, obj, dx):
    out = g.copy()
    out.pose[obj] = tf.translation([dx, 0.0, 0.0]) @ g.pose[obj]  # a new array: the cache must see it
    return out


def test_a_stack_stands_and_the_batch_agrees_with_each_check(stack):
    objs, unstable, depths = _judge(stack)
    assert unstable == {}
    ref_unstable, ref_depths = _one_by_one(stack)
    assert ref_unstable == {}
    np.testing.assert_allclose(depths, ref_depths)
    assert np.all(depths > 0)


@pytest.mark.parametrize("obj", ["plate_3", "plate_6"])
def test_the_contact_cache_sees_a_moved_object_and_a_moved_support(stack, obj):
    cache = ContactCache()
    _judge(stack, cache)  # fill it
    # obj slides off what it rests on (plate_3 also leaves plate_4 resting on thin air above plate_3's old place)
    moved = _shifted(stack, obj, 0.4)
    objs, unstable, depths = _judge(moved, cache)
    ref_unstable, ref_depths = _one_by_one(moved)
    assert unstable == ref_unstable and obj in unstable
    np.testing.assert_allclose(depths, ref_depths)
    # back where it was: the cached answers are those of the stack again
    _, again, _ = _judge(stack, cache)
    assert again == {}


@pytest.mark.parametrize("margin", [0.001, 0.02, 0.08])
def test_the_supports_short_of_a_margin_are_those_whose_depth_is_below_it(stack, margin):
    for g in (stack, _shifted(stack, "plate_4", 0.03), _shifted(stack, "plate_2", 0.4)):
        objs = [o for o in g.nodes if g.nodes[o].movable]
        coms = g.subtree_coms(objs)
        depths, _ = contact_depths(g, objs, coms)
        want = [(o, d) for o, d in zip(objs, depths) if d < margin]
        got = shallow_supports(g, objs, coms, margin, ContactCache())
        assert [o for o, _ in got] == [o for o, _ in want]
        np.testing.assert_allclose([d for _, d in got], [d for _, d in want])
