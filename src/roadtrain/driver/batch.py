"""Batch runs of the two-point driver: many closed loops of one model in one kernel call.

The traffic situation prediction's candidates (:mod:`roadtrain.tsp`) and any sweep of driver
members run here: :func:`run_batch` for :class:`~roadtrain.driver.TwoPointDriver` members,
:func:`run_rows` for packed parameter rows (no per-member objects). Both are re-exported by
:mod:`roadtrain.driver.controller`, where they were first defined.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from roadtrain.driver import kernel as K
from roadtrain.errors import RoadtrainValidationError
from roadtrain.models.system import System, VehicleModel
from roadtrain.quantities import check_finite, check_positive
from roadtrain.sim import BatchResult, Simulation
from roadtrain.sim.kernel import Integrator, kernel_for

if TYPE_CHECKING:
    from roadtrain.driver.controller import TwoPointDriver

__all__ = ["run_batch", "run_rows"]


class _Member:
    """One batch member: the driver's compiled functions with its own params/state rows."""

    output = K.driver_output
    update = K.driver_update
    hold = K.driver_hold

    def __init__(self, params: np.ndarray, state: np.ndarray) -> None:
        self._p = params
        self._s = state

    def params(self) -> np.ndarray:
        return self._p

    def initial_state(self) -> np.ndarray:
        return self._s


def run_batch(
    drivers: Sequence[TwoPointDriver],
    x0s: np.ndarray,
    *,
    duration: float,
    dt: float = 0.1,
    states: np.ndarray | None = None,
    record: bool = True,
    t0: float = 0.0,
) -> BatchResult:
    """Run many closed loops of one model in one parallel kernel call (numba ``prange``).

    Every member has its own driver parameter row and state row: the traffic situation
    prediction's candidate manoeuvres (e.g. 6 modes x 100 steps of 0.1 s) in one call. Rows of
    different length (roads sampled differently) are zero-padded.

    Parameters
    ----------
    drivers
        One driver per member, all for the same model.
    x0s
        Vehicle start states ``(n, n_states)``.
    duration, dt
        Simulated time and output/driver step [s].
    states
        Driver states ``(n, STATE_SIZE)`` to continue from (default: each driver's
        :meth:`TwoPointDriver.initial_state`). Not modified: the batch works on a copy.
    record
        Record model outputs (needed for :meth:`~roadtrain.sim.BatchResult.result`).
    t0
        Time of the start state [s]: a driver state taken from a run at ``t0`` continues exactly
        (the driver's timed switches, lead objects and delay line are in absolute time). The
        result's time axis counts from ``t0`` (sample ``k`` is at ``t0 + k dt``); rebuilding a
        member's channels with :meth:`~roadtrain.sim.BatchResult.result` needs ``record``.
    """
    if len(drivers) == 0:
        raise RoadtrainValidationError("drivers", 0, "needs at least one member")
    model = drivers[0].model
    x0s = np.asarray(x0s, dtype=float)
    if states is None:
        states = np.stack([d.initial_state() for d in drivers])
    rows = [d.params() for d in drivers]
    width = max(len(r) for r in rows)
    params = np.zeros((len(drivers), width))
    for i, r in enumerate(rows):
        params[i, : len(r)] = r
    states = np.array(states, dtype=float, copy=True)
    sims = tuple(
        Simulation(
            model,
            duration=duration,
            dt=dt,
            initial_state=x0s[i],
            controller=_Member(params[i], states[i].copy()),
        )
        for i in range(len(drivers))
    )
    out = run_rows(model, params, x0s, states, duration=duration, dt=dt, record=record, t0=t0)
    return BatchResult(sims, out)


def run_rows(
    model: VehicleModel | System,
    params: np.ndarray,
    x0s: np.ndarray,
    states: np.ndarray,
    *,
    duration: float,
    dt: float,
    record: bool = True,
    t0: float = 0.0,
    parallel: bool = True,
    integrator: Integrator = Integrator.RK4,
    snapshot_step: int = -1,
) -> dict[str, np.ndarray]:
    """The kernel call under :func:`run_batch` for packed rows (no per-member objects).

    ``params`` ``(n, width)`` are packed driver rows (:meth:`TwoPointDriver.params`, edited
    per candidate by the caller), ``states`` ``(n, STATE_SIZE)`` driver states: **advanced in
    place** to the end of the run (pass a copy to keep them). Returns the kernel's raw arrays
    (``xs``, ``us``, ``units``, ``axles``, ``poses``, ``status``, ``done``); sample ``k`` is at
    ``t0 + k dt``. ``parallel``: members on numba's threads (else one compiled loop).
    ``integrator``: the kernel's scheme (:class:`~roadtrain.sim.kernel.Integrator`).
    ``snapshot_step`` ``k`` (``0..n_steps``; ``-1`` none): also return ``snapshot``, the driver
    states as a run of ``k`` steps would leave them (taken inside this run, bit-identical).
    """
    check_positive("duration", duration)
    check_positive("dt", dt)
    n_steps = int(round(duration / dt))
    if n_steps < 1 or abs(n_steps * dt - duration) > 1e-9 * duration:
        raise RoadtrainValidationError("duration", duration, f"must be a whole number of dt = {dt}")
    check_finite("t0", t0)
    x0s = np.ascontiguousarray(x0s, dtype=float)
    params = np.ascontiguousarray(params, dtype=float)
    if states.dtype != np.float64 or not states.flags.c_contiguous:
        raise RoadtrainValidationError("states", states.dtype, "must be C-contiguous float64")
    system = _system_of(model)
    if x0s.shape != (params.shape[0], system.n_states) or states.shape[0] != params.shape[0]:
        raise RoadtrainValidationError(
            "x0s", x0s.shape, f"needs one row of {system.n_states} states per parameter row"
        )
    return _run_rows(
        system, params, x0s, states, n_steps=n_steps, dt=float(dt), record=record,
        t0=float(t0), parallel=parallel, integrator=Integrator(integrator),
        snapshot_step=int(snapshot_step),
    )  # fmt: skip


def _run_rows(
    system: System,
    params: np.ndarray,
    x0s: np.ndarray,
    states: np.ndarray,
    *,
    n_steps: int,
    dt: float,
    record: bool,
    t0: float,
    parallel: bool,
    integrator: Integrator,
    snapshot_step: int,
) -> dict[str, Any]:
    """:func:`run_rows` without its argument checks, for callers that built every array
    themselves (the traffic situation predictor's cycle): C-contiguous float64 ``params``
    ``(n, width)``, ``x0s`` ``(n, n_states)`` and ``states`` ``(n, STATE_SIZE)``, ``n_steps``
    output steps of ``dt``."""
    forms = system.compiled()
    kern = kernel_for(forms.equations, K.driver_output, K.driver_update, K.driver_hold, integrator)
    result: dict[str, Any] = kern.integrate_batch(
        x0s,
        dt,
        n_steps,
        ctrl_params=params,
        ctrl_states=states,
        record=record,
        t0=t0,
        nq=forms.nq,
        tau_per_speed=forms.tau_per_speed,
        v_eps=forms.v_eps,
        arrays=forms.arrays,
        n_inputs=forms.n_inputs,
        parallel=parallel,
        snapshot_step=snapshot_step,
    )
    return result


def _system_of(model: VehicleModel | System) -> System:
    """The model's own (cached) :class:`System`, so that its compiled forms are reused."""
    if isinstance(model, System):
        return model
    cached = getattr(model, "system", None)
    return cached if isinstance(cached, System) else System(model)
