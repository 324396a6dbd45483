"""A drive as a record for reports and interop: road, every unit's box, traffic, candidates.

:class:`DriveRecord` is what the drive animation (:mod:`roadtrain.viz.drive`), the CommonRoad
export (:mod:`roadtrain.io.commonroad`) and the demo summary read, whoever produced the drive:
the traffic situation prediction loop (``roadtrain.tsp``), or :func:`highway_drive`, the drive
that runs with what exists without it: the A-double with the human-like driver model
(:mod:`roadtrain.driver`) on a generated motorway, a scheduled lane change to the left and back,
through emulated IDM/MOBIL traffic (:mod:`roadtrain.traffic`) that reacts to it. Its candidates
are drawn only: at each decision instant (every ``decision_interval``) three kinematic candidate
paths (keep lane, change left, change right: a cosine lateral profile over the lane-change time
at the current speed), each checked against the constant-velocity prediction of the traffic; the
chosen candidate is the one the driver's executed path follows most closely.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError

__all__ = ["DriveRecord", "highway_drive", "tsp_record"]

CANDIDATES = ("keep lane", "change left", "change right")


@dataclass(frozen=True, slots=True)
class DriveRecord:
    """A drive, frame by frame, in earth-fixed axes (ISO 8855, SI).

    Attributes
    ----------
    name
        Label (scenario and strategy).
    time
        Frame times, shape ``(n,)`` [s].
    subject
        Boxes of the subject's units, ``(n, n_units, 5)``: centre x, y [m], heading [rad],
        length, width [m]; unit 0 is the prime mover.
    traffic
        Boxes of the other road users' units, ``(n, m, 5)`` as ``subject``; NaN rows are absent.
    traffic_ids
        Road user id of each of the ``m`` traffic boxes (several boxes for articulated ones).
    candidates
        Candidate paths of the subject's front unit, ``(n, k, p, 2)`` [m]; NaN where no
        decision was taken at that frame.
    candidate_names
        Name of each of the ``k`` candidates.
    feasible
        Whether each candidate passed the constraint check, ``(n, k)``.
    chosen
        Index of the chosen candidate per frame, ``(n,)``; -1: no decision.
    lane_lines
        Lane boundaries to draw, each ``(p, 2)`` [m]; the first and last are the road edges.
    channels
        Time histories at the frame times, by name (units in :attr:`units`).
    units
        Unit of each channel.
    dimensions
        Length and width of every subject unit [m], ``(n_units, 2)``.
    notes
        How the drive was made (strategy, fallbacks).
    """

    name: str
    time: np.ndarray
    subject: np.ndarray
    traffic: np.ndarray
    traffic_ids: np.ndarray
    candidates: np.ndarray
    candidate_names: tuple[str, ...]
    feasible: np.ndarray
    chosen: np.ndarray
    lane_lines: tuple[np.ndarray, ...]
    channels: dict[str, np.ndarray] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    notes: str = ""

    @property
    def n_units(self) -> int:
        """Units of the subject combination."""
        return int(self.subject.shape[1])

    @property
    def dt(self) -> float:
        """Frame interval [s]."""
        return float(self.time[1] - self.time[0])

    def min_clearance(self) -> float:
        """Smallest bumper-to-bumper gap along the subject unit's axis between a subject box and
        a traffic box that overlaps it sideways (within 0.5 m), over the drive [m]; ``inf`` if
        no road user ever shares the subject's lane. Negative means the boxes overlap."""
        best = np.inf
        for k in range(len(self.time)):
            s, t = self.subject[k], self.traffic[k]
            t = t[np.isfinite(t[:, 0])]
            if not len(t):
                continue
            dx = s[:, None, 0] - t[None, :, 0]
            dy = s[:, None, 1] - t[None, :, 1]
            h = s[:, None, 2]
            along = np.abs(dx * np.cos(h) + dy * np.sin(h)) - 0.5 * (s[:, None, 3] + t[None, :, 3])
            across = np.abs(-dx * np.sin(h) + dy * np.cos(h)) - 0.5 * (
                s[:, None, 4] + t[None, :, 4]
            )
            gap = np.where(across < 0.5, along, np.inf)
            best = min(best, float(np.min(gap)))
        return best

    def summary(self) -> dict[str, Any]:
        """Headline numbers, JSON-able."""
        speed = self.channels.get("speed", np.array([np.nan]))
        return {
            "drive": self.name,
            "duration_s": float(self.time[-1] - self.time[0]),
            "units": self.n_units,
            "traffic_vehicles": int(len(np.unique(self.traffic_ids))),
            "min_clearance_m": self.min_clearance(),
            "mean_speed_kmh": float(np.nanmean(speed) * 3.6),
            "decisions": int(np.count_nonzero(self.chosen >= 0)),
        }

    def _repr_html_(self) -> str:
        from roadtrain.viz.drive import drive_section
        from roadtrain.viz.report import iframe

        return iframe(drive_section(self).html())


