"""Controllers composed by name, the integral speed hold, the prescribed speed, and
run_reference across short input pulses."""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import PrescribedSpeed, Pulse, Ramp, Simulation, SingleSine, SpeedHold
from roadtrain.sim.controllers import (
    SpeedHoldController,
    TabulatedInputs,
    allocate_force,
    compose,
    tabulated_params,
)


@pytest.fixture(scope="module")
def model() -> OneTrackModel:
    return OneTrackModel(load_combination("a_double_6x4"))


def test_composed_controllers_equal_the_hand_indexed_controller(model: OneTrackModel) -> None:
    """Table (steer) + speed hold composed by name = the tabulated controller with its speed
    hold packed by hand-placed indices (the layout used before System), to round-off."""
    steer = {"steer": SingleSine(amplitude=0.02, frequency=0.5, start=0.5)}
    hold = SpeedHold(target_speed=22.0)
    system = model.system
    plain = Simulation(model, steer, duration=3.0)  # the table only
    composed = compose(
        system,
        TabulatedInputs(system, plain.time, plain.table),
        SpeedHoldController(system, hold),
    )
    p = model.packed
    loads = p.axle_real[:, 1]
    drive = np.where(p.axle_int[:, 3] > 0, loads, 0.0)
    mass = sum(u.mass for u in model.combination.units)
    by_hand = tabulated_params(
        plain.time,
        plain.table,
        speed_hold=hold,
        total_mass=mass,
        constant_resistance=p.scalars[1] * mass * p.scalars[0],
        drag_coefficient=p.scalars[2],
        drive_weights=drive / drive.sum(),
        brake_weights=loads / loads.sum(),
        first_force_input=p.n_steer,
        speed_state_index=model.nq,
    )
    reference = Simulation(model, steer, duration=3.0, speed_hold=hold)
    np.testing.assert_array_equal(reference.controller.params(), by_hand)
    a = reference.run()
    b = Simulation(
        model, duration=3.0, initial_state=reference.initial_state, controller=composed
    ).run()
    np.testing.assert_allclose(b.states, a.states, rtol=0, atol=1e-9)
    assert composed.ports.reads == ("vx_0",)


def test_compose_refuses_two_writers_of_one_input(model: OneTrackModel) -> None:
    system = model.system
    sim = Simulation(model, duration=1.0)
    table = TabulatedInputs(system, sim.time, sim.table)
    with pytest.raises(RoadtrainValidationError, match="already written"):
        compose(system, table, table)


def test_allocation_sums_to_the_demand(model: OneTrackModel) -> None:
    forces = allocate_force(model.system, np.array([1000.0, -2000.0]))
    np.testing.assert_allclose(forces.sum(axis=1), [1000.0, -2000.0])
    assert np.all(forces[0][~model.system.driven] == 0.0)


def test_integral_speed_hold_holds_100_kmh_within_0_01_kmh(model: OneTrackModel) -> None:
    """Steady cornering at 100 km/h: the tyres' cornering drag is a resistance the
    feed-forward does not know, so a proportional hold settles below the target."""
    target = 100 / 3.6
    steer = {"steer": Ramp(rate=0.008, duration=1.0, start=1.0)}
    runs = {}
    for ki in (0.0, 1.0):
        hold = SpeedHold(target_speed=target, gain=2.0, integral_gain=ki)
        runs[ki] = Simulation(model, steer, duration=40.0, dt=0.05, speed_hold=hold).run()["vx_0"]
    # the proportional hold keeps a steady bias (resistance the feed-forward misses) ...
    p_error = abs(runs[0.0][-1] - target) * 3.6
    # ... the integral action removes it
    i_error = np.max(np.abs(runs[1.0][-100:] - target)) * 3.6
    assert p_error > 0.01
    assert i_error < 0.01


def test_prescribed_speed_is_exact(model: OneTrackModel) -> None:
    steer = {"steer": SingleSine(amplitude=0.03, frequency=0.4, start=0.5)}
    exact = Simulation(model, steer, duration=4.0, speed_hold=PrescribedSpeed(target_speed=20.0))
    result = exact.run()
    assert np.max(np.abs(result["vx_0"] - 20.0)) < 1e-12
    # the lateral response agrees with a tightly held speed (second controller)
    held = Simulation(
        model, steer, duration=4.0, speed_hold=SpeedHold(target_speed=20.0, gain=20.0)
    ).run()
    peak = np.max(np.abs(held["yaw_rate_0"]))
    assert np.max(np.abs(result["yaw_rate_0"] - held["yaw_rate_0"])) < 0.02 * peak


def test_run_reference_honours_a_short_pulse(model: OneTrackModel) -> None:
    """A 0.2 s steer pulse after a quiet lead-in: the adaptive reference once stepped over it
    and returned a yaw rate of exactly 0; it must agree with the fixed-step kernel."""
    sim = Simulation(
        model,
        {"steer": Pulse(amplitude=0.02, width=0.2, start=2.0)},
        duration=5.0,
        speed_hold=SpeedHold(target_speed=22.0),
    )
    fixed = sim.run()["yaw_rate_0"]
    reference = sim.run_reference()["yaw_rate_0"]
    peak = np.max(np.abs(fixed))
    assert peak > 0.01
    assert np.max(np.abs(reference)) == pytest.approx(peak, rel=0.02)
    assert np.max(np.abs(reference - fixed)) < 0.02 * peak


def test_run_reference_honours_the_integral_action_of_the_speed_hold(
    model: OneTrackModel,
) -> None:
    """The speed hold's integral of the speed error is the kernel's sampled controller (advanced
    at every output sample): the adaptive reference must reproduce it, not drop it. The steady
    cornering drag is a resistance the feed-forward misses, so the integral matters."""
    steer = {"steer": Ramp(rate=0.01, duration=1.0, start=0.5)}
    runs = {}
    for ki in (0.0, 1.0):
        hold = SpeedHold(target_speed=25.0, gain=2.0, integral_gain=ki)
        sim = Simulation(model, steer, duration=6.0, dt=0.02, speed_hold=hold)
        runs[ki] = (sim.run(), sim.run_reference(rtol=1e-10, atol=1e-12))
    fixed, reference = runs[1.0]
    gap = np.max(np.abs(reference["vx_0"] - fixed["vx_0"]))
    effect = np.max(np.abs(runs[1.0][0]["vx_0"] - runs[0.0][0]["vx_0"]))
    assert effect > 1e-3  # the integral action changes the speed by millimetres per second
    assert gap < 1e-7 * 25.0  # the reference reproduces it to the integrators' tolerance
    np.testing.assert_allclose(reference.states, fixed.states, rtol=0, atol=1e-6)
    # force inputs m kp (v_target - v_x): a speed gap of 1e-6 m/s is ~0.1 N at ~60 t
    np.testing.assert_allclose(reference.inputs, fixed.inputs, rtol=0, atol=0.5)
