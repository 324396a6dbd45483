"""Dimensioned side and plan drawing of a combination (plotly), for the PBS certificate.

Geometry (straight running, ISO 8855 x forward): every unit's positions are measured from its
reference point, the centre of its first axle (:class:`roadtrain.vehicle.Unit`); coupling ``j``
joins the point ``towing_x`` of unit ``j`` to the point ``towed_x`` of unit ``j + 1``, so unit
``j + 1``'s reference lies at ``X_j + towing_x - towed_x`` on the combination's x axis (unit 0's
reference at 0). Bodies are drawn as boxes (plan: body width; side: from the axle height up to a
nominal height, since the parameter set gives no body height), axles as wheels (side) and axle
lines of the track width (plan), the CoG as a marker at its height (side).

Dimension lines carry their value as a label (``"12.34 m"``): per unit its body length, the
spacing of its consecutive axles and the positions of its coupling points from its first axle;
per combination its overall length. :func:`dimensions` returns them as data, so a test can check
every label against the parameter set.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from roadtrain.vehicle import Combination

__all__ = ["Dimension", "dimensions", "unit_offsets", "vehicle_drawing"]

#: Drawn height of a body box above the road [m] (nominal: the parameter set has no height).
_BODY_TOP = 4.0
#: Drawn wheel radius [m] (nominal).
_WHEEL = 0.5


@dataclass(frozen=True, slots=True)
class Dimension:
    """One dimension line: what it measures, its ends on the combination's x axis, its value."""

    name: str
    start: float = field(metadata={"unit": "m"})
    end: float = field(metadata={"unit": "m"})
    value: float = field(metadata={"unit": "m"})
    row: int = 0

    @property
    def label(self) -> str:
        """The text on the drawing (value to the centimetre)."""
        return f"{self.value:.2f} m"


def unit_offsets(combination: Combination) -> list[float]:
    """x of every unit's reference point (first axle) on the combination's axis [m]."""
    offsets = [0.0]
    for j, coupling in enumerate(combination.couplings):
        offsets.append(offsets[j] + coupling.towing_x - coupling.towed_x)
    return offsets


def _front(unit: Any) -> float:
    """Body front of ``unit`` [m]; a clear error for a dynamics-only unit (no body box)."""
    return unit.body_box("the dimensioned vehicle drawing")[0]


def _rear(unit: Any) -> float:
    """Body rear of ``unit`` [m]; a clear error for a dynamics-only unit (no body box)."""
    return unit.body_box("the dimensioned vehicle drawing")[1]


def dimensions(combination: Combination) -> list[Dimension]:
    """The dimension lines of the drawing (rows: 0 body lengths, 1 axle spacings, 2 coupling
    positions, 3 overall length)."""
    offsets = unit_offsets(combination)
    out: list[Dimension] = []
    for i, (u, x0) in enumerate(zip(combination.units, offsets, strict=True)):
        out.append(
            Dimension(
                f"unit {i} body length",
                x0 + _rear(u),
                x0 + _front(u),
                _front(u) - _rear(u),
                0,
            )
        )
        positions = sorted((a.position for a in u.axles), reverse=True)
        for k in range(len(positions) - 1):
            out.append(
                Dimension(
                    f"unit {i} axle spacing {k + 1}-{k + 2}",
                    x0 + positions[k + 1],
                    x0 + positions[k],
                    positions[k] - positions[k + 1],
                    1,
                )
            )
    for j, c in enumerate(combination.couplings):
        for side, unit, x_local in (("towing", j, c.towing_x), ("towed", j + 1, c.towed_x)):
            if abs(x_local) < 1e-9:
                continue
            x0 = offsets[unit]
            out.append(
                Dimension(
                    f"coupling {j} on unit {unit} ({side}) from its first axle",
                    min(x0, x0 + x_local),
                    max(x0, x0 + x_local),
                    abs(x_local),
                    2,
                )
            )
    front = max(x0 + _front(u) for u, x0 in zip(combination.units, offsets, strict=True))
    rear = min(x0 + _rear(u) for u, x0 in zip(combination.units, offsets, strict=True))
    out.append(Dimension("overall length", rear, front, front - rear, 3))
    return out


