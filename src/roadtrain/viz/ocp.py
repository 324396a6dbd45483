"""Figures of the optimal-control results: G-g diagrams side by side (matplotlib Agg, lazy)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from roadtrain.errors import require_extra
from roadtrain.files import save_figure_atomic
from roadtrain.ocp.gg import GgDiagram

__all__ = ["plot_gg"]


def plot_gg(diagrams: Sequence[GgDiagram], path: Path, *, title: str = "") -> Path:
    """One G-g panel per diagram (lateral on x, longitudinal on y, thesis fig. 5.2 layout) with
    its convex hull and roundness (hull over bounding-box area)."""
    require_extra("matplotlib", "plots", "the G-g figure")
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone
    from scipy.spatial import ConvexHull, QhullError

    n = len(diagrams)
    fig = Figure(figsize=(3.6 * n, 3.8))
    axes = fig.subplots(1, n, sharex=True, sharey=True, squeeze=False)
    for ax, d in zip(axes[0], diagrams, strict=True):
        ax.plot(d.ay, d.ax, ".-", ms=3, lw=0.8)
        pts = np.column_stack((d.ay, d.ax))
        try:
            hull = ConvexHull(pts)
            loop = np.append(hull.vertices, hull.vertices[0])
            ax.plot(pts[loop, 0], pts[loop, 1], "k--", lw=0.6)
        except QhullError:
            pass
        ax.set_title(f"{d.label}\nroundness {d.roundness:.2f}", fontsize=9)
        ax.set_xlabel("lateral acceleration a_y [m/s²]")
        ax.grid(True, lw=0.3)
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.axvline(0.0, color="0.5", lw=0.5)
    axes[0][0].set_ylabel("longitudinal acceleration a_x [m/s²]")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = save_figure_atomic(fig, path, dpi=120)
    return out
