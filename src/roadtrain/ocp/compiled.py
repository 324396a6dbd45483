"""Generated, compiled C for CasADi functions of the optimal-control problems.

Used for the four small pieces of :mod:`roadtrain.ocp.composed` (a cold build of ~15-20 s), from
which the stage functions are composed; the text below describes the earlier unit, a whole
stage's six functions (still possible: the functions are any ``SX`` functions), whose cold build
took minutes. The NLP's cost is in the evaluations of one stage
(:mod:`roadtrain.ocp.structured`): the A-double's equations through RK4, the path constraints
and their derivatives, ~10^5 ``SX`` instructions for a stage Jacobian, which CasADi's virtual
machine runs at ~1 ms. Here each stage function (not the whole NLP: its C took 88-288 s to
compile) is written as C by CasADi's code generator, compiled with the system C compiler into a
shared object and loaded back with ``casadi.external``; the NLP maps it over the stages as it
maps the ``SX`` function, so the iterates are the same to round-off (test: values and Jacobians
equal the ``SX`` stage).

Cache: the shared objects live in :func:`roadtrain.jit.cache_directory` as
``ocp_<function>_<digest>.so``, the digest a SHA-256 of the generated source, the compiler and
the flags, so a stage compiles once per machine until its equations change. The stage graph
holds the combination's numbers as constants, so a new combination (or grid substeps, or
scaling) is a new source and compiles once. Several functions compile concurrently (one
compiler process per core, at most :data:`MAX_WORKERS`).

Fallback: without a C compiler (``shutil.which`` finds none), with ``ROADTRAIN_OCP_COMPILE=0``
or when compilation or loading fails, :func:`compile_functions` returns the ``SX`` functions
themselves, so everything works (slower) through the interpreter.

Flags: ``-O1`` (:data:`CFLAGS`): a stage runs ~10x faster than in the virtual machine; ``-O0``
(``ROADTRAIN_OCP_OPT=-O0``) compiles ~4x faster but runs only ~4x faster than the virtual
machine (measured in ``docs/optimal-control.md``). IEEE arithmetic is kept (no
``-ffast-math``, no FMA contraction). The cold compilation of one stage's six functions is
minutes on a busy 2-core machine: it is paid once per machine and combination.
"""

from __future__ import annotations

import hashlib
import logging
import os
import subprocess
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roadtrain.jit import cache_directory
from roadtrain.sim.fast_rhs import find_compiler

__all__ = [
    "CFLAGS",
    "MAX_WORKERS",
    "CompileReport",
    "compile_functions",
    "compilation_enabled",
    "default_flags",
    "last_report",
]

_log = logging.getLogger(__name__)

#: Compiler flags of the stage functions (optimised, position independent, IEEE arithmetic).
CFLAGS = ("-O1", "-shared", "-fPIC", "-ffp-contract=off", "-fno-math-errno")

#: Optimisation levels ``ROADTRAIN_OCP_OPT`` may choose instead of ``-O1``.
LEVELS = ("-O0", "-O1", "-O2")


def default_flags() -> tuple[str, ...]:
    """:data:`CFLAGS` with the level of ``ROADTRAIN_OCP_OPT`` (``-O0`` compiles ~4x faster,
    runs ~2.4x slower; anything not in :data:`LEVELS` keeps ``-O1``)."""
    level = os.environ.get("ROADTRAIN_OCP_OPT", "").strip()
    return (level, *CFLAGS[1:]) if level in LEVELS else CFLAGS


#: Most compiler processes run at once.
MAX_WORKERS = 2

#: Seconds one compilation may take before it is abandoned (the SX function is used).
COMPILE_TIMEOUT = 900.0

#: Loaded externals of this process by digest.
_LOADED: dict[str, Any] = {}


@dataclass(frozen=True)
class CompileReport:
    """What the last :func:`compile_functions` call did (for the benchmark and the logs)."""

    compiled: int  #: functions compiled now (cold)
    loaded: int  #: functions loaded from the disk cache or this process (warm)
    fallback: int  #: functions left in the SX interpreter
    #: wall time of the compilations
    compile_time: float = field(metadata={"unit": "s"})
    #: wall time of generation, hashing and loading
    load_time: float = field(metadata={"unit": "s"})
    flags: tuple[str, ...]


_REPORT: list[CompileReport] = []


def last_report() -> CompileReport | None:
    """The report of the last :func:`compile_functions` call in this process, if any."""
    return _REPORT[-1] if _REPORT else None


def compilation_enabled() -> bool:
    """Whether stage functions may be compiled (``ROADTRAIN_OCP_COMPILE`` is not ``0`` and a C
    compiler is on the path)."""
    flag = os.environ.get("ROADTRAIN_OCP_COMPILE", "1").strip().lower()
    return flag not in {"0", "false", "no"} and find_compiler() is not None


