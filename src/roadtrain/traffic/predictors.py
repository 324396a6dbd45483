"""Traffic predictors with a box per unit (the :class:`~roadtrain.traffic.prediction.Predictor`
protocol): constant velocity, constant acceleration, IDM, and IDM conditioned on the subject's
candidate.

Boxes: the front unit follows the lane path (its centre at the path's station and offset,
heading the road's plus ``atan(d' / (v (1 - kappa d)))``); trailers follow it with their
kinematic articulation (:mod:`roadtrain.traffic.prediction_kernels`).

**Many candidates at once** (:meth:`ConditionedIDMPredictor.predict_candidates`). Under IDM
without lane changes a road user reacts only to what is ahead of it in its own and its target
lane, and its front at time ``t`` can never be further than ``s + v t + a t^2 / 2`` (``a`` its
IDM maximum acceleration, which bounds the IDM acceleration). The rollout without the subject is
run once for all candidates. A road user is *unaffected* by a candidate when, along its free
path, it stays strictly ahead of everything the candidate affects in its lanes at every step
(the subject's boxes, then by closure the road users they may slow down, by their bound); by
induction over the steps its leaders are then the same in both rollouts, so it moves exactly
as without the subject. Each
candidate then rolls out only its affected users, the unaffected ones entering as obstacles
along their free paths: the result equals the full conditioned rollout (tested to round-off).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roadtrain.errors import RoadtrainValidationError
from roadtrain.jit import njit
from roadtrain.quantities import check_positive, quantity
from roadtrain.traffic.kernel import AMAX, idm_rollout_kernel
from roadtrain.traffic.lane_table import LaneTable
from roadtrain.traffic.objects import TrafficSnapshot
from roadtrain.traffic.prediction import (
    Articulation,
    PredictedTraffic,
    Prediction,
    PredictionModel,
    SubjectPath,
    _lateral,
    predict,
    reference_table,
)
from roadtrain.traffic.prediction_kernels import idm_rollout_along, user_boxes
from roadtrain.traffic.vehicles import VehicleShape

__all__ = [
    "ConstantVelocityPredictor",
    "ConstantAccelerationPredictor",
    "IDMPredictor",
    "ConditionedIDMPredictor",
    "kinematic_paths",
    "overall_lengths",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@functools.lru_cache(maxsize=64)
def _unit_geometry(
    shapes: tuple[VehicleShape, ...], axle_fraction: float
) -> dict[str, NDArray[np.generic]]:
    """Per-unit hinge geometry of road users with ``shapes`` (the arrays of ``user_boxes``)."""
    cols: dict[str, list[float]] = {k: [] for k in (
        "owner", "unit", "lengths", "widths", "centre_from_front", "hitch_back", "centre_back",
        "axle_back", "axle_from_front")}  # fmt: skip
    for i, sh in enumerate(shapes):
        hitch_prev = 0.5 * sh.lengths[0]  # reference point of the front unit: its centre
        for u in range(sh.n_units):
            front, length = sh.front_offsets[u], sh.lengths[u]
            centre = front + 0.5 * length
            if u == 0:
                hitch = axle = 0.0
                hitch_back = 0.0
            else:
                hitch = 0.5 * (front + sh.front_offsets[u - 1] + sh.lengths[u - 1])
                axle = front + axle_fraction * length
                if axle <= hitch:
                    raise RoadtrainValidationError(
                        f"shapes[{i}].front_offsets[{u}]", front,
                        "a trailer's axle point must lie behind its hitch (raise axle_fraction)",
                    )  # fmt: skip
                hitch_back = hitch - hitch_prev
                hitch_prev = hitch
            cols["owner"].append(i)
            cols["unit"].append(u)
            cols["lengths"].append(length)
            cols["widths"].append(sh.widths[u])
            cols["centre_from_front"].append(centre)
            cols["hitch_back"].append(hitch_back)
            cols["centre_back"].append(centre - hitch)
            cols["axle_back"].append(axle - hitch if u else 1.0)
            cols["axle_from_front"].append(axle)
    out: dict[str, NDArray[np.generic]] = {}
    for k, v in cols.items():
        dtype = np.int64 if k in ("owner", "unit") else np.float64
        out[k] = np.ascontiguousarray(v, dtype=dtype)
    return out


_GEOMETRY_BY_ID: dict[tuple[float, tuple[int, ...]], tuple[object, dict[str, NDArray[np.generic]]]]
_GEOMETRY_BY_ID = {}


def _geometry_of(
    shapes: tuple[VehicleShape, ...], axle_fraction: float
) -> dict[str, NDArray[np.generic]]:
    """:func:`_unit_geometry` looked up by the identity of the shape objects first (hashing
    twenty frozen dataclasses costs more than the lookup saves)."""
    key = (axle_fraction, tuple(map(id, shapes)))
    hit = _GEOMETRY_BY_ID.get(key)
    if hit is not None and hit[0] is shapes:
        return hit[1]
    geometry = _unit_geometry(tuple(shapes), axle_fraction)
    if len(_GEOMETRY_BY_ID) > 256:
        _GEOMETRY_BY_ID.clear()
    _GEOMETRY_BY_ID[key] = (shapes, geometry)
    return geometry


def _forecast(
    paths: Prediction, snap: TrafficSnapshot, table: LaneTable, articulation: Articulation
) -> PredictedTraffic:
    """Unit boxes along lane paths (see the module docstring)."""
    ref = reference_table(table, articulation.table_spacing)
    geometry = _geometry_of(snap.shapes, float(articulation.axle_fraction))
    dt = float(paths.times[1] - paths.times[0]) if paths.times.size > 1 else 1.0
    boxes = user_boxes(ref, dt, paths.s, paths.d, paths.speed, geometry)
    owner = np.asarray(geometry["owner"], dtype=np.int64)
    unit = np.asarray(geometry["unit"], dtype=np.int64)
    return PredictedTraffic(paths=paths, boxes=boxes, owner=owner, unit=unit)


@njit
def _kinematic_paths(  # type: ignore[no-untyped-def]
    t, s0, d0, v0, a0, lat, lo, hi, moving, accelerate, s_out, d_out, v_out
):
    """Fill the lane paths ``(N, T)`` of constant velocity (``accelerate`` false) or constant
    acceleration until standstill, the arithmetic of :func:`~roadtrain.traffic.prediction.predict`
    element by element (the same numbers): ``s = s0 + v0 te + a te^2 / 2`` with ``te =
    min(t, -v0 / a)`` for ``a < 0``, ``v = max(v0 + a te, 0)``; a road user ``moving`` to
    another lane goes on at lateral speed ``lat`` [m/s], its offset clipped to ``[lo, hi]``."""
    for i in range(s0.shape[0]):
        t_stop = -v0[i] / a0[i] if a0[i] < 0.0 else math.inf
        for k in range(t.shape[0]):
            if accelerate:
                te = t[k] if t[k] <= t_stop else t_stop  # NaN t_stop: NaN, as np.minimum
                s_out[i, k] = s0[i] + v0[i] * te + 0.5 * a0[i] * te * te
                v = v0[i] + a0[i] * te
                v_out[i, k] = v if not v < 0.0 else 0.0
            else:
                s_out[i, k] = s0[i] + v0[i] * t[k]
                v_out[i, k] = v0[i]
            if moving[i]:
                d = d0[i] + lat[i] * t[k]
                d_out[i, k] = min(max(d, lo[i]), hi[i])
            else:
                d_out[i, k] = d0[i]


def kinematic_paths(
    snap: TrafficSnapshot, table: LaneTable, *, horizon: float, dt: float, accelerate: bool
) -> Prediction:
    """The constant-velocity or constant-acceleration lane paths of
    :func:`~roadtrain.traffic.prediction.predict` (the same numbers) in one compiled pass."""
    check_positive("horizon", horizon)
    check_positive("dt", dt)
    steps = math.ceil(horizon / dt - 1e-9)
    t: FloatArray = np.arange(steps + 1, dtype=np.float64) * float(dt)
    n = snap.size
    moving = snap.target_lane != snap.lane
    lo = np.zeros(n)
    hi = np.zeros(n)
    if moving.any():
        idx = np.flatnonzero(moving)
        goal = table.centre(table.indices(snap.target_lane[idx]), snap.s[idx])
        lo[idx] = np.minimum(snap.d[idx], goal)
        hi[idx] = np.maximum(snap.d[idx], goal)
    s_out = np.empty((n, t.size))
    d_out = np.empty((n, t.size))
    v_out = np.empty((n, t.size))
    _kinematic_paths(
        t, np.ascontiguousarray(snap.s, dtype=np.float64),
        np.ascontiguousarray(snap.d, dtype=np.float64),
        np.ascontiguousarray(snap.speed, dtype=np.float64),
        np.ascontiguousarray(snap.acceleration, dtype=np.float64),
        np.ascontiguousarray(snap.lateral_speed, dtype=np.float64), lo, hi, moving,
        bool(accelerate), s_out, d_out, v_out,
    )  # fmt: skip
    model = (
        PredictionModel.CONSTANT_ACCELERATION if accelerate else PredictionModel.CONSTANT_VELOCITY
    )
    return Prediction(model=model, times=t, ids=snap.ids.copy(), s=s_out, d=d_out, speed=v_out)


@dataclass(frozen=True, slots=True, kw_only=True)
class _KinematicPredictor:
    """Constant velocity or constant acceleration along the lanes (lane changes under way go
    on), boxes per unit along the paths: the two differ only in :attr:`_ACCELERATE`."""

    articulation: Articulation = Articulation()
    _ACCELERATE = False

    def predict(self, snap: TrafficSnapshot, table: LaneTable, *, horizon: float, dt: float,
                subject: SubjectPath | None = None) -> PredictedTraffic:  # fmt: skip
        """See :class:`Predictor`."""
        paths = kinematic_paths(snap, table, horizon=horizon, dt=dt,
                                accelerate=self._ACCELERATE)  # fmt: skip
        return _forecast(paths, snap, table, self.articulation)


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantVelocityPredictor(_KinematicPredictor):
    """Every road user keeps its speed along its lane (lane changes under way go on)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantAccelerationPredictor(_KinematicPredictor):
    """Every road user keeps its acceleration until it stops."""

    _ACCELERATE = True


