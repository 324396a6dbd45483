"""The PBS report: a self-contained ``report.html`` (inline base64 PNG figures), ``results.json``
and the traces as Parquet, from an :class:`~roadtrain.pbs.AssessmentReport`.

Figures (issue 3): first- and last-axle paths in the lane change (as thesis figure 4.4), the
lateral acceleration of every unit in the lane change, the swept path of the 90 degree turn and
the yaw-damping decay after the pulse steer.
"""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from roadtrain.files import write_json_atomic, write_text_atomic

if TYPE_CHECKING:
    from roadtrain.pbs import AssessmentReport

__all__ = ["write_report"]


def _figure_to_base64(fig: Any) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90, bbox_inches="tight")
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _trace(report: AssessmentReport, standard: str, name: str) -> Any | None:
    for r in report:
        if r.standard == standard and name in r.trace:
            return r.trace[name]
    return None


def _figures(report: AssessmentReport) -> list[tuple[str, str]]:
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone

    def subplots(figsize: tuple[float, float]) -> tuple[Any, Any]:
        fig = Figure(figsize=figsize)
        return fig, fig.subplots()

    out: list[tuple[str, str]] = []
    lane = _trace(report, "rearward-amplification", "lane_change")
    if lane is not None:
        n = lane.n_units
        last = max(
            int(k.rsplit("_", 1)[1]) for k in lane.channels if k.startswith(f"axle_y_{n - 1}_")
        )
        fig, ax = subplots(figsize=(8, 3))
        ax.plot(lane["axle_x_0_0"], lane["axle_y_0_0"], "b-", label="first axle")
        ax.plot(
            lane[f"axle_x_{n - 1}_{last}"], lane[f"axle_y_{n - 1}_{last}"], "r--", label="last axle"
        )
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend()
        ax.set_title("Lane change: first and last axle paths (cf. thesis fig. 4.4)")
        out.append(("Lane change paths", _figure_to_base64(fig)))
        fig, ax = subplots(figsize=(8, 3))
        for i in range(n):
            ax.plot(lane.time, lane[f"ay_{i}"], label=f"unit {i}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("a_y [m/s²]")
        ax.legend()
        ax.set_title("Lane change: lateral acceleration of each unit (CoG)")
        out.append(("Lateral acceleration", _figure_to_base64(fig)))
    turn = _trace(report, "low-speed-swept-path", "low_speed_turn")
    if turn is not None:
        fig, ax = subplots(figsize=(6, 6))
        n = turn.n_units
        corners = ("fl", "fr", "rr", "rl", "fl")
        for k in np.linspace(0, len(turn.time) - 1, 12).astype(int):
            for i in range(n):
                xs = [turn[f"corner_x_{i}_{c}"][k] for c in corners]
                ys = [turn[f"corner_y_{i}_{c}"][k] for c in corners]
                ax.plot(xs, ys, color="0.6", lw=0.7)
        for i in range(n):
            for c, style in (("fr", "r-"), ("rl", "b-")):
                ax.plot(turn[f"corner_x_{i}_{c}"], turn[f"corner_y_{i}_{c}"], style, lw=0.8)
        ax.plot(turn["axle_x_0_0"], turn["axle_y_0_0"], "k--", lw=0.8, label="steer axle")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("90° turn, R = 12.5 m: body outlines and corner paths")
        out.append(("Low-speed swept path", _figure_to_base64(fig)))
    pulse = _trace(report, "yaw-damping", "pulse_steer")
    if pulse is not None and pulse.n_units > 1:
        fig, ax = subplots(figsize=(8, 3))
        for j in range(pulse.n_units - 1):
            ax.plot(pulse.time, np.degrees(pulse[f"articulation_{j}"]), label=f"joint {j}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("articulation [deg]")
        ax.legend()
        ax.set_title("Pulse steer: free decay of the articulation angles")
        out.append(("Yaw damping decay", _figure_to_base64(fig)))
    return out


def _format(value: float | None) -> str:
    return "—" if value is None else f"{value:.4g}"


def parameter_set_hash(report: AssessmentReport) -> str:
    """SHA-256 (first 16 hex digits) of the combination's canonical JSON parameter set."""
    import hashlib

    from roadtrain.parameter_sets import combination_to_dict

    text = json.dumps(combination_to_dict(report.combination), sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _units_description(report: AssessmentReport) -> str:
    items = []
    for i, u in enumerate(report.combination.units):
        axles = ", ".join(f"{a.position:+.2f}" for a in u.axles)
        items.append(
            f"<li>unit {i} <b>{html.escape(u.name)}</b> ({html.escape(u.kind.value)}): "
            f"{u.mass / 1000:.2f} t, CoG x {u.cog_x:+.2f} m, h {u.cog_height:.2f} m; body "
            + (
                f"{u.body_front:+.2f} to {u.body_rear:+.2f} m ({u.length:.2f} m) x "
                if u.body_front is not None and u.body_rear is not None
                else "no body box (dynamics only) x "
            )
            + f"{u.body_width:.2f} m; axles at {axles} m (from the first axle)</li>"
        )
    for j, k in enumerate(report.combination.couplings):
        items.append(
            f"<li>coupling {j} ({html.escape(k.kind.value)}): towing unit x {k.towing_x:+.2f} m, "
            f"towed unit x {k.towed_x:+.2f} m</li>"
        )
    return "<ul>" + "".join(items) + "</ul>"


def _html(report: AssessmentReport, figures: list[tuple[str, str]]) -> str:
    rows = []
    for r in report:
        limit = "—"
        if r.limit is not None:
            limit = f"{r.limit.comparison.value} " + " / ".join(f"{v:g}" for v in r.limit.levels)
        passed = {True: "pass", False: "fail", None: "—"}[r.passed]
        clause = r.limit.source if r.limit is not None else r.citation
        cells = (
            r.name,
            r.manoeuvre,
            _format(r.value),
            r.unit,
            limit,
            "—" if r.level is None else r.level,
            passed,
            r.status.value,
            clause,
            r.message,
        )
        rows.append(
            f"<tr class='{passed if passed != '—' else 'none'}'>"
            + "".join(f"<td>{html.escape(str(cell))}</td>" for cell in cells)
            + "</tr>"
        )
    images = "\n".join(
        f"<h2>{html.escape(title)}</h2><img alt='{html.escape(title)}' "
        f"src='data:image/png;base64,{data}'/>"
        for title, data in figures
    )
    c = report.combination
    import datetime

    import roadtrain

    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    version = getattr(roadtrain, "__version__", "unknown")
    banner = ""
    if report.conditions_note:
        banner = (
            "<div class='banner'>" + html.escape(report.conditions_note) + "</div>"
        )  # position: fixed repeats it on every printed page
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"/>
<title>PBS assessment: {html.escape(c.name)}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #999;padding:3px 6px;font-size:90%}}th{{background:#eee}}
tr.pass td{{background:#dff0d8}}tr.fail td{{background:#f2dede}}
.banner{{position:fixed;top:0;left:0;right:0;background:#c00;color:#fff;padding:4px;
font-weight:bold;z-index:9}}</style>
</head><body>
{banner}
<h1>PBS assessment: {html.escape(c.name)}</h1>
<p>Scheme: <b>{report.scheme.value}</b>. Network level reached:
<b>{report.network_level if report.network_level is not None else "none"}</b>
({html.escape(report.network_level_note)}).
Units: {c.n_units}, mass {c.total_mass / 1000:.1f} t, length {c.total_length:.2f} m.</p>
<p>Assessed {stamp} with roadtrain {html.escape(str(version))}; parameter-set hash
(SHA-256 of the canonical set) <code>{parameter_set_hash(report)}</code>.</p>
<p>Data source: {html.escape(c.source)}</p>
<h2>Vehicle</h2>
{_units_description(report)}
<p>Limits and clauses: the limit table of <code>roadtrain.pbs.limits</code>, provenance in
<code>tests/reference/pbs/PROVENANCE.md</code> of the roadtrain repository (NTC limits:
document located, clause text not read, values recalled; no Swedish limit verified).</p>
<table id="results"><thead><tr><th>characteristic</th><th>manoeuvre</th><th>value</th>
<th>unit</th><th>limit (L1 / L2 / ...)</th><th>level</th><th>pass</th><th>status</th>
<th>scheme and clause</th><th>note</th></tr></thead><tbody>
{chr(10).join(rows)}
</tbody></table>
{images}
{banner}
</body></html>
"""


def write_report(report: AssessmentReport, out: str | Path) -> dict[str, Path]:
    """Write ``report.html``, ``results.json`` and ``traces/*.parquet`` into ``out``.

    Returns
    -------
    dict
        Paths written, by kind (``"html"``, ``"json"``, ``"trace:<name>"``).
    """
    out = Path(out)
    (out / "traces").mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    seen: set[int] = set()
    for r in report:
        for name, trace in r.trace.items():
            if id(trace) in seen or not hasattr(trace, "to_parquet"):
                continue
            seen.add(id(trace))
            written[f"trace:{name}"] = trace.to_parquet(out / "traces" / f"{name}.parquet")
    data = report.to_dict()
    data["traces"] = {k.split(":", 1)[1]: str(p.relative_to(out)) for k, p in written.items()}
    json_path = out / "results.json"
    write_json_atomic(json_path, data)
    written["json"] = json_path
    html_path = out / "report.html"
    write_text_atomic(html_path, _html(report, _figures(report)))
    written["html"] = html_path
    return written
