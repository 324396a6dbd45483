"""A PBS assessment as a section of the shared interactive report: table with levels, figures."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from roadtrain.viz.report import Section

if TYPE_CHECKING:
    from roadtrain.pbs import AssessmentReport

__all__ = ["lane_change_ay_figure", "lane_change_paths_figure", "pbs_rows", "pbs_section"]


def pbs_rows(report: AssessmentReport) -> list[dict[str, Any]]:
    """One row per standard: name, value, unit, limits, level, status, note."""
    rows = []
    for r in report:
        limit = "-"
        if r.limit is not None:
            limit = f"{r.limit.comparison.value} " + " / ".join(f"{v:g}" for v in r.limit.levels)
        rows.append(
            {
                "standard": r.name,
                "manoeuvre": r.manoeuvre,
                "value": float("nan") if r.value is None else float(r.value),
                "unit": r.unit,
                "limit (L1 / L2 / ...)": limit,
                "level": "-" if r.level is None else r.level,
                "status": r.status.value,
                "note": r.message[:120],
            }
        )
    return rows


def _trace(report: AssessmentReport, name: str) -> Any | None:
    for r in report:
        if name in r.trace:
            return r.trace[name]
    return None


def lane_change_paths_figure(lane: Any) -> Any:
    """Plotly figure of the first and the last axle's paths in a lane change (the simulation
    result ``lane``, channels ``axle_x_i_k`` / ``axle_y_i_k`` [m]; cf. thesis fig. 4.4)."""
    import plotly.graph_objects as go

    n = lane.n_units
    last = max(int(k.rsplit("_", 1)[1]) for k in lane.channels if k.startswith(f"axle_y_{n - 1}_"))
    fig = go.Figure()
    fig.add_scatter(x=lane["axle_x_0_0"], y=lane["axle_y_0_0"], name="first axle")
    fig.add_scatter(
        x=lane[f"axle_x_{n - 1}_{last}"],
        y=lane[f"axle_y_{n - 1}_{last}"],
        name="last axle",
        line={"dash": "dash"},
    )
    fig.update_layout(
        height=340,
        title="Lane change: first- and last-axle paths (cf. thesis fig. 4.4)",
        xaxis_title="x [m]",
        yaxis_title="y [m]",
    )
    return fig


def lane_change_ay_figure(lane: Any) -> Any:
    """Plotly figure of each unit's CoG lateral acceleration ``ay_i`` [m/s^2] in a lane
    change (the simulation result ``lane``)."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for i in range(lane.n_units):
        fig.add_scatter(x=lane.time, y=np.asarray(lane[f"ay_{i}"]), name=f"unit {i}")
    fig.update_layout(
        height=340,
        title="Lane change: lateral acceleration of each unit (CoG)",
        xaxis_title="t [s]",
        yaxis_title="a_y [m/s²]",
    )
    return fig


def pbs_section(report: AssessmentReport) -> Section:
    """The assessment: the table (``table#pbs-table``) and the lane-change figures."""
    c = report.combination
    level = report.network_level
    section = Section(f"PBS assessment: {c.name} ({report.scheme.value})", anchor="pbs")
    section.text(
        f"Network level reached: {level if level is not None else 'none'}. "
        f"{c.n_units} units, {c.total_mass / 1000:.1f} t, {c.total_length:.2f} m. "
        f"Source: {c.source}"
    )
    section.table(pbs_rows(report), table_id="pbs-table", row_class="status")
    lane = _trace(report, "lane_change")
    if lane is not None:
        section.figure(lane_change_paths_figure(lane), "pbs-lane-change-paths")
        section.figure(lane_change_ay_figure(lane), "pbs-lane-change-ay")
    return section
