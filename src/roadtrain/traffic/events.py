"""Scripted traffic events: small declarative specs the emulation carries out.

Each spec names *when* (``start_time`` [s]), *relative to whom* (``reference``: ``None`` for the
subject vehicle, or a road user's id) and *what*; the emulation spawns the scripted road user (a
road user of ``vehicle_class`` with the class's nominal size) at the stated place and speed and
keeps MOBIL off for it, so the situation unfolds as written. Geometry is in lane coordinates:
gaps are bumper to bumper along the lane [m]; ``side`` is as seen by the reference's driver.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import check_finite, check_nonnegative, check_positive, quantity
from roadtrain.traffic.vehicles import VehicleClass

__all__ = [
    "Side",
    "CutIn",
    "HardBraking",
    "SpawnedLead",
    "SlowVehicle",
    "FastApproach",
    "BlindSpotCar",
    "TrafficEvent",
]


class Side(enum.Enum):
    """A side of the reference road user: the lane to its left (+1 index) or right (-1)."""

    LEFT = 1
    RIGHT = -1


def _check_common(start_time: float, reference: int | None) -> None:
    check_nonnegative("start_time", start_time)
    if reference is not None and (isinstance(reference, bool) or not isinstance(reference, int)):
        raise TypeError(f"reference = {reference!r}: must be None (subject) or a road user id")


@dataclass(frozen=True, slots=True, kw_only=True)
class CutIn:
    """A road user cuts in in front of the reference.

    At ``start_time`` it appears in the lane on ``side`` of the reference, its rear ``gap`` ahead
    of the reference's front, at the reference's speed plus ``speed_difference``, and at once
    changes into the reference's lane, taking ``duration`` centre to centre. With
    ``other_side_if_missing``, a reference with no lane on ``side`` at ``start_time`` (it has
    changed lanes since the scenario was drawn) gets the cut-in from its other side.
    """

    start_time: float = quantity("s", default=0.0)
    gap: float = quantity("m", default=12.0)
    speed_difference: float = quantity("m/s", default=0.0)
    duration: float = quantity("s", default=2.5)
    side: Side = Side.LEFT
    vehicle_class: VehicleClass = VehicleClass.CAR
    reference: int | None = None
    other_side_if_missing: bool = False

    def __post_init__(self) -> None:
        _check_common(self.start_time, self.reference)
        check_nonnegative("gap", self.gap)
        check_finite("speed_difference", self.speed_difference)
        check_positive("duration", self.duration)


@dataclass(frozen=True, slots=True, kw_only=True)
class SpawnedLead:
    """A lead road user created for an event at its first step, in the reference's lane, its
    rear ``gap`` [m] ahead of the reference's front, at the reference's speed (kept until the
    event acts on it)."""

    gap: float = quantity("m")

    def __post_init__(self) -> None:
        check_nonnegative("gap", self.gap)


@dataclass(frozen=True, slots=True, kw_only=True)
class HardBraking:
    """The lead road user of the reference brakes hard.

    With ``spawn_lead`` given, that lead road user is created first (:class:`SpawnedLead`).
    At ``start_time`` the lead road user (that one, or else the nearest one ahead in the
    reference's lane) brakes at ``deceleration`` for ``duration`` (or to standstill).
    """

    start_time: float = quantity("s", default=2.0)
    deceleration: float = quantity("m/s^2", default=6.0)
    duration: float = quantity("s", default=math.inf)
    spawn_lead: SpawnedLead | None = None
    vehicle_class: VehicleClass = VehicleClass.CAR
    reference: int | None = None

    def __post_init__(self) -> None:
        _check_common(self.start_time, self.reference)
        check_positive("deceleration", self.deceleration)
        if not self.duration > 0.0:
            raise RoadtrainValidationError("duration", self.duration, "must be > 0")
        if self.spawn_lead is not None and not isinstance(self.spawn_lead, SpawnedLead):
            raise RoadtrainValidationError(
                "spawn_lead", self.spawn_lead, "must be a SpawnedLead or None"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class SlowVehicle:
    """A slow road user to overtake: spawned ``gap`` ahead in the lane ``lane_offset`` lanes to
    the left of the reference's (0: the same lane), driving at ``speed`` and staying in lane."""

    start_time: float = quantity("s", default=0.0)
    gap: float = quantity("m", default=100.0)
    speed: float = quantity("m/s", default=20.0)
    lane_offset: int = 0
    vehicle_class: VehicleClass = VehicleClass.TRUCK
    reference: int | None = None

    def __post_init__(self) -> None:
        _check_common(self.start_time, self.reference)
        check_nonnegative("gap", self.gap)
        check_positive("speed", self.speed)


@dataclass(frozen=True, slots=True, kw_only=True)
class FastApproach:
    """A fast road user approaching in the lane on ``side`` (the target lane of a lane change):
    spawned with its front ``distance`` behind the reference's rear, at the reference's speed
    plus ``speed_difference``, which it keeps, staying in its lane. ``other_side_if_missing``:
    as :class:`CutIn`'s."""

    start_time: float = quantity("s", default=0.0)
    distance: float = quantity("m", default=60.0)
    speed_difference: float = quantity("m/s", default=8.0)
    side: Side = Side.LEFT
    vehicle_class: VehicleClass = VehicleClass.CAR
    reference: int | None = None
    other_side_if_missing: bool = False

    def __post_init__(self) -> None:
        _check_common(self.start_time, self.reference)
        check_nonnegative("distance", self.distance)
        check_finite("speed_difference", self.speed_difference)


@dataclass(frozen=True, slots=True, kw_only=True)
class BlindSpotCar:
    """A car parked in the blind spot beside one unit of the subject vehicle.

    From ``start_time`` for ``duration`` seconds, a road user in the lane on ``side`` of the
    subject's unit ``unit`` (index into its boxes, -1 the last, usually a trailer) keeps its
    centre ``offset`` [m] ahead of that box's centre at the subject's speed; then it is released
    to IDM and MOBIL. Only the subject vehicle can be the reference.
    """

    start_time: float = quantity("s", default=0.0)
    duration: float = quantity("s", default=math.inf)
    side: Side = Side.RIGHT
    unit: int = -1
    offset: float = quantity("m", default=0.0)
    vehicle_class: VehicleClass = VehicleClass.CAR

    def __post_init__(self) -> None:
        check_nonnegative("start_time", self.start_time)
        if not self.duration > 0.0:
            raise ValueError(f"duration = {self.duration!r}: must be > 0")
        check_finite("offset", self.offset)


TrafficEvent = CutIn | HardBraking | SlowVehicle | FastApproach | BlindSpotCar
