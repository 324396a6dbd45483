"""Issue 14 acceptance 5: the tractor-box-only checker, on hand-built situations: a car within
the gap margin of the rear semitrailer (not the tractor) is a conflict the tractor-only checker
misses (count 1) and the every-unit check catches; beside the tractor, or absent, nothing is
missed (count 0)."""

from __future__ import annotations

import numpy as np
import pytest
from tsp_support import no_users

from roadtrain.driver import TwoPointDriver
from roadtrain.tsp import CONSTRAINTS, TrafficSituationPredictor, TSPConfig, UserForecast
from roadtrain.tsp.tractor_only import judge_tractor_only

V80 = 80.0 / 3.6
TRAFFIC = CONSTRAINTS.index("traffic_gap")


@pytest.fixture(scope="module")
def situation(a_double, highway_3):
    driver = TwoPointDriver(a_double, highway_3, lane_id=-2)
    x0 = driver.vehicle_state(V80, station=100.0)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    state = tsp.initial_driver_state(-2, x0)
    free = tsp.predict(x0, state, no_users(), now=0.0)
    return tsp, x0, state, free


def _car_beside(free, unit, gap):
    """A car ``gap`` [m] to the left of ``unit``'s body now (prediction step 0, the same for
    every candidate) and 500 m behind at every later step."""
    box = free.boxes[0, 0, unit]
    users = np.zeros((free.times.size, 1, 5))
    users[:, 0] = [-500.0, 0.0, 0.0, 4.5, 1.8]
    lateral = 0.5 * box[4] + 0.9 + gap
    users[0, 0] = [box[0] - lateral * np.sin(box[2]), box[1] + lateral * np.cos(box[2]),
                   box[2], 4.5, 1.8]  # fmt: skip
    return UserForecast(free.times, users, np.zeros(1, np.int64), ())


def test_car_beside_the_rear_trailer_is_one_missed_conflict(situation):
    tsp, x0, state, free = situation
    margin = TSPConfig().gap_margin
    cycle = tsp.predict(x0, state, _car_beside(free, unit=3, gap=0.2), now=0.0)
    gaps = cycle.margins.unit_gaps
    assert np.allclose(gaps[:, 0, 3], 0.2, atol=1e-9)  # the rear semitrailer, every candidate
    assert np.all(gaps[:, :, 0] > 10.0)  # the tractor's box is far from the car throughout
    # the every-unit check rejects every candidate (the e-brake fallback) ...
    assert np.all(cycle.margins.values[:, TRAFFIC, 0] == pytest.approx(0.2 - margin))
    assert cycle.choice.fallback
    # ... the tractor-only checker passes them and drives into the conflict: counted once
    judged = judge_tractor_only(cycle, margin)
    assert judged.count == 1 and judged.missed
    assert judged.worst_gap == pytest.approx(0.2, abs=1e-9)
    startable = sum(c.feasible for c in cycle.candidates) - int(np.sum(cycle.infeasible))
    assert judged.candidates_missed == startable
    # its choice is the every-unit arbiter's cost ranking among the candidates it passes
    free_choice = judge_tractor_only(free, margin)
    assert judged.index == free_choice.index == free.choice.index


def test_no_trailer_conflict_counts_zero(situation):
    tsp, x0, state, free = situation
    margin = TSPConfig().gap_margin
    # nobody around
    assert judge_tractor_only(free, margin).count == 0
    assert judge_tractor_only(free, margin).candidates_missed == 0
    # the car beside the tractor: the tractor-only checker sees it too
    cycle = tsp.predict(x0, state, _car_beside(free, unit=0, gap=0.2), now=0.0)
    assert cycle.choice.fallback
    judged = judge_tractor_only(cycle, margin)
    assert judged.count == 0 and judged.candidates_missed == 0
    # the car beside the rear trailer but outside the gap margin: no conflict for either
    cycle = tsp.predict(x0, state, _car_beside(free, unit=3, gap=margin + 0.3), now=0.0)
    assert not cycle.choice.fallback
    assert judge_tractor_only(cycle, margin).count == 0
