"""Cheaper cold compilations (:func:`roadtrain.jit.configure_numba`), same results.

* a callee called with constants is compiled once for the plain type (numba's rule compiles one
  copy per constant), and gives the values a Python evaluation gives;
* a callee that needs the literal value (an index into a heterogeneous tuple) still compiles,
  through numba's own rule;
* a failed slice assignment in a compiled function still raises ``ValueError`` (the cheaper
  message is numba's own wording for targets without strings);
* roadtrain's functions are compiled without numba's C-callable wrapper, other packages' keep
  it, and the flag sets compare and hash as numba's own ``values`` makes them.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from numba.core import compiler
from numba.core import types as nbtypes

from roadtrain import jit


@jit.njit
def _column(a, k):  # type: ignore[no-untyped-def]
    return a[k] * (k + 1)


@jit.njit
def _three_columns(a):  # type: ignore[no-untyped-def]
    return _column(a, 0) + _column(a, 1) + _column(a, 2)


@jit.njit
def _pick(t, k):  # type: ignore[no-untyped-def]
    return t[k]


@jit.njit
def _picks(x):  # type: ignore[no-untyped-def]
    t = (x, 2)  # heterogeneous: t[k] needs the literal k
    return _pick(t, 0) + _pick(t, 1)


@jit.njit
def _assign(a, b):  # type: ignore[no-untyped-def]
    a[:] = b
    return a.sum()


def test_a_callee_with_constant_arguments_compiles_once() -> None:
    a = np.array([1.5, -2.0, 4.0])
    assert _three_columns(a) == 1.5 * 1 + -2.0 * 2 + 4.0 * 3
    _three_columns.dispatcher.recompile()  # typed afresh (a warm disk cache skips the typing)
    assert _three_columns(a) == 1.5 * 1 + -2.0 * 2 + 4.0 * 3
    signatures = _column.dispatcher.signatures
    assert len(signatures) == 1
    assert not any(isinstance(t, nbtypes.Literal) for t in signatures[0])


def test_a_callee_that_needs_the_literal_still_compiles() -> None:
    assert _picks(1.25) == 1.25 + 2
    _picks.dispatcher.recompile()
    assert _picks(1.25) == 1.25 + 2
    assert any(isinstance(t, nbtypes.Literal) for s in _pick.dispatcher.signatures for t in s)


def test_a_failed_slice_assignment_still_raises() -> None:
    assert _assign(np.zeros(3), np.ones(3)) == 3.0
    with pytest.raises(ValueError, match="cannot assign slice"):
        _assign(np.zeros(3), np.ones(4))


def _has_cfunc_wrapper(dispatcher) -> bool:  # type: ignore[no-untyped-def]
    (cres,) = dispatcher.overloads.values()
    names = {f.name for f in cres.library._final_module.functions}
    return cres.fndesc.llvm_cfunc_wrapper_name in names


def _foreign(x):  # type: ignore[no-untyped-def]
    return x + 1.0


def test_roadtrain_functions_compile_without_the_cfunc_wrapper() -> None:
    jit.configure_numba()
    assert _column(np.array([2.0, 3.0]), 1) == 6.0
    _column.dispatcher.recompile()  # compiled here (a warm disk cache would load it)
    assert not _has_cfunc_wrapper(_column.dispatcher)
    # a function of another package (module name not roadtrain's) keeps numba's default
    _foreign.__module__ = "someone_else"
    foreign = numba.njit(_foreign)
    assert foreign(1.0) == 2.0
    assert _has_cfunc_wrapper(foreign)


def test_flag_values_are_numbas() -> None:
    jit.configure_numba()
    flags = compiler.Flags()
    flags.nrt = True
    flags.error_model = "numpy"
    slow = {name: getattr(flags, name) for name in flags.options}
    assert flags.values() == slow
    twin = compiler.Flags()
    twin.error_model = "numpy"
    twin.nrt = True
    assert twin == flags and hash(twin) == hash(flags)
    twin.fastmath = True
    assert twin != flags
