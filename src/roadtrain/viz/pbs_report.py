"""The PBS report, an assessor's certificate on the shared interactive report.

``roadtrain pbs`` writes ``report.html`` through :mod:`roadtrain.viz.report` (plotly offline,
its JavaScript inline: the file opens with no network), ``results.json`` and the traces as
Parquet. The certificate (issue 10) holds:

* the header: scheme, network level and why, date, software version, parameter-set hash
  (SHA-256 of the canonical set), data source; when the test conditions were overridden, a
  banner at the top of the page and of **every** section (and fixed on every printed page);
* the vehicle: a description per unit and a dimensioned side and plan drawing
  (:mod:`roadtrain.viz.vehicle_drawing`: body lengths, axle spacings, coupling positions,
  overall length as dimension lines);
* the test conditions: per standard its manoeuvre, test speed and settings;
* the results: value, unit, limits per level, level, pass/fail (coloured), status, scheme and
  clause per standard, note;
* figures with the values annotated: lane change (rearward amplification, HSTO), the 90 degree
  turn (swept path, tail and frontal swing), the pulse-steer decay (yaw damping);
* model validity (:mod:`roadtrain.viz.validity_report`) of the runs behind the standards, with
  the channels that left the range for those not rated;
* optionally the sensitivity test (worst level per standard and the variant that sets it);
* references: every citation is a document named in the limit table or a file of the
  repository (:data:`REPOSITORY_FILES`).
"""

from __future__ import annotations

import datetime
import hashlib
import html
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from roadtrain.files import write_json_atomic
from roadtrain.viz.pbs_section import lane_change_ay_figure, lane_change_paths_figure
from roadtrain.viz.report import Report, Section
from roadtrain.viz.validity_report import validity_section
from roadtrain.viz.vehicle_drawing import vehicle_drawing

if TYPE_CHECKING:
    from roadtrain.pbs import AssessmentReport
    from roadtrain.pbs.sensitivity import SensitivityReport

__all__ = ["REPOSITORY_FILES", "parameter_set_hash", "pbs_report", "write_report"]

#: Files of the roadtrain repository the report cites (relative to the repository root).
REPOSITORY_FILES = (
    "tests/reference/pbs/PROVENANCE.md",
    "tests/reference/pbs/limits.json",
    "docs/pbs.md",
    "docs/bad_input.md",
)

_BANNER_STYLE = "background:#c00;color:#fff;padding:4px 8px;font-weight:bold;margin:.4em 0;"


