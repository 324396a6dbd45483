"""SUMO co-simulation backend (libsumo, from the ``eclipse-sumo``/``libsumo`` packages).

The road is written as OpenDRIVE and converted by SUMO's ``netconvert`` (coordinates kept: no
offset normalisation), so SUMO's x, y are ours. Every road user of the population becomes a SUMO
vehicle with its own vType (its size and IDM parameters, ``carFollowModel="IDM"``, no speed
deviation), departing at once at its lane and station; SUMO's LC2013 model changes lanes. The
subject vehicle is a SUMO vehicle that SUMO does not drive: each step it is placed with
``vehicle.moveToXY(keepRoute=2)`` at the front of its first box (SUMO's vehicle position is the
front bumper) with its heading and speed, then SUMO steps.

Scripted situations (a cut-in, a braking leader, a vehicle held at a speed) are TraCI
commands at stated times: :class:`SumoLaneChange` (``vehicle.changeLane``, lateral movement over
``lane_change_duration`` when that is set) and :class:`SumoSpeed` (``vehicle.setSpeed``, or
``vehicle.slowDown`` over a duration, then held). A road user named by a command makes no lane
change of its own (lane-change mode 0: only TraCI's).

libsumo runs in-process and holds one simulation per process: close one backend before starting
the next.
"""

from __future__ import annotations

import math
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import numpy as np

from roadtrain.errors import RoadtrainError, RoadtrainValidationError
from roadtrain.quantities import check_nonnegative, check_positive, quantity
from roadtrain.road import Road
from roadtrain.traffic.backend import LaneBackend
from roadtrain.traffic.kernel import AMAX, DELTA, S0, TH, V0, B
from roadtrain.traffic.lane_table import LaneTable
from roadtrain.traffic.objects import TrafficSnapshot
from roadtrain.traffic.opendrive_writer import write_opendrive
from roadtrain.traffic.population import TrafficPopulation
from roadtrain.traffic.subject import FrenetTracker, SubjectVehicle
from roadtrain.traffic.vehicles import VehicleClass

__all__ = ["SumoLaneChange", "SumoSpeed", "SumoTraffic", "build_network", "sumo_angle"]

_VCLASS = {
    VehicleClass.CAR: "passenger",
    VehicleClass.VAN: "delivery",
    VehicleClass.TRUCK: "truck",
    VehicleClass.SEMITRAILER: "trailer",
    VehicleClass.LVC: "trailer",
}
SUBJECT_ID = "subject"


@dataclass(frozen=True, slots=True, kw_only=True)
class SumoLaneChange:
    """At ``time`` [s], road user ``vehicle`` (its index in the population) changes into lane
    ``lane_id`` (a road lane id) whatever the others do, and stays there."""

    time: float = quantity("s")
    vehicle: int
    lane_id: int

    def __post_init__(self) -> None:
        check_nonnegative("time", self.time)


@dataclass(frozen=True, slots=True, kw_only=True)
class SumoSpeed:
    """From ``time`` [s], road user ``vehicle`` goes to ``speed`` [m/s]: at once
    (``duration`` 0) or linearly over ``duration`` [s], then holds it."""

    time: float = quantity("s")
    vehicle: int
    speed: float = quantity("m/s")
    duration: float = quantity("s", default=0.0)

    def __post_init__(self) -> None:
        check_nonnegative("time", self.time)
        check_nonnegative("speed", self.speed)
        check_nonnegative("duration", self.duration)


SumoCommand = SumoLaneChange | SumoSpeed


def _sumo_home() -> Path:
    try:
        import sumo  # the eclipse-sumo wheel
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise RoadtrainError("SUMO is not installed: pip install roadtrain[sumo]") from exc
    return Path(sumo.SUMO_HOME)


def sumo_angle(heading: float) -> float:
    """SUMO's angle [deg] (clockwise from north) of a heading [rad] (counter-clockwise from X)."""
    return (90.0 - math.degrees(heading)) % 360.0


