"""Fixed-step compiled integration kernels with controllers inside the loop.

A *dynamics* function is a generic function with the signature of
:func:`roadtrain.models.one_track_equations.one_track_dynamics`
``f(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out, axle_out)``.

A *controller* is a pair of module-level numba functions that close the loop in the kernel:

``output(t, x, params, state, u)``
    writes the input vector ``u`` for time ``t`` and state ``x``; it may be called at every
    Runge-Kutta stage, so it must not change ``state`` (a tabulated input interpolates here; a
    driver model holds its last command);
``update(t, x, params, state)``
    called once at the start of each output step to advance the controller's own memory
    (delays, integrators, mode switches) in ``state``.

``params`` is a 1-D float array the controller decodes itself (tables, gains, a road ...), so a
driver model, a road and a tabulated signal all fit the same kernel. Batch runs give every member
its own ``params`` and ``state`` rows and run in parallel (``prange``).

Integration: classical RK4 on an output grid of step ``dt``; each step is cut into sub-steps so
that ``h <= 1.5 tau`` with the fastest tyre lag ``tau = tau_per_speed * max(|v_x|, v_eps)`` (tyre
forces behave like dampers of time constant ``m V / C``, stiff at low speed), which keeps the
explicit scheme stable from standstill up. The outputs of the model (unit and axle buffers, unit
poses) are recorded at every sample inside the same loop.

The kernel is *specialised* per (dynamics, output, update) triple: :func:`kernel_for` generates a
small module that imports the three functions and defines ``run``/``run_batch`` around them, so
numba can cache it on disk (see :mod:`roadtrain.jit`); compiling a new triple takes a few seconds
once, loading it from the cache a fraction of a second.
"""

from __future__ import annotations

import enum
import functools
import hashlib
import importlib
import inspect
from collections.abc import Callable
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.jit import CompiledFunction, generated_module, numba_module_for, source_digest
from roadtrain.models.one_track_equations import AXLE_OUT_SIZE, UNIT_OUT_SIZE
from roadtrain.sim import fast_rhs

__all__ = ["Integrator", "Kernel", "kernel_for", "STATUS_OK", "STATUS_DIVERGED"]

STATUS_OK = 0
STATUS_DIVERGED = 1

#: Adapter of the numba form: the generic equations compiled by numba (``fast`` unused; the
#: equations return a fresh ``dx``, copied into ``out``).
_NUMBA_ADAPTER = """\
from {dynamics_module} import {dynamics_name} as dynamics
from {poses_module} import unit_poses


@numba.njit(cache=True, inline="always")
def rhs(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out,
        axle_out, fast, fast_q, out):
    dx = dynamics(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
                  unit_out, axle_out)
    for j in range(out.shape[0]):
        out[j] = dx[j]


@numba.njit(cache=True, inline="always")
def rhs_record(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out,
               axle_out, fast, fast_q, out, units_row, axles_row, poses_row):
    dx = dynamics(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
                  unit_out, axle_out)
    for j in range(out.shape[0]):
        out[j] = dx[j]
    units_row[:] = unit_out
    axles_row[:] = axle_out
    poses_row[:] = unit_poses(x, unit_real)
"""

#: Adapter of the compiled C form (:mod:`roadtrain.sim.fast_rhs`): ``fast`` holds the addresses
#: of the C entry points, which write ``dx`` into the preallocated ``out`` and the recorded
#: outputs straight into their rows (no allocation, no copies). Neither adapter returns an
#: array: a returned array is a new reference, counted atomically at every stage.
_FAST_ADAPTER = """\
from roadtrain.sim.fast_rhs import call_compiled


@numba.njit(cache=True, inline="always")
def rhs(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out,
        axle_out, fast, fast_q, out):
    call_compiled(fast[0], x, u, fast_q, out, unit_out, axle_out, unit_out)


@numba.njit(cache=True, inline="always")
def rhs_record(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out,
               axle_out, fast, fast_q, out, units_row, axles_row, poses_row):
    call_compiled(fast[1], x, u, fast_q, out, units_row, axles_row, poses_row)
"""