def _boxes_from_corners(result: Any, n_units: int) -> np.ndarray:
    """``(n, n_units, 5)`` unit boxes from the corner channels of a one-track result."""
    out = np.empty((len(result.time), n_units, 5))
    for i in range(n_units):
        fl = np.stack([result[f"corner_x_{i}_fl"], result[f"corner_y_{i}_fl"]], axis=-1)
        fr = np.stack([result[f"corner_x_{i}_fr"], result[f"corner_y_{i}_fr"]], axis=-1)
        rl = np.stack([result[f"corner_x_{i}_rl"], result[f"corner_y_{i}_rl"]], axis=-1)
        rr = np.stack([result[f"corner_x_{i}_rr"], result[f"corner_y_{i}_rr"]], axis=-1)
        centre = 0.25 * (fl + fr + rl + rr)
        out[:, i, 0:2] = centre
        out[:, i, 2] = result[f"yaw_{i}"]
        out[:, i, 3] = np.hypot(*(fl - rl).T)
        out[:, i, 4] = np.hypot(*(fl - fr).T)
    return out


def _smooth(u: np.ndarray) -> np.ndarray:
    """Cosine lateral profile 0 -> 1 on ``u`` in [0, 1]."""
    return 0.5 * (1.0 - np.cos(np.pi * np.clip(u, 0.0, 1.0)))


