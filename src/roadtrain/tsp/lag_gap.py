"""The lag-gap constraint at the lane crossing: the time gap left to a road user in the target
lane when the subject's rearmost unit enters that lane.

A careful LVC driver changes lanes (or changes back in front of a vehicle just overtaken) only
when the road user behind in the target lane is at least a time gap behind the rear of the
combination. The driving simulator study of LVC drivers (Nilsson, Laine et al., VTI;
``literature-digest.md`` 1.4, ``tests/reference/tsp/accepted_gaps_simulator_study.json``)
measured an accepted lag gap of about 0.83 s at 17.3 m/s; that is the default limit
(:attr:`~roadtrain.tsp.TSPConfig.lag_time_gap`).

Definitions (those of :mod:`roadtrain.tsp.gaps`, measured along the road, Frenet station ``s``)
at the **crossing step** ``t_c`` of a candidate: the first prediction step at which any corner
of the rearmost unit's body lies in the candidate's final lane. A candidate that stays in its
lane has no crossing and no lag-gap margin. When the rear unit is in the target lane already
now (a lane change under way, or one started while the trailers are still swinging back from an
abort), a candidate that *starts* the lane change is judged now (``t_c = 0``: it must not start
with a road user too close behind), while one that goes on with a change under way, or aborts
it, is not judged (its crossing is past; the gap constraint still guards the bodies). At
``t_c``, a road user box counts when it overlaps the target lane laterally and its rear is
behind the subject's front (the most forward corner of the first unit): behind the combination,
or beside any of its units, as :mod:`roadtrain.tsp.gaps` counts a road user alongside. Its lag
gap [s] is::

    g = (s_rear_subject - s_front_user) / max(v_user, V_MIN)

(negative when it is beside the combination: nobody may be alongside in the target lane when
the rear unit crosses into it), with ``s_rear_subject`` the rearmost corner of the rear unit
and ``v_user`` the road user's predicted speed at ``t_c``. The margin at ``t_c`` is
``min over users of g - limit`` [s]; at every other step, and with no road user beside or behind
in the target lane, it is ``+inf`` (no lag vehicle: the constraint does not bind).

The crossing time, the subject's rear and the road users' positions all come from the
prediction (the candidate's unit boxes and the road users' forecast boxes at ``t_c``), not from
the situation at the decision.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from roadtrain.driver.kernel import (
    C_H,
    _global_index,
    _interp,
    _lane_centre,
    _lane_width,
    _localise,
)
from roadtrain.jit import njit

__all__ = ["V_MIN", "lag_gap_margins", "lag_margins_kernel"]

FloatArray = NDArray[np.float64]

#: Least road-user speed [m/s] the lag distance is divided by (a user at rest behind the
#: subject is 1 m per second of gap; one beside it gives a negative gap either way).
V_MIN = 1.0


@njit(error_model="numpy")  # the inlined _localise: numpy division
def _extent(params, x, y, heading, length, width, guess):  # type: ignore[no-untyped-def]
    """``(s_lo, s_hi, d_lo, d_hi, index)`` of the body box centred at ``(x, y)`` in the road
    frame of ``params`` (the box rotated by its heading relative to the road)."""
    s, d, idx = _localise(params, x, y, guess)
    rel = heading - _interp(params, C_H, s)
    hl = 0.5 * length
    hw = 0.5 * width
    ds = hl * abs(math.cos(rel)) + hw * abs(math.sin(rel))
    dd = hl * abs(math.sin(rel)) + hw * abs(math.cos(rel))
    return s - ds, s + ds, d - dd, d + dd, idx


@njit
def lag_margins_kernel(  # type: ignore[no-untyped-def]
    params,
    rear_boxes,
    front_boxes,
    users,
    speed,
    target_final,
    starts,
    limit,
    v_min,
    stretched,
    out,
    crossing,
):
    """Fill ``out (C, T)`` with the lag-gap margins [s] and ``crossing (C,)`` with each
    candidate's crossing step (-1: none), in place.

    Parameters
    ----------
    params
        The driver row of the cycle (its road block).
    rear_boxes, front_boxes
        The rearmost and the first unit's body box per candidate and step, ``(C, T, 5)``.
    users
        Road user boxes ``(Cu, T, N, 5)``; ``Cu`` is 1 (one forecast for all candidates) or
        ``C`` (a forecast per candidate). Boxes with a non-finite centre are absent.
    speed
        Each box's road user's speed ``(Cu, T, N)`` [m/s].
    target_final
        Lane row each candidate ends in, ``(C,)`` (row 0 the rightmost lane).
    starts
        Whether each candidate starts a lane change, ``(C,)`` (judged at step 0 when its rear
        unit is in the target lane already).
    limit, v_min
        The least lag time gap [s] and the least speed the lag distance is divided by [m/s].
    stretched
        The time [s] by which the user boxes are stretched forward at their speed
        (:func:`~roadtrain.tsp.traffic_forecast.stretch`), taken off here: the lag gap is
        measured to the true front bumpers.
    """
    n_c, n_t = rear_boxes.shape[0], rear_boxes.shape[1]
    n_u = users.shape[2]
    n_cu = users.shape[0]
    for c in range(n_c):
        crossing[c] = -1
        for t in range(n_t):
            out[c, t] = math.inf
        if not math.isfinite(rear_boxes[c, 0, 0]):
            continue
        k = int(target_final[c])
        guess = _global_index(params, rear_boxes[c, 0, 0], rear_boxes[c, 0, 1])
        tc = -1
        s_lo = s_hi = 0.0
        for t in range(n_t):
            if not math.isfinite(rear_boxes[c, t, 0]):
                break
            b = rear_boxes[c, t]
            lo, hi, d_lo, d_hi, guess = _extent(params, b[0], b[1], b[2], b[3], b[4], guess)
            s_mid = 0.5 * (lo + hi)
            right = _lane_centre(params, k, s_mid) - 0.5 * _lane_width(params, k, s_mid)
            left = _lane_centre(params, k, s_mid) + 0.5 * _lane_width(params, k, s_mid)
            inside = d_hi > right and d_lo < left
            if t == 0 and not (inside and starts[c]):
                if inside:
                    break  # a change under way is already in the target lane: no crossing
                continue
            if inside:
                tc = t
                s_lo = lo
                s_hi = hi
                break
        if tc < 0:
            continue
        crossing[c] = tc
        f = front_boxes[c, tc]
        _, s_front, _, _, _ = _extent(params, f[0], f[1], f[2], f[3], f[4], guess)
        cu = c if n_cu > 1 else 0
        worst = math.inf
        for n in range(n_u):
            box = users[cu, tc, n]
            if not math.isfinite(box[0]):
                continue
            v = speed[cu, tc, n]
            extra = v * stretched  # the inverse of ``stretch``
            u_lo, u_hi, ud_lo, ud_hi, _ = _extent(
                params,
                box[0] - 0.5 * extra * math.cos(box[2]),
                box[1] - 0.5 * extra * math.sin(box[2]),
                box[2],
                box[3] - extra,
                box[4],
                guess,
            )
            s_mid = 0.5 * (u_lo + u_hi)
            right = _lane_centre(params, k, s_mid) - 0.5 * _lane_width(params, k, s_mid)
            left = _lane_centre(params, k, s_mid) + 0.5 * _lane_width(params, k, s_mid)
            if not (ud_hi > right and ud_lo < left):
                continue  # not in the target lane
            if u_lo >= max(s_front, s_hi):
                continue  # ahead of the subject: a lead, not a lag vehicle
            gap = (s_lo - u_hi) / max(v, v_min)
            worst = min(worst, gap)
        out[c, tc] = worst - limit


def lag_gap_margins(
    params: FloatArray,
    unit_boxes: FloatArray,
    users: FloatArray,
    speed: FloatArray | None,
    target_final: NDArray[np.int64],
    limit: float,
    stretched: float = 0.0,
    starts: NDArray[np.bool_] | None = None,
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Lag-gap margins ``(C, T)`` [s] and crossing steps ``(C,)`` of every candidate (see the
    module docstring).

    Parameters
    ----------
    params
        The cycle's driver row (road block).
    unit_boxes
        The candidates' unit boxes ``(C, T, U, 5)``; the last unit is the rearmost.
    users
        Road user boxes ``(T, N, 5)`` or per candidate ``(C, T, N, 5)``, stretched forward by
        ``stretched`` [s] times their speed (:func:`~roadtrain.tsp.forecast_users`); the
        stretch is taken off again, so the lag gap is measured to the true front bumpers.
    speed
        Each box's road user's speed ``(T, N)`` or ``(C, T, N)`` [m/s]; ``None``: no speeds,
        so no road users are judged (every margin ``+inf``).
    target_final
        Lane row each candidate ends in ``(C,)``.
    limit
        The least lag time gap [s].
    starts
        Whether each candidate starts a lane change ``(C,)`` (default: none does).
    """
    n_c, n_t = unit_boxes.shape[:2]
    out = np.empty((n_c, n_t))
    crossing = np.empty(n_c, dtype=np.int64)
    rear = unit_boxes[:, :, -1, :]
    front = unit_boxes[:, :, 0, :]
    u = np.asarray(users, dtype=float)
    if speed is None or u.shape[-2] == 0:
        u = np.zeros((1, n_t, 0, 5))
        v = np.zeros((1, n_t, 0))
    else:
        v = np.asarray(speed, dtype=float)
        if u.ndim == 3:
            u = u[None]
            v = v[None]
    lag_margins_kernel(
        params,
        rear,
        front,
        np.ascontiguousarray(u),
        np.ascontiguousarray(v),
        np.ascontiguousarray(target_final, dtype=np.int64),
        np.zeros(n_c, np.int64) if starts is None else np.asarray(starts, dtype=np.int64),
        float(limit),
        V_MIN,
        float(stretched),
        out,
        crossing,
    )
    return out, crossing