def overall_lengths(shapes: tuple[VehicleShape, ...]) -> FloatArray:
    """Overall length of each road user of ``shapes`` [m] (``TrafficSnapshot.lengths``),
    looked up by the identity of the shape objects (a snapshot's shapes change rarely)."""
    key = tuple(map(id, shapes))
    hit = _LENGTHS_BY_ID.get(key)
    if hit is not None and hit[0] is shapes:
        return hit[1]
    lengths = np.array([sh.length for sh in shapes])
    lengths.flags.writeable = False
    if len(_LENGTHS_BY_ID) > 256:
        _LENGTHS_BY_ID.clear()
    _LENGTHS_BY_ID[key] = (shapes, lengths)
    return lengths


_LENGTHS_BY_ID: dict[tuple[int, ...], tuple[object, FloatArray]] = {}


@dataclass(frozen=True, slots=True, kw_only=True)
class IDMPredictor:
    """All road users together under IDM, no lane changes; the subject's boxes (if given) at
    their first-step positions moving on at constant speed, as in :func:`predict`.

    Parameters
    ----------
    ring
        Ring length [m] for a ring road, 0 for an open road.
    max_deceleration
        Hardest braking in the rollout [m/s^2].
    """

    ring: float = quantity("m", default=0.0)
    max_deceleration: float = quantity("m/s^2", default=9.0)
    articulation: Articulation = Articulation()

    def predict(self, snap: TrafficSnapshot, table: LaneTable, *, horizon: float, dt: float,
                subject: SubjectPath | None = None) -> PredictedTraffic:  # fmt: skip
        """See :class:`Predictor`."""
        obstacles = None
        if subject is not None:
            o = subject.obstacles()
            obstacles = (o[0][0], o[1][0], o[2][0], o[3][0], o[4][0])
        paths = predict(snap, table, horizon=horizon, dt=dt, model=PredictionModel.IDM,
                        obstacles=obstacles, ring=self.ring,
                        max_deceleration=self.max_deceleration)  # fmt: skip
        return _forecast(paths, snap, table, self.articulation)