#: Sub-step of the classical Runge-Kutta scheme (4 evaluations of the equations).
_RK4_STAGES = """\
        for sub in range(n_sub):
            ts = t + sub * h
            if sub > 0:
                output(ts, x, ctrl_params, ctrl_state, u)
            if sub > 0 or not recording:
                rhs(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                    scalars, unit_out, axle_out, fast, fast_q, b1)
            for j in range(nx):
                stage[j] = x[j] + 0.5 * h * b1[j]
            output(ts + 0.5 * h, stage, ctrl_params, ctrl_state, u)
            rhs(stage, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                scalars, unit_out, axle_out, fast, fast_q, b2)
            for j in range(nx):
                stage[j] = x[j] + 0.5 * h * b2[j]
            rhs(stage, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                scalars, unit_out, axle_out, fast, fast_q, b3)
            for j in range(nx):
                stage[j] = x[j] + h * b3[j]
            output(ts + h, stage, ctrl_params, ctrl_state, u)
            rhs(stage, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                scalars, unit_out, axle_out, fast, fast_q, b4)
            for j in range(nx):
                x[j] = x[j] + h / 6.0 * (b1[j] + 2.0 * b2[j] + 2.0 * b3[j] + b4[j])
"""

#: Sub-step of Heun's scheme (explicit trapezoid, second order, 2 evaluations of the
#: equations; the controller's output is taken at both ends like RK4's first and last stage).
_HEUN_STAGES = """\
        for sub in range(n_sub):
            ts = t + sub * h
            if sub > 0:
                output(ts, x, ctrl_params, ctrl_state, u)
            if sub > 0 or not recording:
                rhs(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                    scalars, unit_out, axle_out, fast, fast_q, b1)
            for j in range(nx):
                stage[j] = x[j] + h * b1[j]
            output(ts + h, stage, ctrl_params, ctrl_state, u)
            rhs(stage, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                scalars, unit_out, axle_out, fast, fast_q, b2)
            for j in range(nx):
                x[j] = x[j] + 0.5 * h * (b1[j] + b2[j])
"""


class Integrator(enum.Enum):
    """Fixed-step scheme of a kernel (each output step cut into the same sub-steps).

    ``RK4``: classical Runge-Kutta, fourth order, 4 evaluations of the equations per sub-step
    (the default everywhere). ``HEUN``: Heun's explicit trapezoid rule, second order, 2
    evaluations (Hairer, Norsett and Wanner, *Solving ODEs I*, II.1); its accuracy at a given
    step is the caller's to prove (the TSP tests it against a 0.01 s RK4 reference).
    """

    RK4 = "rk4"
    HEUN = "heun"


_STAGES = {Integrator.RK4: _RK4_STAGES, Integrator.HEUN: _HEUN_STAGES}

#: The standstill lock of a controller with a ``hold`` function (:func:`kernel_for`): while
#: it returns true the plant is at rest, held by locked brakes (static friction): every rate
#: is zero and the pose stays, so the step costs no integration (no sub-steps near v = 0).
_HOLD_BLOCK = """\
        if hold(t, x, ctrl_params, ctrl_state):
            for j in range(nq, nx):
                x[j] = 0.0
            output(t, x, ctrl_params, ctrl_state, u)
            for j in range(n_inputs):
                us[step, j] = u[j]
            if recording:
                record(step, x, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                       scalars, unit_out, axle_out, fast, fast_q, b1, units, axles, poses)
            for j in range(nx):
                xs[step + 1, j] = x[j]
            continue
"""

