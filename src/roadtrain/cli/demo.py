"""``roadtrain demo``: the stages of the demo with progress, one report.html, a summary."""

from __future__ import annotations

import concurrent.futures
import contextlib
import json
import multiprocessing
import os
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


@contextlib.contextmanager
def _concurrent_stages(settings: Any) -> Iterator[dict[str, Any]]:
    """Start :data:`CONCURRENT_STAGE` in a worker process (two or more cores), yielding
    ``{name: future}``; on one core nothing is started and every stage runs in turn."""
    from roadtrain.campaign.demo import run_stage

    if (os.cpu_count() or 1) < 2:
        yield {}
        return
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
        yield {CONCURRENT_STAGE: pool.submit(run_stage, CONCURRENT_STAGE, settings)}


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

    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from roadtrain.campaign.demo import STAGES, DemoSettings, run_stage
    from roadtrain.errors import RoadtrainError
    from roadtrain.viz.demo import demo_report

    settings = DemoSettings(combination=combination, quick=quick, seed=seed)
    start = time.perf_counter()
    results = []
    try:
        with Progress(
            SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(), console=console
        ) as bar:
            overall = bar.add_task("demo", total=len(STAGES))
            done = {}
            with _concurrent_stages(settings) as pending:
                # this process's stages first, then the one running beside them
                for name in sorted(STAGES, key=lambda stage: stage in pending):
                    task = bar.add_task(f"stage {name}", total=1)
                    future = pending.get(name)
                    done[name] = future.result() if future else run_stage(name, settings)
                    bar.update(task, completed=1)
                    bar.advance(overall)
            results = [done[name] for name in STAGES]
    except RoadtrainError as exc:
        console.print(f"[bold red]error:[/] {exc}")
        raise typer.Exit(code=2) from None
    summary: dict[str, object] = {"combination": combination, "quick": quick}
    for stage in results:
        summary[f"{stage.name}_seconds"] = round(stage.seconds, 2)
        if stage.note:
            summary[f"{stage.name}_note"] = stage.note
        if stage.name == "drive" and stage.value is not None:
            summary.update({f"drive_{k}": v for k, v in stage.value.summary().items()})
        if stage.name == "cornering" and stage.value is not None:
            summary.update({f"cornering_{k}": v for k, v in stage.value.summary().items()})
        if stage.name == "pbs" and stage.value is not None:
            summary["pbs_network_level"] = stage.value.network_level
            summary["pbs_standards"] = len(stage.value)
    summary["total_seconds"] = round(time.perf_counter() - start, 2)
    path = demo_report(results, summary).write(out / "report.html")
    console.print(json.dumps(summary, indent=1, default=str))
    console.print(f"report: {path.resolve()}")
