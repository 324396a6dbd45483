"""One compile route for every compiled function of roadtrain, cached on disk and never stale.

numba caches a compiled function next to its source file and checks only *that* file's time
stamp, so a cached caller keeps old copies of changed callees (and of the constants it read);
and it cannot cache a function that takes other compiled functions as arguments. roadtrain
therefore compiles everything through generated modules in a cache directory, and names each
module by the :func:`source_digest` of the function it holds: a hash of the function's own
source, its compile options, the values of the constants it reads and the digests of every
compiled function it calls, transitively. An edit changes the digests of exactly the functions
that (transitively) call the edited code, so only those compile again, and a stale kernel cannot
happen; an edit elsewhere (a comment in :mod:`roadtrain.cli.main`) compiles nothing.

Two kinds of functions take this route:

* *generic* functions (:func:`roadtrain.backends.generic`): :func:`numba_module_for` writes a
  module holding the function's source (decorator removed) with the numba primitives and its
  callees (themselves generated) imported, decorated ``@numba.njit(cache=True)``;
* *numba* functions written for the kernels (traffic, driver, controllers), decorated with
  :func:`njit` instead of ``numba.njit``: the same, with the function's own globals.

:func:`generated_module` writes any other generated source (the integration kernels of
:mod:`roadtrain.sim.kernel`, specialised per model and controller; their source names the
generated modules of what they call, so it carries the digests too).

The directory is ``$ROADTRAIN_CACHE_DIR`` or ``~/.cache/roadtrain``, then ``jit-<fingerprint>``,
where :func:`fingerprint` covers only what every compiled form depends on (numba, Python and the
format of the generated modules); directories of other fingerprints are pruned when unused for
two weeks.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
import textwrap
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = [
    "CompiledFunction",
    "cache_directory",
    "compilation_count",
    "configure_numba",
    "fingerprint",
    "generated_module",
    "inline_callees",
    "njit",
    "numba_module_for",
    "source_digest",
]

_PACKAGE_ROOT = Path(__file__).resolve().parent
_PRIMITIVES_MODULE = "roadtrain._numba_primitives"
#: Version of the generated-module format (bump when the generator's output changes).
_FORMAT = "2"


@functools.cache
def configure_numba() -> None:
    """Make numba's cold compilations cheaper, with the same machine code for roadtrain's kernels.

    Called before anything of this route compiles (idempotent):

    * numba formats the shapes of a failed slice assignment (``a[:] = b``) into its error
      message, which compiles numba's string formatting into the caller: about 4 s of CPU for
      the first kernel with such an assignment, and again in every process. The message here is
      numba's own for targets without strings ("cannot assign slice from input of different
      size"); the check itself, and the ``ValueError``, are unchanged.
    * the generated modules unliteral the arguments of calls between compiled functions (see
      :func:`_one_compilation_per_type`);
    * numba's OpenMP threads wait passively (``OMP_WAIT_POLICY=passive``, unless the
      environment sets it): by default they spin after every parallel region, and on a machine
      whose cores are shared (2 cores, other processes) the spinning threads take the cores
      from the thread doing the work: a threaded TSP cycle measured ~21 ms instead of ~2 ms,
      and serial cycles in the same process slowed too (``benchmarks/bench_tsp.py``). Set
      before the first parallel kernel loads the OpenMP runtime, which reads it once;
    * roadtrain's functions are compiled without numba's C-callable ("cfunc") wrapper, which
      only a first-class function value (``numba.types.FunctionType``) calls and roadtrain
      never makes (:func:`_without_cfunc_wrapper`); the function itself is compiled as before;
    * numba's compile flags compare and hash cheaper (:func:`_cheaper_flag_values`).
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    import numba.np.arrayobj as arrayobj
    from numba.extending import overload

    _without_cfunc_wrapper()
    _cheaper_flag_values()
    if getattr(arrayobj, "raise_with_shape_context", None) is None:
        return  # another numba: nothing to replace

    def shape_mismatch(src_shapes: Any, index_shape: Any) -> None:
        raise NotImplementedError  # typed and lowered by the overload below

    @overload(shape_mismatch)
    def _shape_mismatch(src_shapes: Any, index_shape: Any) -> Any:
        def impl(src_shapes: Any, index_shape: Any) -> None:
            raise ValueError("cannot assign slice from input of different size")

        return impl

    arrayobj.raise_with_shape_context = shape_mismatch


