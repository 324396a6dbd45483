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
    C_X,
    C_Y,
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
    _locate,
)
from roadtrain.driver.kernel import _interp_at as _interp_at_k
from roadtrain.jit import njit

__all__ = [
    "road_margins",
    "road_margins_parallel",
    "road_margins_trig",
    "road_margins_trig_parallel",
    "fill_margins",
    "margins_and_terms",
    "heading_trig",
    "stretch_boxes_cs",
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
    trig = np.empty((2,) + poses.shape[:3])
    road_margins_trig(params, poses, box_geo, axle_geo, target_final, boxes, trig, road, corridor)


@njit(parallel=True)
def road_margins_parallel(  # type: ignore[no-untyped-def]
    params, poses, box_geo, axle_geo, target_final, boxes, road, corridor
):
    """:func:`road_margins` with the candidates on numba's threads (the same numbers)."""
    trig = np.empty((2,) + poses.shape[:3])
    first, ax_off, ax_half = _axles_by_unit(box_geo, axle_geo)
    start = _start_indices(params, poses, box_geo)
    for c in numba.prange(poses.shape[0]):
        _road_margins_of(
            c, params, poses, box_geo, first, ax_off, ax_half, target_final, start, boxes, trig,
            road, corridor,
        )  # fmt: skip


@njit
def road_margins_trig(  # type: ignore[no-untyped-def]
    params, poses, box_geo, axle_geo, target_final, boxes, trig, road, corridor
):
    """:func:`road_margins`, and ``trig (2, C, T, U)`` filled with the cos and sin of every
    unit box's heading (for the gap kernel, which then computes no heading again)."""
    first, ax_off, ax_half = _axles_by_unit(box_geo, axle_geo)
    start = _start_indices(params, poses, box_geo)
    for c in range(poses.shape[0]):
        _road_margins_of(
            c, params, poses, box_geo, first, ax_off, ax_half, target_final, start, boxes, trig,
            road, corridor,
        )  # fmt: skip


@njit(parallel=True)
def road_margins_trig_parallel(  # type: ignore[no-untyped-def]
    params, poses, box_geo, axle_geo, target_final, boxes, trig, road, corridor
):
    """:func:`road_margins_trig` with the candidates on numba's threads (the same numbers)."""
    first, ax_off, ax_half = _axles_by_unit(box_geo, axle_geo)
    start = _start_indices(params, poses, box_geo)
    for c in numba.prange(poses.shape[0]):
        _road_margins_of(
            c, params, poses, box_geo, first, ax_off, ax_half, target_final, start, boxes, trig,
            road, corridor,
        )  # fmt: skip


@njit
def _start_indices(params, poses, box_geo):  # type: ignore[no-untyped-def]
    """Per unit ``[nearest sample, x, y]`` of the first candidate's box centre at step 0 (the
    candidates start from one state, so the whole-road search is done once per unit)."""
    n_u = poses.shape[2]
    out = np.full((n_u, 3), math.nan)
    if poses.shape[0] == 0 or poses.shape[1] == 0:
        return out
    for u in range(n_u):
        psi = poses[0, 0, u, 2]
        cx = poses[0, 0, u, 0] + box_geo[u, 0] * math.cos(psi)
        cy = poses[0, 0, u, 1] + box_geo[u, 0] * math.sin(psi)
        out[u, 0] = _global_index(params, cx, cy)
        out[u, 1] = cx
        out[u, 2] = cy
    return out


@njit
def _localise_frame(params, px, py, guess):  # type: ignore[no-untyped-def]
    """:func:`~roadtrain.driver.kernel._localise` (the same arithmetic, bit for bit), also
    returning the sine and cosine of the road heading at the station it finds: ``(s, d,
    index, sin h_r, cos h_r)``. The road block's columns are addressed once (``bx``, ``by``:
    where the x and y columns start), not per sample read."""
    s, d, i, _, sh, ch = _localise_heading(params, px, py, guess, math.nan, 0.0, 1.0)
    return s, d, i, sh, ch


@njit(inline="always", error_model="numpy")
def _localise_heading(params, px, py, guess, h_prev, sh_prev, ch_prev):  # type: ignore[no-untyped-def]
    """:func:`_localise_frame` that also returns the road heading ``h_r`` [rad] it found, and
    takes the last one with its sine and cosine: when ``h_r`` is that same number (every
    straight piece of road), they are reused instead of computed again (the same bits):
    ``(s, d, index, h_r, sin h_r, cos h_r)``."""
    n = int(params[P_N])
    bx = int(params[P_ROAD]) + C_X * n
    by = int(params[P_ROAD]) + C_Y * n
    i = min(max(guess, 0), n - 1)
    best = (params[bx + i] - px) ** 2 + (params[by + i] - py) ** 2
    while i + 1 < n:
        nxt = (params[bx + i + 1] - px) ** 2 + (params[by + i + 1] - py) ** 2
        if not nxt < best:
            break
        i += 1
        best = nxt
    while i > 0:
        prv = (params[bx + i - 1] - px) ** 2 + (params[by + i - 1] - py) ** 2
        if not prv < best:
            break
        i -= 1
        best = prv
    s_best = params[P_S0] + i * params[P_DS]
    d_best = math.inf
    for j in (i - 1, i):
        if j < 0 or j + 1 >= n:
            continue
        ax, ay = params[bx + j], params[by + j]
        ex, ey = params[bx + j + 1] - ax, params[by + j + 1] - ay
        ll = ex * ex + ey * ey
        w = ((px - ax) * ex + (py - ay) * ey) / ll
        w = min(max(w, 0.0), 1.0)
        qx, qy = ax + w * ex, ay + w * ey
        dd = (px - qx) ** 2 + (py - qy) ** 2
        if dd < d_best:
            d_best = dd
            s_best = params[P_S0] + (j + w) * params[P_DS]
    i_s, w_s = _locate(params, s_best)
    h = _interp_at_k(params, C_H, i_s, w_s)
    x0, y0 = _interp_at_k(params, C_X, i_s, w_s), _interp_at_k(params, C_Y, i_s, w_s)
    if h == h_prev:
        sh = sh_prev
        ch = ch_prev
    else:
        sh = math.sin(h)
        ch = math.cos(h)
    d = -(px - x0) * sh + (py - y0) * ch
    return s_best, d, i, h, sh, ch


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


@njit(error_model="numpy")
def _road_margins_of(  # type: ignore[no-untyped-def]
    c, params, poses, box_geo, first, ax_off, ax_half, target_final, start, boxes, trig, road,
    corridor,
):  # fmt: skip
    """:func:`road_margins_trig` of candidate ``c``; ``start (U, 3)`` from
    :func:`_start_indices`."""
    n_t, n_u = poses.shape[1], poses.shape[2]
    nl = int(params[P_NL])
    guess = np.zeros(n_u, dtype=np.int64)
    # each unit's last road heading and its sine and cosine (reused while it repeats)
    h_last = np.full(n_u, math.nan)
    sh_last = np.zeros(n_u)
    ch_last = np.ones(n_u)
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
            trig[0, c, t, u] = cp
            trig[1, c, t, u] = sp
            if t == 0:
                if cx == start[u, 1] and cy == start[u, 2]:
                    # the first candidate's start: its whole-road search, done once
                    guess[u] = int(start[u, 0])
                else:
                    guess[u] = _global_index(params, cx, cy)
            # the road heading at s is the one _localise interpolates: its sine and cosine
            # are taken from there (the same numbers)
            s, d, idx, h, sh, ch = _localise_heading(
                params, cx, cy, guess[u], h_last[u], sh_last[u], ch_last[u]
            )
            guess[u] = idx
            h_last[u] = h
            sh_last[u] = sh
            ch_last[u] = ch
            if u == 0:
                s_ref = s
            i, w = _sample_at(params, s)
            nx = -sh
            ny = ch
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
    inputs = steer.reshape(steer.shape + (1,))
    for c in range(units_out.shape[0]):
        _fill_margins_of(c, units_out, axles_out, inputs, 0, road, corridor, gaps, limits, values)


@njit
def _fill_margins_of(  # type: ignore[no-untyped-def]
    c, units_out, axles_out, inputs, steer_col, road, corridor, gaps, limits, values
):
    """:func:`fill_margins` of candidate ``c``, the road-wheel angle in column ``steer_col``
    of ``inputs (C, T, n)``."""
    n_t, n_u = units_out.shape[1], units_out.shape[2]
    n_a = axles_out.shape[2]
    a_lim, g_margin, e_margin = limits[0], limits[1], limits[2]
    d_max, r_max, mu, dt = limits[3], limits[4], limits[5], limits[6]
    k0 = steer_col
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
            rate = (inputs[c, k, k0] - inputs[c, k - 1, k0]) / dt
        else:
            rate = 0.0
        values[c, 0, t] = a_lim - ay
        values[c, 1, t] = road[c, t] - e_margin
        values[c, 2, t] = corridor[c, t] - e_margin
        values[c, 3, t] = gap - g_margin
        values[c, 4, t] = d_max - abs(inputs[c, t, k0])
        values[c, 5, t] = r_max - abs(rate)
        values[c, 6, t] = 1.0 - use


@njit
def margins_and_terms(  # type: ignore[no-untyped-def]
    units_out, axles_out, inputs, xs, nq, road, corridor, gaps, braking, lag, limits, values,
    terms, violated,
):  # fmt: skip
    """The margins of :func:`fill_margins` and the terms of :func:`cost_terms` in one pass.

    ``inputs (C, T, n_inputs)`` (road-wheel angle in column 0) and ``xs (C, T, n_states)``
    (speed in column ``nq``) as recorded; ``braking (C, T)`` [m/s^2] is the hardest braking a
    candidate imposes (follower-braking margin ``limits[7] - braking``, ``limits[7]`` the
    comfortable deceleration) and ``lag (C, T)`` [s] the lag-gap margins, copied to row 8.
    ``limits`` is that of :func:`fill_margins` followed by the comfortable deceleration.
    Fills ``values (C, K, T)``, ``terms (C, 4)`` and ``violated (C,)`` in place, the same
    numbers as :func:`fill_margins`, then :func:`cost_terms` on the full margins.
    """
    n_t = units_out.shape[1]
    comfortable = limits[7]
    for c in range(units_out.shape[0]):
        _fill_margins_of(c, units_out, axles_out, inputs, 0, road, corridor, gaps, limits, values)
        for t in range(n_t):
            values[c, 7, t] = comfortable - braking[c, t]
            values[c, 8, t] = lag[c, t]
        _cost_terms_of(c, xs, nq, units_out, 7, values, gaps, limits[6], terms, violated)


@njit(error_model="numpy")  # the inlined _localise: numpy division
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
def heading_trig(boxes, cs, sn):  # type: ignore[no-untyped-def]
    """Fill ``cs, sn (T, M)`` with the cos and sin of the headings of boxes ``(T, M, 5)``."""
    for t in range(boxes.shape[0]):
        for m in range(boxes.shape[1]):
            cs[t, m] = math.cos(boxes[t, m, 2])
            sn[t, m] = math.sin(boxes[t, m, 2])


@njit
def stretch_boxes_cs(boxes, speed, time_gap, cs, sn, out, rad):  # type: ignore[no-untyped-def]
    """:func:`stretch_boxes` with the cos and sin of the headings ``cs, sn (T, M)`` given (the
    same numbers), also filling ``rad (T, M)`` with the stretched boxes' half diagonals [m] (as
    the gap kernel computes them)."""
    n_t, n_m = boxes.shape[0], boxes.shape[1]
    for t in range(n_t):
        for m in range(n_m):
            extra = speed[t, m] * time_gap[m]
            out[t, m, 0] = boxes[t, m, 0] + 0.5 * extra * cs[t, m]
            out[t, m, 1] = boxes[t, m, 1] + 0.5 * extra * sn[t, m]
            out[t, m, 2] = boxes[t, m, 2]
            out[t, m, 3] = boxes[t, m, 3] + extra
            out[t, m, 4] = boxes[t, m, 4]
            rad[t, m] = 0.5 * math.sqrt(out[t, m, 3] ** 2 + out[t, m, 4] ** 2)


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
    sp = speed.reshape(speed.shape + (1,))
    a = ay.reshape(ay.shape + (1,))
    for c in range(speed.shape[0]):
        _cost_terms_of(c, sp, 0, a, 0, values, gaps, dt, out, violated)


@njit
def _cost_terms_of(  # type: ignore[no-untyped-def]
    c, xs, v_col, units_out, ay_col, values, gaps, dt, out, violated
):
    """:func:`cost_terms` of candidate ``c``: the speed in column ``v_col`` of ``xs (C, T,
    .)``, the lateral accelerations in column ``ay_col`` of ``units_out (C, T, U, .)``."""
    n_t = xs.shape[1]
    n_u = units_out.shape[2]
    n_k = values.shape[1]
    dist = 0.0
    for t in range(1, n_t):
        dist += 0.5 * (xs[c, t, v_col] + xs[c, t - 1, v_col])
    out[c, 0] = dist * dt
    acc2 = 0.0
    n_j = n_t - 2
    for t in range(n_j):
        a0 = (xs[c, t + 1, v_col] - xs[c, t, v_col]) / dt
        a1 = (xs[c, t + 2, v_col] - xs[c, t + 1, v_col]) / dt
        jerk = (a1 - a0) / dt
        acc2 += jerk * jerk
    out[c, 1] = math.sqrt(acc2 / n_j) if n_j > 0 else 0.0
    peak = 0.0
    low = math.inf
    for t in range(n_t):
        for u in range(n_u):
            # NaN (a diverged candidate) wins, as in numpy's max and min
            a = abs(units_out[c, t, u, ay_col])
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
