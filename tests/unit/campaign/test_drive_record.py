"""Drive records from the TSP loop's result: boxes, candidates and accelerations."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from roadtrain.campaign.drive import _kinematic_channels, tsp_record


def circle(n: int = 201, v: float = 20.0, radius: float = 200.0) -> tuple[np.ndarray, np.ndarray]:
    """Two units on a left-hand circle at speed v; the second 10 m of arc behind the first."""
    t = np.linspace(0.0, 10.0, n)
    boxes = np.zeros((n, 2, 5))
    for i, lag in enumerate((0.0, 10.0)):
        phi = (v * t - lag) / radius
        boxes[:, i] = np.stack(
            [radius * np.sin(phi), radius * (1 - np.cos(phi)), phi, 6.0 + 0 * t, 2.55 + 0 * t], -1
        )
    return t, boxes


def test_channels_of_steady_circular_motion_are_the_closed_form() -> None:
    t, boxes = circle()
    ch, units = _kinematic_channels(t, boxes)
    inner = slice(5, -5)  # one-sided differences at the ends
    assert ch["speed"][inner] == pytest.approx(20.0, rel=1e-4)
    assert ch["ay_0"][inner] == pytest.approx(20.0**2 / 200.0, rel=1e-3)  # v^2 / R, left > 0
    assert ch["ax_0"][inner] == pytest.approx(0.0, abs=1e-3)
    assert ch["yaw_rate_1"][inner] == pytest.approx(20.0 / 200.0, rel=1e-6)
    # theta_0 = psi_0 - psi_1: the unit in front has turned 10 m / R further
    assert ch["articulation_0"] == pytest.approx(10.0 / 200.0, rel=1e-9)
    assert units["ay_0"] == "m/s^2"


def test_tsp_record_takes_the_choice_and_feasibility_from_the_cycle_log() -> None:
    t, boxes = circle(n=3)
    paths = np.zeros((3, 40, 2))
    paths[:, :, 0] = np.arange(40)
    paths[1, :, 1] = 3.5
    log = []
    for k in range(3):
        for c, name in enumerate(("maintain-lane", "lane-change-left", "e-brake")):
            log.append(
                {"time": float(k), "candidate": name, "feasible": c != 2, "chosen": c == k % 2}
            )
    result = SimpleNamespace(
        times=t,
        unit_boxes=boxes,
        traffic_boxes=(np.zeros((0, 5)), np.ones((2, 5)), np.ones((1, 5))),
        predicted_paths=(paths, paths, paths),
        log=log,
        summary=lambda: {"manoeuvres": ["maintain-lane"], "min_gap_m": 5.0},
    )
    samples = SimpleNamespace(
        x=np.array([0.0, 100.0]),
        y=np.zeros(2),
        heading=np.zeros(2),
        centre=np.array([[-5.25, -5.25], [-1.75, -1.75]]),
        width=np.array([[3.5, 3.5], [3.5, 3.5]]),
        lane_ids=(-2, -1),
    )
    record = tsp_record(result, samples, "t", max_points=10)
    assert record.candidate_names == ("maintain-lane", "lane-change-left", "e-brake")
    assert record.chosen.tolist() == [0, 1, 0]
    assert record.feasible[0].tolist() == [True, True, False]
    assert record.candidates.shape == (3, 3, 10, 2)
    assert record.candidates[0, 1, -1].tolist() == [39.0, 3.5]
    assert record.traffic.shape == (3, 2, 5) and np.isnan(record.traffic[0]).all()
    assert record.traffic[2, 1, 0] != record.traffic[2, 1, 0]  # padding is NaN
    # lane lines: left edge, the line between the lanes, right edge (d = 0, -3.5, -7)
    assert [line[0, 1] for line in record.lane_lines] == pytest.approx([0.0, -3.5, -7.0])


def test_tsp_record_keeps_each_road_users_box_in_one_column_across_cycles() -> None:
    """The object list reorders and drops users between cycles; each (user, unit) keeps its own
    column, so an exported obstacle is the same road user throughout."""
    t, boxes = circle(n=3)
    car7 = [[10.0 + k, 0.0, 0.0, 4.5, 1.8] for k in range(3)]
    truck3 = [[50.0 + k, 3.5, 0.0, 8.0, 2.55] for k in range(3)]  # unit 0 only
    result = SimpleNamespace(
        times=t,
        unit_boxes=boxes,
        traffic_boxes=(
            np.array([car7[0], truck3[0]]),
            np.array([truck3[1], car7[1]]),  # reordered
            np.array([truck3[2]]),  # car 7 gone
        ),
        traffic_keys=(
            np.array([[7, 0], [3, 0]]),
            np.array([[3, 0], [7, 0]]),
            np.array([[3, 0]]),
        ),
        predicted_paths=(np.zeros((0, 2, 2)),) * 3,
        log=[],
        summary=lambda: {"manoeuvres": [], "min_gap_m": 5.0},
    )
    samples = SimpleNamespace(
        x=np.array([0.0, 100.0]), y=np.zeros(2), heading=np.zeros(2),
        centre=np.array([[-1.75, -1.75]]), width=np.array([[3.5, 3.5]]), lane_ids=(-1,),
    )  # fmt: skip
    record = tsp_record(result, samples, "t")
    assert record.traffic_ids.tolist() == [3, 7]
    assert record.traffic[:, 0, 0].tolist() == [50.0, 51.0, 52.0]  # truck 3 throughout
    assert record.traffic[:2, 1, 0].tolist() == [10.0, 11.0]  # car 7, then absent
    assert np.isnan(record.traffic[2, 1]).all()
