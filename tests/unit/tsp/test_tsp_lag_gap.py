"""Issue 14: the lag-gap constraint at the lane crossing (``roadtrain.tsp.lag_gap``).

Hand-built scenes on a straight three-lane road (reference line along +x, so the station is x
and the left offset is y): a truck in the target lane at the subject's speed, beside the
trailers, 0.5 s and 3 s behind. The expected margin is computed here from the predicted rear
unit's corners (``corners_of_boxes``) and the truck's hand-placed front, at the crossing step
found here from the corners against the lane border (``Road.lane_border_offset``), not by the
kernel. The limit is the simulator study's accepted lag gap (0.83 s at 17.3 m/s,
``tests/reference/tsp/accepted_gaps_simulator_study.json``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from tsp_support import no_users

from roadtrain.driver import TwoPointDriver, straight_road
from roadtrain.errors import RoadtrainValidationError
from roadtrain.geometry import corners_of_boxes
from roadtrain.tsp import CONSTRAINTS, Manoeuvre, TrafficSituationPredictor, TSPConfig, UserForecast
from roadtrain.tsp.lag_gap import lag_gap_margins

V80 = 80.0 / 3.6
LAG = CONSTRAINTS.index("lag_gap")
TRAFFIC = CONSTRAINTS.index("traffic_gap")
TRUCK_LENGTH, TRUCK_WIDTH = 16.5, 2.55
ROAD = straight_road(3, length=3000.0)
REFERENCE = Path(__file__).parents[2] / "reference" / "tsp" / "accepted_gaps_simulator_study.json"


def test_default_limit_is_the_simulator_studys_lag_gap():
    study = json.loads(REFERENCE.read_text())
    assert TSPConfig().lag_time_gap == study["lag_gap_s"] == 0.83


def test_negative_lag_limit_is_a_clear_error():
    with pytest.raises(RoadtrainValidationError, match="lag_time_gap"):
        TSPConfig(lag_time_gap=-0.1)


def _truck(times, lane_id, x_front0, speed):
    """A truck box in ``lane_id`` whose front is at ``x_front0`` at t = 0, at constant speed."""
    y = float(ROAD.lane_centre_offset(lane_id, 0.0))
    boxes = np.zeros((times.size, 1, 5))
    boxes[:, 0, 0] = x_front0 + speed * times - 0.5 * TRUCK_LENGTH
    boxes[:, 0, 1] = y
    boxes[:, 0, 3] = TRUCK_LENGTH
    boxes[:, 0, 4] = TRUCK_WIDTH
    speeds = np.full((times.size, 1), speed)
    return UserForecast(times, boxes, np.zeros(1, np.int64), (), speeds)


@pytest.fixture(scope="module")
def scene(a_double, highway_3):
    driver = TwoPointDriver(a_double, highway_3, lane_id=-2)
    x0 = driver.vehicle_state(V80, station=300.0)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    state = tsp.initial_driver_state(-2, x0)
    free = tsp.predict(x0, state, no_users())
    return tsp, x0, state, free


def _crossing(boxes, side):
    """First step at which a corner of the rear unit (boxes ``(T, 5)``) is in the lane on
    ``side`` of the middle lane (-2), and the rear unit's rearmost station then."""
    corners = corners_of_boxes(boxes)  # (T, 4, 2)
    if side == "right":
        border = float(ROAD.lane_border_offset(-2, 0.0))
        inside = corners[:, :, 1].min(axis=1) < border
    else:
        border = float(ROAD.lane_border_offset(-1, 0.0))
        inside = corners[:, :, 1].max(axis=1) > border
    assert not inside[0]
    tc = int(np.argmax(inside))
    assert inside[tc]
    return tc, float(corners[tc, :, 0].min())


def _run(scene, side, lag_seconds):
    """Cycle with a truck in the target lane whose front is ``lag_seconds`` (at V80) behind the
    subject's rearmost corner now (negative: beside it), and the hand-computed margin."""
    tsp, x0, state, free = scene
    manoeuvre = Manoeuvre.LANE_CHANGE_RIGHT if side == "right" else Manoeuvre.LANE_CHANGE_LEFT
    k = [c.manoeuvre for c in free.candidates].index(manoeuvre)
    rear_now = float(corners_of_boxes(free.boxes[k, 0, -1])[:, 0].min())
    lane = -3 if side == "right" else -1
    front0 = rear_now - lag_seconds * V80
    users = _truck(free.times, lane, front0, V80)
    cycle = tsp.predict(x0, state, users)
    tc, rear = _crossing(cycle.boxes[k, :, -1], side)
    front = front0 + V80 * free.times[tc]
    expected = (rear - front) / V80 - tsp.config.lag_time_gap
    return cycle, k, tc, expected


