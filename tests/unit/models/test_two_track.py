"""Two-track model against independent numbers (issue 4, acceptance 2-5).

* low lateral acceleration: agreement with the one-track model (a second model);
* static wheel loads: half the one-track axle loads; steady-turn load transfer: the roll-moment
  balance ``sum(m h a_y) + sum(m_s g h' phi)`` per roll-coupled group (an invariant);
* mirror symmetry and straight-line invariants; straight braking without yaw;
* the numba, NumPy and CasADi forms of the one set of equations agree to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.backends import to_casadi, to_numba
from roadtrain.models import OneTrackModel, Resistance
from roadtrain.models.two_track import TwoTrackModel, TwoTrackOptions, roll_groups, unit_roll
from roadtrain.models.two_track_equations import two_track_core, two_track_rhs
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import Simulation, SpeedHold
from roadtrain.sim.signals import Constant, Ramp, SingleSine
from roadtrain.units import G

SPEED = 22.0
NO_ROLLING = Resistance(rolling_coefficient=0.0)


@pytest.fixture(scope="module")
def a_double():
    return load_combination("a_double_6x4")


@pytest.fixture(scope="module")
def two_track(a_double):
    return TwoTrackModel(a_double, NO_ROLLING)


def _run(model, steer, duration, **signals):
    sim = Simulation(
        model,
        {"steer": steer, **signals},
        duration=duration,
        speed_hold=SpeedHold(target_speed=SPEED),
    )
    return sim.run()


def test_interface_matches_the_one_track_model(a_double, two_track) -> None:
    one = OneTrackModel(a_double)
    assert two_track.name == "two_track"
    assert two_track.input_names == one.input_names
    assert two_track.state_names[: one.n_states] == one.state_names
    assert two_track.state_names[one.n_states :] == (
        "roll_group_0",
        "roll_group_1",
        "roll_rate_group_0",
        "roll_rate_group_1",
    )
    assert two_track.nq == one.nq
    assert two_track.steer_input_name() == one.steer_input_name()
    assert roll_groups(a_double) == ((0, 1), (2, 3))


def test_static_wheel_loads_are_half_the_axle_loads(a_double, two_track) -> None:
    one = OneTrackModel(a_double)
    x = two_track.initial_state(SPEED)
    u = np.zeros(two_track.n_inputs)
    out = two_track.outputs(0.0, x, u)
    reference = one.outputs(0.0, one.initial_state(SPEED), u)
    for i, unit in enumerate(a_double.units):
        for k in range(len(unit.axles)):
            half = 0.5 * reference[f"fz_{i}_{k}"]
            assert out[f"fz_left_{i}_{k}"] == pytest.approx(half, rel=1e-12)
            assert out[f"fz_right_{i}_{k}"] == pytest.approx(half, rel=1e-12)
            assert out[f"fz_{i}_{k}"] == pytest.approx(reference[f"fz_{i}_{k}"], rel=1e-12)
    assert out["ltr_3"] == 0.0
    assert out["lifted_any"] == 0.0
    # straight running at constant speed with no inputs is an equilibrium but for the drag
    dx = two_track.rhs(0.0, x, u)
    assert np.all(dx[two_track.nq + 1 :] == 0.0)


def test_every_one_track_channel_exists(a_double, two_track) -> None:
    one = OneTrackModel(a_double)
    u = np.zeros(one.n_inputs)
    names_one = set(one.outputs(0.0, one.initial_state(SPEED), u))
    names_two = set(two_track.outputs(0.0, two_track.initial_state(SPEED), u))
    assert names_one <= names_two
    assert {"roll_3", "ltr_3", "ltr_group_1", "fz_left_3_0", "lifted_right_0_1"} <= names_two


def test_kernel_and_channel_history_share_one_compiled_core(two_track) -> None:
    # issue 11: the integration kernel (through two_track_dynamics) and the channel history
    # call two_track_core with the same argument types, so numba compiles it once (a cold
    # compilation of the core takes ~20 s on this machine)
    result = _run(two_track, Constant(level=0.01), 0.5)
    wheels, rolls = two_track.wheel_and_roll_outputs(result.states, result.inputs)
    # (loaded from a warm cache, the callers bring the core compiled in: no signature here;
    # test_one_compiled_core_on_a_fresh_cache checks the cold case)
    assert len(to_numba(two_track_core).signatures) <= 1
    # the shared scratch buffer leaks nothing between samples: a sample alone gives its row
    k = len(result.time) // 2
    one_wheels, one_rolls = two_track.wheel_and_roll_outputs(
        result.states[k : k + 1], result.inputs[k : k + 1]
    )
    np.testing.assert_array_equal(wheels[k], one_wheels[0])
    np.testing.assert_array_equal(rolls[k], one_rolls[0])
    assert np.all(np.isfinite(wheels)) and np.all(np.isfinite(rolls))


_FRESH_CORE = """
from roadtrain.backends import to_numba
from roadtrain.models.two_track import TwoTrackModel
from roadtrain.models.two_track_equations import two_track_core
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import Simulation, SpeedHold
from roadtrain.sim.signals import Constant

