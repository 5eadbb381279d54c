"""Graph drawings: layout invariants, proximal pairs, surface lists, edit highlights."""

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cgplus.graph import ROOT
from cgplus.problem import apply_action
from cgplus.viz.graph_plot import (
    DELETED,
    INSERTED,
    STATUS_CHANGED,
    draw_contact_graph,
    draw_plan_graphs,
    edit_highlights,
    proximal_pairs,
    surface_lines,
    tree_layout,
)
from sim import scenes
from sim.scenes import TABLE_TOP, at


def _axes(n=1):
    fig = Figure(figsize=(4 * n, 4))
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(1, n, i + 1) for i in range(n)]


@pytest.mark.parametrize("make", [scenes.table_scene, scenes.wardrobe_scene])
def test_tree_layout_is_a_tidy_tree(make):
    g = make()
    pos = tree_layout(g)
    assert set(pos) == {ROOT, *g.nodes}
    assert len(set(pos.values())) == len(pos)  # no two nodes on top of each other
    for o in g.nodes:
        assert pos[o][1] == -g.depth(o)
        kids = g.children(o)
        if kids:
            xs = sorted(pos[c][0] for c in kids)
            assert pos[o][0] == pytest.approx((xs[0] + xs[-1]) / 2)


def test_children_are_ordered_as_in_the_world():
    pos = tree_layout(scenes.table_scene())
    assert pos["a"][0] < pos["b"][0]  # a stands at x = -0.3, b at +0.3


def test_proximal_pairs_are_near_and_not_related():
    g = scenes.table_scene()
    assert proximal_pairs(g) == []
    g.pose["a"] = at(0.3 - 0.11 - 0.005, 0, TABLE_TOP + 0.05)  # 5 mm from b
    assert proximal_pairs(g) == [("a", "b")]
    g.pose["a"] = at(0.3 - 0.11 - 0.02, 0, TABLE_TOP + 0.05)  # 2 cm from b
    assert proximal_pairs(g) == []


def test_surface_lines_summarise_auto_surfaces():
    g = scenes.wardrobe_scene()
    assert surface_lines(g, "box") == ["6 surfaces (auto)"]
    assert surface_lines(g, "cup") == ["0:+z (support)", "0:-z (support)"]
    assert surface_lines(g, "cone") == ["no surfaces"]
    assert surface_lines(g, "wardrobe") == ["inside (contain)", "shelf (contain)", "top (support)"]
    assert surface_lines(g, ROOT) == ["ground (support)"]


def test_drawing_labels_every_node_and_edge():
    g = scenes.wardrobe_scene()
    fig, (ax,) = _axes()
    draw_contact_graph(g, ax, highlight=["cup"], title="wardrobe")
    texts = [t.get_text() for t in ax.texts]
    assert "scene" in texts and "drawer\n[closed]" in texts and "wardrobe\n[opened]" in texts
    assert texts.count("inside") == 3 and "shelf" in texts and "top" in texts
    assert ax.get_title() == "wardrobe"
    fig.canvas.draw()


def test_drawing_without_axes_and_with_a_held_object():
    g = scenes.table_scene()
    apply_action(g, scenes.restack_plan().actions[0])
    ax = draw_contact_graph(g)
    assert tree_layout(g)["c"][1] == -1.0
    ax.figure.canvas.draw()


def test_class_is_shown_when_it_differs_from_the_id():
    fig, (ax,) = _axes()
    draw_contact_graph(scenes.table_scene(), ax)
    assert "a\n(box)" in [t.get_text() for t in ax.texts]


def test_edit_highlights_of_a_restack():
    g0 = scenes.table_scene()
    g1 = g0.copy()
    for a in scenes.restack_plan().actions:
        apply_action(g1, a)
    g1.set_status("table", "opened")  # a status change, only to see it marked
    deleted, inserted, status = edit_highlights(g0, g1)
    assert deleted == {"c": DELETED} and inserted == {"c": INSERTED}
    assert status == {"table": STATUS_CHANGED}
    fig, axes = _axes(2)
    draw_plan_graphs(g0, g1, axes)
    fig.canvas.draw()


def test_bad_highlight_is_an_error():
    with pytest.raises(ValueError, match="highlight"):
        draw_contact_graph(scenes.table_scene(), highlight=3)


def test_a_deep_stack_is_drawn_at_a_bounded_size():
    from cgplus.io import load_scene
    from cgplus.viz.graph_plot import MAX_FIGURE_INCHES, figure_size

    objects = [{"id": "b0", "pose": {"xyz": [0, 0, 0.01]}, "geometry": [{"type": "box", "size": [0.1, 0.1, 0.02]}]}]
    for i in range(1, 300):
        objects.append(
            {
                "id": f"b{i}",
                "parent": f"b{i - 1}",
                "surface": "0:+z",
                "pose": {"xyz": [0, 0, 0.01 + 0.02 * i]},
                "geometry": [{"type": "box", "size": [0.1, 0.1, 0.02]}],
            }
        )
    objects[0].update(parent="scene", surface="ground")
    g = load_scene({"format": "cgplus-scene/1", "objects": objects})
    w, h = figure_size(g)
    assert max(w, h) <= MAX_FIGURE_INCHES + 1e-9 and min(w, h) > 0