_TEMPLATE = """\
# Generated by roadtrain.sim.kernel ({variant} form of the equations); do not edit.
# controller sources: output {output_digest}, update {update_digest}; fast path {fast_digest}
import numba
import numpy as np
from {output_module} import {output_name} as output
from {update_module} import {update_name} as update
{hold_import}{adapter}
STABILITY_FACTOR = 1.5
SMALLEST_NORMAL = 2.2250738585072014e-308


@numba.njit(cache=True, error_model="numpy")
def substeps(x, nq, dt, tau_per_speed, v_eps, base_substeps):
    # called every step: no exception path and x alive to the end, so that numba needs no
    # reference counting (atomic increments) for it
    n = base_substeps
    if tau_per_speed > 0.0 and nq < x.shape[0]:
        speed = max(abs(x[nq]), v_eps)
        need = int(np.ceil(dt / (STABILITY_FACTOR * tau_per_speed * speed)))
        if need > n:
            n = need
    x = x
    return n


@numba.njit(cache=True)
def record(step, x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
           unit_out, axle_out, fast, fast_q, out, units, axles, poses):
    # the model's outputs at (x, u), and dx/dt there (the first RK stage) into out
    rhs_record(x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
                      unit_out, axle_out, fast, fast_q, out, units[step], axles[step], poses[step])


@numba.njit(cache=True)
def run(x0, t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps, ctrl_params,
        ctrl_state, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
        n_inputs, recording, xs, us, units, axles, poses, fast, fast_q, snap_step, snap_state):
    nx = x0.shape[0]
    x = x0.copy()
    u = np.zeros(n_inputs)
    stage = np.empty(nx)
    b1 = np.empty(nx)
    b2 = np.empty(nx)
    b3 = np.empty(nx)
    b4 = np.empty(nx)
    unit_out = np.zeros((unit_real.shape[0], {unit_out_size}))
    axle_out = np.zeros((axle_real.shape[0], {axle_out_size}))
    xs[0] = x
    for step in range(n_steps):
        t = t0 + step * dt
        update(t, x, ctrl_params, ctrl_state)
        if step == snap_step:
            # the controller's memory at this output step (what a run that ends here leaves)
            for j in range(snap_state.shape[0]):
                snap_state[j] = ctrl_state[j]
        output(t, x, ctrl_params, ctrl_state, u)
        for j in range(n_inputs):  # element-wise: a row view would cost reference counting
            us[step, j] = u[j]
{hold_block}        if recording:
            # same (x, u) as the first stage of the first sub-step: reuse its dx/dt (in b1)
            record(step, x, u, unit_real, unit_int, axle_real, axle_int, tyre_params,
                        scalars, unit_out, axle_out, fast, fast_q, b1, units, axles, poses)
        n_sub = substeps(x, nq, dt, tau_per_speed, v_eps, base_substeps)
        h = dt / n_sub
{stages}        finite = True
        for j in range(nx):
            xj = x[j]
            if abs(xj) < SMALLEST_NORMAL:
                # flush subnormals (decaying articulation states reach ~1e-322): arithmetic
                # on them is ~50x slower on x86 and they are zero to every printed digit
                x[j] = 0.0
            elif not np.isfinite(xj) or abs(xj) > 1e12:
                finite = False
            xs[step + 1, j] = x[j]
        if not finite:
            for rest in range(step + 1, n_steps + 1):
                xs[rest] = np.nan
                us[rest] = np.nan
                if recording:
                    units[rest] = np.nan
                    axles[rest] = np.nan
                    poses[rest] = np.nan
            return {status_diverged}, step + 1
    t_end = t0 + n_steps * dt
    update(t_end, x, ctrl_params, ctrl_state)
    if snap_step == n_steps:
        for j in range(snap_state.shape[0]):
            snap_state[j] = ctrl_state[j]
    output(t_end, x, ctrl_params, ctrl_state, u)
    us[n_steps] = u
    if recording:
        record(n_steps, x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
               unit_out, axle_out, fast, fast_q, b1, units, axles, poses)
    return {status_ok}, n_steps


@numba.njit(cache=True, parallel=True)
def run_batch(x0s, t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps, ctrl_params,
              ctrl_states, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars,
              n_inputs, recording, xs, us, units, axles, poses, status, done, fast, fast_q,
              snap_step, snap_states):
    for b in numba.prange(x0s.shape[0]):
        s, d = run(x0s[b], t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps,
                   ctrl_params[b], ctrl_states[b], unit_real, unit_int, axle_real, axle_int,
                   tyre_params, scalars, n_inputs, recording, xs[b], us[b], units[b],
                   axles[b], poses[b], fast, fast_q, snap_step, snap_states[b])
        status[b] = s
        done[b] = d


@numba.njit(cache=True)
def run_batch_serial(x0s, t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps,
                     ctrl_params, ctrl_states, unit_real, unit_int, axle_real, axle_int,
                     tyre_params, scalars, n_inputs, recording, xs, us, units, axles, poses,
                     status, done, fast, fast_q, snap_step, snap_states):
    for b in range(x0s.shape[0]):
        s, d = run(x0s[b], t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps,
                   ctrl_params[b], ctrl_states[b], unit_real, unit_int, axle_real, axle_int,
                   tyre_params, scalars, n_inputs, recording, xs[b], us[b], units[b],
                   axles[b], poses[b], fast, fast_q, snap_step, snap_states[b])
        status[b] = s
        done[b] = d
"""


