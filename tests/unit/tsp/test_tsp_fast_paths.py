"""The cycle's shortcuts change nothing: the per-cycle driver row equals a freshly built
driver's, and the serial and threaded candidate runs agree bit for bit."""

from __future__ import annotations

import numpy as np
from tsp_support import no_users

from roadtrain.driver import LeadObject, TwoPointDriver, lvc_driver
from roadtrain.tsp import TrafficSituationPredictor, TSPConfig

V80 = 80.0 / 3.6


def test_cycle_row_equals_a_freshly_built_drivers_row(a_double, highway_3):
    tsp = TrafficSituationPredictor(a_double, highway_3)
    window = highway_3.window(140.0, 520.0)
    leads = (
        LeadObject(position=260.0, speed=20.0, acceleration=-0.5, lane_id=-2),
        LeadObject(position=300.0, speed=25.0, lane_id=0),
        LeadObject(position=330.0, speed=18.0, acceleration=0.2, lane_id=-1),
    )
    fresh = TwoPointDriver(a_double, window, lvc_driver(), lane_id=-3, leads=leads).params()
    np.testing.assert_array_equal(tsp.driver_row(window, -3, leads), fresh)
    fresh = TwoPointDriver(a_double, highway_3, lvc_driver(), lane_id=-1).params()
    np.testing.assert_array_equal(tsp.driver_row(highway_3, -1, ()), fresh)


def test_threaded_and_serial_candidates_agree_bit_for_bit(a_double, highway_3):
    driver = TwoPointDriver(a_double, highway_3, lane_id=-2)
    x0 = driver.vehicle_state(V80, station=100.0)
    serial = TrafficSituationPredictor(a_double, highway_3)
    threaded = TrafficSituationPredictor(a_double, highway_3, config=TSPConfig(parallel=True))
    state = serial.initial_driver_state(-2, x0)
    a = serial.predict(x0, state, no_users())
    b = threaded.predict(x0, state, no_users())
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.next_states, b.next_states)
    np.testing.assert_array_equal(a.margins.values, b.margins.values)


def test_next_states_taken_inside_the_horizon_run_equal_a_separate_cycle_run(a_double, highway_3):
    """The driver state the loop carries on, snapshotted inside the horizon run, is bit for bit
    the state a separate run of one control cycle leaves (the run it replaces), also from a
    mid-manoeuvre state at t0 > 0."""
    from roadtrain.driver import kernel as K
    from roadtrain.driver.controller import run_rows
    from roadtrain.tsp import Manoeuvre, Situation
    from roadtrain.tsp.candidates import rebase_state

    driver = TwoPointDriver(a_double, highway_3, lane_id=-2)
    x0 = driver.vehicle_state(V80, station=100.0)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    cfg = tsp.config
    state = tsp.initial_driver_state(-2, x0)
    first = tsp.predict(x0, state, no_users())
    pick = [c.manoeuvre for c in first.candidates].index(Manoeuvre.LANE_CHANGE_LEFT)
    x1, s1 = first.states[pick, cfg.cycle_steps], first.next_states[pick]
    for x, st, now in ((x0, state, 0.0), (x1, s1, cfg.cycle)):
        got = tsp.predict(x, st, no_users(), now=now)
        _, _, rows, states, x0s, offset = tsp._prepare(Situation(x, st, no_users(), now))
        ref = states.copy()
        run_rows(
            tsp.system, rows, x0s, ref, duration=cfg.cycle, dt=cfg.dt, record=False,
            parallel=False, integrator=cfg.integrator,
        )  # fmt: skip
        for i in range(len(ref)):
            ref[i] = rebase_state(ref[i], now)
            ref[i, K.S_IDX] += offset
        assert len(ref) == len(got.candidates) >= 5
        np.testing.assert_array_equal(got.next_states, ref)


def test_cycle_row_from_the_road_block_equals_the_windowed_driver_row(a_double, highway_3):
    """The per-cycle row sliced from the road block built once equals ``driver_row`` of the
    cycle's :meth:`window` bit for bit: on a straight road and a curved one (the next-curved
    column, capped at the window's end), with the window clamped at either end of the road,
    with leads per lane and every start lane."""
    from roadtrain.driver import RoadSamples
    from roadtrain.driver import kernel as K
    from roadtrain.road import county_road

    curved = RoadSamples.from_road(county_road(0, length=2000.0))
    assert np.count_nonzero(curved.curvature) > 0
    for samples in (highway_3, curved):
        tsp = TrafficSituationPredictor(a_double, samples)
        state = np.zeros(K.STATE_SIZE)
        end = samples.s0 + samples.ds * (len(samples.x) - 1)
        for s_eye in (0.0, 3.0, 57.3, 480.25, 1200.0, end - 120.0, end - 1.0, end + 50.0):
            state[K.S_S] = s_eye
            for speed in (0.0, 13.4, 27.0):
                for lane in samples.lane_ids:
                    leads = tuple(
                        LeadObject(position=s_eye + 30.0 + 7.0 * k, speed=20.0 - k,
                                   acceleration=-0.1 * k, lane_id=lid)
                        for k, lid in enumerate((0, *samples.lane_ids))
                    )  # fmt: skip
                    win, offset = tsp.window(state, speed)
                    row, got_offset = tsp._cycle_row(state, speed, lane, leads)
                    assert got_offset == offset
                    np.testing.assert_array_equal(row, tsp.driver_row(win, lane, leads))


def test_cycle_row_rejects_what_the_public_path_rejects(a_double, highway_3):
    import pytest

    from roadtrain.driver import kernel as K
    from roadtrain.errors import RoadtrainValidationError

    tsp = TrafficSituationPredictor(a_double, highway_3)
    state = np.zeros(K.STATE_SIZE)
    state[K.S_S] = 400.0
    with pytest.raises(RoadtrainValidationError, match="lane_id"):
        tsp._cycle_row(state, 20.0, 7, ())
    with pytest.raises(RoadtrainValidationError, match="lane_id"):
        tsp._cycle_row(state, 20.0, -2, (LeadObject(position=450.0, speed=10.0, lane_id=9),))
    state[K.S_S] = np.nan
    with pytest.raises(RoadtrainValidationError, match="s_start"):
        tsp._cycle_row(state, 20.0, -2, ())
