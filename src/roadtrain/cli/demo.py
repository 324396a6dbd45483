"""``roadtrain demo``: the stages of the demo with progress, one report.html, a summary."""

from __future__ import annotations

import concurrent.futures
import contextlib
import json
import multiprocessing
import os
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import typer
from rich.console import Console

console = Console()

#: The stage that runs in a second process while the others run in this one (on a machine with
#: two or more cores): the PBS assessment shares nothing with the drive, and a first run on a
#: fresh install spends most of its time compiling each stage's kernels.
CONCURRENT_STAGE = "pbs"
#: The stage that runs in whichever process is free first: the second process when the PBS
#: assessment ends before the drive (a fresh install: both compile their kernels), else this one.
FLOATING_STAGE = "cornering"


class _Stages:
    """Where each stage runs: :data:`CONCURRENT_STAGE` in a worker process, :data:`FLOATING_STAGE`
    in the first process to be free, the rest here; on one core, every stage here in turn."""

    def __init__(self, settings: Any, pool: concurrent.futures.Executor | None) -> None:
        self._settings = settings
        self._pool = pool
        self._lock = threading.Lock()
        self._claimed = False
        self.futures: dict[str, concurrent.futures.Future[Any]] = {}
        self._dispatcher: threading.Thread | None = None
        self.prepared: concurrent.futures.Future[float] | None = None
        if pool is not None:
            from roadtrain.campaign.demo import prepare_drive, run_stage

            # the worker first compiles the kernel the drive would compile last (the drive is
            # the critical path of a fresh install), then runs its stage
            self.prepared = pool.submit(prepare_drive, settings)
            self.futures[CONCURRENT_STAGE] = pool.submit(run_stage, CONCURRENT_STAGE, settings)
            self._dispatcher = threading.Thread(target=self._hand_over, daemon=True)
            self._dispatcher.start()

    def _claim(self) -> bool:
        with self._lock:
            first, self._claimed = not self._claimed, True
            return first

    def _hand_over(self) -> None:
        """Give the floating stage to the worker once its stage is done (if still unclaimed)."""
        from roadtrain.campaign.demo import run_stage

        concurrent.futures.wait([self.futures[CONCURRENT_STAGE]])
        if self._pool is None or not self._claim():
            return
        try:
            future = self._pool.submit(run_stage, FLOATING_STAGE, self._settings)
        except RuntimeError:  # the pool is shutting down: this process failed and is leaving
            future = concurrent.futures.Future()
            future.cancel()
        self.futures[FLOATING_STAGE] = future

    def local(self) -> list[str]:
        """The stages this process runs, in order (the floating one last)."""
        from roadtrain.campaign.demo import STAGES

        names = [name for name in STAGES if name not in self.futures]
        return sorted(names, key=lambda name: name == FLOATING_STAGE)

    def result(self, name: str) -> Any:
        """Run stage ``name`` here, or wait for the process that runs it."""
        from roadtrain.campaign.demo import run_stage

        if name == FLOATING_STAGE and self._pool is not None and not self._claim():
            if self._dispatcher is not None:
                self._dispatcher.join()
            return self.futures[FLOATING_STAGE].result()
        if name in self.futures:
            return self.futures[name].result()
        return run_stage(name, self._settings)


@contextlib.contextmanager
def _concurrent_stages(settings: Any) -> Iterator[_Stages]:
    """The stage placement (:class:`_Stages`): a worker process on two or more cores."""
    if (os.cpu_count() or 1) < 2:
        yield _Stages(settings, None)
        return
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
        yield _Stages(settings, pool)


def demo_command(
    out: Path = typer.Option(Path("out"), help="Output folder (gets report.html)."),
    quick: bool = typer.Option(False, help="A short drive and four standards (tests)."),
    combination: str = typer.Option("a_double_6x4", help="Shipped combination."),
    seed: int = typer.Option(1, help="Seed of the road and the traffic."),
) -> None:
    """Drive the A-double through motorway traffic, assess its PBS, optimise a cornering; write
    one self-contained interactive report.html (no network needed to view it)."""
    import time

    from roadtrain.cli.common import check_output_dir

    check_output_dir(out)

    from rich.progress import Progress, SpinnerColumn, TextColumn

    from roadtrain.campaign.demo import STAGES, DemoSettings
    from roadtrain.errors import RoadtrainError
    from roadtrain.viz.demo import demo_report

    settings = DemoSettings(combination=combination, quick=quick, seed=seed)
    start = time.perf_counter()
    results = []
    try:
        # each stage's own run time (a stage of the second process is done before it is shown,
        # so a wall clock per progress line would read 0 s for it)
        with Progress(
            SpinnerColumn(), TextColumn("{task.description}"), TextColumn("{task.fields[took]}"),
            console=console,
        ) as bar:  # fmt: skip
            overall = bar.add_task("demo", total=len(STAGES), took="")
            done = {}
            prepare_cpu: float | None = None
            with _concurrent_stages(settings) as stages:
                # this process's stages first (the floating one last), then the worker's
                order = stages.local()
                order += [name for name in STAGES if name not in order]
                for name in order:
                    task = bar.add_task(f"stage {name}", total=1, took="")
                    done[name] = stages.result(name)
                    bar.update(task, completed=1, took=f"{done[name].seconds:.1f} s")
                    bar.advance(overall)
                bar.update(overall, took=f"{time.perf_counter() - start:.1f} s")
                prepared = stages.prepared
                # (the worker ran it before its stage: done, unless it failed, which costs the
                # drive only its head start)
                if prepared is not None and prepared.done() and prepared.exception() is None:
                    prepare_cpu = prepared.result()
            results = [done[name] for name in STAGES]
    except RoadtrainError as exc:
        console.print(f"[bold red]error:[/] {exc}")
        raise typer.Exit(code=2) from None
    summary: dict[str, object] = {"combination": combination, "quick": quick}
    for stage in results:
        summary[f"{stage.name}_seconds"] = round(stage.seconds, 2)
        summary[f"{stage.name}_cpu_seconds"] = round(stage.cpu_seconds, 2)
        if stage.note:
            summary[f"{stage.name}_note"] = stage.note
        if stage.name == "drive" and stage.value is not None:
            summary.update({f"drive_{k}": v for k, v in stage.value.summary().items()})
        if stage.name == "cornering" and stage.value is not None:
            summary.update({f"cornering_{k}": v for k, v in stage.value.summary().items()})
        if stage.name == "pbs" and stage.value is not None:
            summary["pbs_network_level"] = stage.value.network_level
            summary["pbs_standards"] = len(stage.value)
    if prepare_cpu is not None:
        summary["drive_prepared_cpu_seconds"] = round(prepare_cpu, 2)
    summary["total_seconds"] = round(time.perf_counter() - start, 2)
    path = demo_report(results, summary).write(out / "report.html")
    console.print(json.dumps(summary, indent=1, default=str))
    console.print(f"report: {path.resolve()}")