def _reference(func: Any, role: str) -> tuple[str, str, str]:
    """Importable (module, name) of a compiled controller function, and a digest of its source.

    A :func:`roadtrain.jit.njit` function is imported from its generated module (named by its
    source digest, so the kernel's own name changes with it); a plain module-level numba
    function from its module, with its source hashed into the kernel (its callees are not
    tracked: use :func:`roadtrain.jit.njit` for those).
    """
    func = getattr(func, "__func__", func)  # a function stored on a class comes back bound
    if isinstance(func, CompiledFunction):
        return func.module_name, func.py_func.__name__, source_digest(func)
    py_func = getattr(func, "py_func", None)
    if py_func is None:
        raise RoadtrainValidationError(role, func, "must be a numba-compiled function (njit)")
    module, name = py_func.__module__, py_func.__name__
    if getattr(importlib.import_module(module), name, None) is not func:
        raise RoadtrainValidationError(
            role, f"{module}.{name}", "must be a module-level numba function (importable by name)"
        )
    try:
        text = inspect.getsource(py_func)
    except (OSError, TypeError):
        text = f"{module}.{name}"
    return module, name, hashlib.sha1(text.encode()).hexdigest()[:16]


def _snapshot(
    out: dict[str, Any], states: np.ndarray, step: int, n_steps: int
) -> tuple[int, np.ndarray]:
    """The kernel's snapshot arguments: the step (``-1``: none) and the array it fills, a copy
    of the controller ``states`` (stored as ``out["snapshot"]`` when a step is asked)."""
    if step == -1:
        return -1, np.zeros((1,) * states.ndim)
    if not 0 <= step <= n_steps:
        raise RoadtrainValidationError(
            "snapshot_step", step, f"must be -1 (none) or within 0..{n_steps} (the run's steps)"
        )
    out["snapshot"] = np.array(states, dtype=float, copy=True, order="C")
    return int(step), out["snapshot"]


def _outputs(
    lead: tuple[int, ...],
    n_steps: int,
    nx: int,
    n_inputs: int,
    arrays: tuple[np.ndarray, ...],
    record: bool,
) -> dict[str, Any]:
    """The arrays a run writes (``lead``: ``()`` for one run, ``(n_batch,)`` for a batch):
    states and inputs at every sample and, recorded, the unit and axle outputs and the poses."""
    n_units, n_axles = arrays[0].shape[0], arrays[2].shape[0]
    rows = n_steps + 1 if record else 1
    # the kernel writes every recorded row (NaN after a divergence); unrecorded: one row of 0
    fill = np.empty if record else np.zeros
    return {
        "xs": np.empty((*lead, n_steps + 1, nx)),
        "us": np.empty((*lead, n_steps + 1, n_inputs)),
        "units": fill((*lead, rows, n_units, UNIT_OUT_SIZE)),
        "axles": fill((*lead, rows, n_axles, AXLE_OUT_SIZE)),
        "poses": fill((*lead, rows, n_units, 3)),
    }


#: The arrays a run writes, in the kernel's argument order.
_WRITTEN = ("xs", "us", "units", "axles", "poses")


