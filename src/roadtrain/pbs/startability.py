"""Startability and gradeability A: the steepest grade the combination can start on / climb.

Quasi-static (:mod:`roadtrain.pbs.longitudinal`): the largest phi with
``min(F_max, mu W_d cos phi) >= W (sin phi + f_r cos phi)`` (digest 3.4), found by bisection.
Startability is at rest (no drag); gradeability A at a crawl of 5 km/h (drag included). In this
model they differ only by that drag (the NTC tests differ in procedure: starting involves the
clutch, which is not modelled).

Limits (NTC, recalled, digest 3.3, unverified): startability L1 15 %, L2 12 %, L3 10 %, L4 5 %;
gradeability A L1 20 %, L2 15 %, L3 12 %, L4 8 %.
"""

from __future__ import annotations

from scipy.optimize import brentq

from roadtrain.pbs.common import Scheme, StandardInfo, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.longitudinal import ForceModel, force_model, grade_percent, missing

__all__ = [
    "INFO_GRADEABILITY_A",
    "INFO_STARTABILITY",
    "assess",
    "assess_gradeability_a",
    "max_grade",
]

INFO_STARTABILITY = standard_info(
    standard="startability",
    name="Startability",
    manoeuvre="quasi-static-start-on-grade-v1",
    unit="%",
    method="method: digest 3.4",
)
INFO_GRADEABILITY_A = standard_info(
    standard="gradeability-a",
    name="Gradeability A (maintain motion)",
    manoeuvre="quasi-static-climb-5kmh-v1",
    unit="%",
    method="method: ",
)


def max_grade(model: ForceModel, speed: float = 0.0) -> float:
    """Steepest grade angle [rad] at ``speed`` [m/s] (traction limited; power ignored)."""

    def surplus(phi: float) -> float:
        return model.traction(phi) - model.resistance(speed, phi)

    if surplus(0.0) <= 0.0:
        return 0.0
    return float(brentq(surplus, 0.0, 1.2, xtol=1e-12))


def _assess(info: StandardInfo, assessment: Assessment, speed: float) -> StandardResult:
    model = force_model(assessment.combination)
    if model is None:
        return missing(info, assessment)
    phi = max_grade(model, speed)
    return info.judge(
        assessment.scheme,
        grade_percent(phi),
        settings={"friction": model.friction, "speed_kmh": speed * 3.6},
        extra={"grade_angle_rad": phi, "driven_load_n": model.driven_load},
        message="" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved",
    )


def assess(assessment: Assessment) -> StandardResult:
    """Startability [%]."""
    return _assess(INFO_STARTABILITY, assessment, 0.0)


def assess_gradeability_a(assessment: Assessment) -> StandardResult:
    """Gradeability A [%] at 5 km/h."""
    return _assess(INFO_GRADEABILITY_A, assessment, 5.0 / 3.6)