def parameter_set_hash(report: AssessmentReport) -> str:
    """SHA-256 (first 16 hex digits) of the combination's canonical JSON parameter set."""
    from roadtrain.parameter_sets import combination_to_dict

    text = json.dumps(combination_to_dict(report.combination), sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _trace(report: AssessmentReport, standard: str, name: str) -> Any | None:
    for r in report:
        if r.standard == standard and name in r.trace:
            return r.trace[name]
    return None


def _verdict(report: AssessmentReport, standard: str) -> str:
    """``"RA = 2.32 (<= 2.9, level 1, passed)"``-like text of one standard, or ``""``."""
    for r in report:
        if r.standard != standard:
            continue
        if r.value is None:
            return f"{r.name}: {r.status.value}"
        limit = ""
        if r.limit is not None:
            limit = f"{r.limit.comparison.value} {r.limit.levels[0]:.4g}, "
        level = f"level {r.level}, " if r.level is not None else ""
        return f"{r.name} = {r.value:.4g} {r.unit} ({limit}{level}{r.status.value})"
    return ""


def _banner(note: str) -> str:
    return f'<div class="banner" style="{_BANNER_STYLE}">{html.escape(note)}</div>'


def _limit_text(r: Any) -> str:
    if r.limit is None:
        return "-"
    return f"{r.limit.comparison.value} " + " / ".join(f"{v:g}" for v in r.limit.levels)


def results_rows(report: AssessmentReport) -> list[dict[str, Any]]:
    """One row per standard: the certificate's results table."""
    rows = []
    for r in report:
        rows.append(
            {
                "characteristic": r.name,
                "value": float("nan") if r.value is None else float(r.value),
                "unit": r.unit,
                "limit (L1 / L2 / ...)": _limit_text(r),
                "level": "-" if r.level is None else r.level,
                "pass": {True: "pass", False: "fail", None: "-"}[r.passed],
                "status": r.status.value,
                "scheme and clause": f"{report.scheme.value.upper()}: "
                + (r.limit.source if r.limit is not None else r.citation),
                "note": r.message,
            }
        )
    return rows


def conditions_rows(report: AssessmentReport) -> list[dict[str, Any]]:
    """One row per standard: manoeuvre, test speed and the settings used."""
    rows = []
    for r in report:
        speed = r.settings.get("speed_kmh")
        rest = {k: v for k, v in r.settings.items() if k not in ("speed_kmh", "manoeuvre")}
        rows.append(
            {
                "characteristic": r.name,
                "manoeuvre": r.manoeuvre,
                "test speed [km/h]": float(speed) if speed is not None else "-",
                "settings": "; ".join(
                    f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
                    for k, v in rest.items()
                )
                or "-",
            }
        )
    return rows


def _vehicle_section(report: AssessmentReport) -> Section:
    c = report.combination
    section = Section("Vehicle", anchor="vehicle")
    rows = []
    for i, u in enumerate(c.units):
        rows.append(
            {
                "unit": i,
                "name": u.name,
                "kind": u.kind.value,
                "mass [t]": u.mass / 1000.0,
                "CoG x [m]": u.cog_x,
                "CoG height [m]": u.cog_height,
                "body [m]": (
                    f"{u.body_front:+.2f} to {u.body_rear:+.2f}"
                    if u.body_front is not None and u.body_rear is not None
                    else "none (dynamics only)"
                ),
                "body width [m]": u.body_width,
                "axles at [m]": ", ".join(f"{a.position:+.2f}" for a in u.axles),
            }
        )
    section.text(
        f"{c.n_units} units, {c.total_mass / 1000:.1f} t, {c.total_length:.2f} m. Positions "
        "from each unit's first axle, forward positive (ISO 8855)."
    )
    section.table(rows, table_id="vehicle-units")
    couplings = [
        {
            "coupling": j,
            "kind": k.kind.value,
            "towing unit x [m]": k.towing_x,
            "towed unit x [m]": k.towed_x,
        }
        for j, k in enumerate(c.couplings)
    ]
    if couplings:
        section.table(couplings, table_id="vehicle-couplings")
    fig, _ = vehicle_drawing(c)
    section.figure(fig, "vehicle-drawing")
    return section


def _box(fig: Any, lines: list[str]) -> None:
    text = "<br>".join(html.escape(t) for t in lines if t)
    if text:
        fig.add_annotation(
            xref="paper",
            yref="paper",
            x=0.01,
            y=0.99,
            text=text,
            showarrow=False,
            align="left",
            bgcolor="rgba(255,255,255,0.85)",
            bordercolor="#345",
        )


def _figures_section(report: AssessmentReport) -> Section:
    import plotly.graph_objects as go

    section = Section("Figures", anchor="figures")
    lane = _trace(report, "rearward-amplification", "lane_change") or _trace(
        report, "high-speed-transient-offtracking", "lane_change"
    )
    if lane is not None:
        fig = lane_change_paths_figure(lane)
        _box(fig, [_verdict(report, "high-speed-transient-offtracking")])
        section.figure(fig, "pbs-lane-change-paths")
        fig = lane_change_ay_figure(lane)
        n = lane.n_units
        k = int(np.nanargmax(np.abs(np.asarray(lane[f"ay_{n - 1}"]))))
        fig.add_annotation(
            x=float(lane.time[k]),
            y=float(lane[f"ay_{n - 1}"][k]),
            text=f"peak last unit {abs(float(lane[f'ay_{n - 1}'][k])):.3g} m/s²",
        )
        _box(fig, [_verdict(report, "rearward-amplification")])
        section.figure(fig, "pbs-lane-change-ay")
    turn = _trace(report, "low-speed-swept-path", "low_speed_turn")
    if turn is not None and any(k.startswith("corner_x_") for k in turn.channels):
        fig = go.Figure()
        corners = ("fl", "fr", "rr", "rl", "fl")
        for k in np.linspace(0, len(turn.time) - 1, 12).astype(int):
            for i in range(turn.n_units):
                fig.add_scatter(
                    x=[turn[f"corner_x_{i}_{c}"][k] for c in corners],
                    y=[turn[f"corner_y_{i}_{c}"][k] for c in corners],
                    mode="lines",
                    line={"color": "#bbb", "width": 0.7},
                    showlegend=False,
                    hoverinfo="skip",
                )
        for i in range(turn.n_units):
            for c, colour in (("fr", "red"), ("rl", "blue")):
                fig.add_scatter(
                    x=turn[f"corner_x_{i}_{c}"],
                    y=turn[f"corner_y_{i}_{c}"],
                    mode="lines",
                    line={"color": colour, "width": 1},
                    name=f"unit {i} corner {c}",
                )
        _box(
            fig,
            [
                _verdict(report, "low-speed-swept-path"),
                _verdict(report, "tail-swing"),
                _verdict(report, "frontal-swing"),
            ],
        )
        fig.update_layout(
            height=620,
            title="90 degree turn, R = 12.5 m: body outlines and corner paths",
            xaxis_title="x [m]",
            yaxis_title="y [m]",
        )
        fig.update_yaxes(scaleanchor="x", scaleratio=1)
        section.figure(fig, "pbs-swept-path")
    pulse = _trace(report, "yaw-damping", "pulse_steer")
    if pulse is not None and pulse.n_units > 1:
        fig = go.Figure()
        for j in range(pulse.n_units - 1):
            fig.add_scatter(
                x=pulse.time, y=np.degrees(pulse[f"articulation_{j}"]), name=f"joint {j}"
            )
        extra = next((r.extra for r in report if r.standard == "yaw-damping"), {})
        modal = extra.get("linear_least_damped")
        _box(
            fig,
            [
                _verdict(report, "yaw-damping"),
                f"least-damped mode of the linearised model: {modal:.3f}" if modal else "",
            ],
        )
        fig.update_layout(
            height=340,
            title="Pulse steer: free decay of the articulation angles",
            xaxis_title="t [s]",
            yaxis_title="articulation [deg]",
        )
        section.figure(fig, "pbs-yaw-damping")
    if not section.parts:
        section.text("No run of this assessment has figures.")
    return section


def _validity(report: AssessmentReport) -> Section:
    runs: dict[str, Any] = {}
    for r in report:
        for name, trace in r.trace.items():
            if hasattr(trace, "violations") and name not in runs:
                runs[name] = trace
    section = validity_section(
        runs, combination=report.combination, title="Model validity of the runs"
    )
    unrated = [r for r in report if "validity range" in r.message]
    if unrated:
        section.text(
            "Not rated because their run left the model's validity range: "
            + ", ".join(r.name for r in unrated)
        )
    return section


def _sensitivity_section(sensitivity: SensitivityReport) -> Section:
    section = Section("Sensitivity test (NTC Rules, Part 2, clauses 11-15)", anchor="sensitivity")
    section.text(
        f"{len(sensitivity.variants)} variants (payload, CoG height, tyre cornering stiffness, "
        "coupling positions, test speed within its tolerance); worst level per standard and "
        "the variant that sets it."
    )
    rows = []
    for s in sensitivity.standards:
        rows.append(
            {
                "characteristic": s.nominal.name,
                "nominal": float("nan") if s.nominal.value is None else s.nominal.value,
                "nominal level": s.nominal.level if s.nominal.level is not None else "-",
                "worst": float("nan") if s.worst.value is None else s.worst.value,
                "worst level": s.worst.level if s.worst.level is not None else "-",
                "status": s.worst.status.value,
                "set by": s.worst_variant,
            }
        )
    section.table(rows, table_id="sensitivity-table", row_class="status")
    return section


def _references(report: AssessmentReport) -> Section:
    from roadtrain.pbs.limits import LIMITS, REFERENCE

    documents = sorted(
        {row.document for row in LIMITS.values()} | {row.document for row in REFERENCE.values()}
    )
    section = Section("References", anchor="references")
    section.text("Documents of the limit table (roadtrain.pbs.limits):")
    section.raw("<ul>" + "".join(f"<li>{html.escape(d)}</li>" for d in documents) + "</ul>")
    section.text("Files of the roadtrain repository cited here (provenance of every number):")
    section.raw(
        "<ul>"
        + "".join(f"<li><code>{html.escape(p)}</code></li>" for p in REPOSITORY_FILES)
        + "</ul>"
    )
    return section


def pbs_report(report: AssessmentReport, *, sensitivity: SensitivityReport | None = None) -> Report:
    """The certificate of ``report`` as a shared :class:`~roadtrain.viz.report.Report`."""
    import roadtrain

    c = report.combination
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    version = getattr(roadtrain, "__version__", "unknown")
    level = report.network_level
    summary = (
        f"Scheme: <b>{html.escape(report.scheme.value)}</b>. Network level reached: "
        f"<b id='network-level'>{level if level is not None else 'none'}</b> "
        f"({html.escape(report.network_level_note)}).<br>Assessed <span id='assessed'>"
        f"{stamp}</span> with roadtrain <span id='version'>{html.escape(str(version))}</span>; "
        f"parameter-set hash (SHA-256 of the canonical set) <code id='parameter-hash'>"
        f"{parameter_set_hash(report)}</code>.<br>Data source: {html.escape(c.source)}"
    )
    sections = [
        _vehicle_section(report),
        Section("Test speeds and conditions", anchor="conditions").table(
            conditions_rows(report), table_id="conditions-table"
        ),
        Section("Results", anchor="results").table(
            results_rows(report), table_id="pbs-table", row_class="status"
        ),
        _figures_section(report),
        _validity(report),
    ]
    if sensitivity is not None:
        sections.append(_sensitivity_section(sensitivity))
    sections.append(_references(report))
    if report.conditions_note:
        summary = _banner(report.conditions_note) + summary
        for s in sections:
            s.parts.insert(0, _banner(report.conditions_note))
    out = Report(f"PBS assessment: {c.name}", sections, summary=summary)
    return out


def write_report(
    report: AssessmentReport,
    out: str | Path,
    *,
    sensitivity: SensitivityReport | None = None,
) -> dict[str, Path]:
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
    data["parameter_set_hash"] = parameter_set_hash(report)
    data["traces"] = {k.split(":", 1)[1]: str(p.relative_to(out)) for k, p in written.items()}
    if sensitivity is not None:
        data["sensitivity"] = sensitivity.to_dict()
    json_path = out / "results.json"
    write_json_atomic(json_path, data)
    written["json"] = json_path
    written["html"] = pbs_report(report, sensitivity=sensitivity).write(out / "report.html")
    return written