def _leading(
    x0: np.ndarray,
    t0: float,
    dt: float,
    n_steps: int,
    nq: int,
    base_substeps: int,
    tau_per_speed: float,
    v_eps: float,
    ctrl_params: np.ndarray,
) -> tuple[Any, ...]:
    """The kernel's leading arguments, typed as it was compiled for them."""
    return (
        np.ascontiguousarray(x0, dtype=float), float(t0), float(dt), int(n_steps), int(nq),
        int(base_substeps), float(tau_per_speed), float(v_eps),
        np.ascontiguousarray(ctrl_params, dtype=float),
    )  # fmt: skip


_NO_FAST = np.zeros(2, dtype=np.int64)
_NO_Q = np.zeros(1)


class Kernel:
    """The compiled ``run`` / ``run_batch`` of one (dynamics, output, update) triple.

    Two forms of the equations can drive it: the numba form of the generic ``dynamics`` (always
    available) and, for the equations :mod:`roadtrain.sim.fast_rhs` supports, their compiled C
    form for the packed combination passed to :meth:`integrate` (faster; chosen automatically,
    per combination, whenever it can be built). Each kernel module is generated and compiled on
    first use.
    """

    def __init__(
        self,
        sources: Callable[[str], tuple[str, str]],
        dynamics: Callable[..., Any] | None = None,
    ) -> None:
        self._sources = sources
        self._dynamics = dynamics
        self._modules: dict[str, Any] = {}

    def _variant(self, variant: str) -> Any:
        if variant not in self._modules:
            tag, source = self._sources(variant)
            self._modules[variant] = generated_module(tag, source)
        return self._modules[variant]

    @property
    def module(self) -> Any:
        """The generated module of the numba form."""
        return self._variant("numba")

    def compiled_rhs(
        self, arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
    ) -> fast_rhs.CompiledRhs | None:
        """The compiled C equations the kernel uses for ``arrays``, or ``None`` (numba form)."""
        if self._dynamics is None:
            return None
        return fast_rhs.compiled_rhs(self._dynamics, arrays, n_states, n_inputs)

    def _select(
        self, arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
    ) -> tuple[Any, np.ndarray, np.ndarray]:
        compiled = self.compiled_rhs(arrays, n_states, n_inputs)
        if compiled is None:
            return self._variant("numba"), _NO_FAST, _NO_Q
        return self._variant("fast"), compiled.addresses, compiled.parameters

    def integrate(
        self,
        x0: np.ndarray,
        dt: float,
        n_steps: int,
        *,
        nq: int,
        tau_per_speed: float,
        v_eps: float,
        ctrl_params: np.ndarray,
        ctrl_state: np.ndarray,
        arrays: tuple[np.ndarray, ...],
        n_inputs: int,
        record: bool = True,
        base_substeps: int = 1,
        t0: float = 0.0,
        snapshot_step: int = -1,
    ) -> dict[str, Any]:
        """One run; returns states, inputs, recorded outputs, status and steps done.

        ``snapshot_step`` (``0 <= k <= n_steps``): ``out["snapshot"]`` is the controller state
        after its update at output step ``k``, bit-identical to the state a run of ``k`` steps
        leaves in ``ctrl_state`` (the initial state if the run diverges before step ``k``).
        """
        out = _outputs((), n_steps, int(x0.shape[0]), n_inputs, arrays, record)
        module, fast, fast_q = self._select(arrays, int(x0.shape[0]), int(n_inputs))
        status, done = module.run(
            *_leading(x0, t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps, ctrl_params),
            ctrl_state,
            *arrays,
            int(n_inputs),
            bool(record),
            *(out[k] for k in _WRITTEN),
            fast,
            fast_q,
            *_snapshot(out, ctrl_state, snapshot_step, n_steps),
        )
        out["status"], out["done"] = int(status), int(done)
        return out

    def integrate_batch(
        self,
        x0s: np.ndarray,
        dt: float,
        n_steps: int,
        *,
        nq: int,
        tau_per_speed: float,
        v_eps: float,
        ctrl_params: np.ndarray,
        ctrl_states: np.ndarray,
        arrays: tuple[np.ndarray, ...],
        n_inputs: int,
        record: bool = True,
        base_substeps: int = 1,
        t0: float = 0.0,
        parallel: bool = True,
        snapshot_step: int = -1,
    ) -> dict[str, Any]:
        """``len(x0s)`` runs in parallel (``parallel=False``: one after the other in one
        compiled loop, no thread launch, for small batches on a busy machine); every array
        gains a leading batch axis (``snapshot_step``: ``out["snapshot"]`` per member, as in
        :meth:`integrate`)."""
        n_batch, nx = x0s.shape
        out = _outputs((n_batch,), n_steps, int(nx), n_inputs, arrays, record)
        out["status"] = np.zeros(n_batch, dtype=np.int64)
        out["done"] = np.zeros(n_batch, dtype=np.int64)
        module, fast, fast_q = self._select(arrays, int(nx), int(n_inputs))
        runner = module.run_batch if parallel else module.run_batch_serial
        runner(
            *_leading(x0s, t0, dt, n_steps, nq, base_substeps, tau_per_speed, v_eps, ctrl_params),
            np.ascontiguousarray(ctrl_states),
            *arrays,
            int(n_inputs),
            bool(record),
            *(out[k] for k in _WRITTEN),
            out["status"],
            out["done"],
            fast,
            fast_q,
            *_snapshot(out, ctrl_states, snapshot_step, n_steps),
        )
        return out


