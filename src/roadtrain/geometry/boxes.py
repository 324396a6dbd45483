"""Oriented boxes in the ground plane and their exact gaps (separating-axis theorem).

A box is a float64 row ``(x, y, heading, length, width)``: centre [m], heading [rad] (ISO 8855,
counter-clockwise from the earth-fixed x axis), length along the heading and width across it [m].
Arrays of boxes have a last axis of 5 (:data:`BOX_FIELDS`).

The *gap* between two boxes (:func:`box_gap`) is signed:

* ``> 0``: the exact Euclidean distance between the two disjoint rectangles. For disjoint convex
  polygons the distance is attained between a vertex of one and the other polygon, so it is the
  least of the eight vertex-to-rectangle distances, each computed in the other box's own frame
  (``hypot(max(|u| - l/2, 0), max(|v| - w/2, 0))``);
* ``<= 0``: minus the penetration depth by the separating-axis theorem (Gottschalk, Lin and
  Manocha 1996, OBBTree, SIGGRAPH; Ericson, *Real-Time Collision Detection*, 2005, sect. 4.4):
  two rectangles overlap exactly when their projections overlap on all four edge normals, and
  the depth is the least of those four overlaps, ``o_k = r_a,k + r_b,k - |c . n_k|`` with the
  projected half extents ``r`` and the centre offset ``c``: the shortest translation along an
  edge normal that separates the boxes (it exceeds the length of the common interval when one
  projection holds the other). Touching boxes have gap 0.

The kernels are compiled by numba (layer 0 imports numpy and numba only); every compiled
function calls only functions of this file, so numba's per-file cache cannot hold a stale
callee. :func:`min_gaps` prunes a pair by the lower bound ``|c| - R_a - R_b`` (``R`` the half
diagonals) when that bound is positive and already above the best gap found.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from roadtrain.errors import RoadtrainValidationError

__all__ = [
    "BOX_FIELDS",
    "OrientedBox",
    "as_boxes",
    "box_gap",
    "boxes_overlap",
    "min_gaps",
    "nearest_users",
    "pairwise_gaps",
    "corners_of_boxes",
    "lateral_half_extent",
    "lateral_margins",
    "box_gap_kernel",
    "boxes_overlap_kernel",
    "min_gaps_kernel",
    "min_gaps_batch_kernel",
    "min_gaps_batch_kernel_parallel",
    "min_gaps_batch_trig_kernel",
    "pairwise_gaps_kernel",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Column names of a box row.
BOX_FIELDS = ("x", "y", "heading", "length", "width")


@dataclass(frozen=True, slots=True)
class OrientedBox:
    """A rectangle in the ground plane.

    Parameters
    ----------
    x, y
        Centre [m], earth-fixed axes.
    heading
        Direction of the length axis [rad], counter-clockwise from x (ISO 8855).
    length
        Extent along the heading [m], > 0.
    width
        Extent across the heading [m], > 0.
    """

    x: float = field(metadata={"unit": "m"})
    y: float = field(metadata={"unit": "m"})
    heading: float = field(metadata={"unit": "rad"})
    length: float = field(metadata={"unit": "m"})
    width: float = field(metadata={"unit": "m"})

    def __post_init__(self) -> None:
        for name in BOX_FIELDS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise RoadtrainValidationError(name, value, "must be a real number")
            if not math.isfinite(value):
                raise RoadtrainValidationError(name, value, "must be finite (no NaN or inf)")
        for name in ("length", "width"):
            if getattr(self, name) <= 0.0:
                raise RoadtrainValidationError(name, getattr(self, name), "must be > 0")

    def as_array(self) -> FloatArray:
        """The box row ``(x, y, heading, length, width)``, shape ``(5,)``."""
        return np.array([self.x, self.y, self.heading, self.length, self.width], dtype=np.float64)

    def corners(self) -> FloatArray:
        """Corner points [m], shape ``(4, 2)``, counter-clockwise from the rear right corner."""
        return corners_of_boxes(self.as_array())


def as_boxes(boxes: ArrayLike, name: str = "boxes", *, ndim: int | None = None) -> FloatArray:
    """``boxes`` as a C-contiguous float64 array with last axis 5, validated.

    Raises :class:`~roadtrain.errors.RoadtrainValidationError` naming ``name`` when the shape is
    wrong, a value is not finite, or a length or width is not positive.
    """
    try:
        arr = np.ascontiguousarray(boxes, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise RoadtrainValidationError(name, boxes, "must be an array of numbers") from exc
    if arr.ndim == 0 or arr.shape[-1] != 5:
        raise RoadtrainValidationError(
            f"{name}.shape", arr.shape, "last axis must hold (x, y, heading, length, width)"
        )
    if ndim is not None and arr.ndim != ndim:
        raise RoadtrainValidationError(f"{name}.shape", arr.shape, f"must have {ndim} axes")
    flat = arr.reshape(-1, 5)
    bad = int(_first_bad_value(flat))
    if bad >= 0:
        row, column = divmod(bad, 5)
        where = ", ".join(map(str, np.unravel_index(row, arr.shape[:-1])))
        value = flat[row, column]
        rule = "must be finite" if not math.isfinite(value) else "must be > 0"
        raise RoadtrainValidationError(f"{name}[{where}].{BOX_FIELDS[column]}", value, rule)
    return arr


# --- compiled kernels ----------------------------------------------------------------------------


@numba.njit(cache=True)
def _first_bad_value(flat: FloatArray) -> int:
    """Flat index of the first non-finite value or non-positive size in ``(K, 5)`` rows, or -1."""
    for k in range(flat.shape[0]):
        for c in range(5):
            v = flat[k, c]
            if not math.isfinite(v) or (c >= 3 and v <= 0.0):
                return k * 5 + c
    return -1


# The gap helpers are compiled as functions, not inlined at numba's IR level (inline="always"):
# each is typed and lowered once and LLVM inlines it where it pays. Measured on a fresh cache,
# the gap kernels of the drive compile in 21-30 s instead of 31-36 s (2 cores under load, two
# runs each) and a batch call takes the same time within the noise (3.8-4.3 ms).
@numba.njit(cache=True)
def _point_box_distance2(u: float, v: float, half_l: float, half_w: float) -> float:
    """Squared distance [m^2] from point ``(u, v)`` in a box's frame to the box (0 inside)."""
    du = abs(u) - half_l
    dv = abs(v) - half_w
    if du < 0.0:
        du = 0.0
    if dv < 0.0:
        dv = 0.0
    return du * du + dv * dv


