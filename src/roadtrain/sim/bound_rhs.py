"""A model's equations for one combination as a fast Python call: the compiled C form when it can
be built, else the numba form.

Python-driven solvers (the quasi-static march and the steady-turn root finding of the low-speed
standards, :mod:`roadtrain.pbs.quasi_static`) call the equations once per state from Python. The
numba form costs a cold compilation (~20 s for the one-track equations on a fresh cache) that a
run whose kernel already uses the C form (:mod:`roadtrain.sim.fast_rhs`) would pay only for these
calls; the C form is compiled (or loaded) once per model structure anyway. :func:`bound_dynamics`
returns a callable with reused buffers and prebuilt ctypes pointers, so a call is a copy of
``x`` and ``u`` and one C call.

Both forms come from the same generic function, and agree to round-off (the tests of
:mod:`roadtrain.sim.fast_rhs`); ``ROADTRAIN_FAST_RHS=0`` selects the numba form here too.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np

from roadtrain.models.one_track_equations import AXLE_OUT_SIZE, UNIT_OUT_SIZE
from roadtrain.sim import fast_rhs

__all__ = ["BoundDynamics", "bound_dynamics"]

#: ``f(x, u, unit_out, axle_out) -> dx``: the equations bound to one combination's arrays.
BoundDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


class _CompiledCall:
    """``roadtrain_record`` of one :class:`~roadtrain.sim.fast_rhs.CompiledRhs` with its buffers
    allocated and its pointers built once."""

    def __init__(self, compiled: fast_rhs.CompiledRhs) -> None:
        self._x = np.zeros(compiled.n_states)
        self._u = np.zeros(compiled.n_inputs)
        self._dx = np.zeros(compiled.n_states)
        self._units = np.zeros((compiled.n_units, UNIT_OUT_SIZE))
        self._axles = np.zeros((compiled.n_axles, AXLE_OUT_SIZE))
        self._poses = np.zeros((compiled.n_units, 3))
        self._q = compiled.parameters
        function = fast_rhs._C_SIGNATURE(compiled.library.roadtrain_record)
        buffers = (self._x, self._u, self._q, self._dx, self._units, self._axles, self._poses)
        pointers = [b.ctypes.data_as(fast_rhs._POINTER) for b in buffers]
        self._call = functools.partial(function, *pointers)

    def __call__(
        self, x: np.ndarray, u: np.ndarray, unit_out: np.ndarray, axle_out: np.ndarray
    ) -> np.ndarray:
        self._x[:] = x
        self._u[:] = u
        self._call()
        unit_out[...] = self._units
        axle_out[...] = self._axles
        return self._dx.copy()


def bound_dynamics(model: Any, arrays: tuple[np.ndarray, ...] | None = None) -> BoundDynamics:
    """``f(x, u, unit_out, axle_out) -> dx`` of ``model`` with its packed ``arrays`` (default: the
    model's own), filling ``unit_out`` and ``axle_out`` as the numba form does.

    The compiled C form when :func:`roadtrain.sim.fast_rhs.compiled_rhs` builds one for the
    model's equations and ``arrays``, else ``model.dynamics`` (numba).

    Parameters
    ----------
    model
        A vehicle model (``equations``, ``dynamics``, ``packed``, ``n_states``, ``n_inputs``).
    arrays
        The packed arrays the equations read.
    """
    bound = arrays if arrays is not None else model.packed.arrays()
    compiled = fast_rhs.compiled_rhs(model.equations, bound, model.n_states, model.n_inputs)
    if compiled is not None:
        return _CompiledCall(compiled)
    dynamics = model.dynamics

    def numba_form(
        x: np.ndarray, u: np.ndarray, unit_out: np.ndarray, axle_out: np.ndarray
    ) -> np.ndarray:
        return np.asarray(dynamics(x, u, *bound, unit_out, axle_out))

    return numba_form