@functools.cache
def kernel_for(
    dynamics: Callable[..., Any],
    output: Any,
    update: Any,
    hold: Any = None,
    integrator: Integrator = Integrator.RK4,
) -> Kernel:
    """The kernel specialised for a generic ``dynamics`` function and a controller pair.

    For the equations :mod:`roadtrain.sim.fast_rhs` can compile (the one-track model), the
    kernel runs on their compiled C form whenever it can be built, else on the numba form.

    ``hold(t, x, params, state) -> bool`` (optional, a compiled function like ``update``): the
    controller's standstill lock, asked after ``update`` and ``output`` at each step; while
    true, the rates ``x[nq:]`` are zero and the step is not integrated (a stopped vehicle held
    by its brakes; the driver's emergency brake, :func:`roadtrain.driver.kernel.driver_hold`).
    Without it the generated kernel is unchanged.

    ``integrator``: the scheme of each sub-step (:class:`Integrator`, default RK4).
    """
    from roadtrain.backends import is_generic
    from roadtrain.models.one_track_equations import unit_poses

    if not is_generic(dynamics):
        raise RoadtrainValidationError("dynamics", dynamics, "must be a @generic function")
    output_module, output_name, output_digest = _reference(output, "controller.output")
    update_module, update_name, update_digest = _reference(update, "controller.update")
    if hold is None:
        hold_import = hold_block = ""
    else:
        hold_module, hold_name, hold_digest = _reference(hold, "controller.hold")
        hold_import = f"from {hold_module} import {hold_name} as hold  # {hold_digest}\n"
        hold_block = _HOLD_BLOCK

    def sources(variant: str) -> tuple[str, str]:
        if variant == "numba":
            adapter = _NUMBA_ADAPTER.format(
                dynamics_module=numba_module_for(dynamics).__name__,
                dynamics_name=dynamics.__name__,
                poses_module=numba_module_for(unit_poses).__name__,
            )
        else:
            adapter = _FAST_ADAPTER
        source = _TEMPLATE.format(
            variant=variant,
            adapter=adapter,
            output_module=output_module,
            output_name=output_name,
            update_module=update_module,
            update_name=update_name,
            output_digest=output_digest,
            update_digest=update_digest,
            hold_import=hold_import,
            hold_block=hold_block,
            stages=_STAGES[Integrator(integrator)],
            fast_digest=fast_rhs._generator_digest()[:16],
            unit_out_size=UNIT_OUT_SIZE,
            axle_out_size=AXLE_OUT_SIZE,
            status_ok=STATUS_OK,
            status_diverged=STATUS_DIVERGED,
        )
        return f"kernel_{hashlib.sha1(source.encode()).hexdigest()[:12]}", source

    fast = dynamics if dynamics in fast_rhs.ELIGIBLE else None
    return Kernel(sources, fast)
