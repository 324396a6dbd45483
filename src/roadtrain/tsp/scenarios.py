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
``dense-v1``              10 minutes of dense traffic on three lanes (30 road users     no conflict
                          per km), desired speeds 60-90 km/h
``overtake-sumo-v1``      ``overtake-v1`` with the traffic driven by SUMO               lane change
``cut-in-sumo-v1``        ``cut-in-v1`` with the traffic driven by SUMO (TraCI          e-brake
                          commands: lane change over 1.5 s, then 5 m/s^2 to a stop)
``random-highway-v1-``    seeded random highway (:func:`random_highway`): traffic       no conflict
``seed<N>``               ahead, a cut-in from the left, a braking leader
``random-highway-v2-``    seeded random highway (:func:`random_highway_v2`): traffic    no conflict
``seed<N>``               ahead, behind and beside, a cut-in from either side, a
                          braking leader, a fast approach from behind
========================  ============================================================  ===========

The SUMO scenarios need the ``sumo`` extra (libsumo); their backend is closed after the run.
In ``dense-v1`` (a 26 km road, the A-double starting 6 km in, road users ahead of and behind
it, so that the stream stays around it for the 10 minutes) the TSP sees the road users within
its sensor range (:class:`SensorRange`, 300 m behind to 400 m ahead of the subject's box
centres); collisions are judged against all of them.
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
    IDMParameters,
    Side,
    SlowVehicle,
    SpawnedLead,
    TrafficPopulation,
    VehicleClass,
    nominal_shape,
    random_population,
)
from roadtrain.traffic.objects import TrafficSnapshot
from roadtrain.traffic.population import DRIVER_RANGES
from roadtrain.traffic.subject import SubjectVehicle
from roadtrain.tsp.candidates import Manoeuvre
from roadtrain.tsp.config import TSPConfig
from roadtrain.tsp.loop import DriveLoop, DriveResult, LoopOptions
from roadtrain.tsp.predictor import CycleResult, TrafficSituationPredictor

__all__ = [
    "GENERATORS",
    "Scenario",
    "SCENARIOS",
    "SensorRange",
    "scenario",
    "random_highway",
    "random_highway_v2",
    "random_scenario",
    "run",
]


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
    traffic: Callable[[Road], Any]
    lane_id: int
    speed: float = field(metadata={"unit": "m/s"})
    station: float = field(metadata={"unit": "m"})
    duration: float = field(metadata={"unit": "s"})
    requested: Manoeuvre | None = None
    expect: Manoeuvre | None = None
    forbid: Manoeuvre | None = None
    backend: str = "emulation"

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
#: Distance from the subject's start station (the tractor's CoG) to its front [m], about (the
#: shipped A-double); the SUMO scenarios place their road users from it.
_FRONT = 3.0


class SensorRange:
    """A traffic backend seen through a sensor range: :meth:`snapshot` keeps the road users from
    ``behind`` [m] behind the subject's rearmost to ``ahead`` [m] ahead of its most forward box
    centre (along the road); everything else (stepping, ground-truth objects) is the inner
    backend's."""

    def __init__(self, inner: Any, *, behind: float = 300.0, ahead: float = 400.0) -> None:
        self._inner = inner
        self.behind = float(behind)
        self.ahead = float(ahead)
        self._span: tuple[float, float] | None = None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)

    def step(self, subject: SubjectVehicle | None = None) -> None:
        """Step the inner backend; remember where the subject is."""
        if subject is not None:
            xs = np.array([b.x for b in subject.boxes])
            ys = np.array([b.y for b in subject.boxes])
            st, _ = self._inner.road.to_frenet(xs, ys)
            self._span = (float(np.min(st)) - self.behind, float(np.max(st)) + self.ahead)
        self._inner.step(subject)

    def snapshot(self) -> TrafficSnapshot:
        """The road users within range."""
        snap: TrafficSnapshot = self._inner.snapshot()
        if self._span is None:
            return snap
        lo, hi = self._span
        keep = (snap.s >= lo) & (snap.s - snap.lengths <= hi)
        if np.all(keep):
            return snap
        idx = np.flatnonzero(keep)
        return dataclasses.replace(
            snap,
            ids=snap.ids[idx],
            classes=tuple(snap.classes[i] for i in idx),
            shapes=tuple(snap.shapes[i] for i in idx),
            s=snap.s[idx],
            d=snap.d[idx],
            lane=snap.lane[idx],
            target_lane=snap.target_lane[idx],
            speed=snap.speed[idx],
            acceleration=snap.acceleration[idx],
            lateral_speed=snap.lateral_speed[idx],
            parameters=snap.parameters[idx],
        )


