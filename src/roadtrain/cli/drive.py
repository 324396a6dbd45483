"""``roadtrain drive <scenario>``: drive a closed-loop scenario with the traffic situation
prediction; print progress and a summary (with the lead/lag gaps accepted at each lane-change
start and the tractor-box-only checker's misses), write the cycle log (Parquet) and optionally
an animation; ``--ltr-replay`` replays each chosen candidate on the two-track model and reports
the peak load transfer ratio per roll-coupled group. No logic lives here
(:func:`roadtrain.tsp.campaign.drive_seed` does the work).

The scenario ``county-road`` is not a TSP scenario: it compares the MPC and the driver model on
the county road; its function is registered in :data:`EXTERNAL_SCENARIOS` (the hook the lead
wires to the ocp helper's library function).
"""

from __future__ import annotations

import enum
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

__all__ = ["drive_command", "EXTERNAL_SCENARIOS"]

console = Console()

#: Scenarios driven by another library function: ``name -> f(combination, strategy, out)``
#: returning a JSON-able summary (e.g. ``county-road`` from the ocp package).
EXTERNAL_SCENARIOS: dict[str, Callable[..., dict[str, Any]]] = {}


class PlantChoice(enum.StrEnum):
    """Plant models the loop can drive."""

    one_track = "one-track"
    two_track = "two-track"


class MpcSolverChoice(enum.StrEnum):
    """How the county-road MPC solves each step."""

    ipopt = "ipopt"
    rti = "rti"


class StrategyChoice(enum.StrEnum):
    """Strategy for the external scenarios (county-road)."""

    driver = "driver"
    mpc = "mpc"


def drive_command(
    scenario: str = typer.Argument(
        ...,
        help="Scenario id (overtake-v1, blind-spot-right-v1, fast-approach-v1, cut-in-v1, "
        "dense-v1, overtake-sumo-v1, cut-in-sumo-v1, random-highway-v1-seed<N>, "
        "random-highway-v2-seed<N>, county-road).",
    ),
    combination: str = typer.Option("a_double_6x4", help="Shipped combination name."),
    plant: PlantChoice = typer.Option(PlantChoice.one_track, help="Plant model."),
    duration: float | None = typer.Option(None, help="Driven time [s] (default: the scenario's)."),
    strategy: StrategyChoice = typer.Option(
        StrategyChoice.driver, help="county-road only: the driver model or the MPC."
    ),
    mpc_solver: MpcSolverChoice = typer.Option(
        MpcSolverChoice.ipopt,
        help="county-road MPC only: IPOPT to convergence or one real-time iteration per step.",
    ),
    out: Path = typer.Option(
        Path("drive_out"), help="Output folder (cycles.parquet, summary.json)."
    ),
    animate: Path | None = typer.Option(None, help="Write an animation (.gif) of the drive."),
    ltr_replay: bool = typer.Option(
        False, help="Replay each chosen candidate on the two-track model: peak LTR per group."
    ),
    ltr_limit: float = typer.Option(0.6, help="Limit of the peak load transfer ratio [-]."),
    ltr_every: int = typer.Option(1, help="Replay every N-th cycle (with --ltr-replay)."),
) -> None:
    """Drive a scenario with the TSP and report the manoeuvres, margins and cycle times."""
    from roadtrain.cli.common import check_finite_option, check_output_dir, fail
    from roadtrain.errors import RoadtrainError, RoadtrainValidationError

    if duration is not None:
        check_finite_option("--duration", duration, positive=True)
    check_finite_option("--ltr-limit", ltr_limit, positive=True)
    if ltr_limit > 1.0:
        fail(RoadtrainValidationError("--ltr-limit", ltr_limit, "an LTR limit must be <= 1"))
    if ltr_every < 1:
        fail(RoadtrainValidationError("--ltr-every", ltr_every, "must be >= 1"))
    check_output_dir(out)
    if scenario in EXTERNAL_SCENARIOS:
        external = EXTERNAL_SCENARIOS[scenario](
            combination, strategy.value, out, mpc_solver=mpc_solver.value
        )
        console.print(json.dumps(external, indent=1, default=str))
        return
    if scenario == "county-road":
        console.print(
            "[bold red]error:[/] scenario 'county-road' (MPC vs driver) is not wired in this "
            "build (roadtrain.cli.drive.EXTERNAL_SCENARIOS)"
        )
        raise typer.Exit(code=2)
    from roadtrain.tsp.campaign import drive_seed
    from roadtrain.tsp.gaps import SIMULATOR_STUDY
    from roadtrain.tsp.scenarios import scenario as find

    ltr: Any = None
    try:
        scn = find(scenario)
        total = scn.duration if duration is None else float(duration)
        if ltr_replay:
            from roadtrain.models import OneTrackModel
            from roadtrain.parameter_sets import load_combination
            from roadtrain.tsp import TSPConfig
            from roadtrain.tsp.ltr import LoadTransferCheck

            ltr = LoadTransferCheck(
                OneTrackModel(load_combination(combination)), dt=TSPConfig().dt,
                limit=ltr_limit, every=ltr_every,
            )  # fmt: skip
        with Progress(console=console, transient=True) as progress:
            task = progress.add_task(scn.id, total=total)

            def step(t: float, cycle: Any) -> None:
                if ltr is not None:
                    ltr(t, cycle)
                progress.update(
                    task, completed=t, description=f"{scn.id}: {cycle.chosen.manoeuvre.value}"
                )

            outcome, result = drive_seed(
                scn,
                combination=combination,
                plant=plant.value.replace("-", "_"),
                duration=total,
                progress=step,
            )
    except RoadtrainError as exc:
        fail(exc)
    out.mkdir(parents=True, exist_ok=True)
    log_path = out / f"{scn.id}_cycles.parquet"
    result.write_parquet(log_path)
    summary: dict[str, Any] = {
        "scenario": scn.id, "combination": combination, "plant": plant.value,
        "traffic": scn.backend,
    }  # fmt: skip
    summary.update(result.summary())
    summary["lead_gaps_s"] = [round(g, 3) for g in outcome.lead_gaps]
    summary["lag_gaps_s"] = [round(g, 3) for g in outcome.lag_gaps]
    summary["simulator_study_gaps_s"] = (
        f"lead {SIMULATOR_STUDY['lead_s']}, lag "
        f"{SIMULATOR_STUDY['lag_s']} at {SIMULATOR_STUDY['speed_mps']} m/s"
    )
    summary["tractor_only_missed_cycles"] = outcome.tractor_only_conflicts
    summary["tractor_only_missed_candidates"] = outcome.tractor_only_missed
    if ltr is not None:
        summary.update(ltr.summary())
    (out / f"{scn.id}_summary.json").write_text(json.dumps(summary, indent=1, default=float))
    table = Table("quantity", "value")
    for key, value in summary.items():
        table.add_row(key, f"{value:.3f}" if isinstance(value, float) else str(value))
    console.print(table)
    console.print(f"wrote {log_path}")
    if animate is not None:
        from roadtrain.viz.tsp_animation import animate_drive

        animate_drive(result, scn.samples(), animate)
        console.print(f"wrote {animate}")
    if result.collided or result.left_road:
        raise typer.Exit(code=1)
