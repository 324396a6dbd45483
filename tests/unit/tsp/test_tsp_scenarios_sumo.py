"""Issue 14: the highway scenarios with SUMO driving the traffic (the ``sumo`` extra). The
decisions are those of the built-in emulation's scenarios, and no unit of the A-double touches
a road user or leaves the road (ground truth: the plant's unit boxes against SUMO's vehicles)."""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.errors import RoadtrainValidationError
from roadtrain.tsp import Manoeuvre
from roadtrain.tsp.gaps import RecordingTraffic
from roadtrain.tsp.scenarios import SCENARIOS, run

pytest.importorskip("libsumo")


def _no_conflict(result) -> None:  # type: ignore[no-untyped-def]
    assert not result.collided, f"least gap {np.min(result.actual_gap):.3f} m"
    assert not result.left_road, f"least road margin {np.min(result.actual_road_margin):.3f} m"


@pytest.mark.slow
def test_overtake_on_sumo_changes_lane_and_passes_the_truck():
    scn = SCENARIOS["overtake-sumo-v1"]
    assert scn.backend == "sumo"
    traffic = RecordingTraffic(scn.traffic(scn.road))
    try:
        result = run(scn, traffic=traffic)
    finally:
        traffic.close()
    _no_conflict(result)
    chosen = result.manoeuvres()
    assert chosen[0] == Manoeuvre.LANE_CHANGE_LEFT.value
    assert result.lane.max() == 1  # reached the left lane
    # SUMO drove the truck at its desired 16 m/s (IDM, nobody ahead) while it was overtaken
    # (its IDM brakes for the A-double merging back in front of it: measured down to 13.9 m/s),
    # and the A-double ended ahead of it: the overtake is done
    times = np.array([snap.time for snap, _ in traffic.records])
    speeds = np.array([snap.speed[0] for snap, _ in traffic.records])
    assert np.all(np.abs(speeds[(times > 5.0) & (times < 10.0)] - 16.0) < 0.05)
    snap, subject = traffic.records[-1]
    s_rear = min(scn.road.to_frenet(np.array([b.x]), np.array([b.y]))[0][0]
                 for b in subject.boxes)  # fmt: skip
    assert s_rear > snap.s[0]


@pytest.mark.slow
def test_cut_in_on_sumo_forces_an_emergency_brake():
    scn = SCENARIOS["cut-in-sumo-v1"]
    traffic = RecordingTraffic(scn.traffic(scn.road))
    try:
        result = run(scn, traffic=traffic)
    finally:
        traffic.close()
    _no_conflict(result)
    assert Manoeuvre.EMERGENCY_BRAKE.value in result.chosen
    # SUMO carried out the script: the car changed into the subject's lane, then braked at
    # 5 m/s^2 (the speeds it reported, 3.5 s to 6.5 s) to a stop
    times = np.array([snap.time for snap, _ in traffic.records])
    speed = np.array([snap.speed[0] for snap, _ in traffic.records])
    lanes = np.array([snap.lane[0] for snap, _ in traffic.records])
    assert lanes[times < 0.9].tolist() == [-1] * int(np.sum(times < 0.9))
    assert np.all(lanes[times > 3.0] == -2)
    window = (times > 3.5) & (times < 6.5)
    slope = np.polyfit(times[window], speed[window], 1)[0]
    assert slope == pytest.approx(-5.0, rel=0.03)
    assert speed[-1] == pytest.approx(0.0, abs=1e-9)


def test_sumo_commands_are_checked_before_sumo_starts():
    from roadtrain.driver import straight_road
    from roadtrain.traffic import TrafficPopulation, VehicleClass, nominal_shape
    from roadtrain.traffic.sumo import SumoLaneChange, SumoSpeed, SumoTraffic

    road = straight_road(2, length=1000.0)
    pop = TrafficPopulation.from_vehicles(
        [(VehicleClass.CAR, nominal_shape(VehicleClass.CAR), 100.0, -1, 20.0)]
    )
    with pytest.raises(RoadtrainValidationError, match="lane_id"):
        SumoTraffic(road, pop, commands=(SumoLaneChange(time=1.0, vehicle=0, lane_id=-5),))
    with pytest.raises(RoadtrainValidationError, match="vehicle"):
        SumoTraffic(road, pop, commands=(SumoSpeed(time=1.0, vehicle=3, speed=1.0),))
    with pytest.raises(RoadtrainValidationError, match="speed"):
        SumoSpeed(time=1.0, vehicle=0, speed=-1.0)
