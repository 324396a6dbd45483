"""``roadtrain optimise ...``: optimal-control problems (parse, solve, write; no logic here)."""

from __future__ import annotations

import enum
import json
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

optimise_app = typer.Typer(help="Optimal control (CasADi / IPOPT).", no_args_is_help=True)
console = Console()


class ObjectiveChoice(enum.StrEnum):
    """The objectives of thesis 5.2 (opt 1, 2, 3)."""

    min_time = "min-time"
    min_acceleration = "min-acceleration"
    min_jerk = "min-jerk"


class HessianChoice(enum.StrEnum):
    """IPOPT's second derivatives."""

    exact = "exact"
    gauss_newton = "gauss-newton"


@optimise_app.command("cornering")
def cornering(
    objective: list[ObjectiveChoice] = typer.Option(  # noqa: B008
        [ObjectiveChoice.min_jerk], help="Objective(s); repeat the option for several."
    ),
    combination: str = typer.Option("a_double_6x4", help="Shipped name or a YAML file."),
    speed_kmh: float = typer.Option(60.0, help="Entry speed and least mean speed [km/h]."),
    radius: float = typer.Option(150.0, help="Radius of the curve's arc [m]."),
    intervals: int = typer.Option(40, help="Shooting intervals over the 300 m road."),
    out: Path = typer.Option(Path("out"), help="Output folder."),
    compiled: bool = typer.Option(
        True, help="Stage functions from compiled pieces (first run compiles them, then cached)."
    ),
    hessian: HessianChoice = typer.Option(
        HessianChoice.exact, help="Exact Hessian or the Gauss-Newton one of the stage costs."
    ),
) -> None:
    """Optimise the combination through the thesis fig. 5.2 curve; write JSON and a G-g figure."""
    from roadtrain.errors import RoadtrainError
    from roadtrain.models import OneTrackModel
    from roadtrain.ocp import (
        CorneringOptions,
        CorneringProblem,
        Hessian,
        Objective,
        thesis_curve,
    )
    from roadtrain.ocp.gg import GgDiagram
    from roadtrain.parameter_sets import load_combination
    from roadtrain.units import kmh_to_ms
    from roadtrain.viz.ocp import plot_gg

    try:
        model = OneTrackModel(load_combination(combination))
        speed = kmh_to_ms(speed_kmh)
        options = CorneringOptions(entry_speed=speed, min_mean_speed=speed, intervals=intervals)
        with console.status("building the NLP ..."):
            problem = CorneringProblem(
                model,
                thesis_curve(radius=radius),
                options,
                hessian=Hessian(hessian.value),
                compiled=compiled,
            )
        table = Table(
            "objective",
            "status",
            "iterations",
            "solve [s]",
            "time [s]",
            "int |j|^2 dt",
            "roundness",
        )
        diagrams, records = [], {}
        for choice in objective:
            with console.status(f"solving {choice.value} ..."):
                sol = problem.solve(Objective(choice.value))
            acc = sol.outputs["front_axle_acc"]
            gg = GgDiagram(label=choice.value, ax=acc[0], ay=acc[1])
            diagrams.append(gg)
            table.add_row(
                choice.value,
                sol.stats.status,
                str(sol.stats.iterations),
                f"{sol.stats.solve_time:.2f}",
                f"{sol.final_time:.2f}",
                f"{sol.jerk_integral():.3g}",
                f"{gg.roundness:.3f}",
            )
            records[choice.value] = {
                "status": sol.stats.status,
                "iterations": sol.stats.iterations,
                "solve_time_s": sol.stats.solve_time,
                "final_time_s": sol.final_time,
                "jerk_integral": sol.jerk_integral(),
                "acceleration_integral": sol.acceleration_integral(),
                "roundness": gg.roundness,
                "station_m": sol.station.tolist(),
                "speed_ms": sol.speed.tolist(),
                "ax_front_ms2": acc[0].tolist(),
                "ay_front_ms2": acc[1].tolist(),
            }
    except RoadtrainError as exc:
        console.print(f"[bold red]error:[/] {exc}")
        raise typer.Exit(code=2) from exc
    console.print(table)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "cornering.json"
    path.write_text(json.dumps(records, indent=1))
    figure = plot_gg(diagrams, out / "cornering_gg.png", title=f"{combination}, R {radius:g} m")
    console.print(f"wrote {path}")
    console.print(f"wrote {figure}")
