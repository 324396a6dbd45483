"""``roadtrain pbs``: assess a combination against the performance-based standards.

Parses the arguments, calls :func:`roadtrain.pbs.assess` (and with ``--sensitivity`` the
sensitivity campaign, :func:`roadtrain.campaign.sensitivity.run_sensitivity`), prints the tables
and writes the certificate (:mod:`roadtrain.viz.pbs_report`). No logic lives here.
"""

from __future__ import annotations

import enum
from pathlib import Path
from typing import Any

import typer
from rich.progress import Progress
from rich.table import Table

from roadtrain.cli.common import check_finite_option, check_output_dir, console, fail, safe

__all__ = ["pbs_command"]


class SchemeChoice(enum.StrEnum):
    """Schemes the CLI offers (:class:`roadtrain.pbs.Scheme`)."""

    ntc = "ntc"
    sweden = "sweden"


def pbs_command(
    combination: str = typer.Argument(
        ..., help="Shipped name (see `roadtrain list`) or YAML file."
    ),
    scheme: SchemeChoice = typer.Option(SchemeChoice.ntc, help="Rules: ntc or sweden."),
    speed: float | None = typer.Option(
        None,
        help="One speed for every high-speed standard [km/h]; outside the scheme's test speeds "
        "it needs --override-conditions (default: the scheme's speeds).",
    ),
    override_conditions: bool = typer.Option(
        False, help="Accept a speed outside the test conditions (the report says so throughout)."
    ),
    sensitivity: bool = typer.Option(
        False,
        help="Parameter sensitivity test (NTC Rules clauses 11-15): payload, CoG height, tyre "
        "cornering stiffness, coupling positions, test speed; worst level per standard.",
    ),
    workers: int | None = typer.Option(
        None,
        help="Processes of the sensitivity campaign (default: one per CPU; 1 runs in this "
        "process).",
    ),
    out: Path = typer.Option(Path("pbs_out"), help="Output folder (report.html, results.json)."),
) -> None:
    """Assess a combination against every PBS characteristic; print a table, write a report."""
    from roadtrain import pbs
    from roadtrain.campaign.runner import MAX_WORKERS
    from roadtrain.errors import RoadtrainError, RoadtrainValidationError
    from roadtrain.parameter_sets import load_combination
    from roadtrain.viz.pbs_report import write_report

    if speed is not None:
        check_finite_option("--speed", speed, positive=True)
    check_output_dir(out)  # before the assessment, not after it
    try:
        vehicle = load_combination(combination)
    except RoadtrainError as exc:
        fail(exc)
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        fail(RoadtrainValidationError("--workers", workers, f"must be in [1, {MAX_WORKERS}]"))
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("assessing", total=len(pbs.STANDARDS))

        def step(standard: pbs.Standard, _result: pbs.StandardResult) -> None:
            progress.update(task, advance=1, description=standard.info.name)

        try:
            report = pbs.assess(
                vehicle,
                scheme.value,
                speed=None if speed is None else speed / 3.6,
                progress=step,
                override_conditions=override_conditions,
            )
        except RoadtrainError as exc:
            fail(exc)
    if report.conditions_note:
        console.print(f"[bold red]{safe(report.conditions_note)}[/]")
    table = Table(
        "characteristic", "value", "unit", "level", "pass", "note", title=safe(vehicle.name)
    )
    colours = {True: "[green]pass[/]", False: "[red]fail[/]", None: "—"}
    for r in report:
        value = "—" if r.value is None else f"{r.value:.4g}"
        level = "—" if r.level is None else str(r.level)
        note = r.message if r.value is None else ""
        table.add_row(safe(r.name), value, safe(r.unit), level, colours[r.passed], safe(note[:60]))
    console.print(table)
    network = report.network_level
    console.print(
        f"network level reached: {network if network is not None else 'none'} "
        f"({safe(report.network_level_note)})"
    )
    varied = _sensitivity(vehicle, scheme.value, out, workers) if sensitivity else None
    try:
        files = write_report(report, out, sensitivity=varied)
    except RoadtrainError as exc:
        fail(exc)
    console.print(
        f"wrote {safe(files['html'])} and {safe(files['json'])} ({len(files) - 2} traces)"
    )


def _sensitivity(vehicle: object, scheme: str, out: Path, workers: int | None) -> Any:
    """Run the sensitivity test as a campaign, print the worst level per standard, write JSON;
    returns the :class:`~roadtrain.pbs.sensitivity.SensitivityReport` (for the report)."""
    import json

    from roadtrain.campaign.runner import Executor
    from roadtrain.campaign.sensitivity import run_sensitivity
    from roadtrain.files import write_text_atomic

    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("sensitivity variants", total=None)

        def step(p: object) -> None:
            bar.update(task, completed=p.done, total=p.total)  # type: ignore[attr-defined]

        report, errors = run_sensitivity(
            vehicle,  # type: ignore[arg-type]
            scheme,
            out=out / "sensitivity",
            executor=Executor.SERIAL if workers == 1 else Executor.LOCAL,
            workers=workers,
            progress=step,
        )
    table = Table(
        "characteristic",
        "nominal",
        "nominal level",
        "worst",
        "worst level",
        "set by",
        title=f"{safe(report.combination.name)}: {len(report.variants)} variants",
    )
    for s in report.standards:
        table.add_row(
            safe(s.standard),
            "—" if s.nominal.value is None else f"{s.nominal.value:.4g}",
            str(s.nominal.level) if s.nominal.level is not None else s.nominal.status.value,
            "—" if s.worst.value is None else f"{s.worst.value:.4g}",
            str(s.worst.level) if s.worst.level is not None else s.worst.status.value,
            safe(s.worst_variant),
        )
    console.print(table)
    for code, error in errors.items():
        console.print(f"[red]variant {safe(code)} not assessed:[/] {safe(error)}")
    path = out / "sensitivity.json"
    summary = {**report.to_dict(), "failed_variants": errors}
    write_text_atomic(path, json.dumps(summary, indent=1))
    console.print(f"wrote {safe(path)} (campaign folder {safe(out / 'sensitivity')})")
    return report
