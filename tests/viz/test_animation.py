"""Animations of a plan's replay (``cgplus simulate --gif``): the GIF writer lives in ``viz``, not ``sim``."""

import ast
from pathlib import Path

import numpy as np
import pytest

import cgplus
from cgplus.viz import animate_plan
from cgplus.viz.palette import scene_colors
from cgplus.viz.render import open_world
from sim import scenes


def test_sim_never_imports_viz():
    # viz draws with the simulator's renderer; sim must not depend back on viz (no import cycle)
    sim = Path(cgplus.__file__).parent / "sim"
    for f in sim.glob("*.py"):
        for n in ast.walk(ast.parse(f.read_text())):
            if isinstance(n, ast.ImportFrom):
                mod = "." * n.level + (n.module or "")
                assert "viz" not in mod.split("."), (f.name, mod)
            elif isinstance(n, ast.Import):
                assert not any("viz" in a.name.split(".") for a in n.names), f.name


def test_bodies_take_the_colours_they_are_given():
    from cgplus.sim.bullet import DEFAULT_COLOR, BulletScene

    g = scenes.cabinet_scene()
    with open_world(g) as world:
        assert world.color == scene_colors(g)
    some = next(iter(g.nodes))
    with BulletScene(g, visual=True, colors={some: (1.0, 0.0, 0.0)}) as world:
        assert world.color[some] == (1.0, 0.0, 0.0)
        assert all(c == DEFAULT_COLOR for o, c in world.color.items() if o != some)


def test_an_animation_is_a_gif(tmp_path):
    with pytest.raises(ValueError, match="GIF"):
        animate_plan(scenes.table_scene(), scenes.restack_plan(), tmp_path / "replay.png", settle_steps=1)
    assert list(tmp_path.iterdir()) == []


def test_gif_has_a_frame_per_step(tmp_path):
    from PIL import Image

    out = tmp_path / "replay.gif"
    report = animate_plan(scenes.table_scene(), scenes.restack_plan(), out, settle_steps=60)
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == report.frames > 1
    assert [p.name for p in tmp_path.iterdir()] == ["replay.gif"]  # no temp file left


def test_gif_shows_the_inside_of_the_drawer_beside_the_scene(tmp_path):
    from PIL import Image

    from cgplus.viz.animation import GIF_SIZE
    from cgplus.viz.palette import scene_colors

    g = scenes.wardrobe_scene()
    out = tmp_path / "replay.gif"
    report = animate_plan(g, scenes.wardrobe_plan(), out, settle_steps=30)
    # settling, the initial scene, one frame per open / pick / close and two per place
    assert report.frames == 2 + 3 + 2
    cup = np.array(scene_colors(g)["cup"]) * 255
    with Image.open(out) as im:
        assert im.width == 2 * GIF_SIZE[0] + 4
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
    closeup = first[22:, GIF_SIZE[0] + 4 :].reshape(-1, 3).astype(float)
    ratio = closeup / (closeup.sum(axis=1, keepdims=True) + 1e-9)
    # the cup, standing in the drawer behind its front wall, shows in the close-up
    assert (np.abs(ratio - cup / cup.sum()).max(axis=1) < 0.04).sum() > 100


def test_gif_without_containers_has_one_panel(tmp_path):
    from PIL import Image

    from cgplus.viz.animation import GIF_SIZE

    out = tmp_path / "replay.gif"
    animate_plan(scenes.table_scene(), scenes.restack_plan(), out, settle_steps=10)
    with Image.open(out) as im:
        assert im.size == (GIF_SIZE[0], GIF_SIZE[1] + 22)


@pytest.mark.slow
def test_wardrobe_example_gif_stays_small(tmp_path):
    from cgplus import load_example
    from cgplus.pipeline import plan

    scene, goal = load_example("wardrobe")
    result = plan(scene, goal, seed=0, time_limit=120)
    out = tmp_path / "plan.gif"
    report = animate_plan(scene, result, out)
    assert report.ok, report.lines()
    assert report.frames <= 60
    assert out.stat().st_size < 2_000_000
