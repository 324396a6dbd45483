"""Validity range of the one-track model against the two-track model (thesis 4.5.1 and 6.2).

Runs both models side by side for the A-double (``a_double_6x4``, Magic Formula tyres on every
axle, 80 km/h) over a grid of peak lateral acceleration and steer frequency, in a single-sine
steer (one period: a single lane change) and a double lane change (one period out, one back),
plus braking in a steady turn, and reports the one-track model's relative error in

* ``ay``: peak lateral acceleration of the last unit,
* ``offtracking``: peak lateral offset of the last axle from the path of the steer axle,
* ``articulation``: peak articulation angle (worst coupling),

taking the two-track model as the reference. A cell where the two-track model lifts a whole
side of a roll-coupled group (rollover) is marked ``R``.

Reproduce (about 2 minutes; writes the table, the heat map and a JSON file)::

    roadtrain study model-validity --out docs

The figures quoted in docs/model_validity.md come from this command.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from roadtrain.files import write_json_atomic, write_text_atomic
from roadtrain.models import OneTrackModel
from roadtrain.models.two_track import TwoTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import Simulation, SimulationResult, SpeedHold
from roadtrain.sim.signals import SingleSine
from roadtrain.tyre import MagicFormulaTyre
from roadtrain.units import G
from roadtrain.vehicle import Combination

METRICS = ("ay", "offtracking", "articulation")
MANOEUVRES = ("single-sine", "lane-change")
SPEED = 80.0 / 3.6
ACCELERATIONS = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45)
FREQUENCIES = (0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.5)
BRAKE_DECELERATION = 0.3  # [g]


@dataclass(frozen=True, slots=True)
class _Steer:
    """Single-sine steer, optionally followed by the inverted period (double lane change)."""

    amplitude: float = field(metadata={"unit": "rad"})
    frequency: float = field(metadata={"unit": "Hz"})
    start: float = field(metadata={"unit": "s"})
    periods: int

    def value(self, t: np.ndarray) -> np.ndarray:
        first = SingleSine(amplitude=self.amplitude, frequency=self.frequency, start=self.start)
        out = first.value(t)
        if self.periods == 2:
            second = SingleSine(
                amplitude=-self.amplitude,
                frequency=self.frequency,
                start=self.start + 1.0 / self.frequency,
            )
            out = out + second.value(t)
        return np.asarray(out, dtype=float)


@dataclass
class ValidityResult:
    """Errors of the one-track model [-] by manoeuvre and metric, ``(n_ay, n_freq)`` each."""

    accelerations: tuple[float, ...]
    frequencies: tuple[float, ...]
    errors: dict[str, dict[str, np.ndarray]]
    rollover: dict[str, np.ndarray]
    achieved_ay: dict[str, np.ndarray]
    braking: list[dict[str, float]] = field(default_factory=list)
    kernel_seconds: dict[str, float] = field(default_factory=dict)

    @property
    def cost_ratio(self) -> float:
        """Kernel time of the two-track model over that of the one-track model."""
        return self.kernel_seconds["two_track"] / self.kernel_seconds["one_track"]

    def worst(self, manoeuvre: str) -> np.ndarray:
        """Largest error over the three metrics, per cell."""
        return np.max(np.stack([self.errors[manoeuvre][m] for m in METRICS]), axis=0)

    def table_markdown(self) -> str:
        """Worst error (%) per cell, one table per manoeuvre; ``R``: two-track rollover."""
        lines = []
        for manoeuvre in MANOEUVRES:
            worst = self.worst(manoeuvre)
            lines.append(f"**{manoeuvre}** (worst of {', '.join(METRICS)}, %)\n")
            lines.append(
                "| a_y [g] \\ f [Hz] | " + " | ".join(f"{f:g}" for f in self.frequencies) + " |"
            )
            lines.append("|---" * (len(self.frequencies) + 1) + "|")
            for a, ay in enumerate(self.accelerations):
                cells = []
                for f in range(len(self.frequencies)):
                    if self.rollover[manoeuvre][a, f]:
                        cells.append("R")
                    else:
                        value = 100 * worst[a, f]
                        mark = "**" if value > 10 else ("*" if value > 5 else "")
                        cells.append(f"{mark}{value:.1f}{mark}")
                lines.append(f"| {ay:g} | " + " | ".join(cells) + " |")
            lines.append("")
        lines.append(f"**braking in a turn** ({BRAKE_DECELERATION:g} g deceleration demand, %)\n")
        lines.append("| a_y [g] | " + " | ".join(METRICS) + " | two-track rollover |")
        lines.append("|---" * (len(METRICS) + 2) + "|")
        for row in self.braking:
            values = " | ".join(f"{100 * row[m]:.1f}" for m in METRICS)
            lines.append(f"| {row['target']:g} | {values} | {'yes' if row['rollover'] else 'no'} |")
        return "\n".join(lines)

    def to_json(self) -> dict[str, object]:
        return {
            "accelerations": list(self.accelerations),
            "frequencies": list(self.frequencies),
            "errors": {m: {k: v.tolist() for k, v in e.items()} for m, e in self.errors.items()},
            "rollover": {m: v.tolist() for m, v in self.rollover.items()},
            "achieved_ay": {m: v.tolist() for m, v in self.achieved_ay.items()},
            "braking": self.braking,
            "kernel_seconds": self.kernel_seconds,
            "cost_ratio": self.cost_ratio,
        }


def study_combination() -> Combination:
    """The A-double with the default Magic Formula tyre on every axle."""
    base = load_combination("a_double_6x4")
    tyre = MagicFormulaTyre()
    units = tuple(
        replace(u, axles=tuple(replace(a, tyre=tyre) for a in u.axles)) for u in base.units
    )
    return replace(base, units=units)


def _offtracking(ch: Mapping[str, np.ndarray], last: str) -> float:
    """Peak lateral offset of the last axle from the steer axle's path [m]."""
    x0, y0 = ch["axle_x_0_0"], ch["axle_y_0_0"]
    x1, y1 = ch[f"axle_x_{last}"], ch[f"axle_y_{last}"]
    ok = np.isfinite(x1) & (x1 >= x0[0])
    return float(np.max(np.abs(y1[ok] - np.interp(x1[ok], x0, y0))))