def _sumo(
    vehicles: list[tuple[VehicleClass, float, int, float, float]],
    commands: tuple[Any, ...] = (),
) -> Callable[[Road], Any]:
    """A SUMO traffic of ``(class, gap ahead of the subject's front to the user's rear [m],
    lane id, speed [m/s], desired speed [m/s])`` road users and TraCI commands."""

    def build(road: Road) -> Any:
        from roadtrain.traffic.sumo import SumoTraffic

        rows, idms = [], []
        for cls, gap, lane, speed, desired in vehicles:
            shape = nominal_shape(cls)
            rows.append((cls, shape, 60.0 + _FRONT + gap + shape.length, lane, speed))
            idms.append(IDMParameters(desired_speed=desired))
        pop = TrafficPopulation.from_vehicles(rows, idm=idms)
        return SumoTraffic(road, pop, dt=0.1, commands=commands, lane_change_duration=1.5)

    return build


def _sumo_cut_in() -> tuple[Any, ...]:
    from roadtrain.traffic.sumo import SumoLaneChange, SumoSpeed

    return (
        SumoSpeed(time=0.0, vehicle=0, speed=V80),
        SumoLaneChange(time=1.0, vehicle=0, lane_id=-2),
        SumoSpeed(time=3.0, vehicle=0, speed=0.0, duration=V80 / 5.0),
    )


def _dense(road: Road) -> SensorRange:
    lo, hi = 60.0 / 3.6, 90.0 / 3.6
    ranges = {k: dataclasses.replace(r, desired_speed=(lo, hi)) for k, r in DRIVER_RANGES.items()}
    n = int(round(30.0 * road.length / 1000.0))
    pop = random_population(road, n, 2026, ranges=ranges, s_range=(0.0, road.length - 200.0))
    # room for the subject (tractor's CoG at _DENSE_START): traffic ahead and behind it, so that
    # the stream stays around it for the whole drive
    keep = ~(np.abs(pop.s - _DENSE_START - 10.0) < 45.0)
    keep &= ~((pop.lane == -3) & (np.abs(pop.s - _DENSE_START - 10.0) < 90.0))
    return SensorRange(EmulatedTraffic(road, _subset(pop, keep), dt=0.1))