@dataclass(frozen=True, slots=True, kw_only=True)
class ConditionedIDMPredictor:
    """IDM rollout conditioned on the subject's candidate: at every step the subject's unit
    boxes stand where the candidate puts them, as leaders in every lane they touch.

    Without a subject path it is :class:`IDMPredictor` without obstacles.

    Parameters
    ----------
    ring
        Ring length [m] for a ring road, 0 for an open road.
    max_deceleration
        Hardest braking in the rollout [m/s^2].
    """

    ring: float = quantity("m", default=0.0)
    max_deceleration: float = quantity("m/s^2", default=9.0)
    articulation: Articulation = Articulation()

    def predict(self, snap: TrafficSnapshot, table: LaneTable, *, horizon: float, dt: float,
                subject: SubjectPath | None = None) -> PredictedTraffic:  # fmt: skip
        """See :class:`Predictor`."""
        if subject is None:
            return IDMPredictor(ring=self.ring, max_deceleration=self.max_deceleration,
                                articulation=self.articulation).predict(
                snap, table, horizon=horizon, dt=dt)  # fmt: skip
        check_positive("horizon", horizon)
        check_positive("dt", dt)
        steps = math.ceil(horizon / dt - 1e-9)
        t: FloatArray = np.arange(steps + 1, dtype=np.float64) * float(dt)
        s, v, _ = idm_rollout_along(
            float(dt), steps, float(self.ring), snap.s, snap.speed, table.indices(snap.lane),
            table.indices(snap.target_lane), snap.lengths, snap.parameters, subject.obstacles(),
            float(self.max_deceleration),
        )  # fmt: skip
        if self.ring > 0.0:
            s = np.mod(s, self.ring)
        paths = Prediction(model=PredictionModel.IDM, times=t, ids=snap.ids.copy(), s=s,
                           d=_lateral(snap, table, t), speed=v)  # fmt: skip
        return _forecast(paths, snap, table, self.articulation)

    def predict_candidates(
        self,
        snap: TrafficSnapshot,
        table: LaneTable,
        *,
        horizon: float,
        dt: float,
        subjects: Sequence[SubjectPath],
    ) -> list[PredictedTraffic]:
        """:meth:`predict` for each of ``subjects``, sharing the rollout without the subject and
        rolling out per candidate only the road users it can affect (module docstring).

        It pays when few road users are behind the subject in the lanes it touches; in dense
        traffic with lane changes under way nearly all are affected and it costs one rollout
        more than calling :meth:`predict` per candidate (``benchmarks/bench_geometry.py``).
        """
        check_positive("horizon", horizon)
        check_positive("dt", dt)
        if self.ring > 0.0:  # on a ring everybody is behind somebody: no shortcut
            return [self.predict(snap, table, horizon=horizon, dt=dt, subject=sub)
                    for sub in subjects]  # fmt: skip
        steps = math.ceil(horizon / dt - 1e-9)
        t: FloatArray = np.arange(steps + 1, dtype=np.float64) * float(dt)
        lane, target = table.indices(snap.lane), table.indices(snap.target_lane)
        lengths = snap.lengths
        params = np.ascontiguousarray(snap.parameters)
        empty_i = np.zeros(0, dtype=np.int64)
        free_s, free_v, _ = idm_rollout_kernel(
            float(dt), steps, 0.0, snap.s.astype(float), snap.speed.astype(float), lane, target,
            lengths, params, np.ones(snap.size, dtype=bool), np.zeros(0), np.zeros(0),
            np.zeros(0), empty_i, empty_i, float(self.max_deceleration),
        )  # fmt: skip
        d = _lateral(snap, table, t)
        low, high = np.minimum(lane, target), np.maximum(lane, target)
        # upper bound of every road user's front at every step in any rollout [m]
        reach = (snap.s[:, None] + np.maximum(snap.speed, 0.0)[:, None] * t[None, :]
                 + 0.5 * np.maximum(params[:, AMAX], 0.0)[:, None] * t[None, :] ** 2)  # fmt: skip
        out = []
        for subject in subjects:
            if subject.steps != steps + 1:
                raise RoadtrainValidationError(
                    "subject.front.shape", subject.front.shape,
                    f"needs one row per prediction time ({steps + 1})",
                )  # fmt: skip
            hit = _affected(subject, free_s, low, high, reach, table.n_lanes)
            s, v = free_s, free_v
            if hit.any():
                idx, rest = np.flatnonzero(hit), np.flatnonzero(~hit)
                o = subject.obstacles()
                k = t.size
                obstacles = (
                    np.hstack((o[0], free_s[rest].T)),
                    np.hstack((o[1], np.broadcast_to(lengths[rest], (k, rest.size)))),
                    np.hstack((o[2], free_v[rest].T)),
                    np.hstack((o[3], np.broadcast_to(low[rest], (k, rest.size)))),
                    np.hstack((o[4], np.broadcast_to(high[rest], (k, rest.size)))),
                )
                s_hit, v_hit, _ = idm_rollout_along(
                    float(dt), steps, 0.0, snap.s[idx], snap.speed[idx], lane[idx],
                    target[idx], lengths[idx], params[idx], obstacles,
                    float(self.max_deceleration),
                )  # fmt: skip
                s, v = free_s.copy(), free_v.copy()
                s[idx], v[idx] = s_hit, v_hit
            paths = Prediction(model=PredictionModel.IDM, times=t, ids=snap.ids.copy(), s=s,
                               d=d, speed=v)  # fmt: skip
            out.append(_forecast(paths, snap, table, self.articulation))
        return out


