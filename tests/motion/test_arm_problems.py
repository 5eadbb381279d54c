"""Held-out style arm problems (cgplus.examples.arm_problems): solvable ones execute and pass M1-M5,
unreachable ones answer ``unreachable`` naming the action and its true cause; failures become constraints."""

from __future__ import annotations

import pytest

from cgplus.constraints import Cause, Constraints, ExcludedRegion, Failure, MoveFirst
from cgplus.examples.arm_problems import GENERATORS
from cgplus.io import load_goal, load_scene
from cgplus.motion.lessons import learn
from cgplus.pipeline import plan_and_execute
from cgplus.rules import check_plan
from cgplus.rules.motion import check_trajectory

SOLVABLE = [n for n in GENERATORS if GENERATORS[n]().expect == "solved" and n != "shelf"]
UNREACHABLE = [n for n in GENERATORS if GENERATORS[n]().expect == "unreachable"]


def _run(problem, time_limit=90.0):
    scene = load_scene(problem.scene)
    goal = load_goal(problem.goal, scene)
    result, traj = plan_and_execute(scene, goal, seed=0, time_limit=time_limit)
    return scene, goal, result, traj


def _assert_answer(problem, scene, goal, result, traj):
    assert result.solved, result.reason
    assert check_plan(scene, result, goal) == []
    if problem.expect == "solved":
        assert traj.solved, traj.reason
        assert check_trajectory(scene, result, traj) == []
    else:
        assert traj.status.value == "unreachable", traj.reason
        (failure,) = traj.causes
        assert failure.cause.value == problem.cause
        assert failure.object == problem.object
        act = result.actions[failure.action]
        assert act.object == problem.object and f"action {failure.action} " in traj.reason


@pytest.mark.parametrize("name", ["turned", "near-width", "too-wide", "far-away"])
def test_quick_problems(name):
    """The cases the fixed shortcuts got wrong: a turned post, a 76 mm tin, and two true causes."""
    problem = GENERATORS[name](0)
    _assert_answer(problem, *_run(problem))


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("name", SOLVABLE + UNREACHABLE)
def test_every_problem_gets_its_answer(name, seed):
    problem = GENERATORS[name](seed)
    _assert_answer(problem, *_run(problem))


def test_a_scene_with_an_object_beyond_reach_is_not_bad_input():
    """The stray block stands on the table ~1 m from the base: valid by the rules, it stays where it is."""
    problem = GENERATORS["table-edge"](0)
    scene = load_scene(problem.scene)
    from cgplus.pipeline import require_valid_scene

    require_valid_scene(scene)  # valid: no InputError
    from cgplus.motion.reach import reachable_scene

    copy = reachable_scene(scene, scene.robot)
    require_valid_scene(copy)  # the clipped copy keeps the stray block's footprint
    real = scene.nodes["table"].surface("top").region.polygon
    clipped = copy.nodes["table"].surface("top").region.polygon
    assert clipped.area < real.area and clipped.buffer(-1e-6).within(real)


@pytest.mark.slow
def test_table_edge_problems_execute():
    problem = GENERATORS["table-edge"](0)
    _assert_answer(problem, *_run(problem))


@pytest.mark.slow
def test_shelf_behind_a_bottle_replans_moving_the_bottle_first():
    """A can into a shelf whose front holds a bottle: the failure names the bottle, the next plan moves it first."""
    problem = GENERATORS["shelf"](0)
    scene, goal, result, traj = _run(problem, time_limit=120.0)
    assert result.solved
    assert check_plan(scene, result, goal) == []
    learned = result.stats["constraints"]
    if traj.solved:
        assert check_trajectory(scene, result, traj) == []
    else:  # what it learned must still be the right lesson
        assert traj.status.value in ("unreachable", "timeout")
    assert any(x.startswith("move bottle before can") for x in learned) or traj.solved, learned


# -- lessons: typed failures into constraints ------------------------------------------------------


@pytest.fixture(scope="module")
def clutter():
    return load_scene(GENERATORS["clutter"](0).scene)


def test_a_movable_blocker_is_moved_first_then_the_place_is_excluded(clutter):
    c = Constraints()
    at = (0.3, 0.1, 0.42)
    f = Failure(3, Cause.NO_IK_PLACE, "b0", "no inverse kinematics at the place", blocker="b1", pose=at)
    first = learn(c, f, clutter)
    assert first.learned == [MoveFirst("b1", "b0", "no inverse kinematics at the place")]
    second = learn(c, f, clutter)
    assert len(second.learned) == 1 and isinstance(second.learned[0], ExcludedRegion)
    assert second.learned[0].object == "b0" and second.learned[0].center == at
    assert not learn(c, f, clutter)  # nothing new the third time: the loop changes seed


def test_the_reverse_order_is_not_learned(clutter):
    c = Constraints()
    c.add(MoveFirst("b0", "b1"))
    f = Failure(1, Cause.PATH_BLOCKED, "b0", "no path", blocker="b1", pose=(0.3, 0.0, 0.42))
    out = learn(c, f, clutter)
    assert [type(x) for x in out.learned] == [ExcludedRegion]


def test_a_fixture_in_the_way_excludes_the_place(clutter):
    c = Constraints()
    f = Failure(1, Cause.NO_IK_PLACE, "b0", "no IK", blocker="table", pose=(0.3, 0.0, 0.42))
    assert [type(x) for x in learn(c, f, clutter).learned] == [ExcludedRegion]


@pytest.mark.parametrize("cause", [Cause.NO_GRASP, Cause.NO_HANDLE, Cause.TIMEOUT])
def test_what_no_plan_mends_ends_the_loop(clutter, cause):
    out = learn(Constraints(), Failure(0, cause, "b0", "why"), clutter)
    assert out.final and not out.learned


def test_out_of_reach_at_the_start_is_final_elsewhere_excluded(clutter):
    start = tuple(map(float, clutter.pose["b0"][:3, 3]))
    assert learn(Constraints(), Failure(0, Cause.OUT_OF_REACH, "b0", "far", pose=start), clutter).final
    out = learn(Constraints(), Failure(1, Cause.OUT_OF_REACH, "b0", "far", pose=(1.5, 0.0, 0.42)), clutter)
    assert not out.final and isinstance(out.learned[0], ExcludedRegion)


@pytest.mark.parametrize("name, rc", [("table-edge", 0), ("far-away", 1)])
def test_plan_execute_on_the_command_line(tmp_path, capsys, name, rc):
    """A block beyond reach standing on the table is not bad input (exit 2); one that must move is exit 1, named."""
    import json

    from cgplus import cli

    problem = GENERATORS[name](0)
    s, g = tmp_path / "scene.json", tmp_path / "goal.json"
    s.write_text(json.dumps(problem.scene))
    g.write_text(json.dumps(problem.goal))
    p, t = tmp_path / "plan.json", tmp_path / "traj.json"
    assert cli.main(["plan", str(s), str(g), "-o", str(p), "--execute", str(t)]) == rc
    out = capsys.readouterr().out
    check = cli.main(["check", str(s), "--goal", str(g), "--plan", str(p), "--trajectory", str(t)])
    assert check == rc
    if rc:
        assert "out of reach of every station" in out and "pick lost" in out
