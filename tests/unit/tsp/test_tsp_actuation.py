"""The actuation requests go to the axles through the public allocation: the chosen
candidate's first cycle, turned into (road-wheel angle, acceleration request) and allocated
again, gives back the axle forces the driver kernel applied in the prediction."""

from __future__ import annotations

import numpy as np
from tsp_support import no_users

from roadtrain.driver import TwoPointDriver
from roadtrain.driver import kernel as K
from roadtrain.tsp import Manoeuvre, TrafficSituationPredictor
from roadtrain.tsp.actuation import acceleration_request, allocate


def test_requests_allocated_again_give_the_predicted_axle_forces(a_double, highway_3):
    tsp = TrafficSituationPredictor(a_double, highway_3)
    x = TwoPointDriver(a_double, highway_3, lane_id=-2).vehicle_state(22.0, station=100.0)
    cycle = tsp.predict(x, tsp.initial_driver_state(-2, x), no_users())
    row = tsp.driver.params()
    n_in = a_double.system.n_inputs
    first, n_ax = int(row[K.P_FX0]), int(row[K.P_NAX])
    for m in (Manoeuvre.FOLLOW, Manoeuvre.SLOW_DOWN, Manoeuvre.EMERGENCY_BRAKE):
        c = [cand.manoeuvre for cand in cycle.candidates].index(m)
        us = cycle.inputs[c, :60]
        v = cycle.states[c, :60, a_double.nq]
        acc = acceleration_request(row, us, v)
        steer = us[:, int(row[K.P_STEER])]
        grade = us[:, int(row[K.P_GRADE_IN])]
        again = allocate(row, steer, acc, grade, v, n_in, system=a_double.system)
        scale = np.abs(us[:, first : first + n_ax]).max()
        np.testing.assert_allclose(again, us, rtol=0, atol=1e-9 * scale)
    # independent figure: the axle forces add up to the feed-forward force, split by the
    # drive weights when driving and the brake weights when braking
    system = a_double.system
    acc = np.array([0.5, -2.0])
    out = allocate(row, 0.0, acc, 0.0, 20.0, n_in, system=system)
    force = system.total_mass * acc + system.constant_resistance + system.drag_coefficient * 400.0
    fx = out[:, first : first + n_ax]
    np.testing.assert_allclose(fx.sum(axis=1), force, rtol=1e-12)
    np.testing.assert_allclose(fx[0], force[0] * system.drive_weights, rtol=1e-12)
    np.testing.assert_allclose(fx[1], force[1] * system.brake_weights, rtol=1e-12)


def test_the_plant_shares_the_tabulated_inputs_kernel():
    """The plant's controller is the tabulated inputs' (one compiled kernel for the plant and
    the PBS manoeuvres, issue 11); its update leaves the state alone (no speed hold)."""
    from roadtrain.sim import controllers
    from roadtrain.tsp.actuation import Actuation

    actuation = Actuation(n_inputs=5, n_axles=3)
    assert Actuation.output is controllers.TabulatedInputs.output
    assert Actuation.update is controllers.TabulatedInputs.update
    params = actuation.table(np.array([0.0, 0.1]), np.ones((2, 5)))
    state = actuation.initial_state() + 0.25
    Actuation.update(0.05, np.full(8, 3.0), params, state)
    np.testing.assert_array_equal(state, [0.25])
