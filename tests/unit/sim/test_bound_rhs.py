"""The equations bound to one combination as a Python call (:mod:`roadtrain.sim.bound_rhs`):
the C form agrees with the numba form, buffers do not leak between calls, and the low-speed
standards' Python-driven solvers use it (no numba compilation of the one-track equations on a
run whose kernel uses the C form; issue 11, the main job's cold start)."""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.models import OneTrackModel
from roadtrain.models.one_track_equations import AXLE_OUT_SIZE, UNIT_OUT_SIZE
from roadtrain.parameter_sets import load_combination
from roadtrain.pbs import quasi_static as qs
from roadtrain.sim import fast_rhs
from roadtrain.sim.bound_rhs import bound_dynamics

needs_c = pytest.mark.skipif(
    fast_rhs.find_compiler() is None or not fast_rhs.fast_path_enabled(),
    reason="no C compiler, or the fast path is switched off (ROADTRAIN_FAST_RHS=0)",
)


def _states(model: OneTrackModel, rng: np.random.Generator, n: int) -> list[tuple]:
    out = []
    for _ in range(n):
        x = model.initial_state(rng.uniform(2.0, 25.0))
        x[3 : model.nq] = rng.uniform(-0.3, 0.3, model.nq - 3)
        x[model.nq + 1 :] = rng.uniform(-0.2, 0.2, model.n_states - model.nq - 1)
        u = np.zeros(model.n_inputs)
        u[0] = rng.uniform(-0.1, 0.1)
        u[model.packed.n_steer : -1] = rng.uniform(-5e3, 5e3, model.packed.n_axles)
        out.append((x, u))
    return out


def _buffers(model: OneTrackModel) -> tuple[np.ndarray, np.ndarray]:
    p = model.packed
    return np.zeros((p.n_units, UNIT_OUT_SIZE)), np.zeros((p.n_axles, AXLE_OUT_SIZE))


@needs_c
@pytest.mark.parametrize("name", ["a_double_6x4", "b_double"])
def test_c_form_agrees_with_the_numba_form_call_after_call(name: str) -> None:
    model = OneTrackModel(load_combination(name))
    arrays = model.packed.arrays()
    bound = bound_dynamics(model, arrays)
    assert type(bound).__name__ == "_CompiledCall"
    # several states in a row, each against the numba form on fresh buffers: nothing of an
    # earlier call is left in the reused C buffers
    for x, u in _states(model, np.random.default_rng(3), 6):
        units, axles = _buffers(model)
        ref_units, ref_axles = _buffers(model)
        dx = bound(x, u, units, axles)
        ref = np.asarray(model.dynamics(x, u, *arrays, ref_units, ref_axles))
        scale = np.maximum(np.abs(ref), 1.0)
        assert np.max(np.abs(dx - ref) / scale) < 1e-9
        np.testing.assert_allclose(units, ref_units, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(axles, ref_axles, rtol=1e-9, atol=1e-6)


def test_numba_form_without_the_fast_path(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROADTRAIN_FAST_RHS", "0")
    model = OneTrackModel(load_combination("a_double_6x4"))
    arrays = model.packed.arrays()
    bound = bound_dynamics(model, arrays)
    ((x, u),) = _states(model, np.random.default_rng(5), 1)
    units, axles = _buffers(model)
    ref_units, ref_axles = _buffers(model)
    np.testing.assert_array_equal(
        bound(x, u, units, axles), model.dynamics(x, u, *arrays, ref_units, ref_axles)
    )
    np.testing.assert_array_equal(units, ref_units)


@needs_c
def test_steady_turn_does_not_call_the_numba_equations() -> None:
    # the steady low-speed turn of the PBS low-speed standards: with the C form available it
    # never calls the numba form (a ~20 s cold compilation in the main job otherwise); the
    # result satisfies its own residual (steady state: the generalised accelerations vanish)
    model = OneTrackModel(load_combination("a_double_6x4"))

    def forbidden(*args: object) -> None:
        raise AssertionError("the numba form was called")

    model.__dict__["dynamics"] = forbidden
    steady = qs.steady_circle(model, 50.0)
    assert steady["residual"] < 1e-9
    assert 0.0 < steady["offtracking"] < 5.0
