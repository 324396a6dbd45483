"""Validity guards: is a simulated run inside the range where its model means anything?

A run that completes numerically can still be physically meaningless: a jack-knife folds the
units through each other, a linear tyre gives lateral forces far beyond friction, a model made for
forward driving is run backwards. :func:`check_channels` looks at the channels of a finished run
and names every range that was left; :class:`~roadtrain.sim.result.SimulationResult` carries the
list as ``violations`` and reports ``status == "ok"`` only when it is empty.

The ranges (documented in ``docs/bad_input.md``):

* **tyre slip** - a law without saturation (linear) is valid only while its force stays within
  the friction limit, ``C_alpha |S_Y| <= mu F_z`` (thesis eq. 4.2 with the friction circle of
  eq. 4.6); a saturating law (brush, Magic Formula) only within the slip range over which truck
  tyre laws are fitted to flat-track measurements, ``|alpha| <= MAX_SLIP_ANGLE``;
* **articulation** - below the geometric jack-knife limit of the two bodies at each coupling
  (:func:`jackknife_limit`: the smallest articulation at which the bodies' plan-view boxes touch,
  outside the overlap they already have in straight running, e.g. a semitrailer over the tractor
  chassis; behind a dolly, the fifth wheel's +-90 deg);
* **lateral acceleration** - the horizontal acceleration of the combination's centre of mass,
  ``|sum m_i a_i| / sum m_i``, within the available friction ``mu_max g`` (tyre forces are the only
  horizontal forces besides small driving resistances; Newton's second law);
* **road-wheel angle** within ``MAX_ROAD_WHEEL_ANGLE`` (steering lock of a heavy vehicle);
* **reversing** only in a model that declares ``supports_reversing``;
* **path error** of a path-following manoeuvre within its tolerance
  (:func:`path_error_violation`);
* every channel finite.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import quantity
from roadtrain.sim.guard_scans import (
    peak_abs,
    peak_horizontal_acceleration,
    slip_scan,
    worst_ratio,
)
from roadtrain.vehicle.combination import Combination, CouplingKind
from roadtrain.vehicle.unit import UnitKind

__all__ = [
    "MAX_SLIP_ANGLE",
    "MAX_ROAD_WHEEL_ANGLE",
    "FRICTION_MARGIN",
    "REVERSING_SPEED",
    "FIFTH_WHEEL_RANGE",
    "jackknife_limit",
    "check_channels",
    "check_states",
    "path_error_violation",
    "path_tolerance",
]

#: Slip-angle range of a saturating tyre law [rad]: truck tyre force laws are fitted to
#: flat-track data that rarely extend beyond 20 deg (Pacejka, *Tire and Vehicle Dynamics*, 3rd
#: ed. 2012, ch. 4); beyond it the law is an extrapolation.
MAX_SLIP_ANGLE = math.radians(20.0)
#: Largest road-wheel angle of a heavy vehicle's steering [rad] (steering lock about 45-50 deg).
MAX_ROAD_WHEEL_ANGLE = math.radians(50.0)
#: Relative margin on friction checks [-] (driving resistances and the regularised slip at
#: standstill let the summed tyre force exceed ``mu F_z`` by round-off-sized amounts).
FRICTION_MARGIN = 0.05
#: Forward speed below which a unit counts as reversing [m/s].
REVERSING_SPEED = -0.05
#: Articulation range of a fifth wheel on a dolly [rad]: ISO 1726 asks for clearance over
#: +-90 deg of articulation about the kingpin.
FIFTH_WHEEL_RANGE = math.radians(90.0)
_G = 9.81


def _friction(tyre: Any) -> float:
    """Peak friction coefficient of a tyre law [-] (largest of its lateral coefficients)."""
    for name in ("friction_coefficient", "lateral_friction_coefficient"):
        value = getattr(tyre, name, None)
        if value is not None:
            sensitivity = abs(float(getattr(tyre, "friction_load_sensitivity", 0.0)))
            return float(value) * (1.0 + sensitivity)
    return 1.0


def _saturates(tyre: Any) -> bool:
    """Whether the law limits its own force to friction (brush, Magic Formula, combined rule)."""
    name = type(tyre).__name__
    if "Linear" not in name:
        return True
    return int(getattr(tyre, "combined_slip", 0)) != 0


def _box(front: float, rear: float, half: float) -> np.ndarray:
    return np.array([[front, half], [front, -half], [rear, -half], [rear, half]])


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test of two convex polygons (vertices in order) in the plane."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for ex, ey in edges:
            axis = np.array([-ey, ex])
            pa, pb = a @ axis, b @ axis
            if pa.max() <= pb.min() + 1e-9 or pb.max() <= pa.min() + 1e-9:
                return False
    return True


def _coupling_limit(combination: Combination, i: int) -> float:
    """Geometric jack-knife limit of coupling ``i`` [rad] (:func:`jackknife_limit`)."""
    coupling = combination.couplings[i]
    if coupling.kind is CouplingKind.RIGID:
        return math.inf
    front, rear = combination.units[i], combination.units[i + 1]
    if front.kind in (UnitKind.DOLLY, UnitKind.C_DOLLY):
        # a dolly sits beneath the unit it carries: their plan-view boxes overlap at any
        # angle without touching; the limit is the fifth wheel's own range
        return FIFTH_WHEEL_RANGE
    purpose = f"the geometric jack-knife limit of coupling {i}"
    front_front, front_rear, front_width = front.body_box(purpose)
    rear_front, rear_rear, rear_width = rear.body_box(purpose)
    # both boxes in coordinates with the coupling point at the origin, x forward
    return _box_pair_limit(
        front_front - coupling.towing_x,
        front_rear - coupling.towing_x,
        0.5 * front_width,
        rear_front - coupling.towed_x,
        rear_rear - coupling.towed_x,
        0.5 * rear_width,
    )


#: Articulation angles the jack-knife limit is searched over [rad] (0.5 deg steps).
_ANGLES = np.radians(np.arange(0.5, 180.0, 0.5))


@functools.lru_cache(maxsize=1024)
def _box_pair_limit(
    towing_front: float,
    towing_rear: float,
    towing_half: float,
    towed_front: float,
    towed_rear: float,
    towed_half: float,
) -> float:
    """The smallest articulation of :data:`_ANGLES` at which the towed box, rotated about the
    coupling point (the origin), touches the towing box; ``pi`` if none (every angle at once:
    separating-axis test of the two rectangles, vectorised over the angles). Depends on the
    geometry alone, so a payload sweep computes it once."""
    # the parts that do not already overlap in straight running (different heights)
    towing_part = (towing_front, max(towing_rear, towed_front))
    towed_part = (min(towed_front, towing_rear), towed_rear)
    if towing_part[0] <= towing_part[1] or towed_part[0] <= towed_part[1]:
        return math.pi
    a = _box(*towing_part, towing_half)
    b0 = _box(*towed_part, towed_half)
    c, s = np.cos(_ANGLES)[:, None], np.sin(_ANGLES)[:, None]
    # b0 @ [[c, s], [-s, c]] for every angle: vertices (angles, 4)
    bx = b0[None, :, 0] * c - b0[None, :, 1] * s
    by = b0[None, :, 0] * s + b0[None, :, 1] * c
    separated = np.zeros(len(_ANGLES), dtype=bool)
    # axes normal to the towing box's edges (fixed) ...
    edges = np.roll(a, -1, axis=0) - a
    for ex, ey in edges:
        pa = a @ np.array([-ey, ex])
        pb = bx * -ey + by * ex
        separated |= (pa.max() <= pb.min(axis=1) + 1e-9) | (pb.max(axis=1) <= pa.min() + 1e-9)
    # ... and to the rotated towed box's edges
    for k in range(4):
        ex = np.roll(bx, -1, axis=1)[:, k] - bx[:, k]
        ey = np.roll(by, -1, axis=1)[:, k] - by[:, k]
        pa = a[None, :, 0] * -ey[:, None] + a[None, :, 1] * ex[:, None]
        pb = bx * -ey[:, None] + by * ex[:, None]
        separated |= (pa.max(axis=1) <= pb.min(axis=1) + 1e-9) | (
            pb.max(axis=1) <= pa.min(axis=1) + 1e-9
        )
    touching = np.flatnonzero(~separated)
    return float(_ANGLES[touching[0]]) if touching.size else math.pi


@functools.lru_cache(maxsize=256)
def _limits(combination: Combination) -> tuple[float, ...]:
    return tuple(_coupling_limit(combination, i) for i in range(len(combination.couplings)))


def _guard_limits(combination: Combination) -> tuple[float, ...]:
    """The jack-knife limits the guards apply: ``inf`` (not judged) at a coupling whose bodies
    have no box (dynamics-only units; the other ranges still apply)."""
    out = []
    for i in range(len(combination.couplings)):
        try:
            out.append(_coupling_limit(combination, i))
        except RoadtrainValidationError:
            out.append(math.inf)
    return tuple(out)


def jackknife_limit(combination: Combination) -> tuple[float, ...]:
    """Geometric jack-knife limit of every coupling [rad] (``inf`` for a rigid coupling).

    The smallest articulation (0.5 deg resolution) at which the plan-view body box of the
    towing unit touches that of the towed unit, rotated about the coupling point. Only the
    parts of the boxes that do not already overlap in straight running are compared: a
    semitrailer's front overhang sits above the tractor chassis, so what it can hit is the cab
    (the tractor box ahead of the semitrailer's front face). A pair that can fold fully gets
    ``pi``. The boxes are symmetric about the centre line, so the limit holds for both signs.
    A dolly carries its towed unit above it, so a coupling behind a dolly gets the fifth
    wheel's range :data:`FIFTH_WHEEL_RANGE` instead. A unit without a body box (dynamics only)
    gets a clear error naming it (the run guards then skip that coupling's geometric limit).
    """
    # the limits depend on the plan-view geometry only: variants of other masses, CoG heights
    # or tyres (a sensitivity test) share one computation
    key = (
        tuple((c.kind, c.towing_x, c.towed_x) for c in combination.couplings),
        tuple((u.kind, u.body_front, u.body_rear, u.body_width) for u in combination.units),
    )
    return _limits_of_geometry(key, combination)


#: Jack-knife limits by plan-view geometry (bounded: cleared when it reaches 256 entries).
_GEOMETRY_LIMITS: dict[tuple[Any, ...], tuple[float, ...]] = {}


def _limits_of_geometry(key: tuple[Any, ...], combination: Combination) -> tuple[float, ...]:
    hit = _GEOMETRY_LIMITS.get(key)
    if hit is None:
        hit = _limits.__wrapped__(combination)
        if len(_GEOMETRY_LIMITS) >= 256:
            _GEOMETRY_LIMITS.clear()
        _GEOMETRY_LIMITS[key] = hit
    return hit


def path_tolerance(width: float) -> float:
    """Tolerance on the path error of a path-following lane change of ``width`` [m]:
    10 % of the width, at least 0.05 m [m] (a run off the target path by more is not the
    standard manoeuvre)."""
    return max(0.05, 0.1 * abs(width))


def path_error_violation(path_error: float, tolerance: float) -> str | None:
    """The violation message if ``path_error`` [m] exceeds ``tolerance`` [m] (or is not finite)."""
    if not math.isfinite(path_error) or path_error > tolerance:
        return f"path error {path_error:.3g} m exceeds the manoeuvre's tolerance {tolerance:.3g} m"
    return None


def _max_abs(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.max(np.abs(finite))) if finite.size else 0.0


def check_states(model: Any, xs: np.ndarray) -> list[str]:
    """Violations visible in the states alone (articulation, reversing, non-finite values):
    what a batch run that did not record its channels can report per member."""
    xs = np.asarray(xs, dtype=float)
    out: list[str] = []
    finite_rows = np.all(np.isfinite(xs), axis=1)
    n = model.n_units
    limits = _static(model.combination).limits
    for i, limit in enumerate(limits):
        peak = _max_abs(xs[finite_rows, 3 + i])
        if peak > limit:
            out.append(
                f"articulation {i} reaches {math.degrees(peak):.1f} deg, beyond the geometric "
                f"jack-knife limit {math.degrees(limit):.1f} deg of its bodies"
            )
    if model.name != "kinematic" and not getattr(model, "supports_reversing", False):
        vx = xs[finite_rows, n + 2] if xs.shape[1] > n + 2 else np.zeros(0)
        if vx.size and float(np.min(vx)) < REVERSING_SPEED:
            out.append(
                f"reversing (forward speed {float(np.min(vx)):.3g} m/s): the {model.name} model "
                "does not support it"
            )
    return out


@dataclass(frozen=True, slots=True, eq=False)
class _Axle:
    """What the tyre guard needs of one axle (unit ``unit``, axle ``index`` within it)."""

    unit: int
    index: int
    tyre: Any
    saturates: bool
    friction: float = quantity("-")


@dataclass(frozen=True, slots=True)
class _Static:
    """The per-combination data of the guards (computed once per combination object)."""

    axles: tuple[_Axle, ...]
    masses: tuple[float, ...]
    limits: tuple[float, ...]
    friction: float = quantity("-")


_STATIC: dict[int, tuple[Combination, _Static]] = {}


def _static(combination: Combination) -> _Static:
    """The guards' data of ``combination``, cached by identity (hashing a combination costs
    more than the guards themselves)."""
    entry = _STATIC.get(id(combination))
    if entry is not None and entry[0] is combination:
        return entry[1]
    axles = tuple(
        _Axle(i, k, axle.tyre, _saturates(axle.tyre), _friction(axle.tyre))
        for i, unit in enumerate(combination.units)
        for k, axle in enumerate(unit.axles)
    )
    static = _Static(
        axles=axles,
        masses=tuple(float(unit.mass) for unit in combination.units),
        friction=max(axle.friction for axle in axles),
        limits=_guard_limits(combination)
        if not all(u.has_body_box for u in combination.units)
        else jackknife_limit(combination),
    )
    if len(_STATIC) >= 256:
        _STATIC.pop(next(iter(_STATIC)))
    _STATIC[id(combination)] = (combination, static)
    return static


def check_channels(model: Any, channels: Mapping[str, np.ndarray], completed: bool) -> list[str]:
    """Every validity range the run left, as messages (empty: inside the model's range).

    Parameters
    ----------
    model
        The model that produced the run (its ``combination``, ``n_units``, ``name``).
    channels
        The run's channels (:mod:`roadtrain.models.channels` names). A
        :class:`~roadtrain.models.channels.Channels` mapping is judged from the arrays it is
        built from where that suffices (finiteness), so only the channels a guard reads are
        computed.
    completed
        Whether the run completed; a diverged run is judged on its finite samples and also
        reported for the non-finite ones elsewhere (its ``message``).
    """
    out: list[str] = []
    combination: Combination = model.combination
    static = _static(combination)
    raw_finite = getattr(channels, "raw_finite", None)
    # every channel finite, known from the recorded arrays: the guards need no masks
    finite = raw_finite is not None and raw_finite() is True
    if completed and not finite:
        bad = sorted(k for k, v in channels.items() if not np.all(np.isfinite(v)))
        if bad:
            out.append(f"non-finite values in channels {bad[:5]}")
    # articulation and reversing
    for i, limit in enumerate(static.limits):
        key = f"articulation_{i}"
        if key in channels and _max_abs(channels[key]) > limit:
            out.append(
                f"articulation {i} reaches {math.degrees(_max_abs(channels[key])):.1f} deg, "
                f"beyond the geometric jack-knife limit {math.degrees(limit):.1f} deg of its "
                "bodies"
            )
    if "vx_0" in channels and not getattr(model, "supports_reversing", False):
        vx = channels["vx_0"][np.isfinite(channels["vx_0"])]
        if vx.size and float(np.min(vx)) < REVERSING_SPEED:
            out.append(
                f"reversing (forward speed {float(np.min(vx)):.3g} m/s): the {model.name} model "
                "does not support it"
            )
    out.extend(_tyre_violations(static, channels))
    out.extend(_friction_violation(static, channels))
    return out


def _columns(channels: Mapping[str, np.ndarray], names: list[str]) -> np.ndarray:
    """The named channels as the columns of ``(n_samples, len(names))``: a view of the recorded
    block where the channels are one (:meth:`~roadtrain.models.channels.Channels.block`), else
    stacked."""
    block = getattr(channels, "block", None)
    found = block(names) if block is not None else None
    if found is not None:
        return np.asarray(found, dtype=float)
    return np.stack([np.asarray(channels[name], dtype=float) for name in names], axis=1)


def _tyre_violations(static: _Static, channels: Mapping[str, np.ndarray]) -> list[str]:
    """Slip beyond each axle's tyre law range (one message, the worst axle named) and
    road-wheel angles beyond the steering lock (compiled scans, :mod:`.guard_scans`)."""
    beyond: list[tuple[float, str]] = []  # (how far beyond, 1 = at the limit; description)
    steer_names = [f"steer_{a.unit}_{a.index}" for a in static.axles]
    steer_names = [name for name in steer_names if name in channels]
    worst_steer = 0.0
    if steer_names:
        worst_steer = float(np.max(peak_abs(_columns(channels, steer_names))))
    rows = [
        a
        for a in static.axles
        if f"slip_{a.unit}_{a.index}" in channels and f"fz_{a.unit}_{a.index}" in channels
    ]
    if rows:
        slips, loads, ok, peaks, counts = slip_scan(
            _columns(channels, [f"slip_{a.unit}_{a.index}" for a in rows]),
            _columns(channels, [f"fz_{a.unit}_{a.index}" for a in rows]),
        )
        limit_slip = math.tan(MAX_SLIP_ANGLE)
        for row in np.flatnonzero((counts > 0) & (peaks > limit_slip)):
            a = rows[row]
            if a.saturates:
                beyond.append(
                    (
                        float(peaks[row]) / limit_slip,
                        f"unit {a.unit} axle {a.index}: slip {float(peaks[row]):.3g} beyond the "
                        f"{type(a.tyre).__name__} law's fitted range "
                        f"tan({math.degrees(MAX_SLIP_ANGLE):.0f} deg)",
                    )
                )
        beyond.extend(_linear_beyond(rows, slips, loads, ok))
    out: list[str] = []
    if beyond:
        _, worst = max(beyond)
        out.append(f"tyre slip beyond the tyre law's range on {len(beyond)} axle(s), worst {worst}")
    if worst_steer > MAX_ROAD_WHEEL_ANGLE:
        out.append(
            f"road-wheel angle reaches {math.degrees(worst_steer):.1f} deg, beyond the steering "
            f"lock {math.degrees(MAX_ROAD_WHEEL_ANGLE):.0f} deg"
        )
    return out


def _linear_beyond(
    rows: list[_Axle], slips: np.ndarray, loads: np.ndarray, ok: np.ndarray
) -> list[tuple[float, str]]:
    """Axles of a non-saturating law whose force ``C_alpha(F_z) |S_Y|`` exceeds friction
    ``mu F_z`` (with :data:`FRICTION_MARGIN`, plus 1 N): ``(demand / limit, message)`` at the
    worst sample of each. Axles of one law (equal tyres) are evaluated in one call."""
    out: list[tuple[float, str]] = []
    for members in _linear_groups(tuple(rows)):
        tyre, friction = rows[members[0]].tyre, rows[members[0]].friction
        if members == list(range(members[0], members[-1] + 1)):
            pick: Any = slice(members[0], members[-1] + 1)  # a view, no copy
        else:
            pick = members
        s, f, mask = slips[pick], loads[pick], ok[pick]
        stiffness = np.asarray(tyre.cornering_stiffness(f.ravel()), dtype=float)
        worst, ratio, demand = worst_ratio(
            stiffness.reshape(f.shape), s, f, mask, (1.0 + FRICTION_MARGIN) * friction
        )
        for m, row in enumerate(members):
            j = int(worst[m])
            if j >= 0 and ratio[m] > 1.0:
                a = rows[row]
                out.append(
                    (
                        float(ratio[m]),
                        f"unit {a.unit} axle {a.index}: slip {float(s[m, j]):.3g} makes the "
                        f"{type(a.tyre).__name__} law give {float(demand[m]):.4g} N, beyond "
                        f"friction mu F_z = {friction * float(f[m, j]):.4g} N",
                    )
                )
    return out


@functools.lru_cache(maxsize=256)
def _linear_groups(rows: tuple[_Axle, ...]) -> list[list[int]]:
    """Rows of the axles of a non-saturating law, grouped by equal tyres (computed once per
    set of axles: hashing tyre laws costs more than the check)."""
    groups: dict[Any, list[int]] = {}
    for row, a in enumerate(rows):
        if not a.saturates:
            groups.setdefault(_tyre_key(a.tyre), []).append(row)
    return list(groups.values())


def _tyre_key(tyre: Any) -> Any:
    """Tyres equal as values share one evaluation (identity for an unhashable law)."""
    try:
        hash(tyre)
    except TypeError:
        return id(tyre)
    return tyre


def _friction_violation(static: _Static, channels: Mapping[str, np.ndarray]) -> list[str]:
    n = len(static.masses)
    needed = [f"{c}_{i}" for i in range(n) for c in ("ax", "ay", "yaw")]
    if not all(key in channels for key in needed):
        return []
    # Newton: the horizontal tyre force on the combination over its mass (earth axes)
    peak = peak_horizontal_acceleration(
        _columns(channels, [f"yaw_{i}" for i in range(n)]),
        _columns(channels, [f"ax_{i}" for i in range(n)]),
        _columns(channels, [f"ay_{i}" for i in range(n)]),
        np.asarray(static.masses, dtype=float),
    )
    available = static.friction * _G
    if peak >= 0.0 and peak > (1.0 + FRICTION_MARGIN) * available:
        return [
            f"horizontal acceleration of the combination reaches {peak:.4g} m/s^2, "
            f"beyond the available friction mu g = {available:.3g} m/s^2"
        ]
    return []
