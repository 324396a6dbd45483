"""Gradeability B: the speed the combination holds on a 1 % grade.

Quasi-static (:mod:`roadtrain.pbs.longitudinal`, digest 3.4): the largest v <= v_max with
``min(F_t, P_wheel / v) = W (sin phi + f_r cos phi) + 0.5 rho C_d A v^2`` on phi = atan(0.01).
(OpenPBS / the Swedish slides state the same force balance as a grade at 70 km/h, digest 3.2.)

Limits (NTC, recalled, digest 3.3, unverified): L1 80 km/h, L2 70, L3 70, L4 60 km/h.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

from roadtrain.pbs.common import StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.longitudinal import ForceModel, force_model, missing

__all__ = ["INFO", "assess", "sustained_speed"]

INFO = standard_info(
    standard="gradeability-b",
    name="Gradeability B (speed on 1 % grade)",
    manoeuvre="quasi-static-climb-1pct-v1",
    unit="km/h",
    method="method: digest 3.4",
)


def sustained_speed(model: ForceModel, grade: float) -> float:
    """Highest steady speed [m/s] on ``grade`` [rad] (0 if it cannot climb it)."""
    v_max = model.params.powertrain.max_speed

    def surplus(v: float) -> float:
        return model.drive_force(v, grade) - model.resistance(v, grade)

    if surplus(v_max) >= 0.0:
        return v_max
    low = 0.05
    if surplus(low) <= 0.0:
        return 0.0
    return float(brentq(surplus, low, v_max, xtol=1e-10))


def assess(assessment: Assessment) -> StandardResult:
    """Gradeability B [km/h]."""
    model = force_model(assessment.combination)
    if model is None:
        return missing(INFO, assessment)
    grade = math.atan(0.01)
    v = sustained_speed(model, grade)
    return INFO.judge(
        assessment.scheme,
        v * 3.6,
        settings={"grade_percent": 1.0, "max_speed_kmh": model.params.powertrain.max_speed * 3.6},
        message="capped at the governed speed" if v >= model.params.powertrain.max_speed else "",
    )