@pytest.mark.parametrize("side", ["right", "left"])
def test_truck_beside_the_trailers_makes_the_lane_change_infeasible(scene, side):
    """A truck beside the rear units in the target lane: at the step the rear unit enters that
    lane the lag gap is negative (the truck's front is ahead of the subject's rear), so the
    margin is the hand-computed one, < 0, at that step only, and the lane change is out."""
    ahead = 0.5 * TRUCK_LENGTH + 3.0  # its front 11.25 m ahead of the subject's rear now
    cycle, k, tc, expected = _run(scene, side, -ahead / V80)
    lag = cycle.margins.values[k, LAG]
    assert lag[tc] == pytest.approx(expected, abs=1e-9)
    assert expected < -0.83
    assert np.all(np.isinf(np.delete(lag, tc)))
    assert cycle.margins.first_violation()[k, LAG] == tc
    assert not cycle.choice.feasible[k]
    # staying in lane has no crossing and is not judged by this constraint
    keep = [c.manoeuvre for c in cycle.candidates].index(Manoeuvre.FOLLOW)
    assert np.all(np.isinf(cycle.margins.values[keep, LAG]))
    assert cycle.choice.feasible[keep]


def test_the_tractor_only_checker_does_not_see_the_lag_gap(scene):
    """Acceptance 5 stays a tractor-box check: the lag gap of the rear unit is none of its
    business, so with the truck beside the trailers it passes the right lane change (its
    tractor box stays clear of the truck) and counts that trailer conflict as missed."""
    from roadtrain.tsp.tractor_only import judge_tractor_only

    cycle, k, _, _ = _run(scene, "right", -(0.5 * TRUCK_LENGTH + 3.0) / V80)
    gaps = cycle.margins.unit_gaps[k]
    assert np.min(gaps[:, 0]) > 0.5 and np.min(gaps) < 0.5  # tractor clear, a trailer not
    judged = judge_tractor_only(cycle, 0.5)
    assert judged.candidates_missed >= 1


@pytest.mark.parametrize("side", ["right", "left"])
def test_truck_0_7_s_behind_is_caught_only_by_the_lag_gap(scene, side):
    """0.7 s behind (below the 0.83 s limit): no body overlap, the gap margin (with the users'
    forward stretch of ``time_gap`` = 0.5 s) is met, only the lag-gap constraint makes the lane
    change infeasible, by the hand-computed margin."""
    cycle, k, tc, expected = _run(scene, side, 0.7)
    assert cycle.margins.values[k, LAG, tc] == pytest.approx(expected, abs=1e-9)
    assert -0.3 < expected < 0.0
    assert cycle.margins.minimum()[k, TRAFFIC] > 0.0
    others = np.delete(cycle.margins.values[k], LAG, axis=0)
    assert np.all(others >= 0.0)
    assert not cycle.choice.feasible[k]


@pytest.mark.parametrize("side", ["right", "left"])
def test_truck_three_seconds_behind_lets_the_lane_change_go(scene, side):
    cycle, k, tc, expected = _run(scene, side, 3.0)
    assert cycle.margins.values[k, LAG, tc] == pytest.approx(expected, abs=1e-9)
    assert expected > 0.0
    # the subject's speed hardly changes in the lane change: the lag stays close to 3 s
    assert expected + 0.83 == pytest.approx(3.0, abs=0.1)
    assert cycle.choice.feasible[k]


def test_left_and_right_are_mirror_images(scene):
    """The same scene mirrored about the middle lane gives the same crossing step and margin."""
    for lag_seconds in (-0.5, 0.7, 3.0):
        right = _run(scene, "right", lag_seconds)
        left = _run(scene, "left", lag_seconds)
        assert right[2] == left[2]
        assert right[0].margins.values[right[1], LAG, right[2]] == pytest.approx(
            left[0].margins.values[left[1], LAG, left[2]], abs=1e-6
        )


def test_a_truck_ahead_of_the_subject_is_a_lead_and_one_beside_the_tractor_counts(scene):
    """A truck whose rear is ahead of the subject's front is a lead, not a lag vehicle; one
    beside the tractor (ahead of the rear unit) when the rear unit crosses is alongside the
    combination in the target lane: a negative lag gap, by the hand-computed margin."""
    tsp, x0, state, free = scene
    k = [c.manoeuvre for c in free.candidates].index(Manoeuvre.LANE_CHANGE_RIGHT)
    front_now = float(corners_of_boxes(free.boxes[k, 0, 0])[:, 0].max())
    rear_unit_front = float(corners_of_boxes(free.boxes[k, 0, -1])[:, 0].max())
    users = _truck(free.times, -3, front_now + TRUCK_LENGTH + 5.0, V80)
    cycle = tsp.predict(x0, state, users)
    assert np.all(np.isinf(cycle.margins.values[k, LAG]))
    # its rear 2 m ahead of the rear unit's front: beside the first semitrailer and the tractor
    front0 = rear_unit_front + 2.0 + TRUCK_LENGTH
    assert front0 - TRUCK_LENGTH < front_now
    cycle = tsp.predict(x0, state, _truck(free.times, -3, front0, V80))
    tc, rear = _crossing(cycle.boxes[k, :, -1], "right")
    expected = (rear - (front0 + V80 * free.times[tc])) / V80 - 0.83
    assert cycle.margins.values[k, LAG, tc] == pytest.approx(expected, abs=1e-9)
    assert expected < -0.83


