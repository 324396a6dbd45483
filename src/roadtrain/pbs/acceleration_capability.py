"""Acceleration capability: the time to travel 100 m from rest on a level road.

Quasi-static longitudinal motion (:mod:`roadtrain.pbs.longitudinal`; digest 3.2-3.4):
``m dv/dt = min(F_t, P_wheel / v) - W f_r - 0.5 rho C_d A v^2`` (no drive above v_max), integrated
with scipy to the event x = 100 m. No gear-shift pauses (stated simplification).

Limits (NTC, recalled, digest 3.3, unverified): L1 20 s, L2 23 s, L3 26 s, L4 29 s.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from roadtrain.pbs.common import (
    ManoeuvreFailed,
    Scheme,
    StandardResult,
)
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.longitudinal import ForceModel, force_model, missing

__all__ = ["INFO", "assess", "time_to_distance"]

INFO = standard_info(
    standard="acceleration-capability",
    name="Acceleration capability (100 m from rest)",
    manoeuvre="quasi-static-acceleration-100m-v1",
    unit="s",
    method="method: OpenPBS Longitudinal (digest 3.2)",
)


def time_to_distance(model: ForceModel, distance: float = 100.0) -> float:
    """Time [s] to travel ``distance`` [m] from rest on a level road.

    Raises
    ------
    ManoeuvreFailed
        If the combination cannot move off or does not arrive within 600 s.
    """
    v_max = model.params.powertrain.max_speed
    if model.traction() <= model.resistance(0.0):
        raise ManoeuvreFailed("the traction does not overcome the rolling resistance")

    def rhs(_t: float, z: np.ndarray) -> list[float]:
        v = z[1]
        drive = model.drive_force(v) if v < v_max else 0.0
        return [v, (drive - model.resistance(v)) / model.mass]

    def arrived(_t: float, z: np.ndarray) -> float:
        return float(z[0] - distance)

    arrived.terminal = True  # type: ignore[attr-defined]
    sol = solve_ivp(
        rhs, (0.0, 600.0), [0.0, 0.0], events=arrived, rtol=1e-10, atol=1e-10, max_step=0.5
    )
    if len(sol.t_events[0]) == 0:
        raise ManoeuvreFailed(f"does not travel {distance} m within 600 s")
    return float(sol.t_events[0][0])


def assess(assessment: Assessment) -> StandardResult:
    """Acceleration capability [s]."""
    model = force_model(assessment.combination)
    if model is None:
        return missing(INFO, assessment)
    return INFO.judge(
        assessment.scheme,
        time_to_distance(model),
        settings={"distance_m": 100.0, "grade_percent": 0.0},
        message="" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved",
    )
