"""Issue 14 acceptance tests 2 and 3: exact constraint checks, and no physics of its own."""

from __future__ import annotations

import numpy as np
import pytest
from tsp_support import no_users

from roadtrain.driver import DriverMode, ModeSchedule, TwoPointDriver, lvc_driver
from roadtrain.driver import kernel as K
from roadtrain.sim.stepper import Stepper
from roadtrain.tsp import (
    CONSTRAINTS,
    Integrator,
    Manoeuvre,
    TrafficSituationPredictor,
    TSPConfig,
    UserForecast,
)

V80 = 80.0 / 3.6


def _mid_manoeuvre(model, samples, schedule, t0):
    driver = TwoPointDriver(model, samples, lvc_driver(), lane_id=-2, schedule=schedule)
    stepper = Stepper(model, driver, initial_state=driver.vehicle_state(V80), dt=0.05)
    stepper.advance(int(round(t0 / 0.05)))
    return driver, stepper


@pytest.mark.parametrize(
    ("manoeuvre", "schedule"),
    [
        # the lane change under way goes on in the "follow" candidate
        (Manoeuvre.FOLLOW, ModeSchedule.of((1.0, DriverMode.LANE_CHANGE_LEFT))),
        # abort from mid-change at t0 = 4 s
        (
            Manoeuvre.ABORT,
            ModeSchedule.of(
                (1.0, DriverMode.LANE_CHANGE_LEFT), (4.0, DriverMode.ABORT_LANE_CHANGE_LEFT)
            ),
        ),
        # the decision at t0 is taken after the driver's update at t0, so a new acceleration
        # demand first acts at its next update: the open-loop twin switches at t0 + dt (a lane
        # reference switch is station-based and has no such lag, see the abort case)
        (
            Manoeuvre.EMERGENCY_BRAKE,
            ModeSchedule.of((1.0, DriverMode.LANE_CHANGE_LEFT), (4.05, DriverMode.EMERGENCY_BRAKE)),
        ),
    ],
)
def test_prediction_equals_open_loop_simulation_from_a_mid_manoeuvre_state(
    a_double, highway_3, manoeuvre, schedule
):
    """Acceptance 3: a candidate started at t0 = 4 s (mid lane change) equals the open-loop
    simulation of the same driver and vehicle (uninterrupted, the switch at t0 in its schedule)
    to round-off: the predictor adds no physics of its own. Its carried driver state equals the
    simulation's driver state one cycle later."""
    t0 = 4.0
    _, stepper = _mid_manoeuvre(
        a_double, highway_3, ModeSchedule.of((1.0, DriverMode.LANE_CHANGE_LEFT)), t0
    )
    reference = TwoPointDriver(a_double, highway_3, lvc_driver(), lane_id=-2, schedule=schedule)
    whole = reference.simulation(duration=t0 + 10.0, speed=V80, dt=0.05).run()
    # the simulation integrates with RK4; the predictor's default scheme is Heun's (its
    # accuracy: test_tsp_integrator.py), so the twin is predicted with RK4 here
    rk4 = TSPConfig(integrator=Integrator.RK4)
    tsp = TrafficSituationPredictor(a_double, highway_3, config=rk4)
    cycle = tsp.predict(stepper.state, stepper.controller_state, no_users(), now=t0)
    names = [c.manoeuvre for c in cycle.candidates]
    assert Manoeuvre.ABORT in names and Manoeuvre.LANE_CHANGE_LEFT not in names
    k = names.index(manoeuvre)
    k0 = int(round(t0 / 0.05))
    np.testing.assert_allclose(cycle.states[k], whole.states[k0:], rtol=0, atol=1e-7)
    # the state carried to the next cycle is the reference driver's 0.1 s later
    ref_stepper = Stepper(a_double, reference, initial_state=reference.vehicle_state(V80), dt=0.05)
    ref_stepper.advance(k0 + 2)
    carried = cycle.next_states[k]
    expected = ref_stepper.controller_state
    for idx in (K.S_MODE, K.S_TARGET, K.S_ORIGIN, K.S_WCMD, K.S_WHEEL, K.S_ACC, K.S_IDX, K.S_S):
        assert carried[idx] == pytest.approx(expected[idx], abs=1e-9)


def test_trailer_only_overlap_is_flagged_at_that_step_only(a_double, highway_3):
    """Acceptance 2: a car placed at one prediction step so that it overlaps the rear
    semitrailer's body by 0.2 m sideways, but nowhere near the tractor, is flagged at exactly
    that step and only for that unit; the gap there equals minus the 0.2 m overlap (aligned
    boxes: the separating-axis depth is the overlap of the lateral projections)."""
    driver = TwoPointDriver(a_double, highway_3, lane_id=-2)
    x0 = driver.vehicle_state(V80, station=100.0)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    state = tsp.initial_driver_state(-2, x0)
    free = tsp.predict(x0, state, no_users(), now=0.0)
    keep = [c.manoeuvre for c in free.candidates].index(Manoeuvre.FOLLOW)
    step, unit = 77, 3  # the rear semitrailer
    trailer = free.boxes[keep, step, unit]
    car_width, overlap = 1.8, 0.2
    users = np.zeros((201, 1, 5))
    users[:, 0] = [-500.0, 0.0, 0.0, 4.5, car_width]  # far behind, except at ``step``
    lateral = 0.5 * trailer[4] + 0.5 * car_width - overlap
    users[step, 0] = [
        trailer[0] - lateral * np.sin(trailer[2]),
        trailer[1] + lateral * np.cos(trailer[2]),
        trailer[2],
        4.5,
        car_width,
    ]
    forecast = UserForecast(free.times, users, np.zeros(1, np.int64), ())
    cycle = tsp.predict(x0, state, forecast, now=0.0)
    gaps = cycle.margins.unit_gaps[keep]
    assert gaps[step, unit] == pytest.approx(-overlap, abs=1e-9)
    assert gaps[step, 0] > 10.0 and np.all(gaps[step, :3] > 1.0)  # the rest is clear
    traffic = CONSTRAINTS.index("traffic_gap")
    bad = np.flatnonzero(cycle.margins.values[keep, traffic] < 0.0)
    np.testing.assert_array_equal(bad, [step])
    assert cycle.margins.first_violation()[keep, traffic] == step
    # independent oracle: shapely's polygon intersection of the same two boxes
    shapely = pytest.importorskip("shapely")
    from roadtrain.geometry import corners_of_boxes

    a = shapely.Polygon(corners_of_boxes(cycle.boxes[keep, step, unit]))
    b = shapely.Polygon(corners_of_boxes(users[step, 0]))
    assert a.intersection(b).area == pytest.approx(overlap * 4.5, rel=1e-6)
    # a tractor-box-only checker misses it
    assert np.all(gaps[:, 0] > 0.0)
