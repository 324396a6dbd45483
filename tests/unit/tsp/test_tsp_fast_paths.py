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



def test_next_states_taken_inside_the_horizon_run_equal_a_separate_cycle_run(
    a_double, highway_3
):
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
