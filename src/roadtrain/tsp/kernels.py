"""Compiled geometry of the candidates: unit boxes, and every corner and axle end against the
lane and road edges (road block of the driver row, :mod:`roadtrain.driver.kernel`).

Each unit's box centre is localised on the sampled reference line (local search from the
previous step, as the driver localises itself); its corners and axle ends are placed in the road
frame at that station, ``d = d_c + (-sin h_r, cos h_r) . (p - c)``: exact on straight road, off
by ``r^2 / (2 R)`` on a curve of radius ``R`` for a point ``r`` from the centre (2.5 cm for a
7 m half body on R = 1000 m, below the default edge margin's resolution).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from roadtrain.driver.kernel import (
    C_H,
    C_LANES,
    P_DS,
    P_N,
    P_NL,
    P_ROAD,
    P_S0,
    _global_index,
    _interp,
    _lane_centre,
    _lane_width,
    _localise,
)
from roadtrain.jit import njit

__all__ = [
    "road_margins",
    "road_margins_parallel",
    "fill_margins",
    "unit_frenet",
    "stretch_boxes",
    "cost_terms",
]


@njit
def _lane_of(params, s, d):  # type: ignore[no-untyped-def]
    """Row of the lane holding offset ``d`` at ``s`` (-1 right of the road, NL left of it)."""
    nl = int(params[P_NL])
    for k in range(nl):
        c = _lane_centre(params, k, s)
        w = _lane_width(params, k, s)
        if d < c + 0.5 * w:
            if d >= c - 0.5 * w:
                return k
            return k - 1 if k == 0 else k
    return nl


@njit
def _interp_at(params, col, i, w):  # type: ignore[no-untyped-def]
    """Column ``col`` of the road block at sample ``i`` plus fraction ``w`` (from
    :func:`_sample_at`), the arithmetic of :func:`~roadtrain.driver.kernel._interp`."""
    n = int(params[P_N])
    base = int(params[P_ROAD]) + col * n
    if w < 0.0:
        return params[base + i]
    return (1.0 - w) * params[base + i] + w * params[base + i + 1]


@njit
def _sample_at(params, s):  # type: ignore[no-untyped-def]
    """Sample index and fraction of station ``s`` (``w < 0``: clamped to the end sample ``i``),
    so that several columns are interpolated at one station with one index computation."""
    n = int(params[P_N])
    u = (s - params[P_S0]) / params[P_DS]
    if u <= 0.0:
        return 0, -1.0
    if u >= n - 1:
        return n - 1, -1.0
    i = int(math.floor(u))
    return i, u - i


@njit
def road_margins(  # type: ignore[no-untyped-def]
    params, poses, box_geo, axle_geo, target_final, boxes, road, corridor
):
    """Fill ``boxes (C, T, U, 5)``, ``road (C, T)`` and ``corridor (C, T)`` [m] in place.

    Parameters
    ----------
    params
        The driver row of the cycle (its road block).
    poses
        CoG pose of every unit, ``(C, T, U, 3)`` ``[X, Y, psi]``.
    box_geo
        Per unit ``[centre ahead of the CoG, length, width]`` [m], ``(U, 3)``.
    axle_geo
        Per axle ``[unit, x ahead of the CoG, half track]`` [-, m, m], ``(A, 3)``.
    target_final
        Lane row each candidate ends in, ``(C,)``.
    boxes, road, corridor
        Outputs: unit boxes; least margin of any corner or axle end inside the road edges;
        least margin inside the corridor of lanes the candidate may use (the lanes touched at
        the start and the final lane, and those between).

    Only the extreme points matter: a point ``(a, b)`` of a unit's frame (``a`` ahead of the
    box centre, ``b`` to the left) lies at ``d = d_c + a sin(psi - h_r) + b cos(psi - h_r)``
    across the road, so the corners reach ``d_c +- (l/2 |sin| + w/2 |cos|)`` and the ends of an
    axle ``d_c + a_k sin +- t_k |cos|``; the margins are those of every corner and axle end
    (equal to checking each point, to round-off).
    """
    first, ax_off, ax_half = _axles_by_unit(box_geo, axle_geo)
    for c in range(poses.shape[0]):
        _road_margins_of(
            c, params, poses, box_geo, first, ax_off, ax_half, target_final, boxes, road,
            corridor,
        )  # fmt: skip


@njit(parallel=True)
def road_margins_parallel(  # type: ignore[no-untyped-def]
    params, poses, box_geo, axle_geo, target_final, boxes, road, corridor
):
    """:func:`road_margins` with the candidates on numba's threads (the same numbers)."""
    first, ax_off, ax_half = _axles_by_unit(box_geo, axle_geo)
    for c in numba.prange(poses.shape[0]):
        _road_margins_of(
            c, params, poses, box_geo, first, ax_off, ax_half, target_final, boxes, road,
            corridor,
        )  # fmt: skip


