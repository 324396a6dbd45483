"""Steer-tyre friction demand in the 90 degree turn.

Manoeuvre: the steer history of the kinematic turn (:mod:`roadtrain.pbs.low_speed_turn`),
replayed against distance in the nonlinear one-track model at 5 km/h, where the tyre forces
exist (tandem and tridem scrub load the steer tyres).

Metric (NTC, recalled, digest 3.3, unverified): the peak friction the steer tyres use, as a
percentage of the available peak friction ``mu_peak = 0.8``:
``100 max_t |F_y,steer| / (mu_peak F_z,steer)`` over the steered axles.

Limit (NTC, recalled, digest 3.3, unverified): at most 80 %.
"""

from __future__ import annotations

import numpy as np

from roadtrain.pbs.common import (
    ManoeuvreFailed,
    Scheme,
    StandardResult,
)
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.pbs.low_speed_turn import LOW_SPEED_TURN_ID, turn_run
from roadtrain.sim import Simulation, SimulationResult, SpeedHold, Tabulated

__all__ = ["INFO", "PEAK_FRICTION", "assess", "friction_demand_run"]

#: Peak tyre-road friction of the test (NTC, recalled, digest 3.3, unverified).
PEAK_FRICTION = 0.8
SPEED = 5.0 / 3.6

INFO = standard_info(
    standard="steer-tyre-friction-demand",
    name="Steer-tyre friction demand",
    manoeuvre=LOW_SPEED_TURN_ID,
    unit="%",
    method="method: ",
)


def friction_demand_run(assessment: Assessment) -> SimulationResult:
    """The (cached) one-track replay of the turn at 5 km/h."""

    def build() -> SimulationResult:
        run = turn_run(assessment)
        kin = run.result
        scale = run.speed / SPEED
        times = kin.time * scale
        duration = float(np.round(times[-1] / 0.02) * 0.02)
        model = assessment.one_track
        x0 = model.initial_state(SPEED, x=float(kin["x_0"][0]), y=float(kin["y_0"][0]))
        sim = Simulation(
            model,
            {"steer": Tabulated(times=tuple(times), values=tuple(run.steer))},
            duration=duration,
            dt=0.02,
            initial_state=x0,
            speed_hold=SpeedHold(target_speed=SPEED),
        )
        result = sim.run()
        if not result.completed:
            raise ManoeuvreFailed(f"the 5 km/h turn {result.message}")
        return result

    return assessment.cached("friction-demand", build)


def assess(assessment: Assessment) -> StandardResult:
    """Steer-tyre friction demand of ``assessment.combination`` [%]."""
    result = friction_demand_run(assessment)
    run = turn_run(assessment)
    unit0 = assessment.combination.units[0]
    demands = []
    for k, axle in enumerate(unit0.axles):
        if axle.steered:
            fy = np.abs(result[f"fy_0_{k}"])
            fz = result[f"fz_0_{k}"]
            demands.append(float(np.nanmax(fy / (PEAK_FRICTION * fz))) * 100.0)
    return INFO.judge(
        assessment.scheme,
        max(demands),
        settings={
            "manoeuvre": LOW_SPEED_TURN_ID,
            "speed_kmh": SPEED * 3.6,
            "peak_friction": PEAK_FRICTION,
            "model": f"one-track at 5 km/h, steer replayed from the turn ({run.turn.model.value})",
        },
        trace={"friction_demand_turn": result},
        message="" if assessment.scheme is Scheme.NTC else "no Swedish limit retrieved",
    )