def _peaks(ch: Mapping[str, np.ndarray], n_units: int, last_axle: str) -> dict[str, float]:
    last = n_units - 1
    articulation = max(np.nanmax(np.abs(ch[f"articulation_{i}"])) for i in range(n_units - 1))
    return {
        "ay": float(np.nanmax(np.abs(ch[f"ay_{last}"]))),
        "offtracking": _offtracking(ch, last_axle),
        "articulation": float(articulation),
        "ay_0": float(np.nanmax(np.abs(ch["ay_0"]))),
    }


def _relative(one: dict[str, float], two: dict[str, float]) -> dict[str, float]:
    return {m: abs(one[m] - two[m]) / abs(two[m]) for m in METRICS}


class _Runner:
    def __init__(self, combination: Combination) -> None:
        self.models = {
            "one_track": OneTrackModel(combination),
            "two_track": TwoTrackModel(combination),
        }
        self.seconds = {"one_track": 0.0, "two_track": 0.0}
        unit = combination.units[-1]
        self.n_units = len(combination.units)
        self.last_axle = f"{self.n_units - 1}_{len(unit.axles) - 1}"

    def run(
        self, name: str, inputs: dict[str, object], duration: float, *, hold: bool = True
    ) -> SimulationResult:
        """One run; ``hold``: speed hold at 80 km/h, else coast from 80 km/h (braking)."""
        sim = Simulation(
            self.models[name],
            inputs,  # type: ignore[arg-type]
            duration=duration,
            speed_hold=SpeedHold(target_speed=SPEED) if hold else None,
            initial_speed=SPEED,
        )
        start = time.perf_counter()
        out = sim.kernel.integrate(
            sim.initial_state,
            sim.dt,
            sim.n_steps,
            ctrl_params=sim.controller.params(),
            ctrl_state=sim.controller.initial_state().copy(),
            **sim._kernel_args(),
        )
        self.seconds[name] += time.perf_counter() - start
        return sim.result_from(out)


