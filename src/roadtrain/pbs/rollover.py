"""Static rollover threshold (SRT) and load transfer ratio (LTR): calls the roll model if present.

The roll / load-transfer model (``roadtrain.models.rollover``, the two-track issue) is imported
at run time; when it is not importable both standards are reported as "not assessed", never
with a made-up number, and the rearward-amplification limit (5.7 SRT_rrcu) is not applied.

Interface expected from the roll model (checked at run time, so nothing here breaks when it
lands): ``static_rollover_threshold(combination)`` returning a result with ``groups`` (each with
a ``threshold`` [g], front to rear; :class:`roadtrain.models.rollover.RolloverResult`), a
sequence of thresholds or one float. LTR replays the lane-change steer on the two-track model
(:class:`roadtrain.models.two_track.TwoTrackModel`, channels ``ltr_group_g``).

Limits (NTC SRT, recalled, digest 3.3, unverified): >= 0.35 g (0.40 g for dangerous-goods tankers
and buses). Rigid bound for orientation: ``t / (2 h)`` (digest 6, item 8). LTR: RTAC <= 0.6
(recalled, digest 3.3, unverified).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any

from roadtrain.pbs.common import StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info

__all__ = ["INFO_LTR", "INFO_SRT", "assess", "assess_ltr", "rearmost_unit_srt", "roll_model"]

INFO_SRT = standard_info(
    standard="static-rollover-threshold",
    name="Static rollover threshold",
    manoeuvre="steady-ramp-steer-or-tilt-v1",
    unit="g",
    method="method: thesis section 4.4, fig. 4.5",
)
INFO_LTR = standard_info(
    standard="load-transfer-ratio",
    name="Load transfer ratio",
    manoeuvre="sae-j2179-lane-change-v1",
    unit="-",
    method="RTAC measure, reported beside the value, not judged",
)

_MISSING = (
    "not assessed: the roll / load-transfer model (roadtrain.models.rollover) is not available yet"
)


def roll_model() -> Any | None:
    """The ``roadtrain.models.rollover`` module if it can be imported, else ``None``."""
    try:
        return importlib.import_module("roadtrain.models.rollover")
    except ImportError:
        return None


def _srt_values(assessment: Assessment) -> list[float] | None:
    module = roll_model()
    function = getattr(module, "static_rollover_threshold", None) if module else None
    if function is None:
        return None

    def compute() -> list[float]:
        value = function(assessment.combination)
        groups = getattr(value, "groups", None)
        if groups is not None:  # RolloverResult: one GroupRollover (.threshold) per group
            return [float(g.threshold) for g in groups]
        if isinstance(value, Sequence):
            return [float(v) for v in value]
        return [float(value)]

    return assessment.cached("srt", compute)


def rearmost_unit_srt(assessment: Assessment) -> float | None:
    """SRT of the rearmost roll-coupled unit set [g], or ``None`` if not assessed."""
    values = _srt_values(assessment)
    return values[-1] if values else None


def assess(assessment: Assessment) -> StandardResult:
    """SRT (the lowest of the roll-coupled unit sets), or "not assessed"."""
    values = _srt_values(assessment)
    if not values:
        return INFO_SRT.not_assessed(assessment.scheme, _MISSING)
    return INFO_SRT.judge(
        assessment.scheme,
        min(values),
        extra={f"roll_set_{i}": v for i, v in enumerate(values)},
        settings={"model": "roadtrain.models.rollover"},
    )


def assess_ltr(assessment: Assessment) -> StandardResult:
    """LTR in the lane change: the one-track lane-change steer (SAE J2179 path following)
    replayed on the two-track model; LTR = max over time of |F_z,R - F_z,L| / (F_z,R + F_z,L)
    of the rearmost roll-coupled unit set (RTAC definition, recalled). "Not assessed" if the
    roll model is not available."""
    module = roll_model()
    if module is None:
        return INFO_LTR.not_assessed(assessment.scheme, _MISSING)
    import numpy as np

    from roadtrain.models.two_track import TwoTrackModel
    from roadtrain.pbs.highspeed import lane_change_run
    from roadtrain.sim import Simulation, SpeedHold, Tabulated

    run = lane_change_run(assessment)
    spec = run.spec
    model = TwoTrackModel(assessment.combination)
    result = Simulation(
        model,
        {"steer": Tabulated(times=tuple(run.time), values=tuple(run.steer))},
        duration=spec.duration,
        dt=spec.dt,
        speed_hold=SpeedHold(target_speed=spec.speed),
    ).run()
    if not result.completed:
        return INFO_LTR.failed_to_complete(
            assessment.scheme, f"the two-track lane change {result.message}"
        )
    groups = sorted(k for k in result.channels if k.startswith("ltr_group_"))
    rearmost = groups[-1]
    value = float(np.max(np.abs(result[rearmost])))
    return INFO_LTR.judge(
        assessment.scheme,
        value,
        extra={k: float(np.max(np.abs(result[k]))) for k in groups},
        settings={**spec.settings(), "model": "two_track", "group": rearmost},
    )