def build_network(road: Road, directory: Path, *, speed_limit: float = 50.0) -> Path:
    """Write ``road`` as OpenDRIVE in ``directory`` and convert it with netconvert.

    Returns the path of the ``.net.xml``; netconvert's messages are in the error if it fails.
    """
    xodr = write_opendrive(road, directory / "road.xodr", speed_limit=speed_limit)
    net = directory / "road.net.xml"
    exe = _sumo_home() / "bin" / "netconvert"
    cmd = [str(exe), "--opendrive-files", str(xodr), "-o", str(net),
           "--offset.disable-normalization", "true", "--no-turnarounds", "true",
           "--no-warnings", "true"]  # fmt: skip
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0 or not net.exists():
        raise RoadtrainError(f"netconvert failed ({done.returncode}): {done.stderr.strip()}")
    return net


def _main_edge(net: Path, n_lanes: int) -> tuple[str, float]:
    """Id and length [m] of the non-internal edge that carries the traffic lanes."""
    for edge in ET.parse(net).getroot().iter("edge"):
        if edge.get("function") == "internal":
            continue
        lanes = edge.findall("lane")
        if len(lanes) == n_lanes:
            return str(edge.get("id")), float(lanes[0].get("length", "nan"))
    raise RoadtrainError(f"{net}: no edge with {n_lanes} lanes (netconvert split the road?)")