def _roadtrain_function(func: Any) -> bool:
    """Whether ``func`` is roadtrain's (its own modules or the generated ones)."""
    module = getattr(func, "__module__", None) or ""
    return module == "roadtrain" or module.startswith(("roadtrain.", "roadtrain_jit_"))


def _without_cfunc_wrapper() -> None:
    """Compile roadtrain's functions with numba's ``no_cfunc_wrapper`` flag unless they set it.

    numba lowers, next to each compiled function and its Python wrapper, a C-callable wrapper
    for calls through a first-class function value; roadtrain calls its compiled functions by
    name (and the C equations through an address, :func:`roadtrain.sim.fast_rhs.call_compiled`),
    so the wrapper was lowered, optimised and cached for nothing: about 7 % of the CPU time of
    a cold demo stage (issue 11). Functions of other packages keep numba's default.
    """
    from numba.core import dispatcher

    compiler = getattr(dispatcher, "_FunctionCompiler", None)
    original = getattr(compiler, "_customize_flags", None)
    if original is None or getattr(original, "_roadtrain", False):
        return  # another numba, or done

    def customize_flags(self: Any, flags: Any) -> Any:
        flags = original(self, flags)
        if _roadtrain_function(self.py_func) and not flags.is_set("no_cfunc_wrapper"):
            flags.no_cfunc_wrapper = True
        return flags

    customize_flags._roadtrain = True  # type: ignore[attr-defined]
    compiler._customize_flags = customize_flags  # type: ignore[union-attr]


def _cheaper_flag_values() -> None:
    """Read all of a numba compile-flag set at once (``TargetConfig.values``).

    numba hashes and compares the flags at every typing of a call (its implementation cache is
    keyed by them): ``values`` read each of ~50 options through its property, about a tenth of
    the pure-Python compile time. The same dictionary, from the set values and the defaults.
    """
    from numba.core import targetconfig

    config = getattr(targetconfig, "TargetConfig", None)
    if config is None or getattr(config.values, "_roadtrain", False):
        return

    def values(self: Any) -> dict[str, Any]:
        get = self._values.get
        return {name: get(name, option.default) for name, option in self.options.items()}

    values._roadtrain = True  # type: ignore[attr-defined]
    config.values = values


def _one_compilation_per_type(dispatcher: Any) -> None:
    """Compile a callee once per argument *type*, not once per constant argument value.

    A compiled function called from another with a constant (``_col(a, 3)``) is typed with the
    literal type ``Literal[int](3)`` and numba compiles one copy of the callee per constant
    (twelve of one column accessor in the driver kernel). The callee is compiled for the plain
    type instead, and still inlined and constant-folded by LLVM in the caller; a callee that
    needs the literal (a tuple index, ``literal_unroll``) falls back to numba's own rule.
    """
    from numba.core import errors
    from numba.core import types as nbtypes

    original = dispatcher.get_call_template

    def get_call_template(args: Any, kws: Any) -> Any:
        plain = tuple(nbtypes.unliteral(a) for a in args)
        plain_kws = {k: nbtypes.unliteral(v) for k, v in kws.items()}
        if plain == tuple(args) and plain_kws == dict(kws):
            return original(args, kws)
        try:
            return original(plain, plain_kws)
        except errors.TypingError:
            return original(args, kws)

    dispatcher.get_call_template = get_call_template


@functools.cache
def fingerprint() -> str:
    """Hash of what every compiled form depends on: numba, Python and the module format.

    The roadtrain sources are *not* part of it: each generated module is named by the
    :func:`source_digest` of its function instead, so an edit invalidates only what it touches.
    """
    import numba

    digest = hashlib.sha1(f"{numba.__version__}|{sys.version}|{_FORMAT}".encode())
    return digest.hexdigest()[:16]


