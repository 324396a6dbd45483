"""Assess many parameter variants of one combination as one batch (PBS sensitivity testing).

A sensitivity test (:mod:`roadtrain.pbs.sensitivity`, NTC Rules Part 2 clauses 11-15) assesses
the same standards for tens of variants of one combination: the same model *structure*, other
numbers. :func:`assess_batch` gives exactly the results of :func:`roadtrain.pbs.assess` per
variant (the same procedures run on the same models; acceptance test: a brute-force loop) and
does once for all variants what :func:`~roadtrain.pbs.assess` does once per variant:

* **Linearisation per structure.** The lane change inverts the linearised model and the yaw
  damping scales its pulse by the linear steady-state gain; :func:`~roadtrain.models.linearise`
  builds its Jacobian graph once per model *structure* with the real parameters as run-time
  inputs (:mod:`roadtrain.models.symbolic`), so every variant's linearisation is one evaluation.
* **Shared runs.** Variants whose one-track and kinematic models are identical (e.g. the CoG
  height variants: the one-track model has no roll, CoG height only enters the static rollover
  threshold) and variants that differ only in the test speed share every manoeuvre run whose
  cache key matches (a low-speed turn at 1 km/h is the same run for every speed variant); the
  static rollover threshold is shared only by combinations that differ in nothing it reads
  (the speed and cornering-stiffness variants of one combination).
* **Low-speed turns as one batch.** The quasi-static 1 km/h march of the 90 degree turn
  (:func:`~roadtrain.pbs.quasi_static.march_many`) advances all distinct models of a structure
  in lock-step, each with its own Newton iteration, so the numpy work per step is shared.
* **One BLAS thread** while the batch runs: the standards do many small dense factorisations
  (matrix pencil, Newton chords), which a multi-threaded BLAS on a loaded machine slows by up to
  two orders of magnitude (measured: a 72 x 80 SVD 0.24 s with the default threads, 0.003 s
  with one).

The high-speed manoeuvres are still integrated one variant at a time: the compiled kernels take
one parameter set per call (:meth:`roadtrain.sim.kernel.Kernel.integrate_batch` shares the
model arrays over its members), so variants of other parameters cannot share a kernel call.
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import functools
import glob
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from roadtrain.models.symbolic import structure_key
from roadtrain.pbs.common import Scheme
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.quasi_static import LowSpeedModel
from roadtrain.vehicle import Combination

__all__ = ["assess_batch", "single_blas_thread"]

#: Cache keys of an :class:`Assessment` that depend on the combination beyond its models.
_OWN_KEYS = frozenset({"srt"})
#: Standards read from the 90 degree low-speed turn (:func:`~.low_speed_turn.turn_run`).
_TURN_STANDARDS = frozenset(
    {"low-speed-swept-path", "tail-swing", "frontal-swing", "steer-tyre-friction-demand"}
)


# --- BLAS threads ---------------------------------------------------------------------------
@functools.cache
def _openblas_handles() -> list[tuple[Any, Any]]:
    """(get, set) thread-count functions of the OpenBLAS builds numpy and scipy bundle."""
    import numpy

    roots = [os.path.dirname(numpy.__file__) + ".libs"]
    with contextlib.suppress(ImportError):
        import scipy

        roots.append(os.path.dirname(scipy.__file__) + ".libs")
    handles = []
    for root in roots:
        for path in sorted(glob.glob(os.path.join(root, "*openblas*.so*"))):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for get_name, set_name in (
                ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
                ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
                ("openblas_get_num_threads", "openblas_set_num_threads"),
            ):
                get, put = getattr(lib, get_name, None), getattr(lib, set_name, None)
                if get is not None and put is not None:
                    handles.append((get, put))
                    break
    return handles


_BLAS_LOCK = threading.Lock()
#: Blocks inside :func:`single_blas_thread` (over all threads) and the counts to restore.
_BLAS_STATE: dict[str, Any] = {"depth": 0, "before": []}


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    """Run the block with one OpenBLAS thread (a no-op without OpenBLAS).

    The thread count is process-wide: nested blocks and blocks in several threads (a Dask
    worker's threads) count their depth, so the first one in sets one thread and the last one
    out restores the count found before.
    """
    with _BLAS_LOCK:
        if _BLAS_STATE["depth"] == 0:
            handles = _openblas_handles()
            _BLAS_STATE["before"] = [(put, int(get())) for get, put in handles]
            for _, put in handles:
                put(1)
        _BLAS_STATE["depth"] += 1
    try:
        yield
    finally:
        with _BLAS_LOCK:
            _BLAS_STATE["depth"] -= 1
            if _BLAS_STATE["depth"] == 0:
                for put, n in _BLAS_STATE["before"]:
                    put(max(1, n))


# --- shared runs --------------------------------------------------------------------------
class _SharedCache(dict[Any, Any]):
    """An assessment's cache: model-only entries in a dict shared by the contexts of identical
    models, the rest (:data:`_OWN_KEYS`) in one shared by the contexts of identical
    combinations (e.g. the speed variants of the nominal)."""

    def __init__(self, shared: dict[Any, Any], own: dict[Any, Any]) -> None:
        super().__init__()
        self._shared = shared
        self._own = own

    def _where(self, key: Any) -> dict[Any, Any]:
        return self._own if key in _OWN_KEYS else self._shared

    def __contains__(self, key: object) -> bool:
        return key in self._where(key)

    def __getitem__(self, key: Any) -> Any:
        return self._where(key)[key]

    def __setitem__(self, key: Any, value: Any) -> None:
        self._where(key)[key] = value


def _model_key(c: Combination) -> Combination:
    """``c`` without what only the rollover threshold reads (CoG heights) and its name."""
    units = tuple(dataclasses.replace(u, cog_height=1.0) for u in c.units)
    return dataclasses.replace(c, units=units, name="")


def _rollover_key(c: Combination) -> Combination:
    """``c`` without what the static rollover threshold does not read: its name and the tyres'
    cornering stiffness (the SRT's tilt-table balance loads each axle with ``W_k a_y / g``,
    :mod:`roadtrain.models.rollover`; test: a cornering-stiffness variant's RA limit)."""
    units = []
    for u in c.units:
        axles = tuple(
            dataclasses.replace(a, tyre=dataclasses.replace(a.tyre, cornering_coefficient=1.0))  # type: ignore[type-var]
            if hasattr(a.tyre, "cornering_coefficient")
            else a
            for a in u.axles
        )
        units.append(dataclasses.replace(u, axles=axles))
    return dataclasses.replace(c, units=tuple(units), name="")


def assess_batch(
    items: Sequence[tuple[Combination, float]],
    scheme: Scheme | str = Scheme.NTC,
    *,
    standards: Sequence[str] | None = None,
    low_speed_model: LowSpeedModel = LowSpeedModel.TYRE,
    progress: Callable[[int], None] | None = None,
) -> list[Any]:
    """:func:`roadtrain.pbs.assess` of every ``(combination, speed_offset)`` in ``items``.

    Parameters
    ----------
    items
        Variants: a combination and the deviation of every test speed [m/s].
    scheme
        ``"ntc"`` or ``"sweden"``.
    standards
        Standard ids (default all).
    low_speed_model
        Model of the low-speed standards.
    progress
        Called with the index of each variant when its assessment is done.

    Returns
    -------
    list of AssessmentReport
        One per item, equal to ``assess(combination, scheme, speed_offset=...)``.
    """
    from roadtrain.pbs import STANDARDS, AssessmentReport, _scheme, assess_standard

    chosen_scheme = _scheme(scheme)
    contexts = [
        Assessment(c, chosen_scheme, low_speed_model=low_speed_model, speed_offset=float(offset))
        for c, offset in items
    ]
    groups: dict[str, tuple[Assessment, dict[Any, Any]]] = {}
    owns: dict[str, dict[Any, Any]] = {}
    for ctx in contexts:
        key = repr(_model_key(ctx.combination))
        if key not in groups:
            groups[key] = (ctx, {})
        leader, shared = groups[key]
        if ctx is not leader:  # the same models: share them and their runs
            ctx.__dict__["one_track"] = leader.one_track
            ctx.__dict__["kinematic"] = leader.kinematic
        own = owns.setdefault(repr(_rollover_key(ctx.combination)), {})
        ctx._cache = _SharedCache(shared, own)
    chosen = [s for s in STANDARDS if standards is None or s.info.standard in standards]
    with single_blas_thread():
        ids = {s.info.standard for s in chosen}
        if ids & _TURN_STANDARDS and LowSpeedModel(low_speed_model) is LowSpeedModel.TYRE:
            _prefill_turns([leader for leader, _ in groups.values()])
        reports = []
        for k, ctx in enumerate(contexts):
            results = tuple(assess_standard(standard, ctx) for standard in chosen)
            reports.append(
                AssessmentReport(ctx.combination, ctx.scheme, results, ctx.conditions_note)
            )
            if progress is not None:
                progress(k)
    return reports


def _prefill_turns(contexts: Sequence[Assessment]) -> None:
    """March the low-speed turn of every context (distinct models) by structure, in batches; a
    member that fails is left to its standard, which then reports the same failure."""
    from roadtrain.pbs.low_speed_turn import LowSpeedTurn, run_low_speed_turns_tyre

    turn = LowSpeedTurn(model=LowSpeedModel.TYRE)
    by_structure: dict[str, list[Assessment]] = {}
    for ctx in contexts:
        if ("low-speed-turn", turn) not in ctx._cache:
            by_structure.setdefault(structure_key(ctx.one_track.packed.arrays()), []).append(ctx)
    for members in by_structure.values():
        runs = run_low_speed_turns_tyre([ctx.one_track for ctx in members], turn)
        for ctx, run in zip(members, runs, strict=True):
            if not isinstance(run, Exception):
                ctx._cache[("low-speed-turn", turn)] = run