def _source(function: Any) -> str:
    import casadi as ca

    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return str(generator.dump())


def _digest(source: str, compiler: str, flags: tuple[str, ...]) -> str:
    text = "\n".join([source, compiler, " ".join(flags)])
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _compile(source: str, compiler: str, flags: tuple[str, ...], target: Path) -> bool:
    """Compile ``source`` into ``target`` (private temporary files renamed when complete, so a
    concurrent process never loads a partial object)."""
    directory = target.parent
    c_handle, c_tmp = tempfile.mkstemp(dir=directory, suffix=".c")
    with os.fdopen(c_handle, "w") as stream:
        stream.write(source)
    handle, so_tmp = tempfile.mkstemp(dir=directory, suffix=".so.tmp")
    os.close(handle)
    try:
        subprocess.run(
            [compiler, *flags, "-o", so_tmp, c_tmp, "-lm"],
            check=True,
            capture_output=True,
            timeout=COMPILE_TIMEOUT,
        )
        os.replace(so_tmp, target)
    except (OSError, subprocess.SubprocessError) as error:
        _log.warning("roadtrain ocp: compiling %s failed (%s); using SX", target.name, error)
        Path(so_tmp).unlink(missing_ok=True)
        return False
    finally:
        Path(c_tmp).unlink(missing_ok=True)
    return True


def compile_functions(
    functions: list[Any], flags: tuple[str, ...] | None = None, enabled: bool | None = None
) -> list[Any]:
    """The compiled counterparts (``casadi.external``) of the ``SX`` ``functions``, same names,
    inputs and outputs; a function that cannot be compiled is returned as it is.

    ``enabled``: ``None`` follows :func:`compilation_enabled`; ``False`` returns ``functions``.
    ``flags``: ``None`` is :func:`default_flags`.
    """
    flags = default_flags() if flags is None else tuple(flags)
    started = time.perf_counter()
    compiler = find_compiler()
    if enabled is None:
        enabled = compilation_enabled()
    if not enabled or compiler is None:
        _REPORT.append(CompileReport(0, 0, len(functions), 0.0, 0.0, flags))
        return list(functions)
    directory = cache_directory()
    jobs: list[tuple[int, str, Path, str]] = []
    result: list[Any] = list(functions)
    loaded = 0
    for i, function in enumerate(functions):
        source = _source(function)
        digest = _digest(source, compiler, flags)
        if digest in _LOADED:
            result[i] = _LOADED[digest]
            loaded += 1
            continue
        target = directory / f"ocp_{function.name()}_{digest}.so"
        if not target.exists():
            jobs.append((i, digest, target, source))
            continue
        external = _load(function, target)
        if external is not None:
            _LOADED[digest] = result[i] = external
            loaded += 1
        else:
            jobs.append((i, digest, target, source))
    generated = time.perf_counter()
    compiled = 0
    if jobs:
        with ThreadPoolExecutor(max_workers=min(MAX_WORKERS, len(jobs))) as pool:
            done = list(pool.map(lambda job: _compile(job[3], compiler, flags, job[2]), jobs))
        for (i, digest, target, _), ok in zip(jobs, done, strict=True):
            external = _load(functions[i], target) if ok else None
            if external is not None:
                _LOADED[digest] = result[i] = external
                compiled += 1
    compile_time = time.perf_counter() - generated if jobs else 0.0
    fallback = sum(1 for a, b in zip(result, functions, strict=True) if a is b)
    _REPORT.append(
        CompileReport(
            compiled=compiled,
            loaded=loaded,
            fallback=fallback,
            compile_time=compile_time,
            load_time=time.perf_counter() - started - compile_time,
            flags=flags,
        )
    )
    return result


def _load(function: Any, path: Path) -> Any:
    """``casadi.external`` of ``path`` if it has ``function``'s signature, else ``None``."""
    import casadi as ca

    try:
        # finite differences only declare derivatives (nlpsol builds a gradient function it
        # never calls with the options of the structured NLP); nothing differentiates these
        external = ca.external(function.name(), str(path), {"enable_fd": True})
    except RuntimeError as error:
        _log.warning("roadtrain ocp: loading %s failed (%s); using SX", path.name, error)
        return None
    same = external.n_in() == function.n_in() and external.n_out() == function.n_out()
    same = same and all(
        external.sparsity_in(k) == function.sparsity_in(k) for k in range(function.n_in())
    )
    same = same and all(
        external.sparsity_out(k) == function.sparsity_out(k) for k in range(function.n_out())
    )
    return external if same else None