@njit
def _axles_by_unit(box_geo, axle_geo):  # type: ignore[no-untyped-def]
    """The axles of unit ``u`` at ``first[u] : first[u + 1]``: their offsets ahead of the box
    centre and half tracks [m]."""
    n_u = box_geo.shape[0]
    n_a = axle_geo.shape[0]
    first = np.zeros(n_u + 1, dtype=np.int64)
    for k in range(n_a):
        first[int(axle_geo[k, 0]) + 1] += 1
    for u in range(n_u):
        first[u + 1] += first[u]
    ax_off = np.empty(n_a)
    ax_half = np.empty(n_a)
    fill = first[:n_u].copy()
    for k in range(n_a):
        u = int(axle_geo[k, 0])
        ax_off[fill[u]] = axle_geo[k, 1] - box_geo[u, 0]
        ax_half[fill[u]] = axle_geo[k, 2]
        fill[u] += 1
    return first, ax_off, ax_half


@njit
def _road_margins_of(  # type: ignore[no-untyped-def]
    c, params, poses, box_geo, first, ax_off, ax_half, target_final, boxes, road, corridor
):
    """:func:`road_margins` of candidate ``c``."""
    n_t, n_u = poses.shape[1], poses.shape[2]
    nl = int(params[P_NL])
    guess = np.zeros(n_u, dtype=np.int64)
    lo = nl
    hi = -1
    for t in range(n_t):
        m_road = math.inf
        d_min = math.inf
        d_max = -math.inf
        s_ref = 0.0
        for u in range(n_u):
            psi = poses[c, t, u, 2]
            cp = math.cos(psi)
            sp = math.sin(psi)
            cx = poses[c, t, u, 0] + box_geo[u, 0] * cp
            cy = poses[c, t, u, 1] + box_geo[u, 0] * sp
            boxes[c, t, u, 0] = cx
            boxes[c, t, u, 1] = cy
            boxes[c, t, u, 2] = psi
            boxes[c, t, u, 3] = box_geo[u, 1]
            boxes[c, t, u, 4] = box_geo[u, 2]
            if t == 0:
                guess[u] = _global_index(params, cx, cy)
            s, d, idx = _localise(params, cx, cy, guess[u])
            guess[u] = idx
            if u == 0:
                s_ref = s
            i, w = _sample_at(params, s)
            hr = _interp_at(params, C_H, i, w)
            nx = -math.sin(hr)
            ny = math.cos(hr)
            # sin and cos of the heading relative to the road (projections on its normal)
            sr = nx * cp + ny * sp
            cr = ny * cp - nx * sp
            acr = abs(cr)
            reach = 0.5 * box_geo[u, 1] * abs(sr) + 0.5 * box_geo[u, 2] * acr
            hi_u = reach
            lo_u = -reach
            for k in range(first[u], first[u + 1]):
                along = ax_off[k] * sr
                across = ax_half[k] * acr
                hi_u = max(hi_u, along + across)
                lo_u = min(lo_u, along - across)
            # road edges: lane centres then widths, lanes right to left
            right = _interp_at(params, C_LANES, i, w) - 0.5 * _interp_at(params, C_LANES + nl, i, w)
            left = _interp_at(params, C_LANES + nl - 1, i, w) + 0.5 * _interp_at(
                params, C_LANES + 2 * nl - 1, i, w
            )
            top = d + hi_u
            bottom = d + lo_u
            m_road = min(m_road, left - top, bottom - right)
            d_min = min(d_min, bottom)
            d_max = max(d_max, top)
        road[c, t] = m_road
        if t == 0:
            lo = min(_lane_of(params, s_ref, d_min), int(target_final[c]))
            hi = max(_lane_of(params, s_ref, d_max), int(target_final[c]))
            lo = min(max(lo, 0), nl - 1)
            hi = min(max(hi, 0), nl - 1)
        i, w = _sample_at(params, s_ref)
        e_right = _interp_at(params, C_LANES + lo, i, w) - 0.5 * _interp_at(
            params, C_LANES + nl + lo, i, w
        )
        e_left = _interp_at(params, C_LANES + hi, i, w) + 0.5 * _interp_at(
            params, C_LANES + nl + hi, i, w
        )
        corridor[c, t] = min(e_left - d_max, d_min - e_right)