@functools.cache
def cache_directory() -> Path:
    """Directory of the generated modules for the current fingerprint (created on demand)."""
    base = os.environ.get("ROADTRAIN_CACHE_DIR")
    root = Path(base) if base else Path.home() / ".cache" / "roadtrain"
    directory = root / f"jit-{fingerprint()}"
    try:
        directory.mkdir(parents=True, exist_ok=True)
        directory.touch()
    except OSError:
        # read-only home (containers, CI sandboxes): fall back to the temporary directory
        root = Path(tempfile.gettempdir()) / "roadtrain"
        directory = root / f"jit-{fingerprint()}"
        directory.mkdir(parents=True, exist_ok=True)
    _prune(root, keep=directory)
    return directory


#: Cache directories of other fingerprints unused for this long are removed [s].
_STALE_AFTER = 14 * 24 * 3600.0


def _prune(root: Path, keep: Path) -> None:
    """Remove cache directories of old numba / Python versions (best effort, never raises)."""
    import shutil
    import time

    now = time.time()
    for old in root.glob("jit-*"):
        try:
            if old != keep and now - old.stat().st_mtime > _STALE_AFTER:
                shutil.rmtree(old, ignore_errors=True)
        except OSError:
            continue


def compilation_count(directory: Path | None = None) -> int:
    """Number of compiled objects numba has written to the cache (``.nbc`` files).

    A new compilation (a cache miss) writes at least one; loading from the cache writes none. Used
    by tests and benchmarks to count compilations without timing them.
    """
    root = directory if directory is not None else cache_directory()
    return sum(1 for _ in root.rglob("*.nbc"))


def _write_atomically(path: Path, text: str) -> None:
    # an existing module is never rewritten: numba's cache index holds its time stamp
    if path.exists() and path.read_text() == text:
        return
    handle, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(handle, "w") as stream:
        stream.write(text)
    os.replace(tmp, path)