@numba.njit(cache=True)
def _gap_cs(
    ax: float,
    ay: float,
    ca: float,
    sa: float,
    hla: float,
    hwa: float,
    bx: float,
    by: float,
    cb: float,
    sb: float,
    hlb: float,
    hwb: float,
) -> float:
    """Signed gap [m] of boxes given by centre, cos/sin of heading and half sizes."""
    dx = bx - ax
    dy = by - ay
    # heading of b relative to a
    c = ca * cb + sa * sb
    s = ca * sb - sa * cb
    ac = abs(c)
    as_ = abs(s)
    # centre offset in a's and b's frames
    ua = dx * ca + dy * sa
    va = -dx * sa + dy * ca
    ub = dx * cb + dy * sb
    vb = -dx * sb + dy * cb
    o1 = hla + hlb * ac + hwb * as_ - abs(ua)
    o2 = hwa + hlb * as_ + hwb * ac - abs(va)
    o3 = hlb + hla * ac + hwa * as_ - abs(ub)
    o4 = hwb + hla * as_ + hwa * ac - abs(vb)
    m = min(min(o1, o2), min(o3, o4))
    if m >= 0.0:
        return -m
    best = np.inf
    # corners of b in a's frame: centre (ua, va) + (+-hlb) (c, s) + (+-hwb) (-s, c)
    for i in range(4):
        el = hlb if i == 0 or i == 3 else -hlb
        ew = hwb if i < 2 else -hwb
        dist = _point_box_distance2(ua + el * c - ew * s, va + el * s + ew * c, hla, hwa)
        if dist < best:
            best = dist
    # corners of a in b's frame: centre (-ub, -vb) + (+-hla) (c, -s) + (+-hwa) (s, c)
    for i in range(4):
        el = hla if i == 0 or i == 3 else -hla
        ew = hwa if i < 2 else -hwa
        dist = _point_box_distance2(-ub + el * c + ew * s, -vb - el * s + ew * c, hlb, hwb)
        if dist < best:
            best = dist
    return math.sqrt(best)


