"""Running a campaign: locally in parallel (default), serially, or on a Dask cluster; resumable.

The runner expands the spec into runs, skips the runs already recorded in the output folder,
sends the others to the executor and records each finished run as soon as it comes back (in this
process, so a remote Dask worker needs no access to the output folder). Killed at any moment and
restarted, a campaign runs exactly the runs that have no file yet: no run is lost and none is
recorded twice; since run functions are deterministic, the final result set equals that of an
uninterrupted campaign (acceptance test: ``tests/integration/test_campaign_sigkill.py``).

Executors (:class:`Executor`):

``LOCAL``
    A process pool of ``workers`` processes (default: the number of CPUs), ``spawn`` start
    method (no fork of a process holding compiled kernels or threads).
``SERIAL``
    In this process, one run after the other (debugging, benchmarks of the overhead).
``DASK``
    ``dask.distributed.Client(scheduler)``: any Dask cluster (a ``LocalCluster`` in the tests).

A *batched* run kind (:func:`roadtrain.campaign.runs.batched`, e.g. ``pbs-sensitivity``) is
handed its runs in chunks of ``batch_size`` (default: the runs split evenly over the workers, at
most :data:`MAX_BATCH`), each chunk one task; its rows are recorded when the chunk comes back,
so an interruption loses at most the chunks in flight and still records no run twice.
"""

from __future__ import annotations

import enum
import json
import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import pandas as pd

from roadtrain.campaign.runs import batched, execute, execute_batch
from roadtrain.campaign.spec import CampaignSpec, Case
from roadtrain.campaign.store import ResultStore, frame
from roadtrain.errors import RoadtrainValidationError
from roadtrain.files import atomic_write, write_text_atomic

__all__ = ["MAX_BATCH", "CampaignResult", "Executor", "Progress", "run_campaign"]

#: Largest chunk of a batched run kind handed to one task by default.
MAX_BATCH = 32


class Executor(enum.Enum):
    """Where the runs execute."""

    LOCAL = "local"
    SERIAL = "serial"
    DASK = "dask"


@dataclass(frozen=True, slots=True)
class Progress:
    """State after a run was recorded: counts, elapsed wall time and the estimate of the rest."""

    done: int
    total: int
    failed: int
    resumed: int
    elapsed: float = field(metadata={"unit": "s"})
    eta: float = field(metadata={"unit": "s"})
    last: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class CampaignResult:
    """What a campaign produced: the rows (index order), where they are and how it went."""

    spec: CampaignSpec
    directory: Path
    table: pd.DataFrame
    resumed: int
    executed: int
    wall_time: float = field(metadata={"unit": "s"})

    @property
    def failed(self) -> pd.DataFrame:
        """The rows of the failing runs."""
        return self.table[self.table["status"] == "error"]

    def summary(self) -> dict[str, Any]:
        """Counts and timing, JSON-able."""
        return {
            "name": self.spec.name,
            "kind": self.spec.kind,
            "runs": len(self.table),
            "ok": int((self.table["status"] == "ok").sum()),
            "failed": len(self.failed),
            "resumed": self.resumed,
            "executed": self.executed,
            "wall_time_s": self.wall_time,
            "directory": str(self.directory),
        }

    def _repr_html_(self) -> str:
        from roadtrain.viz.campaign_report import campaign_section
        from roadtrain.viz.report import iframe

        return iframe(campaign_section(self).html())


Task = tuple[int, str, dict[str, Any]]


def _tasks(kind: str, cases: list[Case], size: int) -> list[list[Task]]:
    """Cases as tasks: one run each, or chunks of ``size`` runs for a batched kind."""
    runs = [(c.index, c.run_id, c.params) for c in cases]
    if not batched(kind):
        return [[r] for r in runs]
    return [runs[k : k + size] for k in range(0, len(runs), size)]


def _run_task(kind: str, task: list[Task]) -> list[dict[str, Any]]:
    if len(task) == 1 and not batched(kind):
        index, run_id, params = task[0]
        return [execute(kind, index, run_id, params)]
    return execute_batch(kind, task)


#: Most local worker processes a campaign starts (a process pool beyond this exhausts the
#: machine's process table before it runs anything).
MAX_WORKERS = 256


