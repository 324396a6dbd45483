"""Run kinds a campaign can execute: one run = parameters in, a flat row of metrics out.

Built-in kinds (:class:`RunKind`):

``lane-change`` (``sae-j2179-lane-change-v1`` of :mod:`roadtrain.pbs.lane_change`)
    Parameters: ``combination`` (shipped name or YAML path), ``speed_kmh`` (80),
    ``lateral_acceleration_g`` (0.15), ``frequency`` [Hz] (0.4), ``load_scale`` [-] (1.0).
    Metrics: ``rearward_amplification`` (peak ``|a_y|`` of the last unit over that of the prime
    mover), ``peak_ay_last`` [m/s^2], ``peak_articulation`` [rad], ``path_error`` [m].
``pbs`` (:func:`roadtrain.pbs.assess`, the PBS sensitivity testing)
    Parameters: ``combination``, ``load_scale`` (1.0), ``scheme`` (``ntc``), ``standards``
    (comma-separated ids, default all). Metrics: ``<standard id>:value``, ``<id>:level``,
    ``<id>:status`` and ``network_level``.

``tsp-safety`` (one seed of :func:`roadtrain.tsp.campaign.safety_campaign`)
    Parameters: ``seed`` (int), ``duration`` [s] (10), ``n_vehicles`` (20). Metrics: the seed's
    :class:`~roadtrain.tsp.campaign.SeedOutcome` (``collided``, ``left_road``, ``min_gap`` [m],
    ``min_road_margin`` [m], ``fallback_cycles``, ``candidates_checked``,
    ``tractor_only_missed``, ``cycles``, ``tractor_only_conflicts``, ``tractor_only_worst_gap``
    [m], and ``manoeuvres``, ``lead_gaps`` [s], ``lag_gaps`` [s], ``lane_change_speeds`` [m/s]
    joined by ``,``: :func:`~roadtrain.tsp.campaign.outcome_row`), so the safety campaign of the
    traffic situation prediction scales out, resumes and records failures like any campaign.

``load_scale`` is the load case: the mass and yaw inertia of every towed unit (units 1..n-1)
multiplied by it, centres of gravity unchanged (a uniform change of payload density).

A user function (``function: module:callable`` in the spec) is called with the run's
parameters as keyword arguments and returns a mapping of metric name to a number, a string or a
boolean. Every run function must be deterministic: the same parameters give the same row (the
resume guarantee of the campaign runner rests on it).
"""

from __future__ import annotations

import enum
import importlib
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.vehicle import Combination

__all__ = ["RunKind", "execute", "resolve", "scale_payload"]

Row = dict[str, Any]


class RunKind(enum.Enum):
    """The built-in run kinds."""

    LANE_CHANGE = "lane-change"
    PBS = "pbs"
    TSP_SAFETY = "tsp-safety"


def scale_payload(combination: Combination, scale: float) -> Combination:
    """``combination`` with the mass and yaw inertia of every towed unit times ``scale``."""
    if not (np.isfinite(scale) and scale > 0.0):
        raise RoadtrainValidationError("load_scale", scale, "must be a finite number > 0")
    if scale == 1.0:
        return combination
    units = (combination.units[0],) + tuple(
        replace(u, mass=u.mass * scale, yaw_inertia=u.yaw_inertia * scale)
        for u in combination.units[1:]
    )
    return replace(combination, units=units)


def _combination(params: Mapping[str, Any]) -> Combination:
    from roadtrain.parameter_sets import load_combination

    if "combination" not in params:
        raise RoadtrainValidationError("combination", None, "every run needs a combination")
    base = load_combination(str(params["combination"]))
    return scale_payload(base, float(params.get("load_scale", 1.0)))


def _check_known(params: Mapping[str, Any], known: set[str], kind: str) -> None:
    unknown = sorted(set(params) - known)
    if unknown:
        raise RoadtrainValidationError(
            unknown[0], params[unknown[0]], f"not a parameter of run kind {kind!r}: {sorted(known)}"
        )


def lane_change(**params: Any) -> Row:
    """The path-following single lane change (see the module docstring)."""
    from roadtrain.models import OneTrackModel, linearise
    from roadtrain.pbs.lane_change import LaneChange, run_lane_change
    from roadtrain.units import g_to_ms2, kmh_to_ms

    _check_known(
        params,
        {"combination", "speed_kmh", "lateral_acceleration_g", "frequency", "load_scale"},
        RunKind.LANE_CHANGE.value,
    )
    combination = _combination(params)
    speed = kmh_to_ms(float(params.get("speed_kmh", 80.0)))
    spec = LaneChange(
        speed=speed,
        lateral_acceleration=g_to_ms2(float(params.get("lateral_acceleration_g", 0.15))),
        frequency=float(params.get("frequency", 0.4)),
    )
    model = OneTrackModel(combination)
    run = run_lane_change(model, linearise(model, speed), spec)
    r = run.result
    last = combination.n_units - 1
    peak_first = float(np.max(np.abs(r["ay_0"])))
    peak_last = float(np.max(np.abs(r[f"ay_{last}"])))
    articulation = max(
        float(np.max(np.abs(r[f"articulation_{i}"]))) for i in range(combination.n_units - 1)
    )
    return {
        "rearward_amplification": peak_last / peak_first,
        "peak_ay_last": peak_last,
        "peak_articulation": articulation,
        "path_error": run.path_error,
    }


