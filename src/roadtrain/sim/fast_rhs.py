"""The kernel's fast path: a model's equations as generated, compiled C (CasADi code generation).

The generic equations (:func:`roadtrain.models.one_track_equations.one_track_dynamics`) are
evaluated once on CasADi symbols per model *structure*: the integer arrays (unit and axle counts,
tyre-law codes, steered axles, locked couplings) and the combined-slip codes are numbers, so the
branches on them fold away; every other number of the combination (masses, positions, tyre
coefficients, gravity, resistance) is a symbol of the parameter vector ``p``
(:func:`parameter_vector`). The subexpressions of ``p`` alone are hoisted
(``casadi.extract_parametric``) into ``roadtrain_params``, evaluated once per combination into
``q = [p; w]``; CasADi merges common subexpressions of the rest. The graph is written as C,
compiled with the system C compiler (``cc -O2 -shared -fPIC``) and loaded with :mod:`ctypes`.
The kernel calls it through its address (:func:`call_compiled`, a numba intrinsic: an indirect
call of a C function taking seven ``double *``), so one compiled kernel serves every combination
and stays in numba's disk cache, and one shared object serves every combination of a structure
(a payload or geometry sweep compiles nothing after the first member).

There is still one source of the equations: the C is generated from the same generic function as
the numba form, and the tests check that the two agree to round-off. Compiler flags keep IEEE
semantics (no ``-ffast-math``, no FMA contraction), so the results differ from the numba form only
by the order of a few floating-point operations.

The shared objects live in :func:`roadtrain.jit.cache_directory` named by
:func:`structure_digest` (the equations' transitive source, the generator, compiler and flags and
the structure), so a structure compiles once per machine until the equations change. Without a C
compiler, without CasADi, or if generation or compilation fails, :func:`compiled_rhs` returns
``None`` and the kernel uses the numba form (set ``ROADTRAIN_FAST_RHS=0`` to force that).

C entry points (buffers row-major as in the numba form):

* ``roadtrain_params(const double *p, double *q)`` writes ``q``;
* ``roadtrain_rhs(x, u, q, dx, unit_out, axle_out, poses)`` writes ``dx`` only;
* ``roadtrain_record(x, u, q, dx, unit_out, axle_out, poses)`` writes ``dx``, the ``unit_out`` /
  ``axle_out`` buffers of the equations and the unit poses of
  :func:`~roadtrain.models.one_track_equations.unit_poses`;
* ``roadtrain_n_parameters`` and ``roadtrain_n_derived`` (``const int``): lengths of ``p``, ``q``.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from roadtrain.jit import cache_directory
from roadtrain.models.one_track_equations import (
    AXLE_OUT_SIZE,
    UNIT_OUT_SIZE,
    one_track_dynamics,
    unit_poses,
)
from roadtrain.models.symbolic import (
    parameter_mask,
    parameter_vector,
    symbolic_arrays,
)

__all__ = [
    "CompiledRhs",
    "CompiledStructure",
    "parameter_vector",
    "structure_digest",
    "CFLAGS",
    "call_compiled",
    "compiled_rhs",
    "fast_path_enabled",
    "find_compiler",
    "generate_c",
]

_log = logging.getLogger(__name__)

#: Flags of the compilation: optimised, position independent, IEEE arithmetic kept (no FMA
#: contraction, so results do not depend on the target's FMA support). ``-fno-math-errno`` only
#: lets the compiler treat ``sin``/``cos`` as pure (merged into ``sincos``); values are unchanged.
CFLAGS = ("-O2", "-shared", "-fPIC", "-ffp-contract=off", "-fno-math-errno")

#: Generic dynamics functions the fast path knows how to generate (kernel signature and the
#: kernel's ``UNIT_OUT_SIZE`` / ``AXLE_OUT_SIZE`` buffers). Others run on the numba form.
ELIGIBLE: frozenset[Callable[..., Any]] = frozenset({one_track_dynamics})


def fast_path_enabled() -> bool:
    """Whether the kernel may use compiled C equations (``ROADTRAIN_FAST_RHS`` is not ``0``)."""
    return os.environ.get("ROADTRAIN_FAST_RHS", "1").strip().lower() not in {"0", "false", "no"}


def find_compiler() -> str | None:
    """Path of the C compiler (``$CC``, else ``cc``, ``gcc`` or ``clang`` on ``PATH``)."""
    candidates = [os.environ.get("CC", ""), "cc", "gcc", "clang"]
    for name in candidates:
        if name:
            path = shutil.which(name)
            if path:
                return path
    return None


# The structure / run-time-parameter split of the packed arrays is the models' own
# (:mod:`roadtrain.models.symbolic`, shared with the linearisation).
_structural_mask = parameter_mask
_symbolic_arrays = symbolic_arrays


def _casadi_functions(
    equations: Callable[..., Any], arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
) -> tuple[Any, Any, Any]:
    """``(params, rhs, record)`` casadi Functions of ``equations`` for the structure of ``arrays``.

    The run-time parameters ``p`` (:func:`parameter_vector`) are symbols; the subexpressions that
    depend on ``p`` alone (masses over loads, friction limits, ...) are hoisted into ``params``,
    ``p -> q = [p; w]``, evaluated once per combination; ``rhs`` and ``record`` take
    ``(x, u, q)``.
    """
    import casadi as ca

    from roadtrain.backends import to_casadi

    symbolic, p = _symbolic_arrays(arrays)
    n_units, n_axles = arrays[0].shape[0], arrays[2].shape[0]
    x = ca.SX.sym("x", n_states)
    u = ca.SX.sym("u", n_inputs)
    unit_out = ca.SX.zeros(n_units, UNIT_OUT_SIZE)
    axle_out = ca.SX.zeros(n_axles, AXLE_OUT_SIZE)
    dx = to_casadi(equations)(x, u, *symbolic, unit_out, axle_out)
    poses = ca.densify(ca.vec(to_casadi(unit_poses)(x, symbolic[0]).T))
    dx = ca.densify(ca.vec(dx))
    # row-major buffers, as the kernel's (C-ordered) numpy arrays
    units = ca.densify(ca.vec(unit_out.T))
    axles = ca.densify(ca.vec(axle_out.T))
    sizes = [dx.numel(), units.numel(), axles.numel(), poses.numel()]
    expressions, hoisted, values = ca.extract_parametric(ca.vertcat(dx, units, axles, poses), p)
    w = ca.vertcat(*hoisted) if hoisted else ca.SX(0, 1)
    q = ca.vertcat(p, w)
    parts = ca.vertsplit(expressions, list(np.cumsum([0, *sizes])))
    options = {"cse": True}
    params = ca.Function(
        "roadtrain_params_f", [p], [ca.vertcat(p, *values) if values else p], options
    )
    rhs = ca.Function("roadtrain_rhs_f", [x, u, q], [parts[0]], options)
    record = ca.Function("roadtrain_record_f", [x, u, q], parts, options)
    return params, rhs, record


def generate_c(
    equations: Callable[..., Any], arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
) -> str:
    """C source of the ``roadtrain_params`` / ``roadtrain_rhs`` / ``roadtrain_record`` entry
    points (module docstring) for the *structure* of ``arrays`` (their numbers do not enter).

    Written from the CasADi instruction list (:func:`_emit`); raises ``NotImplementedError``
    if the graph holds an operation that emitter does not know (the kernel then uses numba).
    """
    params, rhs, record = _casadi_functions(equations, arrays, n_states, n_inputs)
    sizes = (
        f"const int roadtrain_n_parameters = {int(params.numel_in(0))};\n"
        f"const int roadtrain_n_derived = {int(params.numel_out(0))};\n\n"
    )
    return (
        _HEADER
        + sizes
        + _emit(params, "roadtrain_params", ("p",), ("q",), "const double *p, double *q")
        + _emit(rhs, "roadtrain_rhs", _IN, _OUT, _SIGNATURE)
        + _emit(record, "roadtrain_record", _IN, _OUT, _SIGNATURE)
    )


_IN = ("x", "u", "q")
_OUT = ("dx", "unit_out", "axle_out", "poses")
_SIGNATURE = (
    "const double *x, const double *u, const double *q, double *dx, double *unit_out,\n"
    "    double *axle_out, double *poses"
)


_HEADER = """\
/* Generated by roadtrain.sim.fast_rhs from the generic equations; do not edit. */
#include <math.h>

