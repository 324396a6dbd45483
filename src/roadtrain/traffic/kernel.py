"""The compiled step of the emulated traffic: neighbours, IDM, MOBIL, lane changes, integration.

One ``numba.njit`` function advances every road user by one time step in lane coordinates
(station of the front bumper, lane index counted from the right, lane-change progress). Obstacles
(the subject vehicle's unit boxes) take part in the neighbour search but are not moved. The
neighbour search sorts the entities by station once per step and looks up each one's leader and
follower in its lane lists (O((n + m) log(n + m)) per step; the all-pairs search it replaces is
kept as the reference, :func:`neighbours_all_pairs`).

Integration is the ballistic scheme of Treiber and Kanagaraj (2015, Physica A 419, eq. 8): positions
advance with ``v dt + a dt^2 / 2`` and a vehicle that would reverse stops where its speed reaches 0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from roadtrain.jit import njit
from roadtrain.traffic.idm import idm_formula

__all__ = [
    "step_kernel",
    "idm_rollout_kernel",
    "lane_index",
    "neighbours_all_pairs",
    "neighbours_sorted",
    "FAR",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Gap used for "no leader" [m]: far enough for the IDM interaction term to vanish.
FAR = 1.0e9

# The helpers are compiled as functions of their own, not inlined at numba's IR level
# (inline="always"): numba then types and lowers each once, and LLVM still inlines them where it
# pays. Measured on a fresh cache (50 vehicles, 2 cores under load, two runs each): the first step
# compiles in 28-36 s instead of 36-58 s, and the emulation steps 2-3x faster.
_idm = njit(idm_formula)

# Parameter columns (roadtrain.traffic.population.PARAMETER_COLUMNS).
V0, TH, S0, AMAX, B, DELTA, POL, ATH, BSAFE, BIAS, DUR = range(11)


@njit
def _acc(p: FloatArray, i: int, v: float, gap: float, v_lead: float) -> float:
    if gap <= 1e-3:
        gap = 1e-3
    return _idm(v, gap, v - v_lead, p[i, V0], p[i, TH], p[i, S0], p[i, AMAX], p[i, B], p[i, DELTA])


@njit
def _car_following(
    i: int,
    n: int,
    v: FloatArray,
    p: FloatArray,
    base: int,
    target_lane: int,
    lead: IntArray,
    lead_ds: FloatArray,
    length: FloatArray,
    o_len: FloatArray,
    o_v: FloatArray,
) -> float:
    """IDM acceleration of road user ``i`` [m/s^2]: free road, then the leader in its own lane
    (k = 1) and, while changing, the leader in the target lane too; the stricter one wins."""
    a_now = _idm(v[i], FAR, 0.0, p[i, V0], p[i, TH], p[i, S0], p[i, AMAX], p[i, B],
                 p[i, DELTA])  # fmt: skip
    for k in (1, target_lane - base):
        j = lead[k]
        if j >= 0:
            lj = length[j] if j < n else o_len[j - n]
            vj = v[j] if j < n else o_v[j - n]
            a_k = _acc(p, i, v[i], lead_ds[k] - lj, vj)
            if a_k < a_now:
                a_now = a_k
    return a_now


@njit
def neighbours_all_pairs(
    i: int,
    s: FloatArray,
    lane: NDArray[np.int64],
    target: NDArray[np.int64],
    active: NDArray[np.bool_],
    o_s: FloatArray,
    o_lo: NDArray[np.int64],
    o_hi: NDArray[np.int64],
    ring: float,
    base: int,
    lead: NDArray[np.int64],
    lead_ds: FloatArray,
    foll: NDArray[np.int64],
    foll_ds: FloatArray,
) -> None:
    """Nearest entity ahead and behind ``i`` in lanes ``base .. base + 2`` (index -1: none).

    Entities ``j < n`` are road users, ``j >= n`` obstacles ``j - n``; ``ds`` compares fronts.
    The reference search over all pairs, O(n (n + m)) per step; the kernels use the lane-sorted
    search (:func:`lane_index`, :func:`neighbours_sorted`), which gives the same result.
    """
    n = s.shape[0]
    m = o_s.shape[0]
    for k in range(3):
        lead[k] = -1
        foll[k] = -1
        lead_ds[k] = np.inf
        foll_ds[k] = -np.inf
    for j in range(n + m):
        if j == i:
            continue
        if j < n:
            if not active[j]:
                continue
            sj = s[j]
            lo = min(lane[j], target[j])
            hi = max(lane[j], target[j])
        else:
            sj = o_s[j - n]
            lo = o_lo[j - n]
            hi = o_hi[j - n]
        ds = sj - s[i]
        if ring > 0.0:
            if ds > 0.5 * ring:
                ds -= ring
            elif ds <= -0.5 * ring:
                ds += ring
        ahead = ds > 0.0 or (ds == 0.0 and j > i)
        for k in range(3):
            ln = base + k
            if ln < lo or ln > hi:
                continue
            if ahead:
                if ds < lead_ds[k]:
                    lead_ds[k] = ds
                    lead[k] = j
            elif ds > foll_ds[k]:
                foll_ds[k] = ds
                foll[k] = j


@njit
def _gap(sj: float, si: float, ring: float) -> float:
    """Front-to-front distance ``sj - si`` [m], wrapped to ``(-ring/2, ring/2]`` on a ring."""
    ds = sj - si
    if ring > 0.0:
        if ds > 0.5 * ring:
            ds -= ring
        elif ds <= -0.5 * ring:
            ds += ring
    return ds


@njit
def lane_index(
    s: FloatArray,
    lane: IntArray,
    target: IntArray,
    active: NDArray[np.bool_],
    o_s: FloatArray,
    o_lo: IntArray,
    o_hi: IntArray,
) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """Entities of every lane sorted by station, for :func:`neighbours_sorted` (once per step).

    Returns ``rank`` (position of each entity in the stable sort by station, so equal stations
    keep the index order), ``members[slot, :count[slot]]`` (the entities touching lane
    ``slot - 1``, in rank order), ``count`` and ``upto[slot, r]``, the number of members of the
    slot of rank at most ``r`` (so an entity's place in any lane is a look-up). Slots
    cover lanes -1 .. (highest lane or target of an active road user) + 1, the lanes any search
    asks for; obstacles are clipped to them.
    """
    n = s.shape[0]
    m = o_s.shape[0]
    top = 0
    for i in range(n):
        if active[i]:
            top = max(top, lane[i], target[i])
    n_slots = top + 3  # lanes -1 .. top + 1
    stations = np.empty(n + m)
    stations[:n] = s
    stations[n:] = o_s
    order = np.argsort(stations, kind="mergesort")
    rank = np.empty(n + m, dtype=np.int64)
    members = np.empty((n_slots, n + m), dtype=np.int64)
    count = np.zeros(n_slots, dtype=np.int64)
    # upto[slot, r]: members of the slot with rank <= r (position lookup without a search)
    upto = np.empty((n_slots, n + m), dtype=np.int64)
    for r in range(n + m):
        j = order[r]
        rank[j] = r
        lo = 0
        hi = -1
        if j < n:
            if active[j]:
                lo = min(lane[j], target[j])
                hi = max(lane[j], target[j])
        else:
            lo = o_lo[j - n]
            hi = o_hi[j - n]
        lo = max(lo, -1)
        hi = min(hi, top + 1)
        for ln in range(lo, hi + 1):
            slot = ln + 1
            members[slot, count[slot]] = j
            count[slot] += 1
        for slot in range(n_slots):
            upto[slot, r] = count[slot]
    return rank, members, count, upto


@njit
def neighbours_sorted(
    i: int,
    s: FloatArray,
    o_s: FloatArray,
    ring: float,
    base: int,
    rank: IntArray,
    members: IntArray,
    count: IntArray,
    upto: IntArray,
    lead: IntArray,
    lead_ds: FloatArray,
    foll: IntArray,
    foll_ds: FloatArray,
) -> None:
    """As :func:`neighbours_all_pairs`, from the lane lists of :func:`lane_index`.

    In each lane the leader is the next entity after ``i`` in station order (cyclically on a
    ring, if within half the ring) and the follower the previous one; the place of ``i`` in each
    lane list is looked up in ``upto``, so the cost per lane is O(1) instead of O(n). Entities at
    exactly the same gap are resolved to the lowest index, as the all-pairs search does.
    """
    n = s.shape[0]
    si = s[i]
    ri = rank[i]
    for k in range(3):
        lead[k] = -1
        foll[k] = -1
        lead_ds[k] = np.inf
        foll_ds[k] = -np.inf
        slot = base + k + 1
        if slot < 0 or slot >= count.shape[0]:
            continue
        c = count[slot]
        if c == 0:
            continue
        # first position whose rank exceeds i's
        lo_ = upto[slot, ri]
        # leader: the successor (cyclic on a ring), then equal gaps for the lowest index
        p = lo_
        for step in range(c):
            if p >= c:
                if ring <= 0.0:
                    break
                p -= c
            j = members[slot, p]
            if j == i:
                break
            sj = s[j] if j < n else o_s[j - n]
            ds = _gap(sj, si, ring)
            ahead = ds > 0.0 or (ds == 0.0 and j > i)
            if not ahead:
                break
            if step == 0:
                lead[k] = j
                lead_ds[k] = ds
            elif ds == lead_ds[k]:
                if j < lead[k]:
                    lead[k] = j
            else:
                break
            p += 1
        # follower: the predecessor (skipping i), then equal gaps for the lowest index
        p = lo_ - 1
        first = True
        for _ in range(c):
            if p < 0:
                if ring <= 0.0:
                    break
                p += c
            j = members[slot, p]
            if j == i:
                p -= 1
                if first:
                    continue
                break
            sj = s[j] if j < n else o_s[j - n]
            ds = _gap(sj, si, ring)
            ahead = ds > 0.0 or (ds == 0.0 and j > i)
            if ahead:
                break
            if first:
                foll[k] = j
                foll_ds[k] = ds
                first = False
            elif ds == foll_ds[k]:
                if j < foll[k]:
                    foll[k] = j
            else:
                break
            p -= 1


@njit
def step_kernel(
    dt: float,
    n_lanes: int,
    ring: float,
    road_end: float,
    s: FloatArray,
    v: FloatArray,
    acc: FloatArray,
    lane: NDArray[np.int64],
    target: NDArray[np.int64],
    progress: FloatArray,
    cooldown: FloatArray,
    length: FloatArray,
    p: FloatArray,
    active: NDArray[np.bool_],
    mobil_on: NDArray[np.bool_],
    acc_cap: FloatArray,
    o_s: FloatArray,
    o_len: FloatArray,
    o_v: FloatArray,
    o_lo: NDArray[np.int64],
    o_hi: NDArray[np.int64],
    o_p: FloatArray,
    max_deceleration: float,
    min_cooldown: float,
    all_pairs: bool,
) -> None:
    """Advance all road users by ``dt`` [s] in place.

    Parameters
    ----------
    dt
        Time step [s].
    n_lanes
        Number of lanes (indices 0 rightmost .. n_lanes - 1).
    ring
        Length of the ring road [m]; 0 for an open road.
    road_end
        Station where an open road ends [m]; road users past it become inactive.
    s, v, acc
        Front-bumper station [m], speed [m/s], acceleration [m/s^2] of each road user.
    lane, target, progress, cooldown
        Lane index, target lane index (``== lane`` when not changing), lane-change progress
        0..1, time since the last lane change [s].
    length
        Overall length [m].
    p
        Parameter matrix ``(n, 11)``.
    active, mobil_on
        Whether the road user is on the road, and whether MOBIL may start a lane change.
    acc_cap
        Upper bound of the acceleration [m/s^2] (scripted braking; ``inf`` for none).
    o_s, o_len, o_v, o_lo, o_hi
        Obstacles (subject unit boxes): front station [m], length [m], speed [m/s], lowest and
        highest lane index they touch.
    o_p
        IDM parameters assumed for the obstacles when MOBIL asks how they would react,
        shape ``(1, 11)``.
    max_deceleration
        Hardest braking any road user can do [m/s^2].
    min_cooldown
        Least time between the end of one lane change and the start of the next [s].
    all_pairs
        Use the reference all-pairs neighbour search instead of the lane-sorted one (same
        result, O(n^2); for tests).
    """
    n = s.shape[0]
    lead = np.empty(3, dtype=np.int64)
    foll = np.empty(3, dtype=np.int64)
    lead_ds = np.empty(3)
    foll_ds = np.empty(3)
    new_acc = np.zeros(n)
    new_target = target.copy()
    rank, members, count, upto = lane_index(s, lane, target, active, o_s, o_lo, o_hi)

    for i in range(n):
        if not active[i]:
            continue
        base = lane[i] - 1
        if all_pairs:
            neighbours_all_pairs(i, s, lane, target, active, o_s, o_lo, o_hi, ring, base,
                                 lead, lead_ds, foll, foll_ds)  # fmt: skip
        else:
            neighbours_sorted(i, s, o_s, ring, base, rank, members, count, upto,
                              lead, lead_ds, foll, foll_ds)  # fmt: skip
        a_now = _car_following(i, n, v, p, base, target[i], lead, lead_ds, length, o_len, o_v)
        a_i = min(a_now, acc_cap[i])
        new_acc[i] = max(a_i, -max_deceleration)

        if not mobil_on[i] or target[i] != lane[i] or cooldown[i] < min_cooldown:
            continue
        # --- MOBIL (Kesting et al. 2007): old follower o ---------------------------------------
        da_old = 0.0
        o = foll[1]
        if o >= 0:
            lo_ = length[i]
            go = -foll_ds[1] - lo_
            gn = FAR
            vl = v[i]
            if lead[1] >= 0:
                jl = lead[1]
                gn = lead_ds[1] - foll_ds[1] - (length[jl] if jl < n else o_len[jl - n])
                vl = v[jl] if jl < n else o_v[jl - n]
            if o < n:
                a_o = _acc(p, o, v[o], go, v[i])
                a_o_new = _acc(p, o, v[o], gn, vl)
            else:
                a_o = _acc(o_p, 0, o_v[o - n], go, v[i])
                a_o_new = _acc(o_p, 0, o_v[o - n], gn, vl)
            da_old = a_o_new - a_o
        best = 0.0
        best_lane = lane[i]
        for k in (0, 2):
            ln = base + k
            if ln < 0 or ln >= n_lanes:
                continue
            jl = lead[k]
            jf = foll[k]
            gap_lead = FAR
            v_lead = v[i]
            if jl >= 0:
                gap_lead = lead_ds[k] - (length[jl] if jl < n else o_len[jl - n])
                v_lead = v[jl] if jl < n else o_v[jl - n]
                if gap_lead <= 0.0:
                    continue
            a_self = _acc(p, i, v[i], gap_lead, v_lead)
            da_new = 0.0
            if jf >= 0:
                gap_f = -foll_ds[k] - length[i]
                if gap_f <= 0.0:
                    continue
                gap_f_now = gap_f + length[i] + gap_lead if jl >= 0 else FAR
                if jf < n:
                    a_n_new = _acc(p, jf, v[jf], gap_f, v[i])
                    a_n = _acc(p, jf, v[jf], gap_f_now, v_lead)
                else:
                    a_n_new = _acc(o_p, 0, o_v[jf - n], gap_f, v[i])
                    a_n = _acc(o_p, 0, o_v[jf - n], gap_f_now, v_lead)
                if a_n_new < -p[i, BSAFE]:
                    continue  # safety criterion
                da_new = a_n_new - a_n
            incentive = a_self - a_i + p[i, POL] * (da_new + da_old)
            bias = p[i, BIAS] if k == 2 else -p[i, BIAS]
            margin = incentive - p[i, ATH] - bias
            if margin > best:
                best = margin
                best_lane = ln
        new_target[i] = best_lane

    # --- integrate ------------------------------------------------------------------------------
    for i in range(n):
        if not active[i]:
            continue
        a_i = new_acc[i]
        acc[i] = a_i
        v_new = v[i] + a_i * dt
        if v_new < 0.0:
            s[i] -= 0.5 * v[i] * v[i] / a_i
            v[i] = 0.0
        else:
            s[i] += (v[i] + 0.5 * a_i * dt) * dt
            v[i] = v_new
        if ring > 0.0:
            if s[i] >= ring:
                s[i] -= ring
        elif s[i] > road_end:
            active[i] = False
        if target[i] != lane[i]:
            progress[i] += dt / p[i, DUR]
            if progress[i] >= 1.0:
                lane[i] = target[i]
                progress[i] = 0.0
                cooldown[i] = 0.0
        elif new_target[i] != lane[i]:
            target[i] = new_target[i]
            progress[i] = 0.0
        else:
            cooldown[i] += dt


@njit
def idm_rollout_kernel(
    dt: float,
    steps: int,
    ring: float,
    s: FloatArray,
    v: FloatArray,
    lane: NDArray[np.int64],
    target: NDArray[np.int64],
    length: FloatArray,
    p: FloatArray,
    active: NDArray[np.bool_],
    o_s: FloatArray,
    o_len: FloatArray,
    o_v: FloatArray,
    o_lo: NDArray[np.int64],
    o_hi: NDArray[np.int64],
    max_deceleration: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """IDM rollout without lane changes; obstacles move at constant speed.

    Returns stations [m], speeds [m/s] and accelerations [m/s^2], shape ``(n, steps + 1)``.
    """
    n = s.shape[0]
    m = o_s.shape[0]
    s = s.copy()
    v = v.copy()
    o_s = o_s.copy()
    s_out = np.empty((n, steps + 1))
    v_out = np.empty((n, steps + 1))
    a_out = np.zeros((n, steps + 1))
    lead = np.empty(3, dtype=np.int64)
    foll = np.empty(3, dtype=np.int64)
    lead_ds = np.empty(3)
    foll_ds = np.empty(3)
    a = np.zeros(n)
    s_out[:, 0] = s
    v_out[:, 0] = v
    for step in range(steps):
        rank, members, count, upto = lane_index(s, lane, target, active, o_s, o_lo, o_hi)
        for i in range(n):
            if not active[i]:
                a[i] = 0.0
                continue
            base = lane[i] - 1
            neighbours_sorted(i, s, o_s, ring, base, rank, members, count, upto,
                              lead, lead_ds, foll, foll_ds)  # fmt: skip
            a_now = _car_following(i, n, v, p, base, target[i], lead, lead_ds, length, o_len, o_v)
            a[i] = max(a_now, -max_deceleration)
        for i in range(n):
            v_new = v[i] + a[i] * dt
            if v_new < 0.0:
                s[i] -= 0.5 * v[i] * v[i] / a[i]
                v[i] = 0.0
            else:
                s[i] += (v[i] + 0.5 * a[i] * dt) * dt
                v[i] = v_new
        for k in range(m):
            o_s[k] += o_v[k] * dt
        s_out[:, step + 1] = s
        v_out[:, step + 1] = v
        a_out[:, step] = a
    a_out[:, steps] = a
    return s_out, v_out, a_out