def pbs_assessment(**params: Any) -> Row:
    """All (or the listed) performance-based standards of one combination and load case."""
    from roadtrain import pbs

    _check_known(params, {"combination", "load_scale", "scheme", "standards"}, RunKind.PBS.value)
    combination = _combination(params)
    standards = params.get("standards")
    ids = [s.strip() for s in str(standards).split(",")] if standards else None
    report = pbs.assess(combination, str(params.get("scheme", "ntc")), standards=ids)
    row: Row = {"network_level": -1 if report.network_level is None else report.network_level}
    for result in report:
        row[f"{result.standard}:value"] = (
            float("nan") if result.value is None else float(result.value)
        )
        row[f"{result.standard}:level"] = -1 if result.level is None else int(result.level)
        row[f"{result.standard}:status"] = result.status.value
    return row


def tsp_safety(**params: Any) -> Row:
    """One seeded random highway scenario driven by the traffic situation prediction."""
    from roadtrain.tsp.campaign import outcome_row, safety_campaign

    _check_known(params, {"seed", "duration", "n_vehicles"}, RunKind.TSP_SAFETY.value)
    if "seed" not in params:
        raise RoadtrainValidationError("seed", None, "tsp-safety runs need a seed")
    outcome = safety_campaign(
        [int(params["seed"])],
        duration=float(params.get("duration", 10.0)),
        n_vehicles=int(params.get("n_vehicles", 20)),
    ).outcomes[0]
    return outcome_row(outcome)


_BUILT_IN: dict[RunKind, Callable[..., Row]] = {
    RunKind.LANE_CHANGE: lane_change,
    RunKind.PBS: pbs_assessment,
    RunKind.TSP_SAFETY: tsp_safety,
}


def resolve(kind: str) -> Callable[..., Row]:
    """The run function of a spec's ``kind`` (a :class:`RunKind` id or ``function:mod:call``)."""
    if kind.startswith("function:"):
        target = kind.removeprefix("function:")
        module_name, _, attr = target.partition(":")
        try:
            function = getattr(importlib.import_module(module_name), attr)
        except (ImportError, AttributeError) as exc:
            raise RoadtrainValidationError(
                "function", target, f"cannot be imported ({type(exc).__name__}: {exc})"
            ) from None
        if not callable(function):
            raise RoadtrainValidationError("function", target, "is not callable")
        return function  # type: ignore[no-any-return]
    try:
        return _BUILT_IN[RunKind(kind)]
    except ValueError:
        raise RoadtrainValidationError(
            "run", kind, f"unknown run kind; known: {[k.value for k in RunKind]}"
        ) from None


def _plain(where: str, value: Any) -> Any:
    if isinstance(value, bool | str):
        return value
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    raise RoadtrainValidationError(
        where, repr(value)[:80], "a metric must be a number, str or bool"
    )


def execute(kind: str, index: int, run_id: str, params: Mapping[str, Any]) -> Row:
    """Run one case and return its row: ``run_id``, ``index``, ``status`` (``ok`` | ``error``),
    ``error`` (type, message and the last traceback line; ``""`` when ok), ``elapsed`` [s],
    ``param:<name>`` for each parameter and the metrics. Never raises for a failing run."""
    start = time.perf_counter()
    row: Row = {"run_id": run_id, "index": index, "status": "ok", "error": ""}
    row.update({f"param:{k}": v for k, v in params.items()})
    try:
        metrics = resolve(kind)(**params)
        if not isinstance(metrics, Mapping):
            raise RoadtrainValidationError(
                "run function", type(metrics).__name__, "must return a mapping of metrics"
            )
        row.update({str(k): _plain(f"metric {k}", v) for k, v in metrics.items()})
    except Exception as exc:  # a failing run is data, not the end of the campaign
        where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        at = f" (at {where.filename.rsplit('/', 1)[-1]}:{where.lineno})" if where else ""
        row["status"] = "error"
        row["error"] = f"{type(exc).__name__}: {exc}{at}"
    row["elapsed"] = time.perf_counter() - start
    return row
