"""The plug-in point for traffic simulators (DESIGN.md section 3: plug-in points are Protocols)."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from roadtrain.road import Road
from roadtrain.traffic.lane_table import LaneTable
from roadtrain.traffic.objects import ObjectList, TrafficSnapshot, object_list
from roadtrain.traffic.subject import SubjectVehicle

__all__ = ["TrafficBackend", "LaneBackend"]


@runtime_checkable
class TrafficBackend(Protocol):
    """A traffic simulator the subject vehicle drives in.

    Each call of :meth:`step` first places the subject vehicle (if given) at its pose, then
    advances the other road users by :attr:`dt`.
    """

    @property
    def road(self) -> Road:
        """The road the traffic drives on."""
        ...

    @property
    def dt(self) -> float:
        """Time step [s]."""
        ...

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        ...

    def step(self, subject: SubjectVehicle | None = None) -> None:
        """Advance by one time step with the subject vehicle at the given pose."""
        ...

    def snapshot(self) -> TrafficSnapshot:
        """The road users (not the subject) in lane coordinates."""
        ...

    def objects(self) -> ObjectList:
        """Ground-truth object list of the road users' unit boxes (not the subject)."""
        ...

    def close(self) -> None:
        """Release resources (a SUMO process); the backend cannot step afterwards."""
        ...


class LaneBackend:
    """What the shipped backends (emulated IDM/MOBIL, SUMO) share: the :class:`TrafficBackend`
    properties read from ``_road``, ``_dt`` and ``_time`` (the backend's own clock, SUMO's in
    SUMO), and the ground-truth object list built from :meth:`snapshot` on the lane
    ``table``. Subclasses set those attributes and define ``step``, ``snapshot`` and
    ``close``."""

    _road: Road
    _dt: float
    _time: float
    table: LaneTable

    @property
    def road(self) -> Road:
        """The road."""
        return self._road

    @property
    def dt(self) -> float:
        """Time step [s]."""
        return self._dt

    @property
    def time(self) -> float:
        """Simulation time [s]."""
        return self._time

    def snapshot(self) -> TrafficSnapshot:
        """The road users in lane coordinates (the subclass's)."""
        raise NotImplementedError

    def objects(self) -> ObjectList:
        """Ground-truth object list (one row per unit box) of the road users of
        :meth:`snapshot`."""
        return object_list(self._road, self.table, self.snapshot())
