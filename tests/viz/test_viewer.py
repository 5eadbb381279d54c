"""The browser viewer (``cgplus view``): plan steps, the viser scene, and a real headless Chromium."""

from __future__ import annotations

import dataclasses
import io
import re
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from cgplus import load_example
from cgplus.examples import get_example
from cgplus.pipeline import plan as make_plan
from cgplus.viz.palette import scene_colors

pytest.importorskip("viser")

from cgplus.viz import viewer as V


@pytest.fixture(scope="module")
def motivation():
    scene, goal = load_example("motivation")
    result = make_plan(scene, goal, seed=0, time_limit=60)
    assert result.solved
    return scene, goal, result


def test_plan_steps_replay_every_action(motivation):
    scene, _, plan = motivation
    steps = V.plan_steps(scene, plan)
    assert [s.index for s in steps] == list(range(len(plan.actions) + 1))
    last = steps[-1].graph
    for o in scene.nodes:  # the last step is the plan's goal configuration
        assert last.parent[o] == plan.goal_scene.parent[o]
        np.testing.assert_allclose(last.pose[o], plan.goal_scene.pose[o], atol=1e-9)
    assert steps[0].graph.parent == scene.parent  # the initial scene is not changed by the replay


def _broken(plan):
    """The plan with its first place moved 5 cm down: R4/R6 fail at that action."""
    i = next(k for k, a in enumerate(plan.actions) if a.type == "place")
    pose = plan.actions[i].pose.copy()
    pose[2, 3] -= 0.05
    actions = list(plan.actions)
    actions[i] = dataclasses.replace(actions[i], pose=pose)
    return dataclasses.replace(plan, actions=actions), i


def test_viewer_moves_objects_and_boxes_violations(motivation):
    scene, goal, plan = motivation
    bad, i = _broken(plan)
    viewer = V.SceneViewer(scene, bad, goal, port=0)
    try:
        assert set(viewer._frames) == set(scene.nodes)
        moved = {o for o in scene.nodes if not np.allclose(plan.goal_scene.pose[o], scene.pose[o])}
        assert moved and len(viewer._ghosts) == len(moved)
        assert viewer.violations and min(v.action for v in viewer.violations) == i
        viewer.go_to(i + 1)
        g = viewer.steps[i + 1].graph
        for o, frame in viewer._frames.items():
            np.testing.assert_allclose(frame.position, g.pose[o][:3, 3], atol=1e-6)
        assert viewer._violation_nodes, "the objects of the violation are boxed in red"
        assert viewer.steps[i + 1].violations and "R" in viewer.problems.content
        viewer.go_to(0)
        assert not viewer._violation_nodes
        assert viewer.slider.value == 0 and viewer.graph.image.ndim == 3
        assert all(f"**{o}**" in viewer.tree.content for o in scene.nodes)
    finally:
        viewer.close()


# -- a real browser -----------------------------------------------------------------
def _chromium() -> str:
    """Chromium for the browser tests (``make chromium`` installs it, as ``make test`` does), else skip."""
    from cgplus.viz.browser import BrowserUnavailable, find_browser

    try:
        return find_browser()
    except BrowserUnavailable as exc:
        pytest.skip(f"no headless Chromium to open the viewer with (make chromium installs it): {exc}")


def _shows_the_scene(png: bytes, scene) -> None:
    """Not a blank page: many non-background pixels, and the colours of the scene's movable objects."""
    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), float).reshape(-1, 3)
    assert (np.abs(rgb - 255).max(axis=1) > 30).mean() > 0.05, "the page is (nearly) blank"
    ratio = rgb / (rgb.sum(axis=1, keepdims=True) + 1e-9)
    colors = scene_colors(scene)
    for o in (o for o, n in scene.nodes.items() if n.movable):
        target = np.array(colors[o]) / sum(colors[o])
        assert (np.abs(ratio - target).max(axis=1) < 0.03).sum() > 50, f"{o} is not on the page"


def _cli(*argv) -> list[str]:
    return [sys.executable, "-m", "cgplus.cli", *map(str, argv)]