@pytest.mark.slow
def test_overtake_changes_back_with_the_lag_gap_at_the_crossing():
    """``overtake-v1``: the change back in front of the overtaken truck (16 m/s) is timed so
    that when the rear semitrailer's body enters the right lane (ground truth: the plant's unit
    boxes and the truck's snapshot, ``gaps.gap_at``), the truck is at least the limit behind.
    Measured: 0.836 s at the crossing (0 s at the decision: the truck is still beside the
    trailers then, as it may be: the crossing comes about 3.8 s later)."""
    from roadtrain.tsp.gaps import RecordingTraffic, crossing_gaps, gap_at
    from roadtrain.tsp.scenarios import SCENARIOS, run

    scn = SCENARIOS["overtake-v1"]
    rec = RecordingTraffic(scn.traffic(scn.road))
    result = run(scn, traffic=rec)
    assert not result.collided and not result.left_road
    chosen = result.chosen
    starts = [i for i, m in enumerate(chosen) if m == "lane-change-right" and chosen[i - 1] != m]
    assert len(starts) == 1
    border = float(scn.road.lane_border_offset(-1, 0.0))
    for i in range(starts[0], len(rec.records)):
        snap, subject = rec.records[i]
        b = subject.boxes[-1]
        corners = corners_of_boxes(np.array([b.x, b.y, b.heading, b.length, b.width]))
        _, d = scn.road.to_frenet(corners[:, 0], corners[:, 1])
        if np.min(d) < border:
            break
    else:
        raise AssertionError("the rear unit never entered the right lane")
    gap = gap_at(scn.road, snap, subject, -2)
    assert np.isfinite(gap.lag_gap) and gap.lag_speed == pytest.approx(16.0, abs=0.1)
    assert gap.lag_gap >= TSPConfig().lag_time_gap - 0.01  # one 0.1 s cycle of closing in
    # the campaign's crossing_gaps (lane lookup) finds the same cycle as the border scan here
    ids = scn.samples().lane_ids
    crossings = crossing_gaps(scn.road, chosen, [ids[int(k)] for k in result.lane], rec.records)
    assert len(crossings) == 2  # out to the left (nobody behind), back to the right
    assert np.isinf(crossings[0].lag_gap)
    assert crossings[1].lag_gap == gap.lag_gap


def test_a_start_with_the_rear_unit_already_in_the_target_lane_is_judged_now(scene):
    """The rear unit's box already overlaps the target lane at the first step (trailers still
    swinging back from an abort): a candidate that starts the lane change is judged at step 0,
    by the hand-computed margin; one that goes on with a change under way is not judged."""
    tsp, x0, state, free = scene
    win, _ = tsp.window(state, float(x0[tsp.model.nq]))
    row = tsp.driver_row(win, -2, ())
    border = float(ROAD.lane_border_offset(-1, 0.0))  # middle lane (-2) | left lane (-1)
    n_t = 3
    rear = np.zeros((2, n_t, 1, 5))  # one unit: it is the first and the rearmost
    rear[:, :, 0] = [300.0, border - 1.0, 0.0, 13.6, 2.6]  # its left edge 0.3 m over the line
    rear[:, :, 0, 0] += 22.0 * 0.05 * np.arange(n_t)
    truck = np.zeros((n_t, 1, 5))
    truck[:, 0] = [
        300.0 - 6.8 - 10.0 - 8.25,
        float(ROAD.lane_centre_offset(-1, 0.0)),
        0.0,
        16.5,
        2.55,
    ]  # its front 10 m behind the rear unit's rear
    truck[:, 0, 0] += 20.0 * 0.05 * np.arange(n_t)
    speed = np.full((n_t, 1), 20.0)
    left_row = win.lane_index(-1)
    out, crossing = lag_gap_margins(
        row, rear, truck, speed, np.array([left_row, left_row]), 0.83,
        starts=np.array([True, False]),
    )  # fmt: skip
    assert crossing.tolist() == [0, -1]
    assert out[0, 0] == pytest.approx(10.0 / 20.0 - 0.83, abs=1e-9)
    assert np.all(np.isinf(out[0, 1:])) and np.all(np.isinf(out[1]))