@njit
def fill_margins(  # type: ignore[no-untyped-def]
    units_out, axles_out, steer, road, corridor, gaps, limits, values
):
    """Fill the margins ``values (C, K, T)`` of :mod:`roadtrain.tsp.constraints` in place.

    ``units_out (C, T, U, .)`` and ``axles_out (C, T, A, .)`` are the recorded model outputs
    (lateral acceleration in unit column 7; ``F_x, F_y, F_z`` in axle columns 1-3), ``steer
    (C, T)`` the road-wheel angle [rad], ``road`` / ``corridor (C, T)`` the corner and axle-end
    margins [m], ``gaps (C, T, U)`` each unit's least gap to a road user [m]; ``limits`` holds
    ``[lateral limit, gap margin, edge margin, max steer, max steer rate, friction, dt]``. The
    steering rate is the backward difference (the first step takes the second's).
    """
    n_c, n_t, n_u = units_out.shape[0], units_out.shape[1], units_out.shape[2]
    n_a = axles_out.shape[2]
    a_lim, g_margin, e_margin = limits[0], limits[1], limits[2]
    d_max, r_max, mu, dt = limits[3], limits[4], limits[5], limits[6]
    for c in range(n_c):
        for t in range(n_t):
            ay = 0.0
            gap = math.inf
            for u in range(n_u):
                ay = max(ay, abs(units_out[c, t, u, 7]))
                gap = min(gap, gaps[c, t, u])
            use = -math.inf
            for a in range(n_a):
                fz = max(axles_out[c, t, a, 3], 1.0)
                fx = axles_out[c, t, a, 1]
                fy = axles_out[c, t, a, 2]
                use = max(use, math.sqrt(fx * fx + fy * fy) / (mu * fz))
            if n_t > 1:
                k = t if t > 0 else 1
                rate = (steer[c, k] - steer[c, k - 1]) / dt
            else:
                rate = 0.0
            values[c, 0, t] = a_lim - ay
            values[c, 1, t] = road[c, t] - e_margin
            values[c, 2, t] = corridor[c, t] - e_margin
            values[c, 3, t] = gap - g_margin
            values[c, 4, t] = d_max - abs(steer[c, t])
            values[c, 5, t] = r_max - abs(rate)
            values[c, 6, t] = 1.0 - use