def _files(tmp_path, motivation):
    from cgplus.io import save_goal, save_plan, save_scene

    scene, goal, plan = motivation
    save_scene(scene, tmp_path / "scene.json")
    save_goal(goal, tmp_path / "goal.json")
    save_plan(plan, tmp_path / "plan.json")
    return tmp_path / "scene.json", tmp_path / "goal.json", tmp_path / "plan.json"


@pytest.mark.slow
def test_served_page_in_headless_chromium_shows_the_scene(tmp_path, motivation):
    from cgplus.viz.browser import capture_page, headless_browser

    _chromium()
    scene_f, goal_f, plan_f = _files(tmp_path, motivation)
    proc = subprocess.Popen(
        _cli("view", plan_f, "--scene", scene_f, "--goal", goal_f, "--port", 0),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        url = re.search(r"http://\S+", line)
        assert url, f"no URL printed: {line!r} {proc.stderr.read() if proc.poll() is not None else ''}"
        with headless_browser(url.group(0), 1200, 800) as port:
            deadline = time.monotonic() + 240  # software WebGL on a busy machine
            while True:  # the page draws once the websocket has delivered the scene
                png = capture_page(port, timeout=60)
                try:
                    _shows_the_scene(png, motivation[0])
                    break
                except AssertionError:
                    if time.monotonic() > deadline:
                        raise
                    time.sleep(2)
        assert proc.poll() is None, "the viewer serves until interrupted"
    finally:
        proc.terminate()
        proc.communicate(timeout=30)


@pytest.mark.slow
def test_screenshot_option_writes_the_page(tmp_path, motivation):
    _chromium()
    scene_f, goal_f, plan_f = _files(tmp_path, motivation)
    out = tmp_path / "view.png"
    r = subprocess.run(
        _cli("view", plan_f, "--scene", scene_f, "--goal", goal_f, "--port", 0, "--screenshot", out, "--timeout", 240),
        capture_output=True,
        text=True,
        timeout=300,  # software WebGL on a busy 2-core machine: a minute or more
    )
    assert r.returncode == 0, r.stderr
    assert f"screenshot written to {out}" in r.stdout and "viser" not in r.stdout
    _shows_the_scene(out.read_bytes(), motivation[0])


def test_a_door_swings_with_the_steps():
    from cgplus.errors import Status
    from cgplus.examples.articulated import door_scene
    from cgplus.graph.articulation import joint_transform
    from cgplus.io import load_scene
    from cgplus.problem import Action, Plan

    scene = load_scene(door_scene())
    plan = Plan(Status.SOLVED, actions=[Action("open", "cabinet")])
    viewer = V.SceneViewer(scene, plan, port=0)
    try:
        door = viewer._moving["cabinet"]
        np.testing.assert_allclose(door.position, 0, atol=1e-9)
        viewer.go_to(1)
        T = joint_transform(scene.nodes["cabinet"].joint, scene.nodes["cabinet"].joint.opened)
        wxyz, pos = V._wxyz_position(T)
        np.testing.assert_allclose(door.position, pos, atol=1e-6)
        assert abs(abs(np.dot(door.wxyz, wxyz)) - 1) < 1e-6
    finally:
        viewer.close()


def test_a_scene_alone_has_no_slider_and_shows_its_violations():
    from cgplus.io import load_scene

    doc = get_example("motivation")[0]
    box = next(o for o in doc["objects"] if o["id"] == "box")
    box["pose"]["xyz"][2] -= 0.03  # sunk 3 cm into its support: R4 and R6
    viewer = V.SceneViewer(load_scene(doc), port=0)
    try:
        assert viewer.slider is None and len(viewer.steps) == 1
        assert viewer.violations and all(v.action is None for v in viewer.violations)
        assert viewer._violation_nodes and "box" in viewer.problems.content
    finally:
        viewer.close()


def test_view_bad_input_is_one_line_exit_2(tmp_path, capsys, motivation):
    from cgplus.cli import main

    scene_f, _, plan_f = _files(tmp_path, motivation)
    assert main(["view", str(scene_f), "--screenshot", str(tmp_path / "no" / "x.png")]) == 2
    assert main(["view", str(scene_f), "--trajectory", str(plan_f)]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 2 and "does not exist" in err[0] and "needs a plan" in err[1]


@pytest.mark.slow
def test_the_arm_carries_the_held_object_along_its_trajectory():
    pytest.importorskip("yourdfpy")
    from cgplus.geometry import transforms as tf
    from cgplus.pipeline import plan_and_execute

    scene, goal = load_example("tabletop-panda")
    plan, traj = plan_and_execute(scene, goal, seed=0, time_limit=120)
    assert plan.solved and traj is not None and traj.solved
    viewer = V.SceneViewer(scene, plan, goal, trajectory=traj, port=0)
    try:
        arm = viewer.robot
        first = traj.segments[0]  # drawn where the trajectory starts, before its slider moves
        np.testing.assert_allclose(arm.base.position, np.asarray(scene.robot.bases[first.base])[:3, 3], atol=1e-9)
        transfer = [k for k, (i, _, _) in enumerate(arm.samples) if traj.segments[i].kind == "transfer"]
        k = transfer[len(transfer) // 2]
        arm.slider.value = k
        seg = traj.segments[arm.samples[k][0]]
        o = seg.holding.object
        T = arm._tool(np.asarray(scene.robot.bases[seg.base], float)) @ np.asarray(seg.holding.grasp, float)
        np.testing.assert_allclose(viewer._frames[o].position, T[:3, 3], atol=1e-6)
        assert viewer.slider.value == seg.action == viewer.shown  # the step slider follows the arm
        arm.slider.value = len(arm.samples) - 1  # the end: every object where the plan leaves it
        last = viewer.steps[-1].graph
        for obj, frame in viewer._frames.items():
            np.testing.assert_allclose(frame.position, tf.apply(last.pose[obj], np.zeros((1, 3)))[0], atol=1e-6)
    finally:
        viewer.close()


def test_labels_of_what_is_in_a_container_are_listed_on_the_container():
    scene, goal = load_example("wardrobe")
    viewer = V.SceneViewer(scene, port=0)
    try:
        inside = [o for o in scene.nodes if scene.containers_of(o) and scene.nodes[o].movable]
        assert inside
        for o in inside:
            assert not viewer._labels[o].visible
            assert any(o in viewer._labels[c].text and viewer._labels[c].visible for c in scene.containers_of(o))
        assert all(viewer._labels[o].visible for o in scene.nodes if o not in inside)
    finally:
        viewer.close()


def test_the_camera_option_places_the_camera():
    scene, _ = load_example("motivation")
    viewer = V.SceneViewer(scene, port=0)
    try:
        viewer.look_from((2.0, -1.0, 1.5))
        np.testing.assert_allclose(viewer.server.initial_camera.position, (2.0, -1.0, 1.5))
        np.testing.assert_allclose(viewer.camera[0], (2.0, -1.0, 1.5))
    finally:
        viewer.close()


def test_a_screenshot_without_chromium_is_a_missing_dependency_exit_2(tmp_path, capsys, monkeypatch, motivation):
    from cgplus.cli import main

    scene_f, _, _ = _files(tmp_path, motivation)
    monkeypatch.delenv("CGPLUS_CHROMIUM", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))  # no browser on it
    assert main(["view", str(scene_f), "--port", "0", "--screenshot", str(tmp_path / "x.png")]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and "Chromium" in err[0] and not (tmp_path / "x.png").exists()


@pytest.mark.slow
def test_a_screenshot_past_its_timeout_is_exit_1(tmp_path, motivation):
    _chromium()
    scene_f, _, _ = _files(tmp_path, motivation)
    out = tmp_path / "view.png"
    t = time.monotonic()
    r = subprocess.run(
        _cli("view", scene_f, "--port", 0, "--screenshot", out, "--timeout", "0.01"),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "within 0.01 s" in r.stderr and "Traceback" not in r.stderr and not out.exists()
    assert time.monotonic() - t < 60
