"""Tail swing in the 90 degree turn (:mod:`roadtrain.pbs.low_speed_turn`).

Metric (digest 3.4; NTC, recalled, digest 3.3, unverified): the largest outward lateral
excursion of each unit's rear outer corner (the right rear corner in the left turn) beyond the
line it ran on before the turn, ``max_t (y_0 - y(t))``; the value is the maximum over the units
(per unit in ``extra``). Rigid-body check: a unit rotating about a fixed centre at lateral
distance b of the corner line and longitudinal distance a behind it swings out by
``sqrt(a^2 + b^2) - b``.

Limits (NTC, recalled, digest 3.3, unverified): L1 0.30 m, L2 0.35 m, L3 0.35 m, L4 0.50 m.
"""

from __future__ import annotations

import numpy as np

from roadtrain.pbs.common import Scheme, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.low_speed_turn import LOW_SPEED_TURN_ID, turn_run
from roadtrain.sim import SimulationResult

__all__ = ["INFO", "assess", "tail_swing"]

INFO = standard_info(
    standard="tail-swing",
    name="Tail swing",
    manoeuvre=LOW_SPEED_TURN_ID,
    unit="m",
    method="method: ",
)


def tail_swing(result: SimulationResult) -> list[float]:
    """Tail swing of every unit [m] (left turn: right rear corner, initial line ``y(0)``)."""
    out = []
    for i in range(result.n_units):
        y = result[f"corner_y_{i}_rr"]
        out.append(max(0.0, float(np.nanmax(y[0] - y))))
    return out


def assess(assessment: Assessment) -> StandardResult:
    """Tail swing of ``assessment.combination`` (maximum over the units)."""
    run = turn_run(assessment)
    swings = tail_swing(run.result)
    return INFO.judge(
        assessment.scheme,
        max(swings),
        settings={**run.turn.settings(), "path_error_m": run.path_error},
        extra={f"unit_{i}": v for i, v in enumerate(swings)},
        trace={"low_speed_turn": run.result},
        message="" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved",
    )
