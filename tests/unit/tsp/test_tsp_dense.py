"""Issue 14: 10 minutes of dense traffic at 60-90 km/h (``dense-v1``): no unit of the A-double
overlaps a road user and none leaves the road; the sensor range the TSP sees it through keeps
exactly the road users within range."""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.driver import straight_road
from roadtrain.traffic import (
    EmulatedTraffic,
    SubjectVehicle,
    TrafficPopulation,
    VehicleClass,
    nominal_shape,
)
from roadtrain.tsp.scenarios import SCENARIOS, SensorRange, run


def test_sensor_range_keeps_the_road_users_within_range():
    road = straight_road(3, length=3000.0)
    car = nominal_shape(VehicleClass.CAR)
    # fronts [m]; the users move about 2 m in the one step below
    fronts = [100.0, 240.0, 260.0, 900.0, 1020.0 + car.length, 1040.0 + car.length]
    pop = TrafficPopulation.from_vehicles([(VehicleClass.CAR, car, s, -1, 20.0) for s in fronts])
    seen = SensorRange(EmulatedTraffic(road, pop, dt=0.1), behind=300.0, ahead=400.0)
    assert seen.snapshot().size == len(fronts)  # never stepped: no subject yet, everybody
    # five 20 m boxes, front at 640 m: centres 630 ... 550 m, so the range is 250 ... 1030 m
    subject = SubjectVehicle.on_road(road.reference_line, s=640.0, d=-5.25, speed=0.0,
                                     lengths=(20.0,) * 5, gaps=(0.0,) * 4)  # fmt: skip
    seen.step(subject)
    everybody = seen._inner.snapshot()
    moved = everybody.s - np.array(fronts)
    assert np.all((moved > 1.0) & (moved < 3.0))
    got = seen.snapshot()
    # in range: front >= 250 m and rear <= 1030 m: the 3rd, 4th and 5th users
    np.testing.assert_array_equal(got.ids, everybody.ids[[2, 3, 4]])
    assert got.s.tolist() == everybody.s[[2, 3, 4]].tolist()
    assert len(seen.objects()) == pop.size  # the ground truth sees everybody


@pytest.mark.slow
def test_ten_minutes_of_dense_traffic_without_a_conflict():
    scn = SCENARIOS["dense-v1"]
    assert scn.duration == 600.0
    result = run(scn)
    assert result.times[-1] == pytest.approx(600.0, abs=1e-6)
    assert not result.collided, f"least gap {np.min(result.actual_gap):.3f} m"
    assert not result.left_road, f"least road margin {np.min(result.actual_road_margin):.3f} m"
    # dense: a road user within 60 m of some unit most of the time; the A-double kept moving
    # with the traffic, congested in its lanes (measured: 7.33 km in the 10 minutes, 44 km/h
    # mean), never faster than the fastest desired speed (90 km/h)
    assert np.mean(result.actual_gap < 60.0) > 0.5
    travelled = result.unit_boxes[-1, 0, 0] - result.unit_boxes[0, 0, 0]
    assert 600.0 * 30.0 / 3.6 < travelled < 600.0 * 90.0 / 3.6
