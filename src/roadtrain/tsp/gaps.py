"""Accepted gaps: the lead and lag time gaps in the target lane when a lane change starts.

Definitions (those of the driving simulator study the figures are compared with, Nilsson, Laine
et al., VTI; ``literature-digest.md`` section 1.4: LVC drivers accepted a lead gap of about
0.85 s and a lag gap of about 0.83 s at a mean speed of 17.3 m/s), all along the road (Frenet
station ``s``) at the cycle the lane change is chosen:

* **lead gap** [s]: the distance from the subject's front (the most forward corner of any unit)
  to the rear bumper of the nearest road user ahead in the target lane, over the subject's speed
  (the time the subject needs to reach where the lead's rear is now);
* **lag gap** [s]: the distance from the front bumper of the nearest road user behind in the
  target lane to the subject's rear (the rearmost corner of any unit), over that road user's
  speed (the time the lag vehicle needs to reach where the subject's rear is now).

A road user counts as ahead when its rear is ahead of the subject's front, as behind when its
front is behind the subject's rear; one alongside (overlapping in ``s``) makes both gaps zero. No
user ahead (behind): the gap is infinite.

:class:`RecordingTraffic` wraps a traffic backend and keeps, for every control cycle, the
snapshot the loop asked for and the subject vehicle it was last stepped with, so that the gaps at
a decision are those the predictor saw.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.geometry import corners_of_boxes
from roadtrain.road import Road
from roadtrain.traffic.objects import TrafficSnapshot
from roadtrain.traffic.subject import SubjectVehicle

__all__ = [
    "SIMULATOR_STUDY",
    "AcceptedGap",
    "RecordingTraffic",
    "accepted_gaps",
    "crossing_gaps",
    "gap_at",
    "gap_row",
    "gap_table",
]

#: LVC drivers' accepted gaps in the driving simulator study (digest section 1.4): lead [s],
#: lag [s], mean speed [m/s].
SIMULATOR_STUDY = {"lead_s": 0.85, "lag_s": 0.83, "speed_mps": 17.3}

_LANE_CHANGES = ("lane-change-left", "lane-change-right")


@dataclass(frozen=True, slots=True)
class AcceptedGap:
    """The gaps in the target lane at the start of one lane change (see the module docstring)."""

    time: float = field(metadata={"unit": "s"})
    manoeuvre: str
    target_lane: int
    speed: float = field(metadata={"unit": "m/s"})
    lead_distance: float = field(metadata={"unit": "m"})
    lag_distance: float = field(metadata={"unit": "m"})
    lead_gap: float = field(metadata={"unit": "s"})
    lag_gap: float = field(metadata={"unit": "s"})
    lag_speed: float = field(metadata={"unit": "m/s"})


def _extent(road: Road, subject: SubjectVehicle) -> tuple[float, float]:
    """Stations of the subject's rearmost and most forward body corner [m]."""
    boxes = np.array([[b.x, b.y, b.heading, b.length, b.width] for b in subject.boxes])
    corners = corners_of_boxes(boxes).reshape(-1, 2)
    s, _ = road.to_frenet(corners[:, 0], corners[:, 1])
    return float(np.min(s)), float(np.max(s))


def gap_at(
    road: Road,
    snapshot: TrafficSnapshot,
    subject: SubjectVehicle,
    target_lane: int,
    *,
    time: float = 0.0,
    manoeuvre: str = "lane-change",
) -> AcceptedGap:
    """Lead and lag gaps of ``subject`` in lane ``target_lane`` (a lane id) among the road users
    of ``snapshot`` (see the module docstring for the definitions)."""
    rear, front = _extent(road, subject)
    speed = float(subject.speed)
    if not math.isfinite(speed) or speed < 0.0:
        raise RoadtrainValidationError("subject.speed", speed, "must be finite and >= 0")
    in_lane = np.asarray(snapshot.lane) == int(target_lane)
    lead_d = lag_d = math.inf
    lag_v = math.nan
    for i in np.flatnonzero(in_lane):
        u_front = float(snapshot.s[i])
        u_rear = u_front - float(snapshot.shapes[i].length)
        if u_rear >= front:
            lead_d = min(lead_d, u_rear - front)
        elif u_front <= rear:
            if rear - u_front < lag_d:
                lag_d, lag_v = rear - u_front, float(snapshot.speed[i])
        else:  # alongside
            lead_d, lag_d, lag_v = 0.0, 0.0, float(snapshot.speed[i])
    lead_gap = lead_d / speed if speed > 0.0 else (0.0 if lead_d == 0.0 else math.inf)
    if math.isinf(lag_d):
        lag_gap = math.inf
    elif lag_v > 0.0:
        lag_gap = lag_d / lag_v
    else:
        lag_gap = 0.0 if lag_d == 0.0 else math.inf
    return AcceptedGap(
        time=float(time),
        manoeuvre=manoeuvre,
        target_lane=int(target_lane),
        speed=speed,
        lead_distance=lead_d,
        lag_distance=lag_d,
        lead_gap=lead_gap,
        lag_gap=lag_gap,
        lag_speed=lag_v,
    )


