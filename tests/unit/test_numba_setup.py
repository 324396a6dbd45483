"""Cheaper cold compilations (:func:`roadtrain.jit.configure_numba`), same results.

* a callee called with constants is compiled once for the plain type (numba's rule compiles one
  copy per constant), and gives the values a Python evaluation gives;
* a callee that needs the literal value (an index into a heterogeneous tuple) still compiles,
  through numba's own rule;
* a failed slice assignment in a compiled function still raises ``ValueError`` (the cheaper
  message is numba's own wording for targets without strings).
"""

from __future__ import annotations

import numpy as np
import pytest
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