model = TwoTrackModel(load_combination("a_double_6x4"))
sim = Simulation(model, {"steer": Constant(level=0.01)}, duration=0.2,
                 speed_hold=SpeedHold(target_speed=22.0))
result = sim.run()
model.wheel_and_roll_outputs(result.states, result.inputs)
print(len(to_numba(two_track_core).signatures))
"""


@pytest.mark.slow
def test_one_compiled_core_on_a_fresh_cache(tmp_path) -> None:
    import os
    import subprocess
    import sys

    env = {
        **os.environ,
        "ROADTRAIN_CACHE_DIR": str(tmp_path / "jit"),
        "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
    }
    out = subprocess.run(
        [sys.executable, "-c", _FRESH_CORE], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split()[-1] == "1"


def test_agrees_with_one_track_at_low_lateral_acceleration(a_double, two_track) -> None:
    """Steady turn and a 0.1 Hz single sine, both at about 0.05 g: last-unit lateral
    acceleration and articulation angles within 2 %. Rolling resistance is off: its
    load-transfer yaw moment is a genuine two-track effect (about 2 % of the yaw rate at
    0.036 g); so is the roll-inertia coupling, which grows with frequency (2.5 % in the
    articulation angles at 0.2 Hz, docs/model_validity.md)."""
    one = OneTrackModel(a_double, NO_ROLLING)
    steady = Ramp(rate=0.0042 / 5.0, start=1.0, duration=5.0)
    r1 = _run(one, steady, 30.0).channels
    r2 = _run(two_track, steady, 30.0).channels
    assert 0.04 < r1["ay_3"][-1] / G < 0.06
    for name in ("ay_3", "articulation_0", "articulation_1", "articulation_2"):
        assert r2[name][-1] == pytest.approx(r1[name][-1], rel=0.02), name
    sine = SingleSine(amplitude=0.0036, frequency=0.1, start=1.0)
    r1 = _run(one, sine, 18.0).channels
    r2 = _run(two_track, sine, 18.0).channels
    assert 0.04 < np.max(np.abs(r1["ay_3"])) / G < 0.06
    for name in ("ay_3", "articulation_0", "articulation_1", "articulation_2"):
        peak1 = np.max(np.abs(r1[name]))
        peak2 = np.max(np.abs(r2[name]))
        assert peak2 == pytest.approx(peak1, rel=0.02), name


@pytest.mark.parametrize("name", ["tractor_semitrailer_6x2", "a_double_6x4"])
def test_steady_turn_load_transfer_is_the_roll_moment_balance(name: str) -> None:
    """Sum over a roll-coupled group of dF_z t / 2 = sum m_i h_i a_y,i + sum m_s,i g h'_i phi.

    Exact for a single group (tractor-semitrailer, to the small-articulation approximation);
    with a drawbar (A-double) the drawbar's lateral force at its height adds a small moment
    (0.5 % here)."""
    combination = load_combination(name)
    model = TwoTrackModel(combination, options=TwoTrackOptions(cornering_stiffness_degression=0))
    result = _run(model, Ramp(rate=0.02 / 5.0, start=1.0, duration=5.0), 30.0)
    ch = result.channels
    tolerance = 2e-3 if len(model.groups) == 1 else 1e-2
    for g, members in enumerate(model.groups):
        transfer = 0.0
        expected = 0.0
        for i in members:
            unit = combination.units[i]
            roll = unit_roll(combination, i)
            sprung = roll.sprung_mass(unit.mass)
            arm = roll.sprung_cog_height(unit.mass, unit.cog_height) - roll.roll_centre_height
            expected += unit.mass * unit.cog_height * ch[f"ay_{i}"][-1]
            expected += sprung * G * arm * ch[f"roll_{i}"][-1]
            for k, axle in enumerate(unit.axles):
                dfz = ch[f"fz_right_{i}_{k}"][-1] - ch[f"fz_left_{i}_{k}"][-1]
                transfer += 0.5 * axle.track_width * dfz
        assert 0.1 < ch["ay_0"][-1] / G < 0.3
        assert transfer == pytest.approx(expected, rel=tolerance), g
        assert ch[f"ltr_group_{g}"][-1] > 0.0  # left turn: load to the right wheels


def test_mirror_symmetry(two_track) -> None:
    left = _run(two_track, SingleSine(amplitude=0.01, frequency=0.4, start=0.5), 6.0).channels
    right = _run(two_track, SingleSine(amplitude=-0.01, frequency=0.4, start=0.5), 6.0).channels
    for name in ("y_3", "yaw_3", "ay_3", "articulation_2", "roll_3", "ltr_3", "roll_0"):
        np.testing.assert_allclose(right[name], -left[name], atol=1e-9 * np.max(np.abs(left[name])))
    np.testing.assert_allclose(right["x_3"], left["x_3"], rtol=1e-12)
    np.testing.assert_allclose(right["fz_left_3_0"], left["fz_right_3_0"], rtol=1e-9)
    assert np.max(np.abs(left["roll_3"])) > 0.005


def test_straight_braking_with_equal_friction_gives_no_yaw(a_double) -> None:
    """Hard braking (friction ellipse of Magic Formula tyres active) on a straight road."""
    from dataclasses import replace

    from roadtrain.tyre import MagicFormulaTyre

    tyre = MagicFormulaTyre()
    units = tuple(
        replace(u, axles=tuple(replace(a, tyre=tyre) for a in u.axles)) for u in a_double.units
    )
    model = TwoTrackModel(replace(a_double, units=units))
    brake = {f"fx_{name}": Constant(level=-60e3) for name in model.packed.axle_names}
    sim = Simulation(
        model, {"steer": Constant(level=0.0), **brake}, duration=3.0, initial_speed=SPEED
    )
    ch = sim.run().channels
    assert ch["vx_0"][-1] < SPEED - 5.0
    for name in ("yaw_rate_0", "y_3", "articulation_0", "articulation_2", "roll_0", "roll_3"):
        assert np.max(np.abs(ch[name])) == 0.0, name
    # 60 kN per axle exceeds the friction of the lighter axles: the ellipse limits both wheels
    assert np.all(ch["fx_left_3_0"] > -0.99 * 60e3 / 2)


def test_numba_numpy_and_casadi_forms_agree(a_double) -> None:
    model = TwoTrackModel(a_double)
    rng = np.random.default_rng(4)
    x = model.initial_state(SPEED)
    x[model.nq + 1 :] = rng.normal(scale=0.05, size=model.n_states - model.nq - 1)
    x[3 : model.nq] = rng.normal(scale=0.05, size=model.nq - 3)
    u = np.zeros(model.n_inputs)
    u[0] = 0.02
    u[1:-1] = rng.normal(scale=2e3, size=model.n_inputs - 2)
    compiled = model.rhs(0.0, x, u)
    plain = two_track_rhs(x, u, *model.packed.arrays())
    symbolic = np.asarray(model.casadi_rhs()(x, u)).ravel()
    np.testing.assert_allclose(plain, compiled, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(symbolic, compiled, rtol=1e-10, atol=1e-10)
    assert to_casadi(two_track_rhs) is to_casadi(two_track_rhs)


def test_lift_off_is_detected_and_loads_stay_non_negative(two_track) -> None:
    x = two_track.initial_state(SPEED)
    x[2 * two_track.nq + 1] = 0.3  # roll the rear group far to the right
    out = two_track.outputs(0.0, x, np.zeros(two_track.n_inputs))
    assert out["lifted_left_3_0"] == 1.0
    assert out["fz_left_3_0"] == 0.0
    assert out["lifted_any"] == 1.0
    assert out["ltr_3"] == pytest.approx(1.0)
    assert out["lifted_left_0_0"] == 0.0  # the front group is upright


def test_energy_is_conserved_without_tyre_forces_and_damping(a_double) -> None:
    """Free motion (no tyre force, drag, rolling resistance or roll damping): the kinetic energy
    of every unit plus the roll potential ``(K - m_s g h') phi^2 / 2`` per group is conserved,
    which checks the mass matrix, the velocity-product terms and the roll terms of the coupling
    kinematics together (DESIGN.md section 5)."""
    from dataclasses import replace

    from roadtrain.tyre import LinearTyre

    tyre = LinearTyre(cornering_coefficient=1e-12)
    units = []
    for i, unit in enumerate(a_double.units):
        roll = unit_roll(a_double, i)
        roll = replace(roll, axles=tuple(replace(a, roll_damping=0.0) for a in roll.axles))
        units.append(
            replace(unit, roll=roll, axles=tuple(replace(a, tyre=tyre) for a in unit.axles))
        )
    free = replace(a_double, units=tuple(units))
    model = TwoTrackModel(free, Resistance(rolling_coefficient=0.0, drag_area=0.0))
    x0 = model.initial_state(SPEED)
    x0[model.nq + 1] = 0.3  # lateral velocity
    x0[model.nq + 2] = 0.05  # yaw rate
    x0[model.nq + 3] = -0.04  # articulation rates
    x0[model.nq + 5] = 0.03
    x0[-2] = 0.05  # roll rates
    x0[-1] = -0.08
    sim = Simulation(model, duration=4.0, dt=0.002, initial_state=x0)
    result = sim.run()
    p = model.packed
    from roadtrain.models.two_track_equations import (
        A_ROLL_STIFFNESS,
        U_ROLL_ARM,
        U_ROLL_INERTIA,
        U_SPRUNG_MASS,
        UI_ROLL_GROUP,
    )

    def energy(t: int) -> float:
        ch = result.channels
        total = 0.0
        x = result.states[t]
        for i in range(model.n_units):
            g = p.unit_int[i, UI_ROLL_GROUP]
            vx, vy, r = ch[f"vx_{i}"][t], ch[f"vy_{i}"][t], ch[f"yaw_rate_{i}"][t]
            rate = x[2 * model.nq + model.n_groups + g]
            mu = p.unit_real[i, U_SPRUNG_MASS] * p.unit_real[i, U_ROLL_ARM]
            total += 0.5 * p.unit_real[i, 0] * (vx**2 + vy**2) + 0.5 * p.unit_real[i, 1] * r**2
            total += 0.5 * p.unit_real[i, U_ROLL_INERTIA] * rate**2 - mu * vy * rate
            total -= 0.5 * mu * G * x[2 * model.nq + g] ** 2
        for k in range(p.n_axles):
            g = p.unit_int[p.axle_int[k, 0], UI_ROLL_GROUP]
            total += 0.5 * p.axle_real[k, A_ROLL_STIFFNESS] * x[2 * model.nq + g] ** 2
        return total

    start = energy(0)
    drift = max(abs(energy(t) - start) for t in range(0, len(result.time), 100))
    assert np.max(np.abs(result.channels["roll_3"])) > 0.005
    assert drift < 1e-7 * start