def highway_drive(
    *,
    combination: str = "a_double_6x4",
    duration: float = 40.0,
    speed: float = 22.0,
    n_traffic: int = 30,
    seed: int = 1,
    frame_dt: float = 0.2,
    decision_interval: float = 1.0,
    horizon: float = 6.0,
) -> DriveRecord:
    """The driver-model highway drive through emulated traffic (see the module docstring).

    Parameters
    ----------
    combination
        Shipped combination name or YAML path.
    duration
        Simulated time [s] (>= 12 s: the lane change left starts at 25 % of it, back at 60 %).
    speed
        Start and desired speed [m/s].
    n_traffic
        Road users on the 3-lane motorway.
    seed
        Seed of the road and the traffic.
    frame_dt
        Frame interval of the record [s] (a multiple of the 0.1 s traffic step).
    decision_interval
        Time between candidate evaluations [s].
    horizon
        Candidate horizon [s].
    """
    from roadtrain.driver import DriverMode, ModeSchedule, ModeSwitch, TwoPointDriver, lvc_driver
    from roadtrain.models import OneTrackModel
    from roadtrain.parameter_sets import load_combination
    from roadtrain.road import highway
    from roadtrain.traffic import EmulatedTraffic, SubjectBox, SubjectVehicle, random_population

    if not duration >= 12.0:
        raise RoadtrainValidationError("duration", duration, "must be >= 12 s")
    traffic_dt = 0.1
    stride = round(frame_dt / traffic_dt)
    if stride < 1 or abs(stride * traffic_dt - frame_dt) > 1e-9:
        raise RoadtrainValidationError("frame_dt", frame_dt, "must be a multiple of 0.1 s")
    road = highway(3, seed=seed, length=max(1500.0, 200.0 + 1.6 * speed * duration))
    vehicle = load_combination(combination)
    model = OneTrackModel(vehicle)
    schedule = ModeSchedule(
        (
            ModeSwitch(0.25 * duration, DriverMode.LANE_CHANGE_LEFT),
            ModeSwitch(0.6 * duration, DriverMode.LANE_CHANGE_RIGHT),
        )
    )
    driver = TwoPointDriver(
        model, road, lvc_driver(desired_speed=speed), lane_id=-3, schedule=schedule
    )
    station0 = 60.0 + vehicle.total_length
    run = driver.simulate(duration=duration, speed=speed, dt=0.05, station=station0)
    result = run.result
    n = int(np.floor(duration / traffic_dt + 1e-9)) + 1
    t_steps = np.arange(n) * traffic_dt
    boxes_all = _boxes_from_corners(result, vehicle.n_units)
    idx = np.clip(np.searchsorted(result.time, t_steps - 1e-9), 0, len(result.time) - 1)
    boxes = boxes_all[idx]
    v_all = np.interp(t_steps, result.time, result["vx_0"])
    a_all = np.interp(t_steps, result.time, result["ax_0"])
    pop = random_population(
        road, n_traffic, seed=seed + 1000, s_range=(station0 + 40.0, road.length - 100.0)
    )
    traffic = EmulatedTraffic(road, pop, dt=traffic_dt)
    frames = list(range(0, n, stride))
    rows_by_frame: dict[int, Any] = {}
    for k in range(n):
        subject = SubjectVehicle(
            boxes=tuple(
                SubjectBox(x=b[0], y=b[1], heading=b[2], length=b[3], width=b[4]) for b in boxes[k]
            ),
            speed=max(0.0, float(v_all[k])),
            acceleration=float(a_all[k]),
        )
        if k > 0:
            traffic.step(subject)
        if k % stride == 0:
            rows_by_frame[k] = traffic.objects()
    # one column per traffic box (vehicle id, unit); absent boxes are NaN
    keys = sorted(
        {
            (int(v), int(u))
            for o in rows_by_frame.values()
            for v, u in zip(o.vehicle_id, o.unit, strict=True)
        }
    )
    column = {key: j for j, key in enumerate(keys)}
    traffic_arr = np.full((len(frames), len(keys), 5), np.nan)
    velocity = np.full((len(frames), len(keys), 2), np.nan)
    for f, k in enumerate(frames):
        o = rows_by_frame[k]
        for r in range(len(o)):
            j = column[(int(o.vehicle_id[r]), int(o.unit[r]))]
            traffic_arr[f, j] = (o.x[r], o.y[r], o.heading[r], o.length[r], o.width[r])
            velocity[f, j] = (o.vx[r], o.vy[r])
    time = t_steps[frames]
    subject_arr = boxes[frames]
    # candidates of the front unit in the Frenet frame, from its track
    front = subject_arr[:, 0]
    s_track, d_track = driver.frenet(
        np.ascontiguousarray(front[:, 0]), np.ascontiguousarray(front[:, 1])
    )
    smp = driver.samples
    centres = {
        lane: np.interp(s_track, smp.station, smp.centre[smp.lane_index(lane)])
        for lane in (-1, -2, -3)
    }
    n_points = 13
    tau = np.linspace(0.0, horizon, n_points)
    lc_time = driver.parameters.steering.lane_change_time
    cand = np.full((len(frames), len(CANDIDATES), n_points, 2), np.nan)
    feasible = np.zeros((len(frames), len(CANDIDATES)), dtype=bool)
    chosen = np.full(len(frames), -1, dtype=int)
    every = max(1, round(decision_interval / frame_dt))
    lane_of = np.array(
        [min(centres, key=lambda ln: abs(centres[ln][f] - d_track[f])) for f in range(len(frames))]
    )
    for f in range(0, len(frames), every):
        lane = int(lane_of[f])
        v = float(np.interp(time[f], result.time, result["vx_0"]))
        s_c = s_track[f] + v * tau
        end = min(f + round(horizon / frame_dt), len(frames) - 1)
        best, best_err = -1, np.inf
        for c, target in enumerate((lane, lane + 1, lane - 1)):
            if target not in centres:
                continue
            d_t = float(np.interp(s_c[-1], s_track, centres[target]))
            d_c = d_track[f] + (d_t - d_track[f]) * _smooth(tau / lc_time)
            x, y, h, _ = road.reference_line.evaluate(s_c)
            cand[f, c, :, 0] = x - d_c * np.sin(h)
            cand[f, c, :, 1] = y + d_c * np.cos(h)
            feasible[f, c] = _clear(cand[f, c], tau, traffic_arr[f], velocity[f], vehicle)
            executed = np.interp(time[f] + tau, time, d_track)
            err = float(
                np.max(
                    np.abs(executed[time[f] + tau <= time[end]] - d_c[time[f] + tau <= time[end]])
                )
            )
            if err < best_err:
                best, best_err = c, err
        chosen[f] = best
    channels = {"speed": np.interp(time, result.time, result["vx_0"])}
    units = {"speed": "m/s"}
    steer_name = f"input_{model.steer_input_name()}"
    channels["steer"] = np.interp(time, result.time, result[steer_name])
    units["steer"] = "rad"
    for i in range(vehicle.n_units):
        for q, unit in (("ax", "m/s^2"), ("ay", "m/s^2"), ("yaw_rate", "rad/s")):
            channels[f"{q}_{i}"] = np.interp(time, result.time, result[f"{q}_{i}"])
            units[f"{q}_{i}"] = unit
    for i in range(vehicle.n_units - 1):
        channels[f"articulation_{i}"] = np.interp(time, result.time, result[f"articulation_{i}"])
        units[f"articulation_{i}"] = "rad"
    s_lines = np.linspace(0.0, road.length, max(50, int(road.length / 10.0)))
    x, y, h, _ = road.reference_line.evaluate(s_lines)
    lines = []
    for d in (0.0, -3.5, -7.0, -10.5, -13.0):
        lines.append(np.stack([x - d * np.sin(h), y + d * np.cos(h)], axis=-1))
    return DriveRecord(
        name=f"highway-3-lanes-v1 seed {seed}: {vehicle.name}, driver model",
        time=time,
        subject=subject_arr,
        traffic=traffic_arr,
        traffic_ids=np.array([k[0] for k in keys], dtype=int),
        candidates=cand,
        candidate_names=CANDIDATES,
        feasible=feasible,
        chosen=chosen,
        lane_lines=tuple(lines),
        channels=channels,
        units=units,
        notes=(
            "Human-like driver model (two-point steering, scheduled lane change left and back) "
            "through emulated IDM/MOBIL traffic; candidates are kinematic (keep, left, right) "
            "checked against constant-velocity traffic predictions, drawn for illustration: "
            "the traffic situation prediction (roadtrain.tsp) replaces this stage when present."
        ),
    )