@functools.cache
def generated_module(name: str, source: str) -> types.ModuleType:
    """Import ``source`` as module ``roadtrain_jit_<name>`` from the cache directory."""
    configure_numba()
    module_name = f"roadtrain_jit_{name}"
    path = cache_directory() / f"{module_name}.py"
    _write_atomically(path, source)
    spec = importlib.util.spec_from_file_location(module_name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    from numba.core.registry import CPUDispatcher

    for value in list(vars(module).values()):
        if isinstance(value, CPUDispatcher) and value.py_func.__module__ == module_name:
            _one_compilation_per_type(value)
    return module


# --- compiled (non-generic) numba functions ---------------------------------------------------
class CompiledFunction:
    """A numba function compiled through the generated-module route (see :func:`njit`).

    Calling it from Python calls the compiled form (compiled, or loaded from the cache, on the
    first call). Inside other functions of this route, and in generated kernels, the name is
    bound to the compiled form directly.
    """

    def __init__(self, func: Callable[..., Any], options: dict[str, Any]) -> None:
        self.py_func = func
        self.options = dict(sorted(options.items()))
        self.__name__ = func.__name__
        self.__qualname__ = func.__qualname__
        self.__module__ = func.__module__
        self.__doc__ = func.__doc__
        self.__wrapped__ = func
        self._dispatcher: Any = None

    @property
    def dispatcher(self) -> Any:
        """The numba dispatcher of the compiled form (generated module, cached on disk)."""
        if self._dispatcher is None:
            self._dispatcher = getattr(_generated_for(self), self.py_func.__name__)
        return self._dispatcher

    @property
    def module_name(self) -> str:
        """Name of the generated module holding the compiled form."""
        return _generated_for(self).__name__

    def __call__(self, *args: Any) -> Any:
        return self.dispatcher(*args)

    def __repr__(self) -> str:
        return f"<roadtrain.jit compiled function {self.__module__}.{self.__qualname__}>"


def njit(
    func: Callable[..., Any] | None = None, **options: Any
) -> Any:  # -> CompiledFunction | Callable[[Callable], CompiledFunction]
    """Decorator: compile ``func`` with numba through the generated-module route.

    Use instead of ``numba.njit(cache=True, ...)`` for any function that is compiled by
    roadtrain (keyword options such as ``inline="always"``, ``parallel=True`` and
    ``error_model`` are passed to numba; ``cache=True`` is implied). Works as ``@njit`` and as
    ``@njit(**options)``, and on a function of another module (``njit(inline="always")(f)``),
    which is then compiled with *its* module's globals.
    """
    options.pop("cache", None)
    if func is None:
        return lambda f: CompiledFunction(f, options)
    return CompiledFunction(func, options)


_INLINE_CALLEES_MARK = "__roadtrain_inline_callees__"


def inline_callees(func: Callable[..., Any]) -> Callable[..., Any]:
    """Decorator (above :func:`roadtrain.backends.generic`): inline, at numba's IR level, every
    generic function that the numba form of ``func`` calls, transitively, into that form.

    The callees keep their own (not inlined) forms for every other caller, so this costs compile
    time only where it is asked for. Used by the one-track equations for the tyre laws of the
    numba-only path (``ROADTRAIN_FAST_RHS=0``), where numba's calls between separately compiled
    functions cost about a fifth of a right-hand side evaluation (issue 11).
    """
    setattr(func, _INLINE_CALLEES_MARK, True)
    return func


def _inlines_callees(func: Callable[..., Any]) -> bool:
    return getattr(func, _INLINE_CALLEES_MARK, False) is True


def _function_source(func: Callable[..., Any]) -> str:
    lines = textwrap.dedent(inspect.getsource(func)).splitlines()
    while lines and lines[0].lstrip().startswith("@"):
        lines.pop(0)
    return "\n".join(lines)


_LITERAL_TYPES = (bool, int, float, complex, str, bytes, type(None))


def _literal(value: Any) -> bool:
    """Whether ``value`` can be written into a generated module as its ``repr``."""
    if isinstance(value, _LITERAL_TYPES):
        return not (isinstance(value, float) and value != value)  # NaN has no literal
    if isinstance(value, tuple):
        return all(_literal(v) for v in value)
    return False


def _py_func(obj: Any) -> Callable[..., Any]:
    return obj.py_func if isinstance(obj, CompiledFunction) else obj


def _compiled_callee(value: Any) -> bool:
    from roadtrain import backends

    return isinstance(value, CompiledFunction) or backends.is_generic(value)


def _plain_numba_source(value: Any) -> str | None:
    """Source of a plain numba dispatcher (not on this route), for the digest; else ``None``."""
    py_func = getattr(value, "py_func", None)
    if py_func is None:
        return None
    try:
        return inspect.getsource(py_func)
    except (OSError, TypeError):
        return None


def _attribute_names(func: Callable[..., Any]) -> set[str]:
    names = set(func.__code__.co_names)
    for const in func.__code__.co_consts:
        if isinstance(const, types.CodeType):
            names |= set(const.co_names)
    return names


@functools.cache
def source_digest(func: Any) -> str:
    """Digest of what the compiled form of ``func`` depends on, transitively.

    ``func`` is a generic function or a :class:`CompiledFunction`. The digest covers the
    function's source, its compile options, the value of every constant global it reads (also
    through a module attribute, ``layout.U_MASS``) and the digests of the compiled functions it
    calls; plain numba functions it calls contribute their own source.
    """
    from roadtrain import backends

    py_func = _py_func(func)
    digest = hashlib.sha1(f"{py_func.__module__}.{py_func.__qualname__}".encode())
    digest.update(_function_source(py_func).encode())
    if isinstance(func, CompiledFunction):
        digest.update(repr(func.options).encode())
    digest.update(f"inline={backends.is_inline(py_func)}".encode())
    if _inlines_callees(py_func):
        digest.update(b"inline_callees")
    primitives = set(backends.PRIMITIVE_NAMES) if backends.is_generic(py_func) else set()
    if primitives:
        digest.update(_primitives_digest().encode())
    names = _attribute_names(py_func)
    for name in sorted(names):
        if name in primitives or name not in py_func.__globals__:
            continue
        value = py_func.__globals__[name]
        digest.update(name.encode())
        if _compiled_callee(value) and value is not func:
            digest.update(source_digest(value).encode())
        elif isinstance(value, types.ModuleType):
            for attribute in sorted(names & set(vars(value))):
                member = getattr(value, attribute)
                if _literal(member):
                    digest.update(f"{attribute}={member!r}".encode())
                elif _compiled_callee(member):
                    digest.update(source_digest(member).encode())
        elif _literal(value):
            digest.update(repr(value).encode())
        else:
            source = _plain_numba_source(value)
            digest.update((source if source is not None else type(value).__qualname__).encode())
    return digest.hexdigest()[:16]


@functools.cache
def _primitives_digest() -> str:
    """Hash of the numba primitives every generic function's numba form imports."""
    return hashlib.sha1((_PACKAGE_ROOT / "_numba_primitives.py").read_bytes()).hexdigest()


def _module_tag(func: Callable[..., Any]) -> str:
    return f"{func.__module__.replace('.', '_')}__{func.__qualname__}"


def _module_source(func: Any, inline: bool = False) -> str:
    """Source of the generated module of a generic function or a :class:`CompiledFunction`
    (``inline``: the form inlined into its callers, with its generic callees inlined too)."""
    from roadtrain import backends

    py_func = _py_func(func)
    generic = backends.is_generic(py_func)
    inline_generic_callees = inline or _inlines_callees(py_func)
    primitives = set(backends.PRIMITIVE_NAMES) if generic else set()
    header = [
        f"# Generated by roadtrain.jit from {py_func.__module__}.{py_func.__qualname__}; "
        "do not edit.",
        f"# source digest {source_digest(func)}",
        "from __future__ import annotations",
        "import importlib",
        "import numba",
    ]
    if primitives:
        header.append(f"from {_PRIMITIVES_MODULE} import " + ", ".join(sorted(primitives)))
    header.append(f"_origin = importlib.import_module({py_func.__module__!r})")
    names = _attribute_names(py_func)
    for name in sorted(set(py_func.__code__.co_names)):
        if name in primitives or name not in py_func.__globals__ or name == "numba":
            continue
        value = py_func.__globals__[name]
        if value is func:
            continue  # direct recursion: the function's own name in its module
        if _compiled_callee(value):
            callee = _generated_for(
                value, inline_generic_callees and backends.is_generic(_py_func(value))
            )
            header.append(f"from {callee.__name__} import {_py_func(value).__name__} as {name}")
        elif isinstance(value, types.ModuleType):
            for attribute in sorted(names & set(vars(value))):
                if _compiled_callee(getattr(value, attribute)):
                    raise TypeError(
                        f"{py_func.__qualname__} calls {name}.{attribute} through its module; "
                        "import compiled functions by name"
                    )
            header.append(f"import {value.__name__} as {name}")
        elif _literal(value):
            header.append(f"{name} = {value!r}")
        else:
            header.append(f"{name} = _origin.{name}")
    options = {"cache": True, **(func.options if isinstance(func, CompiledFunction) else {})}
    if generic:
        options.setdefault("error_model", "numpy")
    if inline or backends.is_inline(py_func):
        options["inline"] = "always"
    arguments = ", ".join(f"{key}={value!r}" for key, value in options.items())
    return "\n".join(header) + f"\n\n\n@numba.njit({arguments})\n{_function_source(py_func)}\n"


@functools.cache
def _generated_for(func: Any, inline: bool = False) -> types.ModuleType:
    py_func = _py_func(func)
    tag = f"{_module_tag(py_func)}_{source_digest(func)}" + ("_inline" if inline else "")
    return generated_module(tag, _module_source(func, inline))


def numba_module_for(func: Callable[..., Any]) -> types.ModuleType:
    """The generated module holding the numba form of generic function ``func``."""
    return _generated_for(func)
