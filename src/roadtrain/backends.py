"""Write an equation once, run it on numpy, numba and CasADi (DESIGN.md section 4).

Equations of motion and tyre laws are written as plain Python functions ("generic functions")
that use only arithmetic, indexing, ``for`` loops over Python/NumPy integers and the primitives
defined here (``sin``, ``cos``, ``atan``, ``select``, ``zeros1``, ...). As written they run on
NumPy (vectorised where the inputs are arrays). :func:`to_numba` recompiles the *same code object*
with numba, and :func:`to_casadi` rebinds it to CasADi primitives so that the same lines build a
symbolic expression graph (for exact Jacobians and optimal control). There is no second copy of
any equation, so the kernel, the linearisation and the optimal-control form agree by construction;
tests still check that they agree to round-off.

Rules for a generic function:

* decorate it with :func:`generic`;
* call primitives and other generic functions by their global name (no attribute access such as
  ``np.sin`` or ``math.cos`` inside it);
* branch on numeric *parameters* with ``if`` (they are numbers on every backend), but on *state*
  only through ``select(condition, if_true, if_false)``;
* allocate arrays only with ``zeros1(n)`` / ``zeros2(n, m)``; ``n`` and ``m`` are integers.
"""

from __future__ import annotations

import functools
import types
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

__all__ = [
    "generic",
    "generic_inline",
    "is_generic",
    "is_inline",
    "PRIMITIVE_NAMES",
    "to_numba",
    "to_casadi",
    "sin",
    "cos",
    "tan",
    "atan",
    "atan2",
    "sqrt",
    "exp",
    "tanh",
    "fabs",
    "fmin",
    "fmax",
    "select",
    "zeros1",
    "zeros2",
]

F = TypeVar("F", bound=Callable[..., Any])

_GENERIC_MARK = "__roadtrain_generic__"

# --- NumPy primitives (the functions as written run with these) -------------------------------
sin = np.sin
cos = np.cos
tan = np.tan
atan = np.arctan
atan2 = np.arctan2
sqrt = np.sqrt
exp = np.exp
tanh = np.tanh
fabs = np.abs
fmin = np.minimum
fmax = np.maximum


def select(condition: Any, if_true: Any, if_false: Any) -> Any:
    """``if_true`` where ``condition`` holds, else ``if_false`` (element-wise)."""
    return np.where(condition, if_true, if_false)


def zeros1(n: int) -> np.ndarray:
    """A zero vector of length ``n``."""
    return np.zeros(n)


def zeros2(n: int, m: int) -> np.ndarray:
    """A zero ``n`` x ``m`` matrix."""
    return np.zeros((n, m))


PRIMITIVE_NAMES = tuple(
    "sin cos tan atan atan2 sqrt exp tanh fabs fmin fmax select zeros1 zeros2".split()
)


_INLINE_MARK = "__roadtrain_inline__"


def generic(func: F) -> F:
    """Mark ``func`` as a generic function that :func:`to_numba` / :func:`to_casadi` can port."""
    setattr(func, _GENERIC_MARK, True)
    return func


def generic_inline(func: F) -> F:
    """As :func:`generic`, and inline the numba form into its callers at numba's IR level.

    Costs compile time of every caller, and need not save any run time: LLVM inlines small
    callees anyway. Measured for the tyre laws (issue 11, fresh cache, 2 cores under load): the
    load-transfer-ratio standard compiled and ran in 149 s without, 377 s with, and a warm run
    took 0.18 s without, 0.63 s with, the same value to the last digit; so no shipped function
    uses it."""
    setattr(func, _INLINE_MARK, True)
    return generic(func)


def is_inline(obj: object) -> bool:
    """Whether ``obj`` was marked :func:`generic_inline`."""
    return getattr(obj, _INLINE_MARK, False) is True


def is_generic(obj: object) -> bool:
    """Whether ``obj`` is a function marked :func:`generic`."""
    return callable(obj) and getattr(obj, _GENERIC_MARK, False) is True


_is_generic = is_generic


def _rebind(func: Callable[..., Any], namespace: dict[str, Any], port: Callable[..., Any]) -> Any:
    """A copy of ``func`` whose globals use ``namespace`` primitives and ported callees."""
    new_globals = dict(func.__globals__)
    for name in func.__code__.co_names:
        value = func.__globals__.get(name)
        if name in namespace:
            new_globals[name] = namespace[name]
        elif _is_generic(value):
            new_globals[name] = port(value)
    clone = types.FunctionType(
        func.__code__, new_globals, func.__name__, func.__defaults__, func.__closure__
    )
    clone.__qualname__ = func.__qualname__
    clone.__doc__ = func.__doc__
    clone.__module__ = func.__module__
    return clone


def to_numba(func: Callable[..., Any]) -> Any:
    """The numba-compiled (``njit``, disk-cached) form of a generic function.

    The compiled form lives in a generated module (:mod:`roadtrain.jit`) so that its disk cache
    is invalidated whenever any roadtrain source changes.
    """
    from roadtrain.jit import numba_module_for

    if not _is_generic(func):
        raise TypeError(f"{func!r} is not marked @generic")
    return getattr(numba_module_for(func), func.__name__)


@functools.cache
def _casadi_namespace() -> dict[str, Any]:
    import casadi as ca

    return {
        "sin": ca.sin,
        "cos": ca.cos,
        "tan": ca.tan,
        "atan": ca.atan,
        "atan2": ca.atan2,
        "sqrt": ca.sqrt,
        "exp": ca.exp,
        "tanh": ca.tanh,
        "fabs": ca.fabs,
        "fmin": ca.fmin,
        "fmax": ca.fmax,
        "select": lambda condition, if_true, if_false: ca.if_else(condition, if_true, if_false),
        "zeros1": lambda n: ca.SX.zeros(int(n), 1),
        "zeros2": lambda n, m: ca.SX.zeros(int(n), int(m)),
    }


@functools.cache
def to_casadi(func: Callable[..., Any]) -> Any:
    """The CasADi form of a generic function: called with ``casadi.SX`` arguments it returns
    symbolic expressions (requires the ``casadi`` extra)."""
    if not _is_generic(func):
        raise TypeError(f"{func!r} is not marked @generic")
    return _rebind(func, _casadi_namespace(), to_casadi)


assert set(PRIMITIVE_NAMES) <= set(globals())
