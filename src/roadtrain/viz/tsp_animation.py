"""Animation of a TSP drive: road edges, road users, the combination's units and the predicted
candidate paths of each cycle (matplotlib, imported lazily; GIF through Pillow)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from roadtrain.errors import require_extra

__all__ = ["animate_drive"]


def animate_drive(result: Any, samples: Any, path: Path, *, every: int = 2, fps: int = 10) -> Path:
    """Write an animation of ``result`` (:class:`roadtrain.tsp.loop.DriveResult`) on the road
    ``samples`` (:class:`roadtrain.driver.RoadSamples`) to ``path`` (.gif)."""
    require_extra("matplotlib", "plots", "the drive animation (--animate)")
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone
    from matplotlib.patches import Polygon

    from roadtrain.geometry import corners_of_boxes

    fig = Figure(figsize=(10, 3))
    ax = fig.subplots()
    h = samples.heading
    right = samples.centre[0] - 0.5 * samples.width[0]
    left = samples.centre[-1] + 0.5 * samples.width[-1]
    for d in (right, left):
        ax.plot(samples.x - d * np.sin(h), samples.y + d * np.cos(h), "k-", lw=1)
    for k in range(len(samples.lane_ids) - 1):
        d = samples.centre[k] + 0.5 * samples.width[k]
        ax.plot(samples.x - d * np.sin(h), samples.y + d * np.cos(h), "k--", lw=0.5)
    ax.set_aspect("equal")
    patches: list[Any] = []
    lines: list[Any] = []
    frames = range(0, len(result.times), every)

    def draw(i: int) -> list[Any]:
        for p in patches + lines:
            p.remove()
        patches.clear()
        lines.clear()
        for box in corners_of_boxes(result.unit_boxes[i]):
            patches.append(ax.add_patch(Polygon(box, closed=True, fc="tab:blue", ec="k")))
        for box in (
            corners_of_boxes(result.traffic_boxes[i]) if len(result.traffic_boxes[i]) else []
        ):
            patches.append(ax.add_patch(Polygon(box, closed=True, fc="tab:orange", ec="k")))
        for path_xy in result.predicted_paths[i]:
            (line,) = ax.plot(path_xy[:, 0], path_xy[:, 1], "-", lw=0.8, alpha=0.6)
            lines.append(line)
        x0 = result.unit_boxes[i][0, 0]
        ax.set_xlim(x0 - 80.0, x0 + 220.0)
        ax.set_ylim(float(np.min(right)) - 5.0, float(np.max(left)) + 5.0)
        ax.set_title(f"t = {result.times[i]:.1f} s   {result.chosen[i]}")
        return patches + lines

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    path = Path(path)
    anim.save(path, writer=PillowWriter(fps=fps))
    return path
