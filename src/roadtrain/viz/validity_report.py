"""Model-validity report: which runs left their model's validity range, and through which channels.

A section of the shared interactive report (:mod:`roadtrain.viz.report`) built from the
``violations`` / ``status`` of :class:`~roadtrain.sim.SimulationResult` (the guards of
:mod:`roadtrain.sim.validity`): a table of the runs with their status, the ranges each one left,
and per run outside its range the time histories of the channels that left it, with the limit
where the guard has one (the geometric jack-knife limit of an articulation, the steering lock).
Used by ``roadtrain simulate --report`` and by the PBS report for the standards that were not
rated because their run left the range.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from roadtrain.viz.report import Section

__all__ = ["channels_left", "validity_rows", "validity_section"]

_ARTICULATION = re.compile(r"articulation (\d+) reaches")
_AXLE = re.compile(r"unit (\d+) axle (\d+)")


def channels_left(result: Any, violation: str) -> list[str]:
    """Channel names of ``result`` that the validity message ``violation`` is about.

    The guards of :mod:`roadtrain.sim.validity` name what they check in their message: an
    articulation joint (``articulation_<i>``), the tyre slip of an axle (``slip_<unit>_<axle>``),
    the road-wheel angle (every ``steer_*``), reversing (``vx_0``), the horizontal acceleration of
    the centre of mass (every ``ay_<unit>``), non-finite channels (those that are not finite).
    """
    channels = getattr(result, "channels", {})
    names: list[str] = []
    for match in _ARTICULATION.finditer(violation):
        names.append(f"articulation_{match.group(1)}")
    if "slip" in violation:
        for unit, axle in _AXLE.findall(violation):
            names.append(f"slip_{unit}_{axle}")
    if "road-wheel angle" in violation:
        names += [k for k in channels if k.startswith("steer_")]
    if "reversing" in violation:
        names.append("vx_0")
    if "lateral acceleration" in violation or "horizontal acceleration" in violation:
        names += [k for k in channels if re.fullmatch(r"ay_\d+", k)]
    if "non-finite" in violation:
        names += [
            k for k, v in channels.items() if not np.all(np.isfinite(np.asarray(v, dtype=float)))
        ]
    seen: dict[str, None] = {}
    for name in names:
        if name in channels:
            seen.setdefault(name, None)
    return list(seen)


def validity_rows(runs: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per run: name, completed, status (``ok`` or outside the range), the ranges left
    and the channels that left them."""
    rows = []
    for name, result in runs.items():
        violations = tuple(getattr(result, "violations", ()))
        left = sorted({c for v in violations for c in channels_left(result, v)})
        rows.append(
            {
                "run": name,
                "completed": bool(getattr(result, "completed", True)),
                "status": "within range" if not violations else "outside range",
                "ranges left": "; ".join(violations) if violations else "-",
                "channels": ", ".join(left) if left else "-",
            }
        )
    return rows


def _limit_of(channel: str, combination: Any) -> float | None:
    """The guard's limit of ``channel`` in its own unit [rad], where it has one."""
    from roadtrain.sim.validity import MAX_ROAD_WHEEL_ANGLE, jackknife_limit

    if channel.startswith("steer_"):
        return MAX_ROAD_WHEEL_ANGLE
    if channel.startswith("articulation_") and combination is not None:
        limits = jackknife_limit(combination)
        i = int(channel.rsplit("_", 1)[1])
        return float(limits[i]) if i < len(limits) else None
    return None


def validity_section(
    runs: Mapping[str, Any],
    *,
    combination: Any = None,
    title: str = "Model validity",
    anchor: str = "validity",
) -> Section:
    """The validity section of ``runs`` (name -> :class:`~roadtrain.sim.SimulationResult`);
    ``combination`` (optional) gives the jack-knife limits drawn on articulation channels.

    The table has id ``validity-table``; each run outside its range adds a figure
    ``validity-<run>`` of the channels that left the range (angles in degrees).
    """
    import plotly.graph_objects as go

    section = Section(title, anchor=anchor)
    rows = validity_rows(runs)
    outside = [r for r in rows if r["status"] != "within range"]
    section.text(
        f"{len(runs)} run(s), {len(outside)} outside their model's validity range "
        "(guards of roadtrain.sim.validity, documented in docs/bad_input.md). A run outside "
        "its range is not rated."
    )
    section.table(rows, table_id="validity-table", row_class="status")
    for row in outside:
        result = runs[row["run"]]
        names = [c for c in row["channels"].split(", ") if c and c != "-"]
        if not names:
            continue
        fig = go.Figure()
        angle = all(n.startswith(("articulation_", "steer_")) for n in names)
        scale = math.degrees(1.0) if angle else 1.0
        for name in names:
            fig.add_scatter(x=result.time, y=np.asarray(result[name]) * scale, name=name)
            limit = _limit_of(name, combination)
            if limit is not None:
                for sign in (1.0, -1.0):
                    fig.add_hline(
                        y=sign * limit * scale,
                        line={"dash": "dot", "color": "red"},
                        annotation_text=f"limit {limit * scale:.1f}" if sign > 0 else None,
                    )
        fig.update_layout(
            height=320,
            title=f"{row['run']}: channels that left the range",
            xaxis_title="t [s]",
            yaxis_title="[deg]" if angle else "value (SI)",
        )
        slug = re.sub(r"[^a-z0-9]+", "-", str(row["run"]).lower()).strip("-")
        section.figure(fig, f"validity-{slug}")
    return section