_DENSE_START = 6000.0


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
        Scenario(
            id="dense-v1",
            description="10 minutes of dense traffic (30 road users per km) at 60-90 km/h",
            road=straight_road(3, length=26000.0),
            traffic=lambda road: _dense(road),
            lane_id=-3,
            speed=70.0 / 3.6,
            station=_DENSE_START,
            duration=600.0,
        ),
        Scenario(
            id="overtake-sumo-v1",
            description="overtake-v1 with SUMO driving the truck at 58 km/h",
            road=straight_road(2, length=5000.0),
            traffic=_sumo([(VehicleClass.TRUCK, 120.0, -2, 16.0, 16.0)]),
            lane_id=-2,
            speed=V80,
            station=60.0,
            duration=40.0,
            requested=Manoeuvre.LANE_CHANGE_LEFT,
            expect=Manoeuvre.LANE_CHANGE_LEFT,
            backend="sumo",
        ),
        Scenario(
            id="cut-in-sumo-v1",
            description="cut-in-v1 with SUMO: a car cuts in 14 m ahead and brakes at 5 m/s^2",
            road=straight_road(2, length=4000.0),
            traffic=lambda road: _sumo([(VehicleClass.CAR, 14.0, -1, V80, 33.3)], _sumo_cut_in())(
                road
            ),
            lane_id=-2,
            speed=V80,
            station=60.0,
            duration=10.0,
            expect=Manoeuvre.EMERGENCY_BRAKE,
            backend="sumo",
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


#: Station of the subject's tractor CoG in ``random-highway-v2`` [m], and the A-double's reach
#: behind it (rear bumper, about; the shipped A-double is 32 m long) [m].
_V2_START = 600.0
_REAR = 30.0
_V2_LANES = (-1, -2, -3)


def random_highway_v2(
    seed: int,
    *,
    n_vehicles: int = 20,
    length: float = 3000.0,
    speed_range: tuple[float, float] = (60.0 / 3.6, 90.0 / 3.6),
    cut_in: bool = True,
    braking: bool = True,
    approach: bool = True,
    beside: bool = True,
) -> Scenario:
    """A seeded random highway, version 2 (three lanes, 3 km): the subject starts 600 m in, in
    any lane, with road users ahead of, **behind and beside** it, so that lag gaps are
    exercised.

    * ``n_vehicles`` road users (:func:`~roadtrain.traffic.random_population`, desired speeds in
      ``speed_range`` [m/s]) over the first 1800 m, none in the subject's lane from 40 m behind
      its rear to 60 m ahead of its front;
    * ``beside``: with probability 1/2 a car or truck beside the trailers in a lane next to the
      subject, slightly slower or faster (-3 to +1 m/s);
    * ``cut_in``: a cut-in at 3-15 s, 8-30 m ahead, from a random side, from the other side when
      the subject has no lane on that side then (:class:`~roadtrain.traffic.CutIn`
      ``other_side_if_missing``: v1 cut in from the left only and failed in the generator when
      the subject had moved to the leftmost lane);
    * ``braking``: a spawned leader that brakes at 2-5 m/s^2 for 1-3 s at 5-20 s;
    * ``approach``: a road user approaching from 20-80 m behind in a lane next to the subject,
      2-10 m/s faster, at 0-8 s (same side rule).

    No event is ever placed in a lane that does not exist; the same seed gives the same
    scenario.
    """
    if n_vehicles < 0:
        raise RoadtrainValidationError("n_vehicles", n_vehicles, "must be >= 0")
    rng = np.random.default_rng(seed)
    road = straight_road(3, length=length)
    lo, hi = speed_range
    ranges = {k: dataclasses.replace(r, desired_speed=(lo, hi)) for k, r in DRIVER_RANGES.items()}
    pop_seed = int(rng.integers(2**31))
    lane = int(rng.choice(_V2_LANES))
    speed = float(rng.uniform(lo, hi))
    sides = (Side.LEFT, Side.RIGHT)
    events: list[object] = []
    if cut_in:
        events.append(
            CutIn(
                start_time=float(rng.uniform(3.0, 15.0)),
                gap=float(rng.uniform(8.0, 30.0)),
                speed_difference=float(rng.uniform(-4.0, 2.0)),
                side=sides[int(rng.integers(2))],
                other_side_if_missing=True,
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
    if approach:
        events.append(
            FastApproach(
                start_time=float(rng.uniform(0.0, 8.0)),
                distance=float(rng.uniform(20.0, 80.0)),
                speed_difference=float(rng.uniform(2.0, 10.0)),
                side=sides[int(rng.integers(2))],
                other_side_if_missing=True,
            )
        )
    # a road user beside the trailers in a lane next to the subject's
    side_lane = 0
    beside_row: tuple[Any, ...] | None = None
    if beside and rng.uniform() < 0.5:
        nearby = [k for k in (lane - 1, lane + 1) if k in _V2_LANES]
        side_lane = nearby[int(rng.integers(len(nearby)))]
        cls = (VehicleClass.CAR, VehicleClass.TRUCK)[int(rng.integers(2))]
        shape = nominal_shape(cls)
        front = _V2_START + float(rng.uniform(-_REAR + 0.5 * shape.length, 0.0))
        v = max(speed + float(rng.uniform(-3.0, 1.0)), 1.0)
        beside_row = (cls, shape, front, side_lane, v)

    def build(r: Road) -> EmulatedTraffic:
        pop = random_population(
            r, n_vehicles, pop_seed, ranges=ranges, s_range=(0.0, min(1800.0, r.length))
        )
        rear_room = _V2_START - _REAR - 40.0
        ahead_room = _V2_START + _FRONT + 60.0
        keep = ~((pop.lane == lane) & (pop.s > rear_room) & (pop.s - pop.lengths < ahead_room))
        if beside_row is not None:
            near = np.abs(pop.s - beside_row[2]) < beside_row[1].length + 25.0
            keep &= ~((pop.lane == side_lane) & near)
        pop = _subset(pop, keep)
        if beside_row is not None:
            extra = TrafficPopulation.from_vehicles(
                [beside_row], idm=IDMParameters(desired_speed=beside_row[4])
            )
            pop = _concat(pop, extra)
        return EmulatedTraffic(r, pop, dt=0.1, events=tuple(events))  # type: ignore[arg-type]

    return Scenario(
        id=f"random-highway-v2-seed{seed}",
        description=f"random highway v2, {n_vehicles} road users around the subject, seed {seed}",
        road=road,
        traffic=build,
        lane_id=lane,
        speed=speed,
        station=_V2_START,
        duration=30.0,
    )


#: The random highway generators by version (ids ``random-highway-<version>-seed<N>``).
GENERATORS: dict[str, Callable[..., Scenario]] = {}


def random_scenario(generator: str, seed: int, *, n_vehicles: int = 20) -> Scenario:
    """The random highway of ``generator`` (``"v1"`` or ``"v2"``) for ``seed``."""
    if generator not in GENERATORS:
        raise RoadtrainValidationError(
            "generator", generator, f"must be one of {sorted(GENERATORS)}"
        )
    return GENERATORS[generator](int(seed), n_vehicles=n_vehicles)


def _concat(a: TrafficPopulation, b: TrafficPopulation) -> TrafficPopulation:
    return TrafficPopulation(
        classes=a.classes + b.classes,
        shapes=a.shapes + b.shapes,
        s=np.concatenate([a.s, b.s]),
        lane=np.concatenate([a.lane, b.lane]),
        speed=np.concatenate([a.speed, b.speed]),
        parameters=np.concatenate([a.parameters, b.parameters]),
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
    """The scenario with id ``name`` (``random-highway-v1-seed<N>`` or
    ``random-highway-v2-seed<N>`` for a random one)."""
    if name in SCENARIOS:
        return SCENARIOS[name]
    for version, generator in GENERATORS.items():
        prefix = f"random-highway-{version}-seed"
        if name.startswith(prefix) and name[len(prefix) :].isdigit():
            return generator(int(name[len(prefix) :]))
    known = sorted(SCENARIOS) + [f"random-highway-{v}-seed<N>" for v in GENERATORS]
    raise RoadtrainValidationError("scenario", name, f"unknown; known: {known}")


GENERATORS.update(v1=random_highway, v2=random_highway_v2)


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
    backend = scn.traffic(scn.road) if traffic is None else traffic
    try:
        loop = DriveLoop(
            predictor,
            backend,
            plant=plant_model,
            lane_id=scn.lane_id,
            speed=scn.speed,
            station=scn.station,
            options=options,
            requested=scn.requested,
        )
        return loop.run(scn.duration if duration is None else duration, progress=progress)
    finally:
        if traffic is None and hasattr(backend, "close"):
            backend.close()  # a SUMO backend: one simulation per process
