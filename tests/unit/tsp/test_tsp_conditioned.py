"""Road users predicted by the IDM conditioned on each candidate (TSPConfig.traffic): a lane
change that makes a follower in the target lane brake hard is flagged for that candidate only.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.driver import RoadSamples, TwoPointDriver, straight_road
from roadtrain.traffic import EmulatedTraffic
from roadtrain.traffic.idm import IDMParameters
from roadtrain.traffic.mobil import MOBILParameters
from roadtrain.traffic.population import TrafficPopulation, parameter_row
from roadtrain.traffic.prediction import ConditionedIDMPredictor, SubjectPath
from roadtrain.traffic.vehicles import VehicleClass, VehicleShape
from roadtrain.tsp import (
    CONSTRAINTS,
    Manoeuvre,
    TrafficModel,
    TrafficSituationPredictor,
    TSPConfig,
    forecast_users,
)
from roadtrain.tsp.kernels import unit_frenet

V = 22.0


def _one_follower(road, front: float, speed: float):  # type: ignore[no-untyped-def]
    car = VehicleShape(lengths=(4.5,), widths=(1.8,), front_offsets=(0.0,))
    pop = TrafficPopulation(
        classes=(VehicleClass.CAR,),
        shapes=(car,),
        s=np.array([front]),
        lane=np.array([-1]),  # the left lane, the target of a lane change left
        speed=np.array([speed]),
        parameters=parameter_row(IDMParameters(desired_speed=speed), MOBILParameters())[None],
    )
    return EmulatedTraffic(road, pop, dt=0.1)


def test_lane_change_that_makes_the_follower_brake_hard_is_flagged(a_double):
    road = straight_road(3, length=3000.0)
    samples = RoadSamples.from_road(road)
    cfg = TSPConfig(traffic=TrafficModel.CONDITIONED_IDM, time_gap=0.0)
    tsp = TrafficSituationPredictor(a_double, samples, config=cfg)
    x = TwoPointDriver(a_double, samples, lane_id=-2).vehicle_state(V, station=500.0)
    state = tsp.initial_driver_state(-2, x)
    # a car in the left lane 12 m behind the last trailer's rear, 5 m/s faster
    traffic = _one_follower(road, front=500.0 - 29.0 - 12.0, speed=V + 5.0)
    users = forecast_users(
        traffic.snapshot(), traffic.table, samples, horizon=cfg.horizon, dt=cfg.dt
    )
    cycle = tsp.predict(x, state, users)
    names = [c.manoeuvre for c in cycle.candidates]
    k = CONSTRAINTS.index("follower_braking")
    low = cycle.margins.minimum()[:, k]
    left = names.index(Manoeuvre.LANE_CHANGE_LEFT)
    # the lane change left makes the car brake harder than the comfortable 2 m/s^2 ...
    assert low[left] < 0.0
    assert not cycle.choice.feasible[left]
    # ... keeping the lane (or changing right, away from it) imposes nothing on it
    for m in (Manoeuvre.KEEP_SPEED, Manoeuvre.FOLLOW, Manoeuvre.LANE_CHANGE_RIGHT):
        assert low[names.index(m)] == pytest.approx(cfg.comfortable_deceleration, abs=1e-12)
    # oracle: the same candidate through the predictor's single-candidate path (no shortcut)
    boxes = cycle.boxes[left : left + 1]
    frenet = np.empty(boxes.shape[:3] + (3,))
    unit_frenet(tsp.driver_row(samples, -2, ()), boxes, frenet)
    sub = SubjectPath.from_frenet(
        traffic.table, s=frenet[0, :, :, 0], d=frenet[0, :, :, 1],
        relative_heading=frenet[0, :, :, 2], length=tsp.box_geo[:, 1], width=tsp.box_geo[:, 2],
        speed=np.repeat(cycle.states[left, :, a_double.nq][:, None], 4, axis=1),
    )  # fmt: skip
    alone = ConditionedIDMPredictor().predict(
        traffic.snapshot(), traffic.table, horizon=cfg.horizon, dt=cfg.dt, subject=sub
    )
    decel = -np.diff(alone.paths.speed[0]) / cfg.dt
    assert decel.max() > cfg.comfortable_deceleration
    assert low[left] == pytest.approx(cfg.comfortable_deceleration - decel.max(), abs=1e-9)


def test_forecast_traffic_model_leaves_the_braking_margin_at_its_limit(a_double, highway_3):
    from tsp_support import no_users

    tsp = TrafficSituationPredictor(a_double, highway_3)
    x = TwoPointDriver(a_double, highway_3, lane_id=-2).vehicle_state(V, station=100.0)
    cycle = tsp.predict(x, tsp.initial_driver_state(-2, x), no_users())
    k = CONSTRAINTS.index("follower_braking")
    np.testing.assert_array_equal(cycle.margins.values[:, k], 2.0)
