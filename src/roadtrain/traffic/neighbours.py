"""Neighbour search of the traffic kernels: each road user's leader and follower per lane.

Entities are the road users ``j < n`` and the obstacles ``j >= n`` (the subject vehicle's unit
boxes). The lane-sorted search orders the entities by station once per step and looks up each
one's leader and follower in its lane lists (O(n + m) per step with the order kept from the
previous step, :func:`sort_by_station`); the all-pairs search it replaces, O(n (n + m)), is kept
as the reference (:func:`neighbours_all_pairs`), and tests check that both give the same result.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from roadtrain.jit import njit

__all__ = [
    "lane_index",
    "lane_lists",
    "neighbours_all_pairs",
    "neighbours_sorted",
    "sort_by_station",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(error_model="numpy")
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


@njit(error_model="numpy")
def _gap(sj: float, si: float, ring: float) -> float:
    """Front-to-front distance ``sj - si`` [m], wrapped to ``(-ring/2, ring/2]`` on a ring."""
    ds = sj - si
    if ring > 0.0:
        if ds > 0.5 * ring:
            ds -= ring
        elif ds <= -0.5 * ring:
            ds += ring
    return ds


@njit(error_model="numpy")
def sort_by_station(stations: FloatArray, order: IntArray) -> None:
    """Sort ``order`` in place by ``(stations[j], j)``: the stable sort by station.

    Insertion sort, started from the previous step's order: road users rarely pass one another
    within one step, so the order is almost sorted and the sort costs O(n + passes) instead of
    O(n log n) (a road user that wraps round a ring moves through the whole order, O(n), once a
    lap). Any starting permutation gives the same result, the order ``np.argsort(stations,
    kind="stable")`` returns.
    """
    for r in range(1, order.shape[0]):
        j = order[r]
        sj = stations[j]
        q = r - 1
        while q >= 0:
            k = order[q]
            sk = stations[k]
            if sk > sj or (sk == sj and k > j):
                order[q + 1] = k
                q -= 1
            else:
                break
        order[q + 1] = j


@njit(error_model="numpy")
def lane_lists(
    order: IntArray,
    n: int,
    lane: IntArray,
    target: IntArray,
    active: NDArray[np.bool_],
    o_lo: IntArray,
    o_hi: IntArray,
) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """The lane lists of :func:`lane_index` from the entities' order by station (``order``)."""
    n_all = order.shape[0]
    top = 0
    for i in range(n):
        if active[i]:
            top = max(top, lane[i], target[i])
    n_slots = top + 3  # lanes -1 .. top + 1
    rank = np.empty(n_all, dtype=np.int64)
    members = np.empty((n_slots, n_all), dtype=np.int64)
    count = np.zeros(n_slots, dtype=np.int64)
    # upto[slot, r]: members of the slot with rank <= r (position lookup without a search)
    upto = np.empty((n_slots, n_all), dtype=np.int64)
    for r in range(n_all):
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


@njit(error_model="numpy")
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
    asks for; obstacles are clipped to them. The step kernel keeps the order from step to step
    instead (:func:`sort_by_station`, then :func:`lane_lists`; the same result).
    """
    n = s.shape[0]
    stations = np.empty(n + o_s.shape[0])
    stations[:n] = s
    stations[n:] = o_s
    order = np.argsort(stations, kind="mergesort")
    return lane_lists(order, n, lane, target, active, o_lo, o_hi)


@njit(error_model="numpy")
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