class RecordingTraffic:
    """A traffic backend that records, per cycle, the snapshot the loop asked for and the subject
    it was last stepped with (everything else is passed through to ``inner``)."""

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self._last: SubjectVehicle | None = None
        self.records: list[tuple[TrafficSnapshot, SubjectVehicle | None]] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)

    def step(self, subject: SubjectVehicle | None = None) -> None:
        """Step the inner backend, remembering the subject."""
        self._last = subject
        self._inner.step(subject)

    def snapshot(self) -> TrafficSnapshot:
        """The inner backend's snapshot, recorded with the subject it was stepped with."""
        snap: TrafficSnapshot = self._inner.snapshot()
        self.records.append((snap, self._last))
        return snap


def accepted_gaps(
    road: Road,
    chosen: Sequence[str],
    target_lanes: Sequence[int],
    records: Sequence[tuple[TrafficSnapshot, SubjectVehicle | None]],
) -> list[AcceptedGap]:
    """The gaps at every cycle a lane change is started (chosen, and not chosen the cycle
    before).

    ``chosen`` are the manoeuvres chosen per cycle, ``target_lanes`` the target lane id after
    each cycle, ``records`` the :class:`RecordingTraffic` records (one per cycle, taken before
    the decision).
    """
    if not len(chosen) == len(target_lanes) == len(records):
        raise RoadtrainValidationError(
            "records", len(records), f"need one per cycle ({len(chosen)} chosen)"
        )
    out = []
    for i in _starts(chosen):
        m = chosen[i]
        snap, subject = records[i]
        if subject is None:
            continue
        out.append(gap_at(road, snap, subject, target_lanes[i], time=snap.time, manoeuvre=m))
    return out


def _starts(chosen: Sequence[str]) -> list[int]:
    return [
        i for i, m in enumerate(chosen) if m in _LANE_CHANGES and not (i > 0 and chosen[i - 1] == m)
    ]


def _rear_in_lane(road: Road, subject: SubjectVehicle, lane: int) -> bool:
    """Whether a corner of the subject's rearmost unit's body lies in lane ``lane``."""
    b = subject.boxes[-1]
    corners = corners_of_boxes(np.array([b.x, b.y, b.heading, b.length, b.width]))
    s, d = road.to_frenet(corners[:, 0], corners[:, 1])
    return bool(np.any(np.asarray(road.lane_at_frenet(s, d)) == int(lane)))


def crossing_gaps(
    road: Road,
    chosen: Sequence[str],
    target_lanes: Sequence[int],
    records: Sequence[tuple[TrafficSnapshot, SubjectVehicle | None]],
) -> list[AcceptedGap]:
    """The gaps at the **lane crossing** of every lane change: the first cycle after its start
    at which a corner of the rearmost unit's body is in the target lane (ground truth: the
    recorded subject and snapshot), which is where the lag-gap constraint
    (:mod:`roadtrain.tsp.lag_gap`) is judged. A lane change given up first (aborted, another
    one started, the target changed) has no crossing and no entry. Arguments as
    :func:`accepted_gaps`."""
    if not len(chosen) == len(target_lanes) == len(records):
        raise RoadtrainValidationError(
            "records", len(records), f"need one per cycle ({len(chosen)} chosen)"
        )
    out = []
    starts = _starts(chosen)
    for k, i0 in enumerate(starts):
        target = int(target_lanes[i0])
        end = starts[k + 1] if k + 1 < len(starts) else len(chosen)
        for i in range(i0, end):
            if i > i0 and (chosen[i] == "abort" or int(target_lanes[i]) != target):
                break
            snap, subject = records[i]
            if subject is not None and _rear_in_lane(road, subject, target):
                out.append(
                    gap_at(road, snap, subject, target, time=snap.time, manoeuvre=chosen[i0])
                )
                break
    return out


def gap_row(
    name: str, values: Sequence[float], speeds: Sequence[float], study: float
) -> dict[str, Any]:
    """One row of :func:`gap_table`: count, the least, median and mean finite gap [s], the
    mean speed [m/s] and the study's figure [s]."""
    v = np.array(values, dtype=float)
    finite = v[np.isfinite(v)]
    sp = np.array(speeds, dtype=float)
    return {
        "gap": name,
        "lane_changes": int(v.size),
        "with_user": int(finite.size),
        "min_s": float(np.min(finite)) if finite.size else math.nan,
        "median_s": float(np.median(finite)) if finite.size else math.nan,
        "mean_s": float(np.mean(finite)) if finite.size else math.nan,
        "mean_speed_mps": float(np.mean(sp)) if sp.size else math.nan,
        "study_s": study,
        "study_speed_mps": SIMULATOR_STUDY["speed_mps"],
    }


def gap_table(gaps: Sequence[AcceptedGap]) -> list[dict[str, Any]]:
    """The accepted gaps beside the simulator study's LVC drivers: one row per gap (lead, lag)
    with the count of lane changes, the least, median and mean of the finite gaps [s], the share
    with no road user in the target lane that way, the TSP's mean speed [m/s] and the study's
    figure."""
    speeds = [g.speed for g in gaps]
    return [
        gap_row(name, [getattr(g, f"{name}_gap") for g in gaps], speeds,
                SIMULATOR_STUDY[f"{name}_s"])
        for name in ("lead", "lag")
    ]  # fmt: skip
