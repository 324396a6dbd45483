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
from typing import Any

import numpy as np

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


@functools.lru_cache(maxsize=256)
def _limits(combination: Combination) -> tuple[float, ...]:
    out = []
    for i, coupling in enumerate(combination.couplings):
        if coupling.kind is CouplingKind.RIGID:
            out.append(math.inf)
            continue
        front, rear = combination.units[i], combination.units[i + 1]
        if front.kind in (UnitKind.DOLLY, UnitKind.C_DOLLY):
            # a dolly sits beneath the unit it carries: their plan-view boxes overlap at any
            # angle without touching; the limit is the fifth wheel's own range
            out.append(FIFTH_WHEEL_RANGE)
            continue
        # both boxes in coordinates with the coupling point at the origin, x forward
        towing_front = front.body_front - coupling.towing_x
        towing_rear = front.body_rear - coupling.towing_x
        towed_front = rear.body_front - coupling.towed_x
        towed_rear = rear.body_rear - coupling.towed_x
        # the parts that do not already overlap in straight running (different heights)
        towing_part = (towing_front, max(towing_rear, towed_front))
        towed_part = (min(towed_front, towing_rear), towed_rear)
        if towing_part[0] <= towing_part[1] or towed_part[0] <= towed_part[1]:
            out.append(math.pi)
            continue
        a = _box(*towing_part, 0.5 * front.body_width)
        b0 = _box(*towed_part, 0.5 * rear.body_width)
        limit = math.pi
        for theta in np.radians(np.arange(0.5, 180.0, 0.5)):
            c, s = math.cos(theta), math.sin(theta)
            b = b0 @ np.array([[c, s], [-s, c]])
            if _overlap(a, b):
                limit = float(theta)
                break
        out.append(limit)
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
    wheel's range :data:`FIFTH_WHEEL_RANGE` instead.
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
    limits = jackknife_limit(model.combination)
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


def check_channels(model: Any, channels: Mapping[str, np.ndarray], completed: bool) -> list[str]:
    """Every validity range the run left, as messages (empty: inside the model's range).

    Parameters
    ----------
    model
        The model that produced the run (its ``combination``, ``n_units``, ``name``).
    channels
        The run's channels (:mod:`roadtrain.models.channels` names).
    completed
        Whether the run completed; a diverged run is judged on its finite samples and also
        reported for the non-finite ones elsewhere (its ``message``).
    """
    out: list[str] = []
    combination: Combination = model.combination
    if completed:
        bad = sorted(k for k, v in channels.items() if not np.all(np.isfinite(v)))
        if bad:
            out.append(f"non-finite values in channels {bad[:5]}")
    # articulation and reversing
    for i, limit in enumerate(jackknife_limit(combination)):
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
    out.extend(_tyre_violations(combination, channels))
    out.extend(_friction_violation(combination, channels))
    return out


def _tyre_violations(combination: Combination, channels: Mapping[str, np.ndarray]) -> list[str]:
    """Slip beyond each axle's tyre law range (one message, the worst axle named) and
    road-wheel angles beyond the steering lock."""
    beyond: list[tuple[float, str]] = []  # (how far beyond, 1 = at the limit; description)
    worst_steer = 0.0
    for i, unit in enumerate(combination.units):
        for k, axle in enumerate(unit.axles):
            steer = channels.get(f"steer_{i}_{k}")
            if steer is not None:
                worst_steer = max(worst_steer, _max_abs(steer))
            slip = channels.get(f"slip_{i}_{k}")
            fz = channels.get(f"fz_{i}_{k}")
            if slip is None or fz is None:
                continue
            ok = np.isfinite(slip) & np.isfinite(fz)
            s, f = np.abs(slip[ok]), np.maximum(fz[ok], 0.0)
            if s.size == 0:
                continue
            tyre = axle.tyre
            law = type(tyre).__name__
            if _saturates(tyre):
                ratio = float(s.max()) / math.tan(MAX_SLIP_ANGLE)
                if ratio > 1.0:
                    beyond.append(
                        (
                            ratio,
                            f"unit {i} axle {k}: slip {float(s.max()):.3g} beyond the {law} "
                            f"law's fitted range tan({math.degrees(MAX_SLIP_ANGLE):.0f} deg)",
                        )
                    )
                continue
            demand = np.asarray(tyre.cornering_stiffness(f), dtype=float) * s
            limit = (1.0 + FRICTION_MARGIN) * _friction(tyre) * f + 1.0
            j = int(np.argmax(demand / limit))
            if demand[j] > limit[j]:
                beyond.append(
                    (
                        float(demand[j] / limit[j]),
                        f"unit {i} axle {k}: slip {float(s[j]):.3g} makes the {law} law give "
                        f"{float(demand[j]):.4g} N, beyond friction mu F_z = "
                        f"{_friction(tyre) * float(f[j]):.4g} N",
                    )
                )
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


def _friction_violation(combination: Combination, channels: Mapping[str, np.ndarray]) -> list[str]:
    units = combination.units
    needed = [f"{c}_{i}" for i in range(len(units)) for c in ("ax", "ay", "yaw")]
    if not all(key in channels for key in needed):
        return []
    fx = np.zeros_like(channels["ay_0"], dtype=float)
    fy = np.zeros_like(fx)
    total = 0.0
    for i, unit in enumerate(units):
        psi, ax, ay = channels[f"yaw_{i}"], channels[f"ax_{i}"], channels[f"ay_{i}"]
        fx = fx + unit.mass * (ax * np.cos(psi) - ay * np.sin(psi))
        fy = fy + unit.mass * (ax * np.sin(psi) + ay * np.cos(psi))
        total += unit.mass
    acc = np.hypot(fx, fy) / total
    acc = acc[np.isfinite(acc)]
    mu = max(_friction(axle.tyre) for unit in units for axle in unit.axles)
    available = mu * _G
    if acc.size and float(acc.max()) > (1.0 + FRICTION_MARGIN) * available:
        return [
            f"horizontal acceleration of the combination reaches {float(acc.max()):.4g} m/s^2, "
            f"beyond the available friction mu g = {available:.3g} m/s^2"
        ]
    return []
