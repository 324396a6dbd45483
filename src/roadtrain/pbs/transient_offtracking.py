"""High-speed transient off-tracking (HSTO) in the path-following lane change.

Definition (NTC / SAE J2179, recalled, digest 3.3-3.4, unverified): the overshoot of the
rearmost unit's most off-tracking axle past the steer axle's final lateral position,
``HSTO = max_k max_t y_k(t) - y_steer(t_end)`` over the axles k of the last unit (the
time-based variant; the distance-based ``max_x |y_last(x) - y_1(x)|`` is larger and not used).
OpenPBS takes the maximum over all axles (digest 3.2); the last unit is the worst in practice.

Limits (NTC, recalled, digest 3.3, unverified): L1 0.6 m, L2 0.8 m, L3 1.0 m, L4 1.2 m.
Sweden: no limit retrieved.
"""

from __future__ import annotations

import numpy as np

from roadtrain.pbs.common import Scheme, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.highspeed import lane_change_run
from roadtrain.pbs.lane_change import LANE_CHANGE_ID
from roadtrain.pbs.limits import standard_info
from roadtrain.sim import SimulationResult

__all__ = ["INFO", "assess", "transient_offtracking"]

INFO = standard_info(
    standard="high-speed-transient-offtracking",
    name="High-speed transient off-tracking",
    manoeuvre=LANE_CHANGE_ID,
    unit="m",
    method="method: SAE J2179 lane change; thesis section 4.4 and fig. 4.4",
)


def transient_offtracking(result: SimulationResult, unit: int | None = None) -> float:
    """``max_k max_t y_k - y_steer(t_end)`` over the axles of ``unit`` (default: the last) [m]."""
    unit = result.n_units - 1 if unit is None else unit
    names = [k for k in result.channels if k.startswith(f"axle_y_{unit}_")]
    final = float(result["axle_y_0_0"][-1])
    return float(max(np.nanmax(result[k]) for k in names) - final)


def assess(assessment: Assessment) -> StandardResult:
    """HSTO of ``assessment.combination``."""
    run = lane_change_run(assessment)
    value = transient_offtracking(run.result)
    message = "" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved (digest 3.2)"
    return INFO.judge(
        assessment.scheme,
        value,
        settings={**run.spec.settings(), "path_error_m": run.path_error},
        trace={"lane_change": run.result},
        message=message,
    )
