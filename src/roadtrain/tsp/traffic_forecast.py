"""The other road users over the horizon: a box per unit per step, and lead objects per lane.

From a :class:`~roadtrain.traffic.TrafficSnapshot` and a pluggable
:class:`~roadtrain.traffic.prediction.Predictor` (constant velocity, constant acceleration, IDM),
a box per unit of every road user at every step (trailers with their kinematic articulation),
and the road users ahead as the driver's lead objects per lane.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from numpy.typing import NDArray

from roadtrain.driver import LeadObject, RoadSamples
from roadtrain.driver.kernel import MAX_LEADS
from roadtrain.errors import RoadtrainValidationError
from roadtrain.traffic import TrafficSnapshot
from roadtrain.traffic.lane_table import LaneTable
from roadtrain.traffic.prediction import (
    ConditionedIDMPredictor,
    ConstantAccelerationPredictor,
    Predictor,
    SubjectPath,
)
from roadtrain.traffic.predictors import overall_lengths
from roadtrain.tsp.kernels import heading_trig, stretch_boxes, stretch_boxes_cs

__all__ = ["UserForecast", "forecast_users", "conditioned_forecast"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class UserForecast:
    """Predicted road users: ``boxes (T, N, 5)`` rows ``(x, y, heading, length, width)`` for
    every unit ``N`` of every road user, the owning road user id of each box, and the road
    users as lead objects for the driver (rear station, speed, acceleration, lane)."""

    times: FloatArray
    boxes: FloatArray
    owner: NDArray[np.int64]
    leads: tuple[LeadObject, ...]
    speed: FloatArray | None = None  # (T, N) speed of each box's road user [m/s]
    #: what the forecast was made from (for per-candidate predictions, ``TrafficModel``)
    snapshot: TrafficSnapshot | None = None
    table: LaneTable | None = None
    time_gap: float = field(default=0.0, metadata={"unit": "s"})
    #: cos and sin of every box's heading ``(T, N)`` (computed once per forecast; ``None``:
    #: not given, the predictor computes them)
    cos: FloatArray | None = None
    sin: FloatArray | None = None

    @property
    def n_boxes(self) -> int:
        """Number of unit boxes."""
        return int(self.boxes.shape[1])


def forecast_users(
    snap: TrafficSnapshot,
    table: LaneTable,
    samples: RoadSamples,
    *,
    horizon: float,
    dt: float,
    predictor: Predictor | None = None,
    subject_front: float = -np.inf,
    time_gap: float = 0.0,
) -> UserForecast:
    """Boxes of every road user unit over ``horizon`` [s] at steps ``dt`` [s], and leads.

    ``predictor``: a :class:`~roadtrain.traffic.prediction.Predictor` (default constant
    acceleration; trailers follow with their kinematic articulation). ``subject_front`` [m]:
    station of the subject's front; road users whose rear is ahead of it (or beside it, up to
    1 m behind) become lead objects, nearest first, at most
    :data:`~roadtrain.driver.kernel.MAX_LEADS`. ``time_gap`` [s]: each box is stretched forward
    by the distance its road user covers in that time (:func:`stretch`); the predictor does
    this itself (``TSPConfig.time_gap``), limited for followers already closer.
    """
    n_t = int(round(horizon / dt)) + 1
    if snap.size == 0:
        empty = np.zeros((n_t, 0, 5))
        return UserForecast(np.arange(n_t, dtype=np.float64) * dt, empty, np.zeros(0, np.int64), ())
    model = predictor or ConstantAccelerationPredictor()
    traffic = model.predict(snap, table, horizon=horizon, dt=dt)
    boxes = np.ascontiguousarray(traffic.boxes[:n_t], dtype=float)
    owner = np.asarray(traffic.owner, dtype=np.int64)
    speed = np.ascontiguousarray(np.maximum(traffic.paths.speed[owner, :n_t], 0.0).T)
    cs = np.empty(boxes.shape[:2])
    sn = np.empty(boxes.shape[:2])
    heading_trig(boxes, cs, sn)
    if time_gap > 0.0:
        out = np.empty_like(boxes)
        stretch_boxes_cs(boxes, speed, time_gap * np.ones(owner.size), cs, sn, out,
                         np.empty(boxes.shape[:2]))  # fmt: skip
        boxes = out
    rear = snap.s - overall_lengths(snap.shapes)
    ahead = np.flatnonzero(rear > subject_front - 1.0)
    ahead = ahead[np.argsort(rear[ahead])][:MAX_LEADS]
    const_acc = isinstance(model, ConstantAccelerationPredictor)
    sampled = set(samples.lane_ids)
    position = rear[ahead].tolist()
    speeds = np.maximum(snap.speed[ahead], 0.0).tolist()
    accel = snap.acceleration[ahead].tolist() if const_acc else [0.0] * ahead.size
    lanes = [lane if lane in sampled else 0 for lane in snap.lane[ahead].tolist()]
    leads = _leads(position, speeds, accel, lanes)
    times = np.asarray(traffic.times[:n_t], dtype=np.float64)
    return UserForecast(
        times, boxes, owner, leads, speed, snap, table, float(time_gap), cos=cs, sin=sn
    )


def _leads(
    position: list[float], speed: list[float], acceleration: list[float], lane: list[int]
) -> tuple[LeadObject, ...]:
    """Lead objects from their columns: checked once for all (finite, speed >= 0), then built
    without the per-object checks; any bad value is built the checked way, which names it."""
    values = np.array([position, speed, acceleration], dtype=float)
    if not (np.all(np.isfinite(values)) and all(v >= 0.0 for v in speed)):
        return tuple(
            LeadObject(position=p, speed=v, acceleration=a, lane_id=k)  # raises, naming it
            for p, v, a, k in zip(position, speed, acceleration, lane, strict=True)
        )
    out = []
    for row in zip(position, speed, acceleration, lane, strict=True):
        lead = object.__new__(LeadObject)
        for name, value in zip(_LEAD_FIELDS, row, strict=True):
            object.__setattr__(lead, name, value)
        out.append(lead)
    return tuple(out)


#: the fields of a lead object, in the order :func:`_leads` fills them
_LEAD_FIELDS = tuple(f.name for f in fields(LeadObject))


def stretch(boxes: FloatArray, speed: FloatArray, time_gap: FloatArray) -> FloatArray:
    """Boxes ``(T, M, 5)`` stretched forward by ``speed (T, M) * time_gap (M,)`` [m] (a copy)."""
    b = np.ascontiguousarray(boxes, dtype=float)
    v = np.ascontiguousarray(np.broadcast_to(speed, b.shape[:2]), dtype=float)
    gap = np.ascontiguousarray(np.broadcast_to(time_gap, b.shape[1:2]), dtype=float)
    out = np.empty_like(b)
    stretch_boxes(b, v, gap, out)
    return out


def conditioned_forecast(
    users: UserForecast,
    frenet: FloatArray,
    box_geo: FloatArray,
    speed: FloatArray,
    *,
    horizon: float,
    dt: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The road users predicted against each candidate by the IDM conditioned on it.

    Parameters
    ----------
    users
        The cycle's forecast (its ``snapshot``, ``table`` and ``time_gap`` are used).
    frenet
        Each candidate unit box centre's station, left offset and heading relative to the
        road, ``(C, T, U, 3)`` [m, m, rad] (:func:`~roadtrain.tsp.kernels.unit_frenet`).
    box_geo
        Per unit ``[centre ahead of the CoG, length, width]`` [m], ``(U, 3)``.
    speed
        The subject's speed along the road per candidate and step, ``(C, T)`` [m/s].

    Returns
    -------
    boxes
        User boxes per candidate ``(C, T, N, 5)``, stretched by ``users.time_gap`` as
        :func:`forecast_users` does.
    speeds
        Speed of each box's road user ``(C, T, N)`` [m/s].
    imposed
        Hardest braking the candidate imposes on any road user at each step ``(C, T)``
        [m/s^2]: its deceleration where it brakes harder than in the IDM rollout without the
        subject (0 where none does), from the speed differences of the rollout's steps.
    """
    snap, table = users.snapshot, users.table
    if snap is None or table is None:
        raise RoadtrainValidationError(
            "users.snapshot", None, "the conditioned IDM needs the forecast's snapshot and table"
        )
    n_c, n_t, n_u = frenet.shape[:3]
    model = ConditionedIDMPredictor()
    subjects = [
        SubjectPath.from_frenet(
            table,
            s=frenet[c, :, :, 0],
            d=frenet[c, :, :, 1],
            relative_heading=frenet[c, :, :, 2],
            length=box_geo[:, 1],
            width=box_geo[:, 2],
            speed=np.repeat(np.maximum(speed[c], 0.0)[:, None], n_u, axis=1),
        )
        for c in range(n_c)
    ]
    per = model.predict_candidates(snap, table, horizon=horizon, dt=dt, subjects=subjects)
    free = model.predict(snap, table, horizon=horizon, dt=dt)
    a_free = np.diff(free.paths.speed, axis=1) / dt
    m = users.n_boxes
    boxes = np.empty((n_c, n_t, m, 5))
    speeds = np.empty((n_c, n_t, m))
    imposed = np.zeros((n_c, n_t))
    for c, traffic in enumerate(per):
        sp = np.ascontiguousarray(np.maximum(traffic.paths.speed[traffic.owner, :n_t], 0.0).T)
        b = np.array(traffic.boxes[:n_t], dtype=float)
        if users.time_gap > 0.0:
            b = stretch(b, sp, users.time_gap * np.ones(m))
        boxes[c], speeds[c] = b, sp
        a = np.diff(traffic.paths.speed, axis=1) / dt
        worse = np.where(a < a_free - 1e-9, np.maximum(-a, 0.0), 0.0).max(axis=0)
        k = min(worse.size, n_t - 1)
        imposed[c, 1 : k + 1] = worse[:k]
        imposed[c, 0] = worse[0] if worse.size else 0.0
    return boxes, speeds, imposed