def _affected(
    subject: SubjectPath,
    free_s: FloatArray,
    low: IntArray,
    high: IntArray,
    reach: FloatArray,
    n_lanes: int,
) -> NDArray[np.bool_]:
    """Road users whose IDM rollout the subject's path can change (module docstring).

    ``bound[l, k]``: the furthest front that anything affected can have in lane ``l`` at step
    ``k`` (the subject's boxes exactly, affected road users by ``reach``); a road user whose
    free-rollout front stays strictly ahead of the bound of its lanes at every step never has
    an affected leader, so it moves as in the free rollout (induction over the steps).
    """
    steps = free_s.shape[1]
    bound = np.full((n_lanes, steps), -np.inf)
    lo = np.clip(subject.lane_low, 0, n_lanes - 1)
    hi = np.clip(subject.lane_high, 0, n_lanes - 1)
    touches = subject.lane_low <= subject.lane_high
    for lane in range(n_lanes):
        inside = touches & (lo <= lane) & (hi >= lane)
        if inside.any():
            bound[lane] = np.max(np.where(inside, subject.front, -np.inf), axis=1)
    hit = np.zeros(free_s.shape[0], dtype=bool)
    while True:
        behind = np.maximum(bound[low], bound[high]) >= free_s
        new = ~hit & np.any(behind, axis=1)
        if not new.any():
            return hit
        hit |= new
        for i in np.flatnonzero(new):
            bound[low[i] : high[i] + 1] = np.maximum(bound[low[i] : high[i] + 1], reach[i])
