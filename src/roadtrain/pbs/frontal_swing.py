"""Frontal swing of the prime mover in the 90 degree turn.

Metric (working form of digest 3.4; NTC, recalled, digest 3.3, unverified): the largest
distance of the prime mover's front outer corner outside the outer steer-tyre path, less the
distance it already has in straight running (the NTC measures to the tyre's outer wall; the
straight-running offset stands in for that wall, so a vehicle that does not swing scores 0).

Limit (NTC, recalled, digest 3.3, unverified): 0.7 m at every level.
"""

from __future__ import annotations

import numpy as np

from roadtrain.pbs.common import Scheme, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.low_speed_turn import LOW_SPEED_TURN_ID, TurnRun, path_coordinates, turn_run

__all__ = ["INFO", "assess", "frontal_swing"]

INFO = standard_info(
    standard="frontal-swing",
    name="Frontal swing",
    manoeuvre=LOW_SPEED_TURN_ID,
    unit="m",
    method="method: working form: excursion beyond the straight-running offset",
)


def frontal_swing(run: TurnRun) -> float:
    """Frontal swing of the prime mover [m]."""
    r = run.result
    _, n = path_coordinates(r["corner_x_0_fr"], r["corner_y_0_fr"], run.turn)
    outside = -n
    return max(0.0, float(np.nanmax(outside) - outside[0]))


def assess(assessment: Assessment) -> StandardResult:
    """Frontal swing of ``assessment.combination``."""
    run = turn_run(assessment)
    return INFO.judge(
        assessment.scheme,
        frontal_swing(run),
        settings={**run.turn.settings(), "path_error_m": run.path_error},
        trace={"low_speed_turn": run.result},
        message="" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved",
    )