class SumoTraffic(LaneBackend):
    """Traffic driven by SUMO (see the module docstring).

    Parameters
    ----------
    road
        The road (its driving lanes towards +s become the SUMO edge's lanes).
    population
        The road users and their initial states.
    dt
        Time step [s].
    seed
        SUMO's random seed.
    speed_limit
        Speed limit written into the network [m/s] (drivers' desired speeds cap their speed).
    directory
        Where to write the network files (default: a temporary directory).
    commands
        Scripted TraCI commands (:class:`SumoLaneChange`, :class:`SumoSpeed`), in any order.
    lane_change_duration
        Time a lane change takes laterally [s] (SUMO's ``--lanechange.duration``; 0: SUMO's
        default, an instant change).
    """

    def __init__(
        self,
        road: Road,
        population: TrafficPopulation,
        *,
        dt: float = 0.1,
        seed: int = 0,
        speed_limit: float = 50.0,
        directory: Path | None = None,
        commands: Sequence[SumoCommand] = (),
        lane_change_duration: float = 0.0,
    ) -> None:
        check_positive("dt", dt)
        check_nonnegative("lane_change_duration", lane_change_duration)
        for c in commands:
            if not isinstance(c, SumoLaneChange | SumoSpeed):
                raise RoadtrainValidationError(
                    "commands", type(c).__name__, "must be SumoLaneChange or SumoSpeed"
                )
            if not 0 <= c.vehicle < population.size:
                raise RoadtrainValidationError(
                    "commands.vehicle",
                    c.vehicle,
                    f"must index the population (0..{population.size - 1})",
                )
            lanes = LaneTable(road).lane_ids
            if isinstance(c, SumoLaneChange) and c.lane_id not in lanes:
                raise RoadtrainValidationError(
                    "commands.lane_id", c.lane_id, f"is not a driving lane; have {lanes}"
                )
        import libsumo

        self._sumo: Any = libsumo
        self._road = road
        self._dt = float(dt)
        self.table = LaneTable(road)
        self._tmp = tempfile.TemporaryDirectory(prefix="roadtrain-sumo-")
        work = Path(directory) if directory is not None else Path(self._tmp.name)
        self.network = build_network(road, work, speed_limit=speed_limit)
        self.edge, edge_length = _main_edge(self.network, self.table.n_lanes)
        self._population = population
        routes = work / "traffic.rou.xml"
        self._write_routes(routes, population, edge_length / road.length)
        libsumo.start([
            "sumo", "-n", str(self.network), "-r", str(routes), "--step-length", repr(self._dt),
            "--seed", str(int(seed)), "--no-step-log", "true", "--no-warnings", "true",
            "--time-to-teleport", "-1", "--collision.action", "warn",
            "--default.speeddev", "0", "--begin", "0",
            *(["--lanechange.duration", repr(float(lane_change_duration))]
              if lane_change_duration > 0.0 else []),
        ])  # fmt: skip
        self._closed = False
        self._subject_in = False
        self._subject_length = 0.0
        self._tracker: FrenetTracker | None = None
        self._tracked: tuple[str, ...] = ()
        self._time = 0.0
        self._commands = sorted(commands, key=lambda c: c.time)
        self._held: list[tuple[float, str, float]] = []  # (time, id, speed) after a slowDown
        libsumo.simulationStep()  # departs the population at t = dt
        self._time = float(libsumo.simulation.getTime())
        for v in sorted({c.vehicle for c in self._commands}):
            libsumo.vehicle.setLaneChangeMode(f"v{v}", 0)

    def _write_routes(self, path: Path, pop: TrafficPopulation, scale: float) -> None:
        root = ET.Element("routes")
        p = pop.parameters
        for i in range(pop.size):
            ET.SubElement(
                root, "vType", id=f"t{i}", vClass=_VCLASS[pop.classes[i]],
                length=repr(float(pop.shapes[i].length)), width=repr(float(pop.shapes[i].width)),
                maxSpeed=repr(float(p[i, V0])), accel=repr(float(p[i, AMAX])),
                decel=repr(float(p[i, B])), emergencyDecel="9", tau=repr(float(p[i, TH])),
                minGap=repr(float(p[i, S0])), delta=repr(float(p[i, DELTA])),
                carFollowModel="IDM", speedFactor="1", speedDev="0", sigma="0",
            )  # fmt: skip
        ET.SubElement(root, "vType", id="subject_type", vClass="trailer", length="25.25",
                      width="2.55", speedDev="0")  # fmt: skip
        ET.SubElement(root, "route", id="r0", edges=self.edge)
        for i in range(pop.size):
            ET.SubElement(
                root, "vehicle", id=f"v{i}", type=f"t{i}", route="r0", depart="0",
                departLane=str(self.table.index(int(pop.lane[i]))),
                departPos=repr(float(pop.s[i] * scale)), departSpeed=repr(float(pop.speed[i])),
                insertionChecks="none",
            )  # fmt: skip
        ET.indent(root)
        path.write_text(ET.tostring(root, encoding="unicode"), encoding="utf-8")

    # --- protocol ---------------------------------------------------------------------------------
    def step(self, subject: SubjectVehicle | None = None) -> None:
        """Place the subject (front of its first box) in SUMO, then let SUMO step."""
        if self._closed:
            raise RoadtrainError("the SUMO backend is closed")
        traci = self._sumo
        if subject is not None:
            self.place_subject(subject)
        self._run_commands()
        traci.simulationStep()
        self._time = float(traci.simulation.getTime())

    def _run_commands(self) -> None:
        """Issue the commands due by the end of the coming step."""
        veh = self._sumo.vehicle
        due = self._time + 0.5 * self._dt
        while self._held and self._held[0][0] <= due:
            _, vid, speed = self._held.pop(0)
            veh.setSpeed(vid, speed)
        while self._commands and self._commands[0].time <= due:
            c = self._commands.pop(0)
            vid = f"v{c.vehicle}"
            if vid not in veh.getIDList():
                continue
            if isinstance(c, SumoLaneChange):
                veh.changeLane(vid, self.table.index(c.lane_id), 1.0e6)
            elif c.duration > 0.0:
                # SUMO caps a slowDown at the vType's deceleration (acceleration): lift the cap
                rate = abs(float(veh.getSpeed(vid)) - c.speed) / c.duration
                veh.setDecel(vid, max(float(veh.getDecel(vid)), rate))
                veh.setAccel(vid, max(float(veh.getAccel(vid)), rate))
                veh.slowDown(vid, c.speed, c.duration)
                self._held.append((c.time + c.duration, vid, c.speed))
                self._held.sort()
            else:
                veh.setSpeed(vid, c.speed)

    def place_subject(self, subject: SubjectVehicle) -> None:
        """Put the subject vehicle into SUMO at its pose (takes effect at the next step)."""
        traci = self._sumo
        first = subject.boxes[0]
        fx, fy = first.front
        hx, hy = subject.boxes[-1].x, subject.boxes[-1].y
        last = subject.boxes[-1]
        rear = math.hypot(fx - hx, fy - hy) + 0.5 * last.length
        if not self._subject_in:
            s, d = self._road.to_frenet(np.array([fx]), np.array([fy]))
            lo, hi = self.table.lane_span(s, d, d)
            lane = int(np.clip(lo[0], 0, self.table.n_lanes - 1))
            speed = repr(float(subject.speed))
            traci.vehicle.add(SUBJECT_ID, "r0", typeID="subject_type", depart="now",
                              departLane=str(lane), departSpeed=speed)  # fmt: skip
            traci.vehicle.setSpeedMode(SUBJECT_ID, 0)
            traci.vehicle.setLaneChangeMode(SUBJECT_ID, 0)
            self._subject_in = True
        if rear != self._subject_length:
            traci.vehicle.setLength(SUBJECT_ID, rear)
            traci.vehicle.setWidth(SUBJECT_ID, max(b.width for b in subject.boxes))
            self._subject_length = rear
        traci.vehicle.moveToXY(SUBJECT_ID, "", -1, fx, fy, sumo_angle(first.heading), 2)
        traci.vehicle.setSpeed(SUBJECT_ID, float(subject.speed))

    def subject_position(self) -> tuple[float, float]:
        """SUMO's position of the subject vehicle (front bumper) [m]."""
        x, y = self._sumo.vehicle.getPosition(SUBJECT_ID)
        return float(x), float(y)

    def vehicle_ids(self) -> tuple[str, ...]:
        """SUMO ids of the road users on the road (not the subject)."""
        return tuple(v for v in self._sumo.vehicle.getIDList() if v != SUBJECT_ID)

    def snapshot(self) -> TrafficSnapshot:
        """Road users in lane coordinates, located by their SUMO x, y in our Frenet frame."""
        veh = self._sumo.vehicle
        ids = self.vehicle_ids()
        idx = np.array([int(v[1:]) for v in ids], dtype=np.int64)
        pos = np.array([veh.getPosition(v) for v in ids], dtype=float).reshape(-1, 2)
        speed = np.array([veh.getSpeed(v) for v in ids], dtype=float)
        acc = np.array([veh.getAcceleration(v) for v in ids], dtype=float)
        lane_idx = np.array([veh.getLaneIndex(v) for v in ids], dtype=np.int64)
        if ids != self._tracked or self._tracker is None:
            self._tracker = FrenetTracker(self._road.reference_line)
            self._tracked = ids
        s, d = self._tracker.locate(pos[:, 0], pos[:, 1])
        lane_ids = np.array(self.table.lane_ids, dtype=np.int64)
        lanes = lane_ids[np.clip(lane_idx, 0, self.table.n_lanes - 1)]
        pop = self._population
        return TrafficSnapshot(
            time=self._time,
            ids=idx,
            classes=tuple(pop.classes[i] for i in idx),
            shapes=tuple(pop.shapes[i] for i in idx),
            s=s,
            d=d,
            lane=lanes,
            target_lane=lanes.copy(),
            speed=speed,
            acceleration=acc,
            lateral_speed=np.zeros(idx.size),
            parameters=pop.parameters[idx].copy(),
        )

    def mean_speed(self) -> float:
        """Mean speed of the road users on the road [m/s] (NaN if none)."""
        ids = self.vehicle_ids()
        if not ids:
            return math.nan
        return float(np.mean([self._sumo.vehicle.getSpeed(v) for v in ids]))

    def close(self) -> None:
        """End the SUMO simulation and remove the temporary files."""
        if not self._closed:
            self._sumo.close()
            self._closed = True
            self._tmp.cleanup()

    def __enter__(self) -> SumoTraffic:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
