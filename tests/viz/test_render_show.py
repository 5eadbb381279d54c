"""Scene renders and the summary PNGs of ``cgplus show``."""

import numpy as np
import pytest
from PIL import Image

from cgplus.viz import render_scene, show_plan, show_scene
from cgplus.viz.palette import class_color, node_color
from cgplus.viz.show import action_lines
from sim import scenes


def test_render_has_the_right_shape_and_content():
    g = scenes.wardrobe_scene()
    rgb = render_scene(g, 160, 120)
    assert rgb.shape == (120, 160, 3) and rgb.dtype == np.uint8
    assert rgb.reshape(-1, 3).std(axis=0).max() > 20
    # the cup shows up in its class colour (shaded, so compare hues loosely)
    cup = np.array(class_color("cup")) * 255
    ratio = rgb.reshape(-1, 3) / (rgb.reshape(-1, 3).sum(axis=1, keepdims=True) + 1e-9)
    target = cup / cup.sum()
    assert (np.abs(ratio - target).max(axis=1) < 0.04).sum() > 5


def test_render_rejects_empty_sizes():
    with pytest.raises(ValueError, match="width"):
        render_scene(scenes.table_scene(), 0, 10)


def test_colours_are_stable_and_fixtures_grey():
    g = scenes.wardrobe_scene()
    r, gr, b = node_color(g.nodes["wardrobe"])
    assert r == gr or abs(r - gr) < 0.03
    assert node_color(g.nodes["cup"]) == class_color("cup") == (0.839, 0.153, 0.157)


def test_show_scene_writes_a_png(tmp_path):
    out = tmp_path / "scene.png"
    show_scene(scenes.wardrobe_scene(), str(out))
    with Image.open(out) as im:
        assert im.format == "PNG" and im.width > 600
    assert [p.name for p in tmp_path.iterdir()] == ["scene.png"]


def test_show_plan_writes_a_png(tmp_path):
    out = tmp_path / "plan.png"
    show_plan(scenes.table_scene(), scenes.restack_plan(), str(out))
    with Image.open(out) as im:
        assert im.format == "PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.png"]


def test_action_lines_number_the_actions():
    lines = action_lines(scenes.wardrobe_plan())
    assert lines[0] == "status: solved"
    assert " 2. place cup on wardrobe:shelf" in lines
