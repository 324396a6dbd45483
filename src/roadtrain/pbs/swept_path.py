"""Low-speed swept path (LSSP) in the 90 degree turn (:mod:`roadtrain.pbs.low_speed_turn`).

Metric (digest 3.4; NTC, recalled, digest 3.3, unverified): the largest width of the swept
path measured across the guide path, i.e. along radial lines in the arc and perpendiculars on
the straights: ``max_s [max n - min n]`` over every body-outline point and tyre centre of every
unit at every instant, binned in station s (0.1 m bins).

* NTC: the outer envelope is the outermost part of the vehicle (body corners included, close to
  the NTC's front-outer-corner choice);
* Sweden (OpenPBS): the outer envelope is the outer steer-tyre path itself (n = 0).

Limits (NTC, recalled, digest 3.3, unverified): L1 7.4 m, L2 8.7 m, L3 10.6 m, L4 13.7 m.
Sweden: no limit retrieved. Rigid-body check: for one rigid unit in steady turning the width
is ``R - (sqrt(R^2 - L^2) - h) + w/2`` (Sweden form), L equivalent wheelbase, h half track,
w body width.
"""

from __future__ import annotations

import numpy as np

from roadtrain.pbs.common import Scheme, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.low_speed_turn import (
    LOW_SPEED_TURN_ID,
    TurnRun,
    outline_points,
    path_coordinates,
    turn_run,
)

__all__ = ["INFO", "assess", "swept_path_width"]

INFO = standard_info(
    standard="low-speed-swept-path",
    name="Low-speed swept path",
    manoeuvre=LOW_SPEED_TURN_ID,
    unit="m",
    method="method: OpenPBS LowSpeedCurve (digest 3.2)",
)


def swept_path_width(
    assessment: Assessment, run: TurnRun, *, outer: str = "vehicle", bin_width: float = 0.1
) -> tuple[float, float]:
    """``(width, station)`` of the widest swept path [m], ``outer`` = ``"vehicle"`` (NTC) or
    ``"guide"`` (OpenPBS: the outer steer-tyre path)."""
    x, y, _ = outline_points(assessment.kinematic, run.result)
    s, n = path_coordinates(x.ravel(), y.ravel(), run.turn)
    inside = s >= 0.0
    s, n = s[inside], n[inside]
    bins = np.floor(s / bin_width).astype(np.int64)
    order = np.argsort(bins, kind="stable")
    bins, n = bins[order], n[order]
    starts = np.flatnonzero(np.r_[True, bins[1:] != bins[:-1]])
    inner = np.maximum.reduceat(n, starts)
    if outer == "guide":
        outer_n = np.zeros_like(inner)
    else:
        outer_n = np.minimum(np.minimum.reduceat(n, starts), 0.0)
    width = inner - outer_n
    k = int(np.argmax(width))
    return float(width[k]), float((bins[starts[k]] + 0.5) * bin_width)


def assess(assessment: Assessment) -> StandardResult:
    """LSSP of ``assessment.combination``."""
    run = turn_run(assessment)
    outer = "guide" if assessment.scheme is Scheme.SWEDEN else "vehicle"
    width, station = swept_path_width(assessment, run, outer=outer)
    return INFO.judge(
        assessment.scheme,
        width,
        settings={
            **run.turn.settings(),
            "outer_envelope": "outer steer-tyre path" if outer == "guide" else "whole vehicle",
            "path_error_m": run.path_error,
        },
        extra={"station_m": station},
        trace={"low_speed_turn": run.result},
        message="" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved",
    )