"""

_UNARY = {
    "OP_ASSIGN": "{0}",
    "OP_NEG": "(-{0})",
    "OP_SQ": "({0}*{0})",
    "OP_TWICE": "(2.*{0})",
    "OP_INV": "(1./{0})",
    "OP_SQRT": "sqrt({0})",
    "OP_SIN": "sin({0})",
    "OP_COS": "cos({0})",
    "OP_TAN": "tan({0})",
    "OP_ATAN": "atan({0})",
    "OP_EXP": "exp({0})",
    "OP_LOG": "log({0})",
    "OP_TANH": "tanh({0})",
    "OP_FABS": "fabs({0})",
    "OP_FLOOR": "floor({0})",
    "OP_CEIL": "ceil({0})",
    "OP_NOT": "(!{0})",
    "OP_SIGN": "({0}<0 ? -1. : ({0}>0 ? 1. : {0}))",
}
_BINARY = {
    "OP_ADD": "({0}+{1})",
    "OP_SUB": "({0}-{1})",
    "OP_MUL": "({0}*{1})",
    "OP_DIV": "({0}/{1})",
    "OP_POW": "pow({0},{1})",
    "OP_CONSTPOW": "pow({0},{1})",
    "OP_ATAN2": "atan2({0},{1})",
    "OP_FMIN": "fmin({0},{1})",
    "OP_FMAX": "fmax({0},{1})",
    "OP_COPYSIGN": "copysign({0},{1})",
    "OP_LT": "({0}<{1})",
    "OP_LE": "({0}<={1})",
    "OP_EQ": "({0}=={1})",
    "OP_NE": "({0}!={1})",
    "OP_AND": "({0}&&{1})",
    "OP_OR": "({0}||{1})",
    "OP_IF_ELSE_ZERO": "({0} ? {1} : 0.)",
}


def _c_constant(value: float) -> str:
    if np.isnan(value):
        return "NAN"
    if np.isinf(value):
        return "INFINITY" if value > 0 else "(-INFINITY)"
    return f"{value!r}" if "." in repr(value) or "e" in repr(value) else f"{value!r}."


def _emit(
    function: Any,
    name: str,
    inputs_c: tuple[str, ...],
    outputs_c: tuple[str, ...],
    signature: str,
) -> str:
    """Straight-line C of an SX ``function``: inputs and outputs are the named pointers.

    Each division ``a / b`` whose divisor (a computed value, not a constant) divides two or more
    times is written ``a * (1 / b)`` with the reciprocal computed once: the generic equations
    multiply by a reciprocal there (slip ``v_y / |v_x|``, Cholesky pivots), which CasADi turns
    into divisions; this restores their rounding and saves the divisions.
    """
    import casadi as ca

    names = {getattr(ca, key): key for key in (*_UNARY, *_BINARY)}
    op_input, op_output, op_const = ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST
    op_div = ca.OP_DIV
    count = int(function.n_instructions())
    version = [0] * max(int(function.sz_w()), 1)
    constant_slot = [False] * len(version)
    # pass 1: divisors by (slot, version)
    uses: dict[tuple[int, int], int] = {}
    for k in range(count):
        op = function.instruction_id(k)
        inputs = function.instruction_input(k)
        if op == op_div and not constant_slot[inputs[1]]:
            key = (inputs[1], version[inputs[1]])
            uses[key] = uses.get(key, 0) + 1
        if op != op_output:
            slot = function.instruction_output(k)[0]
            version[slot] += 1
            constant_slot[slot] = op == op_const
    shared = {key for key, n in uses.items() if n >= 2}
    reciprocal: dict[tuple[int, int], str] = {}
    version = [0] * len(version)
    body: list[str] = []
    for k in range(count):
        op = function.instruction_id(k)
        inputs = function.instruction_input(k)
        if op == op_output:
            target = function.instruction_output(k)
            body.append(f"  {outputs_c[target[0]]}[{target[1]}] = w{inputs[0]};")
            continue
        slot = function.instruction_output(k)[0]
        if op == op_input:
            expression = f"{inputs_c[inputs[0]]}[{inputs[1]}]"
        elif op == op_const:
            expression = _c_constant(float(function.instruction_constant(k)))
        elif op == op_div and (inputs[1], version[inputs[1]]) in shared:
            key = (inputs[1], version[inputs[1]])
            if key not in reciprocal:
                reciprocal[key] = f"r{len(reciprocal)}"
                body.append(f"  const double {reciprocal[key]} = 1./w{inputs[1]};")
            expression = f"(w{inputs[0]}*{reciprocal[key]})"
        elif names.get(op) in _UNARY and len(inputs) >= 1:
            expression = _UNARY[names[op]].format(*(f"w{i}" for i in inputs[:1]))
        elif names.get(op) in _BINARY and len(inputs) == 2:
            expression = _BINARY[names[op]].format(*(f"w{i}" for i in inputs))
        else:
            raise NotImplementedError(f"casadi operation {op}")
        body.append(f"  w{slot} = {expression};")
        version[slot] += 1
    declarations = ", ".join(f"w{i}" for i in range(len(version)))
    unused = "".join(f"  (void){pointer};\n" for pointer in (*inputs_c, *outputs_c))
    return (
        f"int {name}({signature}) {{\n  double {declarations};\n{unused}"
        + "\n".join(body)
        + "\n  return 0;\n}\n\n"
    )


def _compile(source: str, compiler: str, digest: str) -> Path | None:
    """Compile ``source`` into ``fast_rhs_<digest>.so`` in the cache, or ``None`` on failure."""
    directory = cache_directory()
    target = directory / f"fast_rhs_{digest}.so"
    # private temporary files, renamed when complete: concurrent processes never see a partial
    # source or object (the .c stays next to the .so for inspection)
    c_handle, c_tmp = tempfile.mkstemp(dir=directory, suffix=".c")
    with os.fdopen(c_handle, "w") as stream:
        stream.write(source)
    handle, tmp = tempfile.mkstemp(dir=directory, suffix=".so.tmp")
    os.close(handle)
    try:
        subprocess.run(
            [compiler, *CFLAGS, "-o", tmp, c_tmp, "-lm"],
            check=True,
            capture_output=True,
            timeout=300,
        )
        os.replace(c_tmp, directory / f"fast_rhs_{digest}.c")
        os.replace(tmp, target)
    except (OSError, subprocess.SubprocessError) as error:
        _log.debug("roadtrain fast rhs: compilation failed (%s); using numba", error)
        Path(tmp).unlink(missing_ok=True)
        Path(c_tmp).unlink(missing_ok=True)
        return None
    return target


_POINTER = ctypes.POINTER(ctypes.c_double)
_C_SIGNATURE = ctypes.CFUNCTYPE(ctypes.c_int, *(7 * [_POINTER]))
_C_PARAMS = ctypes.CFUNCTYPE(ctypes.c_int, _POINTER, _POINTER)


@dataclass(frozen=True, eq=False)
class CompiledStructure:
    """The loaded compiled equations of one model *structure* (sizes, tyre laws, steering)."""

    path: Path
    library: ctypes.CDLL
    n_parameters: int
    n_derived: int

    def derived_parameters(self, p: np.ndarray) -> np.ndarray:
        """``q = [p; w]``: the parameters and their hoisted functions (C ``roadtrain_params``)."""
        p = np.ascontiguousarray(p, dtype=float)
        if p.shape != (self.n_parameters,):
            raise ValueError(f"p must have shape ({self.n_parameters},), not {p.shape}")
        q = np.zeros(self.n_derived)
        function = _C_PARAMS(self.library.roadtrain_params)
        function(p.ctypes.data_as(_POINTER), q.ctypes.data_as(_POINTER))
        return q


@dataclass(frozen=True, eq=False)
class CompiledRhs:
    """The compiled equations of one structure bound to one combination's parameters."""

    path: Path
    library: ctypes.CDLL
    n_states: int
    n_inputs: int
    n_units: int
    n_axles: int
    parameters: np.ndarray
    """``q``, the kernel's parameter input (run-time parameters and their hoisted functions)."""

    @functools.cached_property
    def addresses(self) -> np.ndarray:
        """``[address of roadtrain_rhs, address of roadtrain_record]`` (int64), kernel input."""
        return np.array(
            [
                ctypes.cast(self.library.roadtrain_rhs, ctypes.c_void_p).value,
                ctypes.cast(self.library.roadtrain_record, ctypes.c_void_p).value,
            ],
            dtype=np.int64,
        )

    def _call(
        self, name: str, x: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        if x.shape != (self.n_states,) or u.shape != (self.n_inputs,):
            raise ValueError(f"x, u must have shapes ({self.n_states},), ({self.n_inputs},)")
        dx = np.zeros(self.n_states)
        unit_out = np.zeros((self.n_units, UNIT_OUT_SIZE))
        axle_out = np.zeros((self.n_axles, AXLE_OUT_SIZE))
        poses = np.zeros((self.n_units, 3))
        function = _C_SIGNATURE(getattr(self.library, name))
        buffers = (x, u, self.parameters, dx, unit_out, axle_out, poses)
        function(*(a.ctypes.data_as(_POINTER) for a in buffers))
        return dx, unit_out, axle_out, poses

    def rhs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``dx/dt`` (slow: a ctypes call from Python, for tests and checks)."""
        return self._call("roadtrain_rhs", x, u)[0]

    def record(
        self, x: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``dx/dt``, the ``unit_out`` / ``axle_out`` buffers and the unit poses."""
        return self._call("roadtrain_record", x, u)


@functools.cache
def _generator_digest() -> str:
    """Hash of the code that turns equations into C (this module and the CasADi backend)."""
    from roadtrain import backends

    digest = hashlib.sha1(Path(__file__).read_bytes())
    digest.update(Path(backends.__file__).read_bytes())
    return digest.hexdigest()


def structure_digest(
    equations: Callable[..., Any],
    arrays: tuple[np.ndarray, ...],
    n_states: int,
    n_inputs: int,
    compiler: str = "",
) -> str:
    """Key of the compiled C for the structure of ``arrays`` (not their parameter values).

    Covers the equations' transitive source (:func:`roadtrain.jit.source_digest`), the C
    generator, the compiler and flags, the sizes, the integer arrays and the structural real
    entries (:data:`STRUCTURAL_TYRE_COLUMNS`).
    """
    from roadtrain.jit import source_digest

    digest = hashlib.sha1(
        "|".join(
            (
                source_digest(equations),
                source_digest(unit_poses),
                _generator_digest(),
                compiler,
                *CFLAGS,
                f"{n_states},{n_inputs}",
            )
        ).encode()
    )
    for index, array in enumerate(arrays):
        digest.update(f"{array.dtype.str}{array.shape}".encode())
        mask = _structural_mask(index, array)
        kept = np.asarray(array) if mask is None else np.asarray(array)[~mask]
        digest.update(np.ascontiguousarray(kept).tobytes())
    return digest.hexdigest()[:24]


#: Loaded structures (``None``: this structure has no compiled form) and bound combinations.
_LOADED: dict[str, Any] = {}
#: Most bound combinations kept in the process (each holds its parameter vector).
_MAX_BOUND = 512
#: Most bound combinations found by the identity of their arrays (``_LOADED["recent"]``: the
#: arrays, their dtypes and shapes, their bytes and the result; the references keep the
#: identities unique)
_MAX_RECENT = 16


def compiled_rhs(
    equations: Callable[..., Any], arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
) -> CompiledRhs | None:
    """The compiled C form of ``equations`` for the packed ``arrays``, or ``None``.

    ``None`` if the fast path is disabled, ``equations`` is not :data:`ELIGIBLE`, or no C compiler
    / CasADi is available or compilation fails (then the numba form is the one to use). The C is
    compiled once per *structure* (:func:`structure_digest`; cached on disk and in the process);
    a combination of a known structure only evaluates its parameters (no compilation).
    """
    if not fast_path_enabled() or equations not in ELIGIBLE:
        return None
    # the same array objects with the same contents as a recent call (every cycle of a
    # predictor): the same binding, found without hashing (a changed entry, shape or dtype
    # misses and re-binds below)
    ident = (equations, n_states, n_inputs, *(id(a) for a in arrays))
    meta = tuple([(a.dtype, a.shape) for a in arrays])
    content = b"".join([a.tobytes() for a in arrays])
    cache = _LOADED.setdefault("recent", {})
    recent = cache.get(ident)
    if (
        recent is not None
        and all(a is b for a, b in zip(recent[0], arrays, strict=True))
        and recent[1] == meta
        and recent[2] == content
    ):
        return recent[3]  # type: ignore[no-any-return]
    result = _bound(equations, arrays, n_states, n_inputs)
    if result is None:
        return None  # asked again next time (a compiler may appear)
    if len(cache) >= _MAX_RECENT:
        del cache[next(iter(cache))]
    cache[ident] = (tuple(arrays), meta, content, result)
    return result


def _bound(
    equations: Callable[..., Any], arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
) -> CompiledRhs | None:
    """:func:`compiled_rhs` without the identity shortcut."""
    # the packed arrays' contents determine the parameters: one hash finds a bound combination
    bound_key = "bound:" + _digest(equations, arrays, n_states, n_inputs)
    if bound_key in _LOADED:
        return _LOADED[bound_key]  # type: ignore[no-any-return]
    compiler = find_compiler()
    if compiler is None:
        _log.debug("roadtrain fast rhs: no C compiler; using numba")
        return None
    key = "structure:" + structure_digest(equations, arrays, n_states, n_inputs, compiler)
    if key not in _LOADED:
        _LOADED[key] = _build(equations, arrays, n_states, n_inputs, compiler, key[10:])
    structure: CompiledStructure | None = _LOADED[key]
    if structure is None:
        return None
    result = CompiledRhs(
        path=structure.path,
        library=structure.library,
        n_states=n_states,
        n_inputs=n_inputs,
        n_units=int(arrays[0].shape[0]),
        n_axles=int(arrays[2].shape[0]),
        parameters=structure.derived_parameters(parameter_vector(arrays)),
    )
    bound = [k for k in _LOADED if k.startswith("bound:")]
    if len(bound) >= _MAX_BOUND:
        del _LOADED[bound[0]]
    _LOADED[bound_key] = result
    return result


def _digest(equations: Callable[..., Any], arrays: tuple[np.ndarray, ...], *sizes: int) -> str:
    digest = hashlib.sha1(f"{equations.__module__}.{equations.__qualname__}|{sizes}".encode())
    for array in arrays:
        digest.update(f"{array.dtype.str}{array.shape}".encode())
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()


def _load(path: Path) -> CompiledStructure | None:
    try:
        library = ctypes.CDLL(str(path))
        library.roadtrain_rhs  # noqa: B018 - resolve the symbols now
        library.roadtrain_record  # noqa: B018
        library.roadtrain_params  # noqa: B018
        n_parameters = ctypes.c_int.in_dll(library, "roadtrain_n_parameters").value
        n_derived = ctypes.c_int.in_dll(library, "roadtrain_n_derived").value
    except (OSError, AttributeError, ValueError) as error:
        _log.debug("roadtrain fast rhs: cannot load %s (%s); using numba", path, error)
        return None
    return CompiledStructure(
        path=path, library=library, n_parameters=n_parameters, n_derived=n_derived
    )


def _build(
    equations: Callable[..., Any],
    arrays: tuple[np.ndarray, ...],
    n_states: int,
    n_inputs: int,
    compiler: str,
    digest: str,
) -> CompiledStructure | None:
    path = cache_directory() / f"fast_rhs_{digest}.so"
    if path.exists():
        return _load(path)
    try:
        source = generate_c(equations, arrays, n_states, n_inputs)
    except ImportError:
        _log.debug("roadtrain fast rhs: casadi unavailable; using numba")
        return None
    except (NotImplementedError, RuntimeError) as error:
        # an operation the emitter does not know, or a branch on a run-time parameter
        _log.debug("roadtrain fast rhs: cannot generate C (%s); using numba", error)
        return None
    compiled = _compile(source, compiler, digest)
    return None if compiled is None else _load(compiled)


def _c_float_array(ty: Any) -> bool:
    return isinstance(ty, types.Array) and ty.dtype == types.float64 and ty.layout == "C"


@intrinsic
def call_compiled(typingctx, address, x, u, q, dx, unit_out, axle_out, poses):  # type: ignore[no-untyped-def]
    """Call the C function at ``address`` (int64) with the data pointers of seven C-contiguous
    float64 arrays (numba only; the arrays must stay alive, which they do in the caller)."""
    arrays = (x, u, q, dx, unit_out, axle_out, poses)
    if not isinstance(address, types.Integer) or not all(_c_float_array(a) for a in arrays):
        return None
    signature = types.int32(address, *arrays)

    def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
        pointer = ir.PointerType(ir.DoubleType())
        function_type = ir.FunctionType(ir.IntType(32), [pointer] * 7)
        function = builder.inttoptr(args[0], function_type.as_pointer())
        data = [
            builder.bitcast(
                cgutils.create_struct_proxy(ty)(context, builder, value=value).data, pointer
            )
            for ty, value in zip(sig.args[1:], args[1:], strict=True)
        ]
        return builder.call(function, data)

    return signature, codegen