@numba.njit(cache=True, inline="always")
def _gap_cs_above(
    ax: float,
    ay: float,
    ca: float,
    sa: float,
    hla: float,
    hwa: float,
    bx: float,
    by: float,
    cb: float,
    sb: float,
    hlb: float,
    hwb: float,
    best: float,
) -> float:
    """:func:`_gap_cs`, or a lower bound of it above ``best`` [m]: when the boxes are apart on
    one of the four edge normals by more than ``best`` (the separation of the projections
    bounds the distance from below), the corner distances are not computed. The result is the
    exact gap whenever that is <= ``best``."""
    dx = bx - ax
    dy = by - ay
    c = ca * cb + sa * sb
    s = ca * sb - sa * cb
    ac = abs(c)
    as_ = abs(s)
    ua = dx * ca + dy * sa
    va = -dx * sa + dy * ca
    ub = dx * cb + dy * sb
    vb = -dx * sb + dy * cb
    o1 = hla + hlb * ac + hwb * as_ - abs(ua)
    o2 = hwa + hlb * as_ + hwb * ac - abs(va)
    o3 = hlb + hla * ac + hwa * as_ - abs(ub)
    o4 = hwb + hla * as_ + hwa * ac - abs(vb)
    m = min(min(o1, o2), min(o3, o4))
    if m >= 0.0:
        return -m
    if -m > best:
        return -m
    best2 = np.inf
    for i in range(4):
        el = hlb if i == 0 or i == 3 else -hlb
        ew = hwb if i < 2 else -hwb
        dist = _point_box_distance2(ua + el * c - ew * s, va + el * s + ew * c, hla, hwa)
        if dist < best2:
            best2 = dist
    for i in range(4):
        el = hla if i == 0 or i == 3 else -hla
        ew = hwa if i < 2 else -hwa
        dist = _point_box_distance2(-ub + el * c + ew * s, -vb - el * s + ew * c, hlb, hwb)
        if dist < best2:
            best2 = dist
    return math.sqrt(best2)


@numba.njit(cache=True)
def box_gap_kernel(a: FloatArray, b: FloatArray) -> float:
    """Signed gap [m] between box rows ``a`` and ``b`` (compiled; no validation)."""
    return _gap_cs(
        a[0], a[1], math.cos(a[2]), math.sin(a[2]), 0.5 * a[3], 0.5 * a[4],
        b[0], b[1], math.cos(b[2]), math.sin(b[2]), 0.5 * b[3], 0.5 * b[4],
    )  # fmt: skip


@numba.njit(cache=True)
def boxes_overlap_kernel(a: FloatArray, b: FloatArray) -> bool:
    """Whether box rows ``a`` and ``b`` overlap or touch (compiled; no validation)."""
    return box_gap_kernel(a, b) <= 0.0