def _clear(
    path: np.ndarray, tau: np.ndarray, boxes: np.ndarray, velocity: np.ndarray, vehicle: Any
) -> bool:
    """Whether the front-unit path keeps 2 m along and 0.5 m across from every traffic box
    moved at constant velocity (the subject's own length trails the path point)."""
    ok = np.isfinite(boxes[:, 0])
    if not np.any(ok):
        return True
    b, vel = boxes[ok], velocity[ok]
    heading = np.arctan2(np.gradient(path[:, 1]), np.gradient(path[:, 0]))
    for j, t in enumerate(tau):
        cx, cy = b[:, 0] + vel[:, 0] * t, b[:, 1] + vel[:, 1] * t
        dx, dy = cx - path[j, 0], cy - path[j, 1]
        along = dx * np.cos(heading[j]) + dy * np.sin(heading[j])
        across = -dx * np.sin(heading[j]) + dy * np.cos(heading[j])
        in_lane = np.abs(across) < 0.5 * (b[:, 4] + vehicle.units[0].body_width) + 0.5
        ahead = along > -(vehicle.total_length + 0.5 * b[:, 3] + 2.0)
        behind = along < 0.5 * b[:, 3] + 2.0
        if np.any(in_lane & ahead & behind):
            return False
    return True


def _kinematic_channels(
    time: np.ndarray, boxes: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Speed, and per unit the longitudinal and lateral acceleration and yaw rate, from the unit
    boxes' centre tracks and headings (finite differences: independent of the plant's states);
    articulation angles theta_i = psi_i - psi_{i+1} (ISO 8855, DESIGN 3)."""
    channels: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    n_units = boxes.shape[1]
    for i in range(n_units):
        x, y, h = boxes[:, i, 0], boxes[:, i, 1], np.unwrap(boxes[:, i, 2])
        vx, vy = np.gradient(x, time), np.gradient(y, time)
        ax, ay = np.gradient(vx, time), np.gradient(vy, time)
        c, s = np.cos(h), np.sin(h)
        if i == 0:
            channels["speed"], units["speed"] = vx * c + vy * s, "m/s"
        channels[f"ax_{i}"], units[f"ax_{i}"] = ax * c + ay * s, "m/s^2"
        channels[f"ay_{i}"], units[f"ay_{i}"] = -ax * s + ay * c, "m/s^2"
        channels[f"yaw_rate_{i}"], units[f"yaw_rate_{i}"] = np.gradient(h, time), "rad/s"
    for i in range(n_units - 1):
        theta = np.unwrap(boxes[:, i, 2]) - np.unwrap(boxes[:, i + 1, 2])
        channels[f"articulation_{i}"], units[f"articulation_{i}"] = theta, "rad"
    return channels, units


def _traffic_columns(result: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Traffic boxes ``(n, m, 5)`` with one column per (road user, unit) over the whole drive
    (NaN where that box is absent), and the road user id of each column.

    The loop's object list changes order and membership from cycle to cycle; its per-cycle
    ``(vehicle id, unit)`` keys (``DriveResult.traffic_keys``) place each box in its own column,
    so an exported obstacle is one road user's unit throughout. Without keys (older results)
    the columns follow the per-cycle order.
    """
    boxes = result.traffic_boxes
    keys = getattr(result, "traffic_keys", ())
    if len(keys) != len(boxes):
        m = max((len(b) for b in boxes), default=0)
        traffic = np.full((n, m, 5), np.nan)
        for k, b in enumerate(boxes):
            if len(b):
                traffic[k, : len(b)] = b
        return traffic, np.arange(m)
    order = sorted({(int(v), int(u)) for kk in keys for v, u in kk})
    column = {key: c for c, key in enumerate(order)}
    traffic = np.full((n, len(order), 5), np.nan)
    for k, (b, kk) in enumerate(zip(boxes, keys, strict=True)):
        for row, (v, u) in zip(b, kk, strict=True):
            traffic[k, column[(int(v), int(u))]] = row
    return traffic, np.array([v for v, _ in order], dtype=np.int64)