def run_study(
    accelerations: tuple[float, ...] = ACCELERATIONS,
    frequencies: tuple[float, ...] = FREQUENCIES,
    *,
    braking: bool = True,
) -> ValidityResult:
    """Run the grid (peak last-unit lateral acceleration [g] x steer frequency [Hz]).

    The steer amplitude of each cell is the target acceleration divided by the one-track
    model's small-amplitude gain (last-unit peak lateral acceleration per steer amplitude) at
    that frequency, so ``accelerations`` are nominal (linear) peak accelerations of the last
    unit (the TSP constraint of thesis 4.5.2); the achieved one-track values are returned too.
    """
    runner = _Runner(study_combination())
    for name in runner.models:  # compile and warm up before timing
        runner.run(name, {"steer": _Steer(1e-3, 0.5, 0.5, 1)}, 1.0)
    runner.seconds = {name: 0.0 for name in runner.models}
    shape = (len(accelerations), len(frequencies))
    errors = {m: {k: np.zeros(shape) for k in METRICS} for m in MANOEUVRES}
    rollover = {m: np.zeros(shape, dtype=bool) for m in MANOEUVRES}
    achieved = {m: np.zeros(shape) for m in MANOEUVRES}
    for f, frequency in enumerate(frequencies):
        probe = 1e-3
        for p, manoeuvre in enumerate(MANOEUVRES):
            periods = p + 1
            duration = round(0.5 + periods / frequency + 5.0, 1)
            steer = _Steer(probe, frequency, 0.5, periods)
            gain = (
                _peaks(
                    runner.run("one_track", {"steer": steer}, duration).channels,
                    runner.n_units,
                    runner.last_axle,
                )["ay"]
                / probe
            )
            for a, target in enumerate(accelerations):
                steer = _Steer(target * G / gain, frequency, 0.5, periods)
                one = runner.run("one_track", {"steer": steer}, duration)
                two = runner.run("two_track", {"steer": steer}, duration)
                whole_side = (not two.completed) or _side_lifted(two.channels, runner)
                rollover[manoeuvre][a, f] = whole_side
                po = _peaks(one.channels, runner.n_units, runner.last_axle)
                if two.completed:
                    pt = _peaks(two.channels, runner.n_units, runner.last_axle)
                    for m, value in _relative(po, pt).items():
                        errors[manoeuvre][m][a, f] = value
                else:
                    for m in METRICS:
                        errors[manoeuvre][m][a, f] = np.nan
                achieved[manoeuvre][a, f] = po["ay"] / G
    rows = _braking(runner, accelerations) if braking else []
    return ValidityResult(
        accelerations=tuple(accelerations),
        frequencies=tuple(frequencies),
        errors=errors,
        rollover=rollover,
        achieved_ay=achieved,
        braking=rows,
        kernel_seconds=dict(runner.seconds),
    )


def _side_lifted(ch: Mapping[str, np.ndarray], runner: _Runner) -> bool:
    """All non-steered wheels of one side of some roll-coupled group lifted at some instant."""
    model = runner.models["two_track"]
    assert isinstance(model, TwoTrackModel)
    combination = model.combination
    for members in model.groups:
        for side in ("left", "right"):
            names = [
                f"lifted_{side}_{i}_{k}"
                for i in members
                for k, axle in enumerate(combination.units[i].axles)
                if not axle.steered
            ]
            together = np.min(np.stack([ch[n] for n in names]), axis=0)
            if np.nanmax(together) > 0.5:
                return True
    return False


def _braking(runner: _Runner, accelerations: tuple[float, ...]) -> list[dict[str, float]]:
    """Steady turn at each last-unit acceleration (steer from the one-track steady gain), then a
    brake demand of 0.3 g on every axle in proportion to its static load from t = 8 s for 4 s
    (no speed hold: the combination coasts from 80 km/h and then brakes)."""
    model = runner.models["one_track"]
    loads = model.packed.axle_real[:, 1]
    probe = 2e-3
    ramp = _RampHold(probe, 1.0, 3.0)
    gain = runner.run("one_track", {"steer": ramp}, 8.0, hold=False).channels["ay_3"][-1] / probe
    rows = []
    for target in accelerations:
        steer = _RampHold(target * G / gain, 1.0, 3.0)
        brake = {
            f"fx_{name}": _Window(-BRAKE_DECELERATION * w, 8.0, 12.0)
            for name, w in zip(model.packed.axle_names, loads, strict=True)
        }
        inputs = {"steer": steer, **brake}
        one = runner.run("one_track", inputs, 12.0, hold=False)
        two = runner.run("two_track", inputs, 12.0, hold=False)
        row: dict[str, float] = {"target": target, "rollover": float(not two.completed)}
        if two.completed:
            row["rollover"] = float(_side_lifted(two.channels, runner))
            po = _peaks(one.channels, runner.n_units, runner.last_axle)
            pt = _peaks(two.channels, runner.n_units, runner.last_axle)
            row.update(_relative(po, pt))
        else:
            row.update({m: float("nan") for m in METRICS})
        rows.append(row)
    return rows


@dataclass(frozen=True, slots=True)
class _RampHold:
    level: float = field(metadata={"unit": "rad"})
    start: float = field(metadata={"unit": "s"})
    duration: float = field(metadata={"unit": "s"})

    def value(self, t: np.ndarray) -> np.ndarray:
        return self.level * np.clip((np.asarray(t, dtype=float) - self.start) / self.duration, 0, 1)


@dataclass(frozen=True, slots=True)
class _Window:
    level: float = field(metadata={"unit": "N"})
    start: float = field(metadata={"unit": "s"})
    end: float = field(metadata={"unit": "s"})

    def value(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.where((t >= self.start) & (t < self.end), self.level, 0.0)


def write_study(result: ValidityResult, out: Path) -> dict[str, Path]:
    """Write the study's JSON and Markdown table under ``out/figures`` and ``out``."""
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    paths = {"json": figures / "model_validity.json", "table": out / "model_validity_table.md"}
    write_json_atomic(paths["json"], result.to_json())
    write_text_atomic(paths["table"], result.table_markdown() + "\n")
    return paths
