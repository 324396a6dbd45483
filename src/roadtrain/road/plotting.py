"""Plan-view figure of a road with its lanes and markings (matplotlib imported lazily)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from roadtrain.errors import require_extra
from roadtrain.road.lanes import LaneKind, Marking, MarkingType

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from roadtrain.road.road import Road

__all__ = ["plot_road"]

_FILL = {LaneKind.DRIVING: "0.80", LaneKind.SHOULDER: "0.90"}


def _line_style(marking: Marking) -> str | None:
    if marking.type in (MarkingType.NONE, MarkingType.GRASS, MarkingType.CURB):
        return None
    return "--" if marking.type.value.startswith("broken") else "-"


def plot_road(
    road: Road, ax: Axes | None = None, *, step: float = 2.0, show_reference: bool = True
) -> Axes:
    """Draw ``road`` in plan view: lane surfaces, markings and the reference line.

    Parameters
    ----------
    road
        The road to draw.
    ax
        Axes to draw into; a new figure is made if omitted.
    step
        Spacing of the drawn points along the road [m].
    show_reference
        Also draw the reference line (thin, dotted).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn into (equal aspect, metres).
    """
    require_extra("matplotlib", "plots", "plotting a road")
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    ends = [sec.s for sec in road.lane_sections[1:]] + [road.length]
    for sec, end in zip(road.lane_sections, ends, strict=True):
        s = np.linspace(sec.s, end, max(2, math.ceil((end - sec.s) / step) + 1))
        for lane in sec.lanes:
            inner = road.lane_border_offset(lane.id - (1 if lane.id > 0 else -1), s)
            outer = road.lane_border_offset(lane.id, s)
            xi, yi = road.to_global(s, inner)
            xo, yo = road.to_global(s, outer)
            colour = _FILL.get(lane.kind, "0.95")
            ax.fill(np.r_[xi, xo[::-1]], np.r_[yi, yo[::-1]], color=colour, lw=0)
            style = _line_style(lane.marking)
            if style is not None:
                ax.plot(xo, yo, style, color="k", lw=0.8)
        style = _line_style(sec.centre_marking)
        if style is not None:
            xc, yc = road.to_global(s, road.lane_offset.value(s))
            ax.plot(xc, yc, style, color="k", lw=0.8)
    if show_reference:
        s = np.linspace(0.0, road.length, max(2, math.ceil(road.length / step) + 1))
        xr, yr = road.reference_line.position(s)
        ax.plot(xr, yr, ":", color="tab:blue", lw=0.6)
    ax.set_aspect("equal")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    return ax
