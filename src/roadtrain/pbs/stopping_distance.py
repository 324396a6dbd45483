"""Stopping distance from 60 km/h (ECE R13 type-0 style, quasi-static).

``s = v t_r + v^2 / (2 a)`` with the equivalent brake delay t_r and the fully developed
deceleration ``a = min(sum F_brake, mu W) / m`` (driving resistances neglected, which is
conservative), mu = 0.8.

Limit (ECE R13 type-0 for N3 vehicles, recalled, digest 3.3, unverified):
``s <= 0.15 v + v^2 / 130`` (v in km/h, s in m) = 36.7 m at 60 km/h; the mean fully developed
deceleration (>= 5.0 m/s^2 there) is reported in ``extra``. Applied in both schemes.
"""

from __future__ import annotations

from roadtrain.pbs.common import StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.longitudinal import ForceModel, force_model, missing

__all__ = ["INFO", "assess", "stopping_distance"]

SPEED_KMH = 60.0
_LIMIT = 0.15 * SPEED_KMH + SPEED_KMH**2 / 130.0

INFO = standard_info(
    standard="stopping-distance",
    name="Stopping distance from 60 km/h",
    manoeuvre="quasi-static-stop-60kmh-v1",
    unit="m",
    method="thesis section 4.4",
)


def stopping_distance(model: ForceModel, speed: float) -> tuple[float, float]:
    """``(distance [m], deceleration [m/s^2])`` from ``speed`` [m/s]."""
    brake = min(model.params.brakes.total_force, model.friction * model.weight)
    deceleration = brake / model.mass
    distance = speed * model.params.brakes.response_time + speed**2 / (2.0 * deceleration)
    return distance, deceleration


def assess(assessment: Assessment) -> StandardResult:
    """Stopping distance [m]."""
    model = force_model(assessment.combination)
    if model is None:
        return missing(INFO, assessment)
    distance, deceleration = stopping_distance(model, SPEED_KMH / 3.6)
    return INFO.judge(
        assessment.scheme,
        distance,
        settings={"speed_kmh": SPEED_KMH, "friction": model.friction},
        extra={"deceleration_ms2": deceleration},
    )
