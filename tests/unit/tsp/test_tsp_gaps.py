"""Issue 14: the lead and lag gaps the TSP accepts when it starts a lane change, against a
hand-computed situation, and the simulator study's figures the report sets them beside."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from roadtrain.driver import straight_road
from roadtrain.errors import RoadtrainValidationError
from roadtrain.traffic import SubjectVehicle
from roadtrain.traffic.objects import TrafficSnapshot
from roadtrain.traffic.vehicles import VehicleClass, VehicleShape
from roadtrain.tsp.gaps import SIMULATOR_STUDY, accepted_gaps, gap_at, gap_table

REFERENCE = Path(__file__).parents[2] / "reference" / "tsp" / "accepted_gaps_simulator_study.json"
LENGTHS = (6.0, 13.6, 2.5, 13.6)  # A-double units, 0.5 m apart: 37.2 m front to rear


def _snapshot(rows):
    """Road users from rows ``(front station [m], lane id, speed [m/s], length [m])``."""
    n = len(rows)
    s, lane, speed, length = (np.array([r[k] for r in rows]) for k in range(4))
    return TrafficSnapshot(
        time=3.0, ids=np.arange(n, dtype=np.int64), classes=(VehicleClass.CAR,) * n,
        shapes=tuple(VehicleShape.box(float(ln), 1.8) for ln in length), s=s.astype(float),
        d=np.zeros(n), lane=lane.astype(np.int64), target_lane=lane.astype(np.int64),
        speed=speed.astype(float), acceleration=np.zeros(n), lateral_speed=np.zeros(n),
        parameters=np.zeros((n, 11)),
    )  # fmt: skip


@pytest.fixture(scope="module")
def road():
    return straight_road(3, length=1000.0)


def _subject(road, front=300.0, speed=22.0):
    d = float(road.lane_centre_offset(-2, front))
    return SubjectVehicle.on_road(road.reference_line, s=front, d=d, speed=speed, lengths=LENGTHS)


def test_gaps_of_a_hand_computed_situation(road):
    # subject: front at s = 300 m, rear at 300 - 37.2 = 262.8 m, 22 m/s, in lane -2; target -1
    snap = _snapshot([
        (340.0, -1, 20.0, 4.5),   # lead: rear at 335.5 m -> 35.5 m, 35.5 / 22 = 1.6136 s
        (420.0, -1, 20.0, 4.5),   # further ahead: not the lead
        (250.0, -1, 25.0, 4.5),   # lag: front 12.8 m behind the rear, 12.8 / 25 = 0.512 s
        (180.0, -1, 30.0, 16.0),  # further behind: not the lag
        (310.0, -2, 15.0, 4.5),   # the subject's own lane: ignored
    ])  # fmt: skip
    g = gap_at(road, snap, _subject(road), -1, time=3.0, manoeuvre="lane-change-left")
    assert g.lead_distance == pytest.approx(35.5, abs=1e-9)
    assert g.lag_distance == pytest.approx(12.8, abs=1e-9)
    assert g.lead_gap == pytest.approx(35.5 / 22.0, abs=1e-9)
    assert g.lag_gap == pytest.approx(12.8 / 25.0, abs=1e-9)
    assert g.lag_speed == 25.0 and g.speed == 22.0 and g.target_lane == -1


def test_alongside_user_makes_both_gaps_zero_and_an_empty_lane_infinite(road):
    beside = _snapshot([(280.0, -1, 22.0, 4.5)])  # between rear 262.8 and front 300
    g = gap_at(road, beside, _subject(road), -1)
    assert g.lead_gap == 0.0 and g.lag_gap == 0.0
    empty = gap_at(road, _snapshot([(280.0, -3, 22.0, 4.5)]), _subject(road), -1)
    assert math.isinf(empty.lead_gap) and math.isinf(empty.lag_gap)
    with pytest.raises(RoadtrainValidationError, match="speed"):
        gap_at(road, beside, _subject(road, speed=float("nan")), -1)


def test_gaps_are_taken_at_each_lane_change_start_only(road):
    snap = _snapshot([(340.0, -1, 20.0, 4.5), (250.0, -1, 25.0, 4.5)])
    sub = _subject(road)
    chosen = ["keep-speed", "lane-change-left", "follow", "lane-change-left", "lane-change-left"]
    lanes = [-2, -1, -1, -1, -1]
    gaps = accepted_gaps(road, chosen, lanes, [(snap, sub)] * 5)
    assert [g.manoeuvre for g in gaps] == ["lane-change-left", "lane-change-left"]  # cycles 1, 3
    with pytest.raises(RoadtrainValidationError, match="records"):
        accepted_gaps(road, chosen, lanes, [(snap, sub)] * 4)
    rows = {r["gap"]: r for r in gap_table(gaps)}
    assert rows["lead"]["median_s"] == pytest.approx(35.5 / 22.0)
    assert rows["lag"]["lane_changes"] == 2 and rows["lag"]["with_user"] == 2


def test_the_study_figures_match_the_reference_file():
    ref = json.loads(REFERENCE.read_text())
    assert SIMULATOR_STUDY == {
        "lead_s": ref["lead_gap_s"], "lag_s": ref["lag_gap_s"], "speed_mps": ref["mean_speed_mps"]
    }  # fmt: skip
