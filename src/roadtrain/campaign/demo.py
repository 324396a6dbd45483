"""The stages of ``roadtrain demo``: what an LVC does, computed with no user files.

Each stage is a function of the demo settings returning a result object that a report section
renders (:mod:`roadtrain.viz.demo`):

1. ``drive``: the A-double driving through motorway traffic with its predicted candidates and the
   chosen one: the traffic situation prediction loop (``roadtrain.tsp``, scenario
   ``overtake-v1``) when present, else :func:`roadtrain.campaign.drive.highway_drive` (the
   driver-model drive with kinematic candidates);
2. ``pbs``: its performance-based standards assessment (:func:`roadtrain.pbs.assess`, NTC scheme;
   quick mode: four high-speed standards);
3. ``cornering``: a minimum-jerk cornering optimisation of the thesis fig. 5.2 curve
   (``roadtrain.ocp``, R = 150 m, 60 km/h), recorded as not available when that package is
   absent.
"""

from __future__ import annotations

import importlib.util
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "CorneringResult",
    "DemoSettings",
    "StageResult",
    "STAGES",
    "prepare_drive",
    "run_stage",
]

QUICK_STANDARDS = (
    "rearward-amplification",
    "high-speed-transient-offtracking",
    "yaw-damping",
    "high-speed-steady-offtracking",
)


@dataclass(frozen=True, slots=True, kw_only=True)
class DemoSettings:
    """What the demo runs.

    Parameters
    ----------
    combination
        Shipped combination name.
    quick
        Short drive, few standards (tests).
    seed
        Seed of the road and the traffic.
    """

    combination: str = "a_double_6x4"
    quick: bool = False
    seed: int = 1


@dataclass(frozen=True, slots=True)
class StageResult:
    """A stage's result, its wall time, a note (why a stage was skipped) and the CPU time of
    its process while it ran (a fresh install's figure on a shared machine: mostly compilation)."""

    name: str
    value: Any
    seconds: float = field(metadata={"unit": "s"})
    note: str = ""
    cpu_seconds: float = field(default=0.0, metadata={"unit": "s"})


#: The TSP scenario the demo drives, and its driven time [s] (full, quick).
TSP_SCENARIO = "overtake-v1"
TSP_DURATION = (30.0, 8.0)


def _drive(settings: DemoSettings) -> tuple[Any, str]:
    from roadtrain.campaign.drive import highway_drive, tsp_record

    if importlib.util.find_spec("roadtrain.tsp") is not None:
        from roadtrain.tsp.scenarios import run, scenario

        scn = scenario(TSP_SCENARIO)
        duration = min(scn.duration, TSP_DURATION[1] if settings.quick else TSP_DURATION[0])
        result = run(scn, combination=settings.combination, duration=duration)
        name = f"{scn.id}: {settings.combination} with the traffic situation prediction"
        return tsp_record(result, scn.samples(), name), ""
    if settings.quick:
        record = highway_drive(
            combination=settings.combination, duration=14.0, n_traffic=12, seed=settings.seed
        )
    else:
        record = highway_drive(
            combination=settings.combination, duration=40.0, n_traffic=30, seed=settings.seed
        )
    return record, ""


def prepare_drive(settings: DemoSettings) -> float:
    """Compile the drive's plant kernel ahead of the drive, in another process; returns the
    CPU time it took [s].

    The drive compiles its kernels in the order it first calls them, and the plant's (the
    one-track model closed around the zero-order hold of the actuation requests,
    :class:`roadtrain.tsp.actuation.Actuation`) comes last, after every prediction kernel. The
    demo's second process runs this first, so the drive loads the kernel from numba's disk
    cache (shared between processes) instead of compiling it on the critical path. One step
    of 0.1 s of the same model and controller compiles the same kernel; nothing is kept.
    """
    start = time.process_time()
    if importlib.util.find_spec("roadtrain.tsp") is None:
        return 0.0
    from roadtrain.models import OneTrackModel
    from roadtrain.parameter_sets import load_combination
    from roadtrain.sim.stepper import Stepper
    from roadtrain.tsp.actuation import Actuation

    model = OneTrackModel(load_combination(settings.combination))
    n_axles = sum(len(unit.axles) for unit in model.combination.units)
    plant = Stepper(
        model, Actuation(model.n_inputs, n_axles), initial_state=model.initial_state(20.0), dt=0.1
    )
    plant.advance(1)
    return time.process_time() - start