@njit
def unit_frenet(params, boxes, frenet):  # type: ignore[no-untyped-def]
    """Fill ``frenet (C, T, U, 3)`` with each unit box centre's station [m], left offset [m]
    and heading relative to the road [rad] on the road block of ``params``, from ``boxes
    (C, T, U, 5)`` (localised as in :func:`road_margins`: local search from the last step)."""
    n_c, n_t, n_u = boxes.shape[0], boxes.shape[1], boxes.shape[2]
    for c in range(n_c):
        for u in range(n_u):
            guess = _global_index(params, boxes[c, 0, u, 0], boxes[c, 0, u, 1])
            for t in range(n_t):
                s, d, guess = _localise(params, boxes[c, t, u, 0], boxes[c, t, u, 1], guess)
                frenet[c, t, u, 0] = s
                frenet[c, t, u, 1] = d
                frenet[c, t, u, 2] = boxes[c, t, u, 2] - _interp(params, C_H, s)


@njit
def stretch_boxes(boxes, speed, time_gap, out):  # type: ignore[no-untyped-def]
    """Fill ``out (T, M, 5)`` with the boxes ``(T, M, 5)`` stretched forward by ``speed (T, M)
    * time_gap (M,)`` [m]: the centre moves half that along the heading and the length grows
    by it, so the rear stays (:func:`~roadtrain.tsp.traffic_forecast.stretch`)."""
    n_t, n_m = boxes.shape[0], boxes.shape[1]
    for t in range(n_t):
        for m in range(n_m):
            extra = speed[t, m] * time_gap[m]
            h = boxes[t, m, 2]
            out[t, m, 0] = boxes[t, m, 0] + 0.5 * extra * math.cos(h)
            out[t, m, 1] = boxes[t, m, 1] + 0.5 * extra * math.sin(h)
            out[t, m, 2] = h
            out[t, m, 3] = boxes[t, m, 3] + extra
            out[t, m, 4] = boxes[t, m, 4]


@njit
def cost_terms(speed, ay, values, gaps, dt, out, violated):  # type: ignore[no-untyped-def]
    """The arbiter's per-candidate terms in one pass (:mod:`roadtrain.tsp.arbiter`).

    From the speed ``(C, T)`` [m/s], the units' lateral accelerations ``(C, T, U)`` [m/s^2],
    the margins ``values (C, K, T)`` and the unit gaps ``(C, T, U)`` [m], fill ``out (C, 4)``
    with the distance covered (trapezoid rule) [m], the rms jerk (second difference of the
    speed over ``dt`` [s]) [m/s^3], the peak ``|a_y|`` of any unit [m/s^2] and the least gap
    [m] (NaN if any value is, as numpy's max and min), and ``violated (C,)`` with whether any
    margin is negative (a NaN margin counts as met, as ``values < 0`` does).
    """
    n_c, n_t = speed.shape[0], speed.shape[1]
    n_u = ay.shape[2]
    n_k = values.shape[1]
    for c in range(n_c):
        dist = 0.0
        for t in range(1, n_t):
            dist += 0.5 * (speed[c, t] + speed[c, t - 1])
        out[c, 0] = dist * dt
        acc2 = 0.0
        n_j = n_t - 2
        for t in range(n_j):
            a0 = (speed[c, t + 1] - speed[c, t]) / dt
            a1 = (speed[c, t + 2] - speed[c, t + 1]) / dt
            jerk = (a1 - a0) / dt
            acc2 += jerk * jerk
        out[c, 1] = math.sqrt(acc2 / n_j) if n_j > 0 else 0.0
        peak = 0.0
        low = math.inf
        for t in range(n_t):
            for u in range(n_u):
                # NaN (a diverged candidate) wins, as in numpy's max and min
                a = abs(ay[c, t, u])
                if a != a:
                    peak = math.nan
                elif a > peak:
                    peak = a
                g = gaps[c, t, u]
                if g != g:
                    low = math.nan
                elif g < low:
                    low = g
        out[c, 2] = peak
        out[c, 3] = low
        bad = False
        for k in range(n_k):
            for t in range(n_t):
                if values[c, k, t] < 0.0:
                    bad = True
        violated[c] = bad
