"""Cutaway close-ups of containers, and colours taken from names."""

import colorsys

import numpy as np
import pytest
from PIL import Image

from cgplus.geometry.collision import aabb
from cgplus.viz import show_scene
from cgplus.viz.palette import PALETTE, class_color, color_in_name, node_color, scene_colors
from cgplus.viz.render import interior_view, interior_views, render_interior, render_scene
from sim import scenes

PURPLE = (0.580, 0.404, 0.741)  # matplotlib tab:purple
BROWN = (0.549, 0.337, 0.294)  # tab:brown


def _pixels_like(rgb: np.ndarray, color, tol: float = 0.04) -> int:
    """Pixels whose chromaticity is within ``tol`` of ``color``'s (renders are shaded, so lightness varies)."""
    px = rgb.reshape(-1, 3).astype(float)
    ratio = px / (px.sum(axis=1, keepdims=True) + 1e-9)
    c = np.asarray(color, float)
    return int((np.abs(ratio - c / c.sum()).max(axis=1) < tol).sum())


# -- colours ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "name, expected",
    [
        ("purple_box", PURPLE),
        ("PurpleBox", PURPLE),
        ("brown-box2", BROWN),
        ("red", (0.839, 0.153, 0.157)),
        ("yellow_cup", (1.0, 1.0, 0.0)),
        ("light_blue_mug", (0.678, 0.847, 0.902)),
        ("grey_bin", (0.498, 0.498, 0.498)),
    ],
)
def test_colour_words_in_a_name_give_the_colour(name, expected):
    assert color_in_name(name) == pytest.approx(expected, abs=2e-3)


@pytest.mark.parametrize("name", ["box", "cup_3", "tank", "bored", "cabinet", "drawer", "wardrobe"])
def test_names_without_a_colour_word_give_none(name):
    assert color_in_name(name) is None


def test_node_colour_prefers_the_id_then_the_class_then_the_palette():
    g = scenes.cabinet_scene()
    assert node_color(g.nodes["purple_box"]) == pytest.approx(PURPLE, abs=2e-3)  # class "box", id purple
    assert node_color(g.nodes["cup1"]) == class_color("cup") in PALETTE
    assert class_color("green_block") == pytest.approx((0.173, 0.627, 0.173), abs=2e-3)
    r, gr, b = node_color(g.nodes["cabinet"])
    assert max(r, gr, b) - min(r, gr, b) < 0.05  # fixtures stay grey


def test_same_coloured_movables_differ_in_lightness_by_id():
    g = scenes.cabinet_scene()
    colors = scene_colors(g)
    assert colors["cup1"] == class_color("cup")  # the first by id keeps the class colour
    assert colors["cup2"] != colors["cup1"]
    hue1, light1, _ = colorsys.rgb_to_hls(*colors["cup1"])
    hue2, light2, _ = colorsys.rgb_to_hls(*colors["cup2"])
    assert hue1 == pytest.approx(hue2, abs=0.02) and abs(light1 - light2) > 0.1
    assert scene_colors(g) == colors  # stable


# -- cutaway ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "make, container, contents",
    [
        (scenes.wardrobe_scene, "drawer", ("cone", "cup")),
        (scenes.cabinet_scene, "cabinet", ("purple_box",)),
    ],
)
def test_interior_view_cuts_away_only_what_lies_over_or_in_front_of_the_contents(make, container, contents):
    g = make()
    views = interior_views(g)
    assert [v.container for v in views][:1] == [container]
    view = views[0]
    assert view.contents == contents
    assert not set(view.hidden) & set(contents)
    box = view.box
    for o, ks in view.hidden.items():
        for k in ks:
            p = g.nodes[o].primitives[k]
            lo, hi = aabb(p, g.pose[o] @ p.frame)
            assert lo[2] >= box[1, 2] - 5e-3 or hi[1] <= box[0, 1] + 5e-3, (o, k)
    # the contents lie inside the framed box
    for o in contents:
        lo, hi = g.world_aabb(o)
        assert np.all(lo >= view.aabb[0] - 1e-9) and np.all(hi <= view.aabb[1] + 1e-9)


def test_wardrobe_cutaway_opens_the_drawer_front_and_everything_above():
    view = interior_view(scenes.wardrobe_scene(), "drawer")
    assert view.hidden == {"drawer": (1,), "wardrobe": (4, 5), "book": (0,), "box": (0,)}
    assert view.title == "inside drawer (cutaway)"


def test_the_box_in_a_closed_cabinet_shows_only_in_the_interior_view():
    g = scenes.cabinet_scene()
    outside = render_scene(g, 240, 180)
    inside = render_interior(g, "cabinet", 240, 180)
    assert _pixels_like(outside, PURPLE) == 0  # the door and roof hide it
    assert _pixels_like(inside, PURPLE) > 500


def test_the_interior_of_the_wardrobe_drawer_shows_cup_and_cone():
    g = scenes.wardrobe_scene()
    rgb = render_interior(g, None, 240, 180)
    colors = scene_colors(g)
    assert _pixels_like(rgb, colors["cup"]) > 100
    assert _pixels_like(rgb, colors["cone"]) > 50


def test_hiding_is_undone_after_the_picture():
    from cgplus.sim.bullet import BulletScene, Camera
    from cgplus.viz.render import render_view

    g = scenes.cabinet_scene()
    with BulletScene(g, visual=True) as world:
        camera = Camera(world.scene_aabb(), aspect=4 / 3)
        before = world.render(camera, 120, 90)
        render_view(world, interior_view(g, "cabinet"), 120, 90)
        assert np.array_equal(world.render(camera, 120, 90), before)


def test_interior_of_a_non_container_is_an_error():
    with pytest.raises(ValueError, match="container"):
        interior_view(scenes.wardrobe_scene(), "cup")
    with pytest.raises(ValueError, match="view"):
        render_interior(scenes.table_scene(), None, 40, 30)
    assert interior_views(scenes.table_scene()) == []


def test_show_scene_adds_the_interior_panel(tmp_path):
    with_box, without = tmp_path / "cabinet.png", tmp_path / "table.png"
    show_scene(scenes.cabinet_scene(), str(with_box))
    show_scene(scenes.table_scene(), str(without))
    with Image.open(with_box) as im:
        rgb = np.asarray(im.convert("RGB"))
    assert _pixels_like(rgb, PURPLE) > 500
    with Image.open(without) as im:
        narrow = im.width
    assert rgb.shape[1] > narrow


def test_plan_interiors_look_into_the_container_the_plan_fills(tmp_path):
    from cgplus.viz import show_plan
    from cgplus.viz.show import goal_graph, plan_interiors

    g0, plan = scenes.wardrobe_scene(), scenes.wardrobe_plan()
    before, after = plan_interiors(g0, goal_graph(g0, plan))
    assert (before.container, after.container) == ("drawer", "drawer")
    assert before.contents == ("cone", "cup") and after.contents == ("cone",)
    assert plan_interiors(scenes.table_scene(), scenes.table_scene()) == []
    out = tmp_path / "plan.png"
    show_plan(g0, plan, str(out))
    with Image.open(out) as im:
        assert im.format == "PNG"
