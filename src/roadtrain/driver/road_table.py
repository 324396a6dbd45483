"""The road block of the driver's parameter row: its layout, interpolation and localisation.

Part of the driver's compiled hot path (:mod:`roadtrain.driver.kernel`, which documents the
whole row): the header entries the road block needs (``P_N`` samples, ``P_NL`` lanes, station
step ``P_DS`` and first station ``P_S0`` [m], where the block starts, ``P_ROAD``) and its
columns (``C_*``: x, y [m], heading [rad], curvature [1/m], grade [rad], then the lane-centre
offsets and lane widths [m] of each lane, right to left, and the index of the next sample with
nonzero curvature). Stations are interpolated linearly on the uniform grid and clamped to its
ends; a point is localised by a local nearest-sample search from a guess and the foot of the
perpendicular on the neighbouring pieces.
"""

from __future__ import annotations

import math

from roadtrain.jit import njit

__all__ = ["P_N", "P_NL", "P_DS", "P_S0", "P_ROAD", "C_X", "C_Y", "C_H", "C_K", "C_GRADE",
           "C_LANES"]  # fmt: skip

P_N, P_NL, P_DS, P_S0, P_ROAD = 0, 1, 2, 3, 4

# road block columns
C_X, C_Y, C_H, C_K, C_GRADE = range(5)
C_LANES = 5


@njit(error_model="numpy")
def _col(params, col, i):  # type: ignore[no-untyped-def]
    n = int(params[P_N])
    return params[int(params[P_ROAD]) + col * n + i]


@njit(error_model="numpy")
def _next_curved(params, i):  # type: ignore[no-untyped-def]
    """Index of the first sample ``>= i`` with nonzero curvature (``n``: none)."""
    n = int(params[P_N])
    if i >= n:
        return n
    return int(_col(params, C_LANES + 2 * int(params[P_NL]), max(i, 0)))


@njit(error_model="numpy")
def _straight_between(params, s_lo, s_hi):  # type: ignore[no-untyped-def]
    """Whether every sample the curvature interpolation reads on ``[s_lo, s_hi]`` is zero."""
    n = int(params[P_N])
    i_lo = int(math.floor((s_lo - params[P_S0]) / params[P_DS]))
    i_hi = int(math.floor((s_hi - params[P_S0]) / params[P_DS])) + 1
    i_lo = min(max(i_lo, 0), n - 1)
    i_hi = min(max(i_hi, 0), n - 1)
    return _next_curved(params, i_lo) > i_hi


@njit(error_model="numpy")
def _interp(params, col, s):  # type: ignore[no-untyped-def]
    """Column ``col`` of the road block at station ``s`` (linear, clamped to the ends)."""
    n = int(params[P_N])
    u = (s - params[P_S0]) / params[P_DS]
    if u <= 0.0:
        return _col(params, col, 0)
    if u >= n - 1:
        return _col(params, col, n - 1)
    i = int(math.floor(u))
    w = u - i
    return (1.0 - w) * _col(params, col, i) + w * _col(params, col, i + 1)


@njit(error_model="numpy")
def _locate(params, s):  # type: ignore[no-untyped-def]
    """Sample ``i`` and weight ``w`` of station ``s`` for :func:`_interp_at` (``i = -1``: before
    the first sample, ``i = n - 1``: at or after the last), located once for several columns."""
    n = int(params[P_N])
    u = (s - params[P_S0]) / params[P_DS]
    if u <= 0.0:
        return -1, 0.0
    if u >= n - 1:
        return n - 1, 0.0
    i = int(math.floor(u))
    return i, u - i


@njit(error_model="numpy")
def _interp_at(params, col, i, w):  # type: ignore[no-untyped-def]
    """:func:`_interp` of column ``col`` at the sample and weight from :func:`_locate` (the
    same arithmetic, bit for bit)."""
    if i < 0:
        return _col(params, col, 0)
    if i >= int(params[P_N]) - 1:
        return _col(params, col, i)
    return (1.0 - w) * _col(params, col, i) + w * _col(params, col, i + 1)


@njit(inline="always", error_model="numpy")
def _point(params, s, d):  # type: ignore[no-untyped-def]
    """Earth-fixed point at station ``s``, left offset ``d`` of the reference line."""
    i, w = _locate(params, s)
    h = _interp_at(params, C_H, i, w)
    x = _interp_at(params, C_X, i, w)
    y = _interp_at(params, C_Y, i, w)
    return x - d * math.sin(h), y + d * math.cos(h)


@njit(error_model="numpy")
def _dist2(params, k, px, py):  # type: ignore[no-untyped-def]
    return (_col(params, C_X, k) - px) ** 2 + (_col(params, C_Y, k) - py) ** 2


@njit(inline="always", error_model="numpy")
def _localise(params, px, py, guess):  # type: ignore[no-untyped-def]
    """Station, left offset and nearest sample index of ``(px, py)``; local search from guess."""
    n = int(params[P_N])
    i = min(max(guess, 0), n - 1)

    best = _dist2(params, i, px, py)
    while i + 1 < n and _dist2(params, i + 1, px, py) < best:
        i += 1
        best = _dist2(params, i, px, py)
    while i > 0 and _dist2(params, i - 1, px, py) < best:
        i -= 1
        best = _dist2(params, i, px, py)
    # foot of the perpendicular on the better of the two neighbouring pieces
    s_best = params[P_S0] + i * params[P_DS]
    d_best = math.inf
    for j in (i - 1, i):
        if j < 0 or j + 1 >= n:
            continue
        ax, ay = _col(params, C_X, j), _col(params, C_Y, j)
        bx, by = _col(params, C_X, j + 1), _col(params, C_Y, j + 1)
        ex, ey = bx - ax, by - ay
        ll = ex * ex + ey * ey
        w = ((px - ax) * ex + (py - ay) * ey) / ll
        w = min(max(w, 0.0), 1.0)
        qx, qy = ax + w * ex, ay + w * ey
        dd = (px - qx) ** 2 + (py - qy) ** 2
        if dd < d_best:
            d_best = dd
            s_best = params[P_S0] + (j + w) * params[P_DS]
    i_s, w_s = _locate(params, s_best)
    h = _interp_at(params, C_H, i_s, w_s)
    x0, y0 = _interp_at(params, C_X, i_s, w_s), _interp_at(params, C_Y, i_s, w_s)
    d = -(px - x0) * math.sin(h) + (py - y0) * math.cos(h)
    return s_best, d, i


@njit(inline="always", error_model="numpy")
def _global_index(params, px, py):  # type: ignore[no-untyped-def]
    n = int(params[P_N])
    best = math.inf
    k = 0
    for i in range(n):
        dd = (_col(params, C_X, i) - px) ** 2 + (_col(params, C_Y, i) - py) ** 2
        if dd < best:
            best = dd
            k = i
    return k


@njit(error_model="numpy")
def _lane_centre(params, lane, s):  # type: ignore[no-untyped-def]
    return _interp(params, C_LANES + lane, s)


@njit(error_model="numpy")
def _lane_width(params, lane, s):  # type: ignore[no-untyped-def]
    return _interp(params, C_LANES + int(params[P_NL]) + lane, s)
