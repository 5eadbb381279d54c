"""Pictures of contact graphs, scenes and plans (matplotlib Agg, PyBullet TinyRenderer)."""

from .animation import animate_plan
from .graph_plot import draw_contact_graph, draw_plan_graphs
from .render import render_scene
from .show import show_plan, show_scene

__all__ = ["animate_plan", "draw_contact_graph", "draw_plan_graphs", "render_scene", "show_plan", "show_scene"]