def _pbs(settings: DemoSettings) -> tuple[Any, str]:
    from roadtrain import pbs
    from roadtrain.parameter_sets import load_combination

    combination = load_combination(settings.combination)
    ids = [s.info.standard for s in pbs.STANDARDS]
    chosen = [s for s in QUICK_STANDARDS if s in ids] if settings.quick else None
    return pbs.assess(combination, "ntc", standards=chosen), ""


@dataclass(frozen=True, slots=True)
class CorneringResult:
    """The minimum-jerk cornering of the thesis fig. 5.2 curve (``roadtrain.ocp``)."""

    combination: str
    radius: float = field(metadata={"unit": "m"})
    entry_speed: float = field(metadata={"unit": "m/s"})
    status: str
    iterations: int
    solve_time: float = field(metadata={"unit": "s"})
    final_time: float = field(metadata={"unit": "s"})
    jerk_integral: float = field(metadata={"unit": "m^2/s^5"})
    roundness: float = field(metadata={"unit": "-"})
    station: Any = None
    speed: Any = None
    ax: Any = None
    ay: Any = None

    def summary(self) -> dict[str, Any]:
        """Headline numbers, JSON-able."""
        return {
            "status": self.status,
            "iterations": self.iterations,
            "solve_time_s": round(self.solve_time, 3),
            "final_time_s": round(self.final_time, 3),
            "jerk_integral": self.jerk_integral,
            "gg_roundness": round(self.roundness, 3),
        }


def _cornering(settings: DemoSettings) -> tuple[Any, str]:
    if importlib.util.find_spec("roadtrain.ocp") is None:
        return None, "roadtrain.ocp (optimal control) is not part of this build"
    from roadtrain.models import OneTrackModel
    from roadtrain.ocp import CorneringOptions, CorneringProblem, Objective, thesis_curve
    from roadtrain.ocp.gg import GgDiagram
    from roadtrain.parameter_sets import load_combination

    speed, radius = 60.0 / 3.6, 150.0
    model = OneTrackModel(load_combination(settings.combination))
    options = CorneringOptions(
        entry_speed=speed, min_mean_speed=speed, intervals=20 if settings.quick else 40
    )
    # (one solve: the SX stages, no compilation inside the main job's time budget)
    solution = CorneringProblem(model, thesis_curve(radius=radius), options, compiled=False).solve(
        Objective("min-jerk")
    )
    acc = solution.outputs["front_axle_acc"]
    gg = GgDiagram(label="min-jerk", ax=acc[0], ay=acc[1])
    return (
        CorneringResult(
            combination=settings.combination,
            radius=radius,
            entry_speed=speed,
            status=str(solution.stats.status),
            iterations=int(solution.stats.iterations),
            solve_time=float(solution.stats.solve_time),
            final_time=float(solution.final_time),
            jerk_integral=float(solution.jerk_integral()),
            roundness=float(gg.roundness),
            station=solution.station,
            speed=solution.speed,
            ax=acc[0],
            ay=acc[1],
        ),
        "",
    )


STAGES: dict[str, Callable[[DemoSettings], tuple[Any, str]]] = {
    "drive": _drive,
    "pbs": _pbs,
    "cornering": _cornering,
}


def run_stage(name: str, settings: DemoSettings) -> StageResult:
    """Run stage ``name`` and time it."""
    start, cpu = time.perf_counter(), time.process_time()
    value, note = STAGES[name](settings)
    return StageResult(
        name=name,
        value=value,
        seconds=time.perf_counter() - start,
        note=note,
        cpu_seconds=time.process_time() - cpu,
    )