def _dimension_traces(fig: Any, dims: list[Dimension], base: float, row: int) -> None:
    for d in dims:
        y = base - 0.9 * d.row
        fig.add_scatter(
            x=[d.start, d.end],
            y=[y, y],
            mode="lines+markers",
            marker={"symbol": "line-ns", "size": 10, "line": {"width": 1.5, "color": "#333"}},
            line={"color": "#333", "width": 1},
            showlegend=False,
            hovertext=d.name,
            hoverinfo="text",
            row=row,
            col=1,
        )
        fig.add_annotation(
            x=0.5 * (d.start + d.end),
            y=y,
            text=d.label,
            showarrow=False,
            yshift=8,
            font={"size": 10},
            hovertext=d.name,
            row=row,
            col=1,
        )


def vehicle_drawing(combination: Combination) -> tuple[Any, list[Dimension]]:
    """Side view (top) and plan view (bottom) with dimension lines; returns the plotly figure
    and its :func:`dimensions`."""
    from plotly.subplots import make_subplots

    offsets = unit_offsets(combination)
    dims = dimensions(combination)
    fig = make_subplots(
        rows=2,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.08,
        subplot_titles=("side view (heights nominal but the CoG)", "plan view"),
    )
    colours = ("#345", "#a52", "#285", "#728", "#b80", "#555")
    half_widths = [0.5 * u.body_width for u in combination.units]
    for i, (u, x0) in enumerate(zip(combination.units, offsets, strict=True)):
        colour = colours[i % len(colours)]
        xs = [x0 + _rear(u), x0 + _front(u), x0 + _front(u), x0 + _rear(u)]
        bottom = 2 * _WHEEL + 0.1 * i
        fig.add_scatter(
            x=[*xs, xs[0]],
            y=[bottom, bottom, _BODY_TOP - 0.15 * i, _BODY_TOP - 0.15 * i, bottom],
            mode="lines",
            line={"color": colour},
            name=f"unit {i}: {u.name}",
            row=1,
            col=1,
        )
        cog = x0 + u.cog_x
        fig.add_scatter(
            x=[cog],
            y=[u.cog_height],
            mode="markers+text",
            marker={"symbol": "circle-cross", "size": 10, "color": colour},
            text=[f"CoG h {u.cog_height:.2f} m"],
            textposition="top center",
            showlegend=False,
            row=1,
            col=1,
        )
        w = half_widths[i]
        fig.add_scatter(
            x=[*xs, xs[0]],
            y=[-w, -w, w, w, -w],
            mode="lines",
            line={"color": colour},
            showlegend=False,
            row=2,
            col=1,
        )
        for a in u.axles:
            x = x0 + a.position
            fig.add_shape(
                type="circle",
                x0=x - _WHEEL,
                x1=x + _WHEEL,
                y0=0.0,
                y1=2 * _WHEEL,
                line={"color": colour},
                row=1,
                col=1,
            )
            fig.add_scatter(
                x=[x, x],
                y=[-0.5 * a.track_width, 0.5 * a.track_width],
                mode="lines",
                line={"color": colour, "width": 4},
                showlegend=False,
                hovertext=f"unit {i} axle at {a.position:+.2f} m",
                hoverinfo="text",
                row=2,
                col=1,
            )
    for j, c in enumerate(combination.couplings):
        x = offsets[j] + c.towing_x
        fig.add_scatter(
            x=[x],
            y=[0.0],
            mode="markers",
            marker={"symbol": "diamond", "size": 9, "color": "black"},
            name=f"coupling {j} ({c.kind.value})" if j == 0 else None,
            showlegend=j == 0,
            hovertext=f"coupling {j} ({c.kind.value})",
            hoverinfo="text",
            row=2,
            col=1,
        )
    width = max(half_widths)
    _dimension_traces(fig, dims, -width - 0.8, 2)
    fig.update_yaxes(scaleanchor="x", scaleratio=1, row=1, col=1, title_text="z [m]")
    fig.update_yaxes(scaleanchor="x", scaleratio=1, row=2, col=1, title_text="y [m]")
    fig.update_xaxes(title_text="x [m] (first axle of unit 0 at 0, forward positive)", row=2)
    fig.update_layout(height=620, title=f"{combination.name}: dimensions", legend={"x": 1.01})
    return fig, dims
