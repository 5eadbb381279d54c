"""Violin plots of benchmark times, like the paper's Fig. 4."""

from __future__ import annotations


def violin_plot(rows, path: str) -> None:
    """One panel per cgplus phase and one for the baseline's total, time against N (log scale)."""
    from .._optional import require
    from ..viz.show import save_figure

    require("matplotlib", extra="viz").use("Agg")
    plt = require("matplotlib.pyplot", extra="viz")

    panels = [
        ("cgplus", "structure_s", "structure synthesis"),
        ("cgplus", "poses_s", "pose synthesis"),
        ("cgplus", "planning_s", "task planning"),
        ("cgplus", "total_s", "cgplus total"),
        ("fast-downward", "total_s", "Fast Downward baseline total"),
    ]
    panels = [p for p in panels if any(r.method == p[0] for r in rows)]
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels), 3.4), sharey=True)
    axes = [axes] if len(panels) == 1 else axes
    sizes = sorted({r.n for r in rows})
    for ax, (method, col, title) in zip(axes, panels):
        data, pos = [], []
        for i, n in enumerate(sizes):
            v = [max(getattr(r, col), 1e-5) for r in rows if r.method == method and r.n == n]
            if v:
                data.append(v)
                pos.append(i)
        if data:
            parts = ax.violinplot(data, positions=pos, showmedians=True, widths=0.8)
            for b in parts["bodies"]:
                b.set_alpha(0.5)
        ax.set_xticks(range(len(sizes)), [str(n) for n in sizes])
        ax.set_yscale("log")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("number of plates N")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("seconds")
    fig.tight_layout()
    try:
        save_figure(fig, path, dpi=120)
    finally:
        plt.close(fig)
