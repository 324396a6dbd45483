"""The ``roadtrain`` command: parse, load, call the public API, write. No logic lives here."""

from __future__ import annotations

import enum
import json
from pathlib import Path

import typer
from rich.table import Column, Table

from roadtrain.cli.common import (
    EXIT_NOT_OK,
    check_finite_option,
    check_output_dir,
    check_output_file,
    console,
    fail,
    safe,
)
from roadtrain.cli.driver import fit_driver

# rich_markup_mode=None: help texts are printed as written, so "[km/h]" stays visible and a
# user value in a usage error can never be read as markup.
app = typer.Typer(
    name="roadtrain",
    help="Vehicle dynamics of long heavy vehicle combinations.",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
)

#: Default limit on the channel data a ``simulate`` run may produce [MB] (``--max-output-mb``).
MAX_OUTPUT_MB = 500.0


def _version(value: bool) -> None:
    if value:
        from roadtrain import __version__

        console.print(f"roadtrain {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Vehicle dynamics of long heavy vehicle combinations."""


class ManoeuvreChoice(enum.StrEnum):
    """Manoeuvres the CLI offers (ids of :mod:`roadtrain.sim.manoeuvres`)."""

    lane_change = "lane-change"
    single_sine = "single-sine"
    step = "step"
    pulse = "pulse"


class ModelChoice(enum.StrEnum):
    """Vehicle models the CLI offers."""

    one_track = "one-track"


@app.command("list")
def list_sets() -> None:
    """List the shipped vehicle combinations."""
    from roadtrain.parameter_sets import list_combinations, load_combination

    # the figures never wrap (a narrow terminal folds the source text instead)
    table = Table(
        Column("name", no_wrap=True),
        Column("units", no_wrap=True),
        Column(safe("length [m]"), no_wrap=True),
        Column(safe("mass [t]"), no_wrap=True),
        Column("source", overflow="fold", ratio=1),
    )
    for name in list_combinations():
        c = load_combination(name)
        table.add_row(
            safe(name),
            str(c.n_units),
            f"{c.total_length:.2f}",
            f"{c.total_mass / 1000:.1f}",
            safe(c.source[:60]),
        )
    console.print(table)


@app.command()
def simulate(
    combination: str = typer.Argument(
        ..., help="Shipped name (see `roadtrain list`) or a YAML file."
    ),
    manoeuvre: ManoeuvreChoice = typer.Option(ManoeuvreChoice.lane_change, help="Manoeuvre."),
    speed_kmh: float = typer.Option(80.0, help="Speed [km/h]."),
    lateral_acceleration_g: float = typer.Option(
        0.15,
        help="Lane change: peak steer-axle lateral acceleration; open-loop steers: steady-state "
        "lateral acceleration of the prime mover that sets the steer amplitude [g].",
    ),
    frequency: float = typer.Option(0.4, help="Frequency of the (single) sine [Hz]."),
    duration: float = typer.Option(10.0, help="Simulated time of the open-loop steers [s]."),
    out: Path = typer.Option(Path("out"), help="Output folder."),
    csv: bool = typer.Option(False, help="Also write CSV next to the Parquet file."),
    max_output_mb: float = typer.Option(
        MAX_OUTPUT_MB,
        help="Refuse a run whose channel data would exceed this size [MB] (estimated before "
        "the run); raise it to allow longer runs.",
    ),
    report: Path | None = typer.Option(
        None,
        help="Also write the model-validity report (self-contained HTML) to this file: the "
        "run's status, the ranges it left and the channels that left them.",
    ),
) -> None:
    """Simulate a combination in a standard manoeuvre; write Parquet (+CSV) and a figure.

    ``lane-change`` is the path-following single lane change of SAE J2179 / ISO 14791
    (``sae-j2179-lane-change-v1``: the steer-axle lateral acceleration follows one sine period;
    the steer is found by model inversion); ``single-sine``, ``step`` and ``pulse`` are
    open-loop road-wheel steers (``single-sine-steer-v1``, ...).
    """
    import numpy as np

    from roadtrain.errors import RoadtrainError
    from roadtrain.models import OneTrackModel
    from roadtrain.parameter_sets import load_combination
    from roadtrain.units import g_to_ms2, kmh_to_ms

    for name, value in (
        ("--speed-kmh", speed_kmh),
        ("--lateral-acceleration-g", lateral_acceleration_g),
        ("--frequency", frequency),
        ("--duration", duration),
        ("--max-output-mb", max_output_mb),
    ):
        check_finite_option(name, value, positive=True)
    check_output_dir(out)
    if report is not None:
        check_output_file(report, "--report")
    try:
        vehicle = load_combination(combination)
        model = OneTrackModel(vehicle)
        seconds = _simulated_time(manoeuvre, frequency, duration)
        size_mb = estimate_output_mb(vehicle, seconds, csv=csv)
        if size_mb > max_output_mb:
            fail(
                f"--duration = {duration!r}: the run would produce about {size_mb:.0f} MB of "
                f"channel data, above --max-output-mb = {max_output_mb:g}; shorten the run or "
                "raise --max-output-mb"
            )
        with console.status("simulating..."):
            result, summary = _run_manoeuvre(
                model,
                manoeuvre,
                kmh_to_ms(speed_kmh),
                g_to_ms2(lateral_acceleration_g),
                frequency,
                duration,
            )
    except RoadtrainError as exc:
        fail(exc)
    reasons = [
        *([] if result.completed else [result.message]),
        *result.violations,
        *summary.pop("violations", []),
    ]
    status = "ok" if not reasons else "outside the model's range: " + "; ".join(reasons)
    stem = f"{Path(combination).stem}_{manoeuvre.value}"
    try:
        files = [result.to_parquet(out / f"{stem}.parquet")]
        if csv:
            files.append(result.to_csv(out / f"{stem}.csv"))
        result.plot(out / f"{stem}.png")
        files.append(out / f"{stem}.png")
        if report is not None:
            files.append(_validity_report(vehicle, result, reasons, stem, report))
    except RoadtrainError as exc:
        fail(exc)
    summary = {
        "combination": vehicle.name,
        **summary,
        "completed": result.completed,
        "message": result.message,
        "status": status,
    }
    table = Table("unit", safe("max |a_y| [m/s²]"), safe("max |yaw rate| [deg/s]"))
    for i in range(vehicle.n_units):
        table.add_row(
            safe(vehicle.units[i].name),
            f"{_peak(result[f'ay_{i}']):.3f}",
            f"{np.degrees(_peak(result[f'yaw_rate_{i}'])):.3f}",
        )
    console.print(table)
    console.print(safe(json.dumps(summary, indent=1, allow_nan=False, default=str)))
    for path in files:
        console.print(f"wrote {safe(path)}")
    if status != "ok":
        fail(status, code=EXIT_NOT_OK)


def _validity_report(
    vehicle: object, result: object, reasons: list[str], stem: str, path: Path
) -> Path:
    """Write the model-validity report of one run (:mod:`roadtrain.viz.validity_report`)."""
    import dataclasses

    from roadtrain.viz.report import Report
    from roadtrain.viz.validity_report import validity_section

    message = getattr(result, "message", "")
    left = tuple(r for r in reasons if r != message or getattr(result, "completed", True))
    run = dataclasses.replace(result, violations=left)  # type: ignore[type-var]
    page = Report(f"Model validity: {stem}", [validity_section({stem: run}, combination=vehicle)])
    return page.write(path)


def _peak(values: object) -> float:
    """Largest finite absolute value (0 if none)."""
    import numpy as np

    array = np.abs(np.asarray(values, dtype=float))
    array = array[np.isfinite(array)]
    return float(array.max()) if array.size else 0.0


def _simulated_time(manoeuvre: ManoeuvreChoice, frequency: float, duration: float) -> float:
    """Simulated time of the run the options ask for [s]."""
    if manoeuvre is ManoeuvreChoice.lane_change:
        from roadtrain.pbs.lane_change import LaneChange

        spec = LaneChange(frequency=frequency)
        return spec.duration
    return duration


def estimate_output_mb(vehicle: object, seconds: float, *, csv: bool, dt: float = 0.01) -> float:
    """Channel data a run of ``seconds`` [s] of ``vehicle`` produces [MB] (8 bytes a value;
    CSV text about 2.5 times that).

    Channels per unit: pose 3, motion 6, box corners 8; per coupling 2; per axle 7
    (:mod:`roadtrain.models.channels`); plus time and the inputs.
    """
    units = vehicle.units  # type: ignore[attr-defined]
    n, n_axles = len(units), sum(len(u.axles) for u in units)
    channels = 1 + 17 * n + 2 * (n - 1) + 7 * n_axles + n_axles + 2
    samples = seconds / dt + 1
    return samples * channels * 8 * (3.5 if csv else 1.0) / 1e6


def _run_manoeuvre(model, manoeuvre, speed, lateral_acceleration, frequency, duration):  # type: ignore[no-untyped-def]
    """Dispatch to the lane change (pbs) or an open-loop manoeuvre (sim); returns the result and
    a summary of the settings used."""
    if manoeuvre is ManoeuvreChoice.lane_change:
        from roadtrain.models import linearise
        from roadtrain.pbs.lane_change import LANE_CHANGE_ID, LaneChange, run_lane_change

        spec = LaneChange(
            speed=speed, lateral_acceleration=lateral_acceleration, frequency=frequency
        )
        from roadtrain.sim.validity import path_error_violation, path_tolerance

        run = run_lane_change(model, linearise(model, speed), spec)
        tolerance = path_tolerance(spec.width)
        violation = path_error_violation(run.path_error, tolerance)
        return run.result, {
            "manoeuvre": LANE_CHANGE_ID,
            "lane_change_width_m": spec.width,
            "path_error_m": run.path_error,
            "path_tolerance_m": tolerance,
            "violations": [] if violation is None else [violation],
        }
    from roadtrain.sim.manoeuvres import ManoeuvreId, OpenLoopManoeuvre

    kinds = {
        ManoeuvreChoice.single_sine: ManoeuvreId.SINGLE_SINE_STEER,
        ManoeuvreChoice.step: ManoeuvreId.STEP_STEER,
        ManoeuvreChoice.pulse: ManoeuvreId.PULSE_STEER,
    }
    spec = OpenLoopManoeuvre(
        kind=kinds[manoeuvre],
        speed=speed,
        lateral_acceleration=lateral_acceleration,
        frequency=frequency,
        duration=duration,
    )
    return spec.simulation(model).run(), {
        "manoeuvre": spec.kind.value,
        "steer_amplitude_rad": spec.amplitude(model),
    }


def _register_pbs() -> None:
    # cli/pbs.py imports only typer and rich at module level; pbs itself loads in the command.
    from roadtrain.cli.pbs import pbs_command

    app.command("pbs")(pbs_command)


_register_pbs()


app.command("fit-driver")(fit_driver)


def _register_drive() -> None:
    # cli/drive.py imports only typer and rich at module level; tsp loads in the command.
    from roadtrain.cli.county_road import county_road_drive
    from roadtrain.cli.drive import EXTERNAL_SCENARIOS, drive_command

    EXTERNAL_SCENARIOS["county-road"] = county_road_drive
    app.command("drive")(drive_command)


_register_drive()


def _register_study() -> None:
    from roadtrain.cli.study import study_app

    app.add_typer(study_app, name="study")


_register_study()


def _register_campaign() -> None:
    from roadtrain.cli.campaign import campaign_command

    app.command("campaign")(campaign_command)


_register_campaign()


def _register_demo() -> None:
    from roadtrain.cli.demo import demo_command

    app.command("demo")(demo_command)


_register_demo()


def _register_optimise() -> None:
    from roadtrain.cli.optimise import optimise_app

    app.add_typer(optimise_app, name="optimise")


_register_optimise()


def main() -> None:
    """Entry point."""
    app()
