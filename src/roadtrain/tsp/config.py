"""Settings of the traffic situation prediction: horizon, limits, margins, cost weights.

The default lateral-acceleration limit follows from the static rollover threshold (SRT) of the
rearmost roll-coupled group and the one-track model's own error (:func:`lateral_limit`): the
project's validity study (thesis 4.5.1, digest: TSP a_y validity < 0.35 g) measured the one-track
peak lateral acceleration of the A-double within 10 % of the two-track model's up to about
0.25 g and 12-34 % low at 0.35 g. A 0.35 g limit on a one-track prediction is therefore not
conservative; the limit is held inside the 10 % band.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import check_nonnegative, check_positive, quantity
from roadtrain.sim.kernel import Integrator
from roadtrain.units import G

__all__ = [
    "TSPConfig",
    "CostWeights",
    "TrafficModel",
    "lateral_limit",
    "ONE_TRACK_ERROR",
    "VALIDITY_BOUND",
]

#: Largest relative under-prediction of the peak lateral acceleration by the one-track model
#: inside :data:`VALIDITY_BOUND` (project validity study, <= 10 % up to ~0.25 g).
ONE_TRACK_ERROR = 0.10
#: Lateral acceleration [m/s^2] up to which :data:`ONE_TRACK_ERROR` holds (0.25 g).
VALIDITY_BOUND = 0.25 * G


class TrafficModel(enum.Enum):
    """How the cycle predicts the other road users against each candidate.

    ``FORECAST``: the forecast given to the cycle (:func:`~roadtrain.tsp.forecast_users`,
    constant acceleration by default), the same for every candidate: road users do not react
    to the subject. ``CONDITIONED_IDM``: for each candidate, an IDM rollout in which the
    subject's unit boxes stand where the candidate puts them
    (:class:`~roadtrain.traffic.ConditionedIDMPredictor`), so a lane change that makes a
    follower brake is seen (the ``follower_braking`` constraint) and the gaps are checked
    against the reacting traffic.
    """

    FORECAST = "forecast"
    CONDITIONED_IDM = "conditioned-idm"


def lateral_limit(srt: float, *, safety_factor: float = 1.5) -> float:
    """Default limit [m/s^2] on every unit's predicted lateral acceleration.

    ``min(VALIDITY_BOUND, srt g / ((1 + ONE_TRACK_ERROR) safety_factor))``: the true peak is at
    most ``1 + ONE_TRACK_ERROR`` times the predicted one inside the validity band, and stays a
    ``safety_factor`` below the rearmost group's SRT ``srt`` [g]. For the A-double (SRT 0.517 g)
    this is the validity bound, 0.25 g = 2.45 m/s^2 (the SRT term gives 3.07 m/s^2).
    """
    check_positive("srt", srt)
    check_positive("safety_factor", safety_factor)
    return min(VALIDITY_BOUND, srt * G / ((1.0 + ONE_TRACK_ERROR) * safety_factor))


@dataclass(frozen=True, slots=True, kw_only=True)
class CostWeights:
    """Weights of the arbiter's cost (each term is dimensionless, see :mod:`roadtrain.tsp.arbiter`).

    Parameters
    ----------
    progress
        Weight of the distance lost against driving at the desired speed over the horizon.
    comfort
        Weight of the peak lateral acceleration over its limit and of the RMS jerk.
    margin
        Weight of the closeness of the nearest road user (``1 / (1 + gap / 5 m)``).
    lane_change
        Penalty of starting a lane change (a careful driver changes lanes only for a gain).
    keep_right
        Bonus of a lane change right into the rightmost lane (the keep-right rule).
    hysteresis
        Bonus of the manoeuvre chosen in the previous cycle (no flipping).
    requested
        Bonus of the manoeuvre a route layer requests.
    """

    progress: float = quantity("-", default=1.0)
    comfort: float = quantity("-", default=0.02)
    margin: float = quantity("-", default=0.02)
    lane_change: float = quantity("-", default=0.02)
    keep_right: float = quantity("-", default=0.04)
    hysteresis: float = quantity("-", default=0.01)
    requested: float = quantity("-", default=0.1)

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            check_nonnegative(name, getattr(self, name))


@dataclass(frozen=True, slots=True, kw_only=True)
class TSPConfig:
    """Settings of one traffic situation prediction cycle and of the loop around it.

    Parameters
    ----------
    horizon
        Prediction horizon [s] (thesis: up to 10 s).
    dt
        Prediction step [s] (0.05 s: peak lateral acceleration within 0.13 % of 0.01 s).
    cycle
        Control cycle [s] (10 Hz).
    lateral_acceleration_limit
        Limit on every unit's lateral acceleration [m/s^2]; ``nan``: :func:`lateral_limit` of
        the combination's rearmost roll-coupled group.
    gap_margin
        Least gap [m] between any unit's body and any road user's box.
    lag_time_gap
        Least lag time gap [s] to a road user beside or behind in the target lane when the
        rearmost unit enters that lane (:mod:`roadtrain.tsp.lag_gap`; default 0.83 s, the lag
        gap LVC drivers accepted in the driving simulator study, digest 1.4); 0 still forbids
        crossing in beside a road user.
    time_gap
        Each road user's box is stretched forward by its speed times this [s] (the lag gap a
        careful driver leaves when cutting in; :func:`~roadtrain.tsp.forecast_users`).
    edge_margin
        Least distance [m] of every body corner and axle end inside the road edges.
    max_steer
        Road-wheel angle limit [rad].
    max_steer_rate
        Road-wheel angle rate limit [rad/s].
    friction
        Road friction coefficient for the friction use per axle [-].
    slow_down
        Speed reduction of the slow-down candidate [m/s].
    window_behind, window_ahead
        Road window around the vehicle for the candidates [m] (behind the rear; ahead of
        the front beyond the distance covered at the present speed over the horizon).
    weights
        Cost weights of the arbiter.
    traffic
        How road users are predicted per candidate (:class:`TrafficModel`). Default
        ``FORECAST``: road users that do not react to the subject are the conservative case
        for the gap check (a follower keeps closing in on a cutting-in trailer), while the
        conditioned IDM assumes that followers yield, up to ``comfortable_deceleration``; it
        also costs one IDM rollout per candidate each cycle.
    comfortable_deceleration
        Hardest braking [m/s^2] a candidate may impose on another road user (conditioned IDM:
        deceleration beyond what the user would do without the subject).
    parallel
        Run the candidates, their road margins and their gaps on numba's threads. Off by
        default: a cycle's few candidates run faster in one compiled loop than with a thread
        launch per call on a busy machine (``benchmarks/bench_tsp.py`` times both); on an idle
        one of 2+ cores the threads pay; always worth it for many situations in one
        :meth:`~roadtrain.tsp.TrafficSituationPredictor.predict_many` call.
    integrator
        Scheme of the candidates' integration (:class:`~roadtrain.sim.kernel.Integrator`).
        Default ``HEUN`` (second order, half the evaluations of RK4): at 0.05 s its peak lateral
        acceleration of the last unit and its lateral offsets are as close to a 0.01 s RK4
        reference as RK4's own at 0.05 s (``tests/unit/tsp/test_tsp_integrator.py``); ``RK4``
        is what :class:`~roadtrain.sim.Simulation` integrates with, so a prediction then equals
        an open-loop simulation to round-off (acceptance test 3).
    """

    horizon: float = quantity("s", default=10.0)
    dt: float = quantity("s", default=0.05)
    cycle: float = quantity("s", default=0.1)
    lateral_acceleration_limit: float = quantity("m/s^2", default=math.nan)
    gap_margin: float = quantity("m", default=0.5)
    time_gap: float = quantity("s", default=0.5)
    lag_time_gap: float = quantity("s", default=0.83)
    edge_margin: float = quantity("m", default=0.0)
    max_steer: float = quantity("rad", default=0.6)
    max_steer_rate: float = quantity("rad/s", default=0.5)
    friction: float = quantity("-", default=0.8)
    slow_down: float = quantity("m/s", default=4.0)
    window_behind: float = quantity("m", default=60.0)
    window_ahead: float = quantity("m", default=150.0)
    weights: CostWeights = CostWeights()
    traffic: TrafficModel = TrafficModel.FORECAST
    comfortable_deceleration: float = quantity("m/s^2", default=2.0)
    parallel: bool = False
    integrator: Integrator = Integrator.HEUN

    def __post_init__(self) -> None:
        for name in (
            "horizon",
            "dt",
            "cycle",
            "max_steer",
            "max_steer_rate",
            "friction",
            "comfortable_deceleration",
        ):
            check_positive(name, getattr(self, name))
        for name in (
            "gap_margin",
            "time_gap",
            "lag_time_gap",
            "edge_margin",
            "slow_down",
            "window_behind",
            "window_ahead",
        ):
            check_nonnegative(name, getattr(self, name))
        if not isinstance(self.integrator, Integrator):
            raise RoadtrainValidationError(
                "integrator", self.integrator, f"must be one of {[m.name for m in Integrator]}"
            )
        if not isinstance(self.traffic, TrafficModel):
            raise RoadtrainValidationError(
                "traffic", self.traffic, f"must be one of {[m.name for m in TrafficModel]}"
            )
        lim = self.lateral_acceleration_limit
        if not (math.isnan(lim) or lim > 0.0):
            raise RoadtrainValidationError(
                "lateral_acceleration_limit", lim, "must be > 0 [m/s^2] or nan (derived)"
            )
        for name, whole in (("cycle", self.cycle), ("horizon", self.horizon)):
            k = whole / self.dt
            if abs(k - round(k)) > 1e-9 or round(k) < 1:
                raise RoadtrainValidationError(
                    name, whole, f"must be a whole number of dt = {self.dt}"
                )
        if self.cycle >= self.horizon:
            raise RoadtrainValidationError("cycle", self.cycle, "must be shorter than the horizon")

    @property
    def n_steps(self) -> int:
        """Prediction steps over the horizon."""
        return int(round(self.horizon / self.dt))

    @property
    def cycle_steps(self) -> int:
        """Prediction steps per control cycle."""
        return int(round(self.cycle / self.dt))
