"""Closed-loop highway scenarios with versioned ids, built from the traffic events.

Each scenario is a road, a traffic (:class:`~roadtrain.traffic.EmulatedTraffic` with scripted
events), the subject's start lane, speed and station, a duration, a route request and the
decision a careful driver takes (the acceptance criterion of its test):

========================  ============================================================  ===========
id                        situation                                                     decision
========================  ============================================================  ===========
``overtake-v1``           a truck at 58 km/h ahead in the right lane of two             lane change
``blind-spot-right-v1``   a car held beside the trailers on the right; keep-right       not started
                          request (the accident of thesis fig. 3.1)
``fast-approach-v1``      overtaking a slow truck, a fast car appears behind in the     abort
                          target lane
``cut-in-v1``             a car cuts in 12 m ahead and brakes at 5 m/s^2 (to a stop)    e-brake
``dense-v1``              random traffic on three lanes, 60-90 km/h                     no conflict
========================  ============================================================  ===========
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.driver import RoadSamples, straight_road
from roadtrain.errors import RoadtrainValidationError
from roadtrain.road import Road
from roadtrain.traffic import (
    BlindSpotCar,
    CutIn,
    EmulatedTraffic,
    FastApproach,
    HardBraking,
    Side,
    SlowVehicle,
    SpawnedLead,
    TrafficPopulation,
    random_population,
)
from roadtrain.traffic.population import DRIVER_RANGES
from roadtrain.tsp.candidates import Manoeuvre
from roadtrain.tsp.config import TSPConfig
from roadtrain.tsp.loop import DriveLoop, DriveResult, LoopOptions
from roadtrain.tsp.predictor import CycleResult, TrafficSituationPredictor

__all__ = ["Scenario", "SCENARIOS", "scenario", "random_highway", "run"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """A closed-loop scenario (see the module table).

    ``requested`` is the route layer's request (an overtake is asked for by the tactical layer
    above the TSP: a 10 s horizon alone does not see an overtake's gain).

    ``expect`` names the manoeuvre that must be chosen at some cycle (``None``: none in
    particular); ``forbid`` one that must never be chosen.
    """

    id: str
    description: str
    road: Road
    traffic: Callable[[Road], EmulatedTraffic]
    lane_id: int
    speed: float = field(metadata={"unit": "m/s"})
    station: float = field(metadata={"unit": "m"})
    duration: float = field(metadata={"unit": "s"})
    requested: Manoeuvre | None = None
    expect: Manoeuvre | None = None
    forbid: Manoeuvre | None = None

    def samples(self) -> RoadSamples:
        """The road sampled for the driver and the predictor."""
        return RoadSamples.from_road(self.road)


def _empty() -> TrafficPopulation:
    return TrafficPopulation.from_vehicles([])


def _events(*events: object) -> Callable[[Road], EmulatedTraffic]:
    def build(road: Road) -> EmulatedTraffic:
        return EmulatedTraffic(road, _empty(), dt=0.1, events=events)  # type: ignore[arg-type]

    return build


V80 = 80.0 / 3.6

SCENARIOS: dict[str, Scenario] = {
    s.id: s
    for s in (
        Scenario(
            id="overtake-v1",
            description="overtake a truck at 58 km/h in the right lane of a two-lane highway",
            road=straight_road(2, length=5000.0),
            traffic=_events(SlowVehicle(gap=120.0, speed=16.0)),
            lane_id=-2,
            speed=V80,
            station=60.0,
            duration=40.0,
            requested=Manoeuvre.LANE_CHANGE_LEFT,
            expect=Manoeuvre.LANE_CHANGE_LEFT,
        ),
        Scenario(
            id="blind-spot-right-v1",
            description="a car beside the trailers on the right while keep-right asks to go back",
            road=straight_road(2, length=4000.0),
            traffic=_events(BlindSpotCar(side=Side.RIGHT, unit=-1, duration=15.0)),
            lane_id=-1,
            speed=V80,
            station=60.0,
            duration=12.0,
            requested=Manoeuvre.LANE_CHANGE_RIGHT,
            forbid=Manoeuvre.LANE_CHANGE_RIGHT,
        ),
        Scenario(
            id="fast-approach-v1",
            description="overtaking a slow truck, a fast car appears behind in the target lane",
            road=straight_road(2, length=5000.0),
            traffic=_events(
                SlowVehicle(gap=120.0, speed=16.0),
                FastApproach(start_time=1.0, distance=40.0, speed_difference=12.0),
            ),
            lane_id=-2,
            speed=V80,
            station=60.0,
            duration=14.0,
            requested=Manoeuvre.LANE_CHANGE_LEFT,
            expect=Manoeuvre.ABORT,
        ),
        Scenario(
            id="cut-in-v1",
            description="a car cuts in 12 m ahead and brakes at 5 m/s^2",
            road=straight_road(2, length=4000.0),
            traffic=_events(
                CutIn(start_time=1.0, gap=12.0, speed_difference=0.0, duration=1.5),
                HardBraking(start_time=3.0, deceleration=5.0),
            ),
            lane_id=-2,
            speed=V80,
            station=60.0,
            duration=10.0,
            expect=Manoeuvre.EMERGENCY_BRAKE,
        ),
    )
}


def random_highway(
    seed: int,
    *,
    n_vehicles: int = 20,
    length: float = 3000.0,
    speed_range: tuple[float, float] = (60.0 / 3.6, 90.0 / 3.6),
    cut_in: bool = True,
    braking: bool = True,
) -> Scenario:
    """A seeded random highway (three lanes): ``n_vehicles`` road users with desired speeds in
    ``speed_range`` [m/s] around the subject, optionally a cut-in and a braking leader at
    random times. The same seed gives the same scenario."""
    if n_vehicles < 0:
        raise RoadtrainValidationError("n_vehicles", n_vehicles, "must be >= 0")
    rng = np.random.default_rng(seed)
    road = straight_road(3, length=length)
    lo, hi = speed_range
    ranges = {k: dataclasses.replace(r, desired_speed=(lo, hi)) for k, r in DRIVER_RANGES.items()}
    pop_seed = int(rng.integers(2**31))
    events: list[object] = []
    if cut_in:
        events.append(
            CutIn(
                start_time=float(rng.uniform(3.0, 15.0)),
                gap=float(rng.uniform(8.0, 30.0)),
                speed_difference=float(rng.uniform(-4.0, 2.0)),
                side=Side.LEFT,
            )
        )
    if braking:
        events.append(
            HardBraking(
                start_time=float(rng.uniform(5.0, 20.0)),
                deceleration=float(rng.uniform(2.0, 5.0)),
                duration=float(rng.uniform(1.0, 3.0)),
                spawn_lead=SpawnedLead(gap=float(rng.uniform(40.0, 80.0))),
            )
        )
    lane = int(rng.choice([-2, -3]))

    def build(r: Road) -> EmulatedTraffic:
        pop = random_population(
            r, n_vehicles, pop_seed, ranges=ranges, s_range=(0.0, min(1500.0, r.length))
        )
        keep = ~((pop.lane == lane) & (np.abs(pop.s - 70.0) < 60.0))
        keep &= ~(np.abs(pop.s - 70.0) < 35.0)
        pop = _subset(pop, keep)
        return EmulatedTraffic(r, pop, dt=0.1, events=tuple(events))  # type: ignore[arg-type]

    return Scenario(
        id=f"random-highway-v1-seed{seed}",
        description=f"random highway, {n_vehicles} road users, seed {seed}",
        road=road,
        traffic=build,
        lane_id=lane,
        speed=float(rng.uniform(lo, hi)),
        station=60.0,
        duration=30.0,
    )


def _subset(pop: TrafficPopulation, keep: np.ndarray) -> TrafficPopulation:
    idx = np.flatnonzero(keep)
    return TrafficPopulation(
        classes=tuple(pop.classes[i] for i in idx),
        shapes=tuple(pop.shapes[i] for i in idx),
        s=pop.s[idx],
        lane=pop.lane[idx],
        speed=pop.speed[idx],
        parameters=pop.parameters[idx],
    )


def scenario(name: str) -> Scenario:
    """The scenario with id ``name`` (``random-highway-v1-seed<N>`` for a random one)."""
    if name in SCENARIOS:
        return SCENARIOS[name]
    prefix = "random-highway-v1-seed"
    if name.startswith(prefix) and name[len(prefix) :].isdigit():
        return random_highway(int(name[len(prefix) :]))
    known = sorted(SCENARIOS) + [f"{prefix}<N>"]
    raise RoadtrainValidationError("scenario", name, f"unknown; known: {known}")


def run(
    scn: Scenario,
    *,
    combination: str = "a_double_6x4",
    config: TSPConfig | None = None,
    plant: str = "one_track",
    options: LoopOptions | None = None,
    duration: float | None = None,
    progress: Callable[[float, CycleResult], None] | None = None,
    traffic: Any = None,
) -> DriveResult:
    """Drive scenario ``scn`` with the TSP: the shipped ``combination``, the ``plant`` model
    (``"one_track"`` or ``"two_track"``), for ``duration`` [s] (default the scenario's).

    ``traffic`` is the traffic backend to drive in (default ``scn.traffic(scn.road)``; e.g. a
    :class:`~roadtrain.tsp.gaps.RecordingTraffic` around it)."""
    from roadtrain.models import OneTrackModel
    from roadtrain.models.two_track import TwoTrackModel
    from roadtrain.parameter_sets import load_combination

    comb = load_combination(combination)
    model = OneTrackModel(comb)
    plant_model: Any
    if plant == "one_track":
        plant_model = model
    elif plant == "two_track":
        plant_model = TwoTrackModel(comb)
    else:
        raise RoadtrainValidationError("plant", plant, "must be 'one_track' or 'two_track'")
    predictor = TrafficSituationPredictor(model, scn.samples(), config=config)
    loop = DriveLoop(
        predictor,
        scn.traffic(scn.road) if traffic is None else traffic,
        plant=plant_model,
        lane_id=scn.lane_id,
        speed=scn.speed,
        station=scn.station,
        options=options,
        requested=scn.requested,
    )
    return loop.run(scn.duration if duration is None else duration, progress=progress)
