"""The compiled C form of the one-track equations (kernel fast path) is the numba form.

It is generated from the same generic function, so the two agree to round-off; a run through the
fast kernel equals one through the numba kernel; without a C compiler the kernel falls back to
the numba form; compiled objects are cached.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.backends import to_numba
from roadtrain.models import OneTrackModel
from roadtrain.models.one_track_equations import (
    AXLE_OUT_SIZE,
    UNIT_OUT_SIZE,
    one_track_dynamics,
    unit_poses,
)
from roadtrain.parameter_sets import list_combinations, load_combination
from roadtrain.sim import BatchSimulation, Simulation, SingleSine, SpeedHold, fast_rhs
from roadtrain.sim.manoeuvres import OpenLoopManoeuvre

unit_poses_numba = to_numba(unit_poses)

pytestmark = pytest.mark.skipif(
    fast_rhs.find_compiler() is None or not fast_rhs.fast_path_enabled(),
    reason="no C compiler, or the fast path is switched off (ROADTRAIN_FAST_RHS=0)",
)


def _compiled(model: OneTrackModel) -> fast_rhs.CompiledRhs:
    compiled = fast_rhs.compiled_rhs(
        one_track_dynamics, model.packed.arrays(), model.n_states, model.n_inputs
    )
    assert compiled is not None
    return compiled


def _random_point(model: OneTrackModel, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    nq, p = model.nq, model.packed
    x = model.initial_state(float(rng.uniform(0.2, 30.0)))
    x[:3] = rng.normal(0.0, 10.0, 3)
    x[3:nq] = rng.normal(0.0, 0.3, nq - 3)
    x[nq + 1 :] = rng.normal(0.0, 0.3, nq - 1)
    u = np.zeros(model.n_inputs)
    u[: p.n_steer] = rng.normal(0.0, 0.1, p.n_steer)
    u[p.n_steer : -1] = rng.normal(0.0, 5e3, p.n_axles)
    u[-1] = rng.normal(0.0, 0.03)
    return x, u


def _close(got: np.ndarray, want: np.ndarray, rtol: float) -> None:
    """Agreement to ``rtol`` relative to the largest entry (round-off, not cancellation)."""
    scale = max(float(np.max(np.abs(want))), 1e-300)
    assert float(np.max(np.abs(got - want))) <= rtol * scale


@pytest.mark.parametrize("name", list_combinations())
def test_compiled_form_equals_numba_form_to_round_off(name: str) -> None:
    model = OneTrackModel(load_combination(name))
    compiled = _compiled(model)
    rng = np.random.default_rng(7)
    arrays = model.packed.arrays()
    for _ in range(100):
        x, u = _random_point(model, rng)
        unit_out = np.zeros((model.n_units, UNIT_OUT_SIZE))
        axle_out = np.zeros((model.packed.n_axles, AXLE_OUT_SIZE))
        want = model.dynamics(x, u, *arrays, unit_out, axle_out)
        dx, units, axles, poses = compiled.record(x, u)
        np.testing.assert_array_equal(compiled.rhs(x, u), dx)
        _close(dx, want, 1e-12)
        _close(units, unit_out, 1e-12)
        _close(axles, axle_out, 1e-12)
        _close(poses, unit_poses_numba(x, model.packed.unit_real), 1e-12)
        # each acceleration against its own scale too (no component is off)
        np.testing.assert_allclose(dx, want, rtol=1e-9, atol=1e-12 * np.max(np.abs(want)))


def _lane_change(model: OneTrackModel) -> object:
    return OpenLoopManoeuvre().simulation(model)


def test_lane_change_through_the_fast_kernel_equals_the_numba_kernel(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    sim = _lane_change(model)
    kernel = sim.kernel  # type: ignore[attr-defined]
    assert kernel.compiled_rhs(model.packed.arrays(), model.n_states, model.n_inputs) is not None
    fast = sim.run()  # type: ignore[attr-defined]
    monkeypatch.setenv("ROADTRAIN_FAST_RHS", "0")
    assert kernel.compiled_rhs(model.packed.arrays(), model.n_states, model.n_inputs) is None
    slow = sim.run()  # type: ignore[attr-defined]
    assert fast.completed and slow.completed
    scale = np.max(np.abs(slow.states), axis=0) + 1e-3
    assert np.max(np.abs(fast.states - slow.states) / scale) <= 1e-10
    for channel in ("ay_1", "articulation_0", "yaw_rate_3"):
        if channel in slow.channels:
            ref = slow[channel]
            assert np.max(np.abs(fast[channel] - ref)) <= 1e-10 * (np.max(np.abs(ref)) + 1e-3)


def test_batch_on_the_fast_kernel_equals_single_runs_bit_for_bit() -> None:
    model = OneTrackModel(load_combination("b_double"))
    settings = dict(duration=3.0, speed_hold=SpeedHold(target_speed=22.0))
    inputs = [{"steer": SingleSine(amplitude=a, frequency=0.5, start=0.5)} for a in (0.01, -0.02)]
    batch = BatchSimulation(model, inputs, **settings).run()
    for k, signals in enumerate(inputs):
        single = Simulation(model, signals, **settings).run()
        np.testing.assert_array_equal(batch.states[k], single.states)
        np.testing.assert_array_equal(batch.result(k)["ay_1"], single["ay_1"])


def test_without_a_compiler_the_kernel_falls_back_to_numba(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    model = OneTrackModel(load_combination("tractor_semitrailer_6x2"))
    sim = _lane_change(model)
    fast = sim.run()  # type: ignore[attr-defined]
    monkeypatch.setattr(fast_rhs, "find_compiler", lambda: None)
    monkeypatch.setattr(fast_rhs, "_LOADED", {})
    assert (
        fast_rhs.compiled_rhs(
            one_track_dynamics, model.packed.arrays(), model.n_states, model.n_inputs
        )
        is None
    )
    slow = sim.run()  # type: ignore[attr-defined]
    assert slow.completed
    scale = np.max(np.abs(slow.states), axis=0) + 1e-3
    assert np.max(np.abs(fast.states - slow.states) / scale) <= 1e-10


def test_a_failing_compiler_falls_back_quietly(monkeypatch: pytest.MonkeyPatch) -> None:
    model = OneTrackModel(load_combination("tractor_semitrailer_6x2"))
    monkeypatch.setattr(fast_rhs, "find_compiler", lambda: "/bin/false")
    monkeypatch.setattr(fast_rhs, "_LOADED", {})
    assert (
        fast_rhs.compiled_rhs(
            one_track_dynamics, model.packed.arrays(), model.n_states, model.n_inputs
        )
        is None
    )


def test_compiled_objects_are_cached(monkeypatch: pytest.MonkeyPatch) -> None:
    model = OneTrackModel(load_combination("nordic_truck_dolly_semitrailer"))
    first = _compiled(model)
    # same process: the loaded object; a fresh process: the shared object on disk, no compiler
    assert _compiled(model) is first
    monkeypatch.setattr(fast_rhs, "_LOADED", {})

    def no_compiling(*args: object, **kwargs: object) -> None:
        raise AssertionError("recompiled")

    monkeypatch.setattr(fast_rhs.subprocess, "run", no_compiling)
    again = _compiled(model)
    assert again is not first and again.path == first.path
    x, u = _random_point(model, np.random.default_rng(1))
    np.testing.assert_array_equal(again.rhs(x, u), first.rhs(x, u))


def test_other_equations_are_not_compiled() -> None:
    from roadtrain.models import KinematicModel

    model = KinematicModel(load_combination("a_double_6x4"))
    assert (
        fast_rhs.compiled_rhs(
            model.equations, model.packed.arrays(), model.n_states, model.n_inputs
        )
        is None
    )


def test_the_same_arrays_rebind_without_hashing_and_a_changed_entry_rebinds(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The identity shortcut: the same array objects with the same contents give the same
    binding without the content hash; an entry changed in place (same objects) re-binds to
    the parameters of the new contents, and changing it back gives the first ones again."""
    from roadtrain.models.layout import U_MASS

    model = OneTrackModel(load_combination("a_double_6x4"))
    arrays = tuple(a.copy() for a in model.packed.arrays())
    first = fast_rhs.compiled_rhs(one_track_dynamics, arrays, model.n_states, model.n_inputs)
    assert first is not None
    real = fast_rhs._digest

    def no_hashing(*args: object) -> str:
        raise AssertionError("hashed again")

    monkeypatch.setattr(fast_rhs, "_digest", no_hashing)
    again = fast_rhs.compiled_rhs(one_track_dynamics, arrays, model.n_states, model.n_inputs)
    assert again is first
    monkeypatch.setattr(fast_rhs, "_digest", real)
    mass = float(arrays[0][1, U_MASS])
    arrays[0][1, U_MASS] = 1.5 * mass  # the semitrailer heavier, in place
    heavier = fast_rhs.compiled_rhs(one_track_dynamics, arrays, model.n_states, model.n_inputs)
    assert heavier is not None and heavier is not first
    assert not np.array_equal(heavier.parameters, first.parameters)
    # the same parameters as a fresh packing of the heavier contents
    fresh = fast_rhs.compiled_rhs(
        one_track_dynamics, tuple(a.copy() for a in arrays), model.n_states, model.n_inputs
    )
    assert fresh is not None
    np.testing.assert_array_equal(heavier.parameters, fresh.parameters)
    arrays[0][1, U_MASS] = mass
    back = fast_rhs.compiled_rhs(one_track_dynamics, arrays, model.n_states, model.n_inputs)
    assert back is not None
    np.testing.assert_array_equal(back.parameters, first.parameters)