def tsp_record(result: Any, samples: Any, name: str, *, max_points: int = 25) -> DriveRecord:
    """A :class:`DriveRecord` of a drive of the traffic situation prediction loop.

    ``result`` is a ``roadtrain.tsp.loop.DriveResult`` (per cycle: unit boxes, the road users'
    boxes, the candidates' predicted paths of unit 0 and the cycle log with each candidate's
    feasibility and the choice); ``samples`` the scenario's ``RoadSamples`` (lane lines).
    Accelerations are differentiated from the boxes (:func:`_kinematic_channels`). Each traffic
    column is one unit of one road user for the whole drive (:func:`_traffic_columns`).
    """
    time = np.asarray(result.times, float)
    n = len(time)
    traffic, traffic_ids = _traffic_columns(result, n)
    by_cycle: list[list[dict[str, Any]]] = []
    last_time = None
    for row in result.log:
        if row["time"] != last_time:
            by_cycle.append([])
            last_time = row["time"]
        by_cycle[-1].append(row)
    names = tuple(r["candidate"] for r in by_cycle[0]) if by_cycle else ()
    k_max = max((len(p) for p in result.predicted_paths), default=0)
    p_len = max((p.shape[1] for p in result.predicted_paths if len(p)), default=2)
    pick = np.unique(np.linspace(0, p_len - 1, min(max_points, p_len)).round().astype(int))
    candidates = np.full((n, k_max, len(pick), 2), np.nan)
    feasible = np.zeros((n, k_max), dtype=bool)
    chosen = np.full(n, -1, dtype=int)
    for k, paths in enumerate(result.predicted_paths):
        if len(paths):
            candidates[k, : len(paths)] = paths[:, pick]
        rows = by_cycle[k] if k < len(by_cycle) else []
        for c, row in enumerate(rows[:k_max]):
            feasible[k, c] = bool(row["feasible"])
            if row["chosen"]:
                chosen[k] = c
    if len(by_cycle) and len(names) < k_max:
        names = names + tuple(f"candidate {c}" for c in range(len(names), k_max))
    h = samples.heading
    right = samples.centre[0] - 0.5 * samples.width[0]
    left = samples.centre[-1] + 0.5 * samples.width[-1]
    offsets = [left]
    for k in range(len(samples.lane_ids) - 2, -1, -1):
        offsets.append(samples.centre[k] + 0.5 * samples.width[k])
    offsets.append(right)
    lines = tuple(
        np.stack([samples.x - d * np.sin(h), samples.y + d * np.cos(h)], axis=-1) for d in offsets
    )
    channels, units = _kinematic_channels(time, np.asarray(result.unit_boxes, float))
    summary = result.summary()
    return DriveRecord(
        name=name,
        time=time,
        subject=np.asarray(result.unit_boxes, float),
        traffic=traffic,
        traffic_ids=traffic_ids,
        candidates=candidates,
        candidate_names=names,
        feasible=feasible,
        chosen=chosen,
        lane_lines=lines,
        channels=channels,
        units=units,
        notes=(
            "Traffic situation prediction (roadtrain.tsp): each cycle predicts the candidate "
            "manoeuvres with the driver model, checks every unit against the predicted road "
            f"users and the road, and chooses one; manoeuvres chosen: {summary['manoeuvres']}, "
            f"least gap {summary['min_gap_m']:.2f} m."
        ),
    )