@numba.njit(cache=True)
def _trig(boxes: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """cos and sin of the headings and half diagonals of ``(T, K, 5)`` boxes."""
    t_n, k_n = boxes.shape[0], boxes.shape[1]
    cs = np.empty((t_n, k_n))
    sn = np.empty((t_n, k_n))
    rad = np.empty((t_n, k_n))
    for t in range(t_n):
        for k in range(k_n):
            h = boxes[t, k, 2]
            cs[t, k] = math.cos(h)
            sn[t, k] = math.sin(h)
            rad[t, k] = 0.5 * math.sqrt(boxes[t, k, 3] ** 2 + boxes[t, k, 4] ** 2)
    return cs, sn, rad


@numba.njit(cache=True)
def min_gaps_kernel(
    units: FloatArray, users: FloatArray, gaps: FloatArray, nearest: IntArray
) -> None:
    """Fill ``gaps (T, U)`` [m] and ``nearest (T, U)`` (user index, -1 if none) in place.

    ``units (T, U, 5)``, ``users (T, N, 5)``; compiled, no validation. One vehicle of
    :func:`min_gaps_batch_kernel` (the same broad phase and exact gap).
    """
    min_gaps_batch_kernel(units.reshape((1,) + units.shape), users,
                          gaps.reshape((1,) + gaps.shape),
                          nearest.reshape((1,) + nearest.shape))  # fmt: skip


@numba.njit(cache=True)
def min_gaps_batch_kernel(
    units: FloatArray, users: FloatArray, gaps: FloatArray, nearest: IntArray
) -> None:
    """:func:`min_gaps_kernel` for ``C`` vehicles (candidates) against the same users: fill
    ``gaps (C, T, U)`` [m] and ``nearest (C, T, U)`` in place from ``units (C, T, U, 5)`` and
    ``users (T, N, 5)``.

    The users' cos/sin and circumscribed radii are computed once per step for every
    candidate. Broad phase, every bound strict so that a skipped pair can neither be nearer
    nor tie: each unit's gap to its nearest user of the previous step bounds its least gap
    from above; a user farther than the largest of those bounds from the circle around the
    whole vehicle is skipped for every unit at once; then, per unit, a pair is skipped when
    the circumscribed circles are apart by more than the best gap so far (``|c| - R_a - R_b``
    bounds the gap from below), and the corner distances of a pair are skipped when its boxes
    are apart on an edge normal by more than that (:func:`_gap_cs_above`); only the pairs
    left get the exact separating-axis gap. The result equals the least gap of
    every pair (:func:`pairwise_gaps_kernel`) exactly, ties to the lowest user index.
    """
    c_n = units.shape[0]
    oc, os_, orad = _trig(users)
    uc = np.empty(units.shape[:3])
    us = np.empty(units.shape[:3])
    for c in range(c_n):
        _unit_trig(c, units, uc, us)
        _min_gaps_of(c, units, uc, us, users, oc, os_, orad, gaps, nearest)


@numba.njit(cache=True)
def min_gaps_batch_trig_kernel(
    units: FloatArray,
    uc: FloatArray,
    us: FloatArray,
    users: FloatArray,
    oc: FloatArray,
    os_: FloatArray,
    orad: FloatArray,
    gaps: FloatArray,
    nearest: IntArray,
) -> None:
    """:func:`min_gaps_batch_kernel` with the cos and sin of every unit's heading ``uc, us
    (C, T, U)`` and the users' cos, sin and half diagonals ``oc, os_, orad (T, N)`` given (a
    caller that has them computes no heading twice; the same numbers)."""
    for c in range(units.shape[0]):
        _min_gaps_of(c, units, uc, us, users, oc, os_, orad, gaps, nearest)


@numba.njit(cache=True, parallel=True)
def min_gaps_batch_kernel_parallel(
    units: FloatArray, users: FloatArray, gaps: FloatArray, nearest: IntArray
) -> None:
    """:func:`min_gaps_batch_kernel` with the vehicles on numba's threads (the same numbers)."""
    oc, os_, orad = _trig(users)
    uc = np.empty(units.shape[:3])
    us = np.empty(units.shape[:3])
    for c in numba.prange(units.shape[0]):
        _unit_trig(c, units, uc, us)
        _min_gaps_of(c, units, uc, us, users, oc, os_, orad, gaps, nearest)


@numba.njit(cache=True)
def _unit_trig(c: int, units: FloatArray, uc: FloatArray, us: FloatArray) -> None:
    """cos and sin of the headings of vehicle ``c``'s unit boxes into ``uc, us (C, T, U)``."""
    for t in range(units.shape[1]):
        for u in range(units.shape[2]):
            uc[c, t, u] = math.cos(units[c, t, u, 2])
            us[c, t, u] = math.sin(units[c, t, u, 2])


@numba.njit(cache=True)
def _min_gaps_of(
    c: int,
    units: FloatArray,
    uc: FloatArray,
    us: FloatArray,
    users: FloatArray,
    oc: FloatArray,
    os_: FloatArray,
    orad: FloatArray,
    gaps: FloatArray,
    nearest: IntArray,
) -> None:
    """:func:`min_gaps_batch_kernel` of vehicle ``c`` (units' and users' cos, sin given)."""
    t_n, u_n, n_n = units.shape[1], units.shape[2], users.shape[1]
    previous = np.full(u_n, -1, dtype=np.int64)
    seed = np.empty(u_n)
    near = np.empty(n_n, dtype=np.int64)
    for t in range(t_n):
        # each unit's gap to its nearest user of the last step bounds its least gap from
        # above; with B the largest of those, a user whose distance to the circle around
        # the whole vehicle exceeds B can be no unit's nearest: one test per user and step
        lo_x = lo_y = np.inf
        hi_x = hi_y = -np.inf
        bound = -np.inf
        for u in range(u_n):
            lo_x = min(lo_x, units[c, t, u, 0])
            hi_x = max(hi_x, units[c, t, u, 0])
            lo_y = min(lo_y, units[c, t, u, 1])
            hi_y = max(hi_y, units[c, t, u, 1])
            j = previous[u]
            if j < 0:
                seed[u] = np.inf
            else:
                seed[u] = _gap_cs(
                    units[c, t, u, 0], units[c, t, u, 1], uc[c, t, u], us[c, t, u],
                    0.5 * units[c, t, u, 3],
                    0.5 * units[c, t, u, 4], users[t, j, 0], users[t, j, 1], oc[t, j],
                    os_[t, j], 0.5 * users[t, j, 3], 0.5 * users[t, j, 4],
                )  # fmt: skip
                if seed[u] != seed[u]:
                    seed[u] = np.inf  # NaN boxes (a diverged candidate): no gap, as below
            bound = max(bound, seed[u])
        vx = 0.5 * (lo_x + hi_x)
        vy = 0.5 * (lo_y + hi_y)
        v_rad = 0.0
        for u in range(u_n):
            hl = 0.5 * units[c, t, u, 3]
            hw = 0.5 * units[c, t, u, 4]
            du = math.sqrt((units[c, t, u, 0] - vx) ** 2 + (units[c, t, u, 1] - vy) ** 2)
            v_rad = max(v_rad, du + math.sqrt(hl * hl + hw * hw))
        n_near = 0
        for j in range(n_n):
            dx = users[t, j, 0] - vx
            dy = users[t, j, 1] - vy
            reach = v_rad + orad[t, j] + max(bound, 0.0)
            if dx * dx + dy * dy <= reach * reach or not math.isfinite(bound):
                near[n_near] = j
                n_near += 1
        for u in range(u_n):
            ax = units[c, t, u, 0]
            ay = units[c, t, u, 1]
            hla = 0.5 * units[c, t, u, 3]
            hwa = 0.5 * units[c, t, u, 4]
            rad = math.sqrt(hla * hla + hwa * hwa)
            ca = uc[c, t, u]
            sa = us[c, t, u]
            first = previous[u]
            best = seed[u]
            arg = first if best < np.inf else -1
            for k in range(n_near):
                j = near[k]
                if j == first:
                    continue
                dx = users[t, j, 0] - ax
                dy = users[t, j, 1] - ay
                reach = rad + orad[t, j] + max(best, 0.0)
                if dx * dx + dy * dy > reach * reach:
                    continue
                g = _gap_cs_above(ax, ay, ca, sa, hla, hwa, users[t, j, 0],
                                  users[t, j, 1], oc[t, j], os_[t, j],
                                  0.5 * users[t, j, 3], 0.5 * users[t, j, 4],
                                  best)  # fmt: skip
                if g < best or (g == best and j < arg):
                    best = g
                    arg = j
            gaps[c, t, u] = best
            nearest[c, t, u] = arg
            previous[u] = arg


@numba.njit(cache=True)
def pairwise_gaps_kernel(units: FloatArray, users: FloatArray, out: FloatArray) -> None:
    """Fill ``out (T, U, N)`` [m] with every unit-user gap in place (compiled, no validation)."""
    t_n, u_n, n_n = units.shape[0], units.shape[1], users.shape[1]
    uc, us, _ = _trig(units)
    oc, os_, _ = _trig(users)
    for t in range(t_n):
        for u in range(u_n):
            for j in range(n_n):
                out[t, u, j] = _gap_cs(
                    units[t, u, 0], units[t, u, 1], uc[t, u], us[t, u],
                    0.5 * units[t, u, 3], 0.5 * units[t, u, 4],
                    users[t, j, 0], users[t, j, 1], oc[t, j], os_[t, j],
                    0.5 * users[t, j, 3], 0.5 * users[t, j, 4],
                )  # fmt: skip


# --- checked public functions --------------------------------------------------------------------


def _box_row(box: ArrayLike | OrientedBox, name: str) -> FloatArray:
    if isinstance(box, OrientedBox):
        return box.as_array()
    return as_boxes(box, name, ndim=1)


def box_gap(a: ArrayLike | OrientedBox, b: ArrayLike | OrientedBox) -> float:
    """Signed gap [m] between two boxes (module docstring: distance if > 0, minus the
    separating-axis penetration depth if <= 0).

    Parameters
    ----------
    a, b
        Box rows ``(x, y, heading, length, width)`` or :class:`OrientedBox` objects.
    """
    return float(box_gap_kernel(_box_row(a, "a"), _box_row(b, "b")))


def boxes_overlap(a: ArrayLike | OrientedBox, b: ArrayLike | OrientedBox) -> bool:
    """Whether two boxes overlap or touch (gap <= 0; the separating-axis test)."""
    return bool(boxes_overlap_kernel(_box_row(a, "a"), _box_row(b, "b")))


def _pair_arrays(units: ArrayLike, users: ArrayLike) -> tuple[FloatArray, FloatArray]:
    u = as_boxes(units, "units", ndim=3)
    o = as_boxes(users, "users", ndim=3)
    if u.shape[0] != o.shape[0]:
        raise RoadtrainValidationError(
            "users.shape", o.shape, f"needs as many steps as units ({u.shape[0]})"
        )
    return u, o


def nearest_users(units: ArrayLike, users: ArrayLike) -> tuple[FloatArray, IntArray]:
    """Least gap of each unit to any user at each step, and that user's index.

    Parameters
    ----------
    units
        Boxes of the subject's units, shape ``(T, U, 5)``.
    users
        Boxes of the other road users (or their units), shape ``(T, N, 5)``; ``N`` may be 0.

    Returns
    -------
    gaps
        Shape ``(T, U)`` [m]; ``+inf`` where there is no user.
    index
        Shape ``(T, U)``, the user attaining the gap (-1 where there is none).
    """
    u, o = _pair_arrays(units, users)
    gaps = np.empty(u.shape[:2])
    index = np.empty(u.shape[:2], dtype=np.int64)
    min_gaps_kernel(u, o, gaps, index)
    return gaps, index


def nearest_users_batch(units: ArrayLike, users: ArrayLike) -> tuple[FloatArray, IntArray]:
    """:func:`nearest_users` for ``C`` vehicles at once: ``units (C, T, U, 5)`` against
    ``users (T, N, 5)``; returns ``gaps (C, T, U)`` [m] (``+inf``: no user) and the index of
    the nearest user ``(C, T, U)`` (-1: none), equal to the least of every pair's gap."""
    u = as_boxes(units, "units", ndim=4)
    o = as_boxes(users, "users", ndim=3)
    if u.shape[1] != o.shape[0]:
        raise RoadtrainValidationError(
            "users.shape", o.shape, f"needs as many steps as units ({u.shape[1]})"
        )
    gaps = np.empty(u.shape[:3])
    index = np.empty(u.shape[:3], dtype=np.int64)
    min_gaps_batch_kernel(u, o, gaps, index)
    return gaps, index


def min_gaps(units: ArrayLike, users: ArrayLike) -> FloatArray:
    """Least gap [m] of each unit to any user at each step, shape ``(T, U)`` (``+inf``: none).

    ``units (T, U, 5)`` and ``users (T, N, 5)`` box arrays (see :func:`nearest_users`).
    """
    return nearest_users(units, users)[0]


def pairwise_gaps(units: ArrayLike, users: ArrayLike) -> FloatArray:
    """Every gap [m] between unit and user boxes at each step, shape ``(T, U, N)``."""
    u, o = _pair_arrays(units, users)
    out = np.empty((u.shape[0], u.shape[1], o.shape[1]))
    pairwise_gaps_kernel(u, o, out)
    return out


# --- vectorised helpers (numpy) ------------------------------------------------------------------

#: Corner signs (along, across) counter-clockwise from the rear right corner.
_CORNER_SIGNS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def corners_of_boxes(boxes: ArrayLike) -> FloatArray:
    """Corner points [m] of boxes ``(..., 5)``, shape ``(..., 4, 2)``.

    Counter-clockwise (positive signed area) from the rear right corner: rear right, front
    right, front left, rear left.
    """
    b = as_boxes(boxes)
    c, s = np.cos(b[..., 2])[..., None], np.sin(b[..., 2])[..., None]
    along = 0.5 * b[..., 3][..., None] * _CORNER_SIGNS[:, 0]
    across = 0.5 * b[..., 4][..., None] * _CORNER_SIGNS[:, 1]
    x = b[..., 0][..., None] + along * c - across * s
    y = b[..., 1][..., None] + along * s + across * c
    return np.stack((x, y), axis=-1)


def lateral_half_extent(
    length: ArrayLike, width: ArrayLike, relative_heading: ArrayLike
) -> FloatArray:
    """Half the extent [m] of a box across a direction at ``relative_heading`` [rad] to it.

    ``l/2 |sin(theta)| + w/2 |cos(theta)|``: the half width of the box's projection onto the
    normal of a line (lane edge) whose direction makes ``theta`` with the box's heading.
    """
    th = np.asarray(relative_heading, dtype=float)
    return np.asarray(
        0.5 * np.asarray(length, dtype=float) * np.abs(np.sin(th))
        + 0.5 * np.asarray(width, dtype=float) * np.abs(np.cos(th))
    )


def lateral_margins(offset: ArrayLike, right: ArrayLike, left: ArrayLike) -> FloatArray:
    """Signed margin [m] of lateral offsets inside a corridor ``[right, left]``.

    ``min(left - offset, offset - right)``: positive inside, the distance to the nearer edge;
    negative outside, by how much the point is beyond an edge. Offsets are left positive
    (ISO 8855), so ``right <= left``; arrays broadcast.
    """
    d = np.asarray(offset, dtype=float)
    return np.asarray(np.minimum(np.asarray(left, dtype=float) - d, d - np.asarray(right, float)))