def _iter_local(kind: str, tasks: list[list[Task]], workers: int) -> Iterator[dict[str, Any]]:
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(_run_task, kind, t) for t in tasks]
        for future in as_completed(futures):
            yield from future.result()


def _iter_serial(kind: str, tasks: list[list[Task]]) -> Iterator[dict[str, Any]]:
    for t in tasks:
        yield from _run_task(kind, t)


def _iter_dask(kind: str, tasks: list[list[Task]], scheduler: str) -> Iterator[dict[str, Any]]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise RoadtrainValidationError(
            "scheduler", scheduler, "needs dask.distributed (pip install 'roadtrain[dask]')"
        ) from None
    with Client(scheduler) as client:
        futures = [
            client.submit(_run_task, kind, t, key=f"run-{t[0][1]}", pure=False) for t in tasks
        ]
        for future in dask_completed(futures):
            yield from future.result()


def run_campaign(
    spec: CampaignSpec,
    out: str | os.PathLike[str],
    *,
    executor: Executor = Executor.LOCAL,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress: Callable[[Progress], None] | None = None,
    batch_size: int | None = None,
) -> CampaignResult:
    """Run (or resume) the campaign ``spec`` into folder ``out``.

    Parameters
    ----------
    spec
        The campaign.
    out
        Output folder (created); a folder holding part of this campaign resumes it.
    executor
        Where to run; ``scheduler`` given implies :attr:`Executor.DASK`.
    workers
        Processes of the local executor (default ``os.cpu_count()``).
    scheduler
        Address of a Dask scheduler (``tcp://host:8786``).
    retry_failed
        Run again the runs recorded as failed (default: keep their error rows).
    progress
        Called after each recorded run.
    batch_size
        Runs per task of a batched run kind (default: the runs split evenly over the workers,
        at most :data:`MAX_BATCH`); ignored for other kinds.

    Returns
    -------
    CampaignResult
        Every row of the campaign, in index order; also written to ``out/results.parquet``.
    """
    if scheduler:
        executor = Executor.DASK
    if executor is Executor.DASK and not scheduler:
        raise RoadtrainValidationError("scheduler", scheduler, "the Dask executor needs an address")
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise RoadtrainValidationError("workers", workers, f"must be in [1, {MAX_WORKERS}]")
    if batch_size is not None and batch_size < 1:
        raise RoadtrainValidationError("batch_size", batch_size, "must be >= 1")
    start = time.perf_counter()
    directory = Path(out)
    store = ResultStore(directory)
    cases = spec.cases()
    write_text_atomic(
        directory / "campaign.json",
        json.dumps({"name": spec.name, "kind": spec.kind, "runs": len(cases)}, indent=1),
    )
    recorded = {r["run_id"]: r for r in store.read_rows([c.run_id for c in cases])}
    if retry_failed:
        recorded = {k: r for k, r in recorded.items() if r["status"] != "error"}
    todo = [c for c in cases if c.run_id not in recorded]
    resumed = len(cases) - len(todo)
    n_workers = 1 if executor is Executor.SERIAL else workers or os.cpu_count() or 1
    size = batch_size or max(1, min(MAX_BATCH, -(-len(todo) // n_workers)))
    tasks = _tasks(spec.kind, todo, size)
    if executor is Executor.SERIAL or not todo:
        rows = _iter_serial(spec.kind, tasks)
    elif executor is Executor.LOCAL:
        rows = _iter_local(spec.kind, tasks, n_workers)
    else:
        assert scheduler is not None
        rows = _iter_dask(spec.kind, tasks, scheduler)
    failed = 0
    run_start = time.perf_counter()
    for k, row in enumerate(rows, start=1):
        store.write(row)
        recorded[row["run_id"]] = row
        failed += row["status"] == "error"
        if progress is not None:
            elapsed = time.perf_counter() - run_start
            progress(
                Progress(
                    done=resumed + k,
                    total=len(cases),
                    failed=failed,
                    resumed=resumed,
                    elapsed=elapsed,
                    eta=elapsed / k * (len(todo) - k),
                    last=row,
                )
            )
    table = frame(recorded.values())
    atomic_write(directory / "results.parquet", lambda tmp: table.to_parquet(tmp, index=False))
    return CampaignResult(
        spec=spec,
        directory=directory,
        table=table,
        resumed=resumed,
        executed=len(todo),
        wall_time=time.perf_counter() - start,
    )
