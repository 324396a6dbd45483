"""Low-speed runs of the one-track model with its tyres: the quasi-static (v -> 0) march.

At walking pace the inertial terms of the one-track equations are ``O(v^2 / R)`` while the
tyre forces depend only on the slip angles, i.e. on ``v_y / v`` and ``r / v``. The low-speed
standards (swept path, tail and frontal swing, low-speed off-tracking; NTC: "at a speed not
above 5 km/h", recalled) are therefore evaluated on the **one-track model with its tyres at
1 km/h in its quasi-static limit**: at every instant the generalised speeds (lateral velocity and
yaw rate of the prime mover, articulation rates), the drive force and the steer angle are those
for which

    dnu/dt = M^-1 Q(q, nu, u) = 0          (all generalised accelerations, one-track equations)
    v_P . n = -k n_P                       (the guide point P stays on the path)

with ``v_x`` of the prime mover fixed at 1 km/h, solved by Newton's method with a reused
(chord) Jacobian, and the positions ``q`` are marched along the path with Heun's rule. Tyre scrub
of multi-axle groups, which the kinematic equivalent axle neglects (issue 10: -3 % on the
A-double's low-speed off-tracking at R = 50 m), is thereby included. The kinematic model stays
available as :attr:`LowSpeedModel.KINEMATIC` (documented error: see ``KINEMATIC_ERROR``).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.models import OneTrackModel
from roadtrain.models.channels import build_channels
from roadtrain.models.one_track_equations import AXLE_OUT_SIZE, UNIT_OUT_SIZE, unit_poses
from roadtrain.pbs.common import ManoeuvreFailed
from roadtrain.sim import SimulationResult
from roadtrain.sim.bound_rhs import bound_dynamics

__all__ = ["KINEMATIC_ERROR", "LOW_SPEED", "LowSpeedModel", "MarchCase", "march", "march_many"]

#: Speed of the quasi-static low-speed runs [m/s] (1 km/h).
LOW_SPEED = 1.0 / 3.6
#: Documented bound of the kinematic option's relative error on low-speed off-tracking against
#: the tyre model (shipped combinations, R = 12.5-50 m; measured -3.3 % to +2.9 %, test-enforced).
#: Where a combination has no steady tyre-model state on the circle (a trailer axle near the turn
#: centre, e.g. the B-double and road train at R = 12.5 m), the tyre model reports "failed to
#: complete" rather than a number.
KINEMATIC_ERROR = 0.05


class LowSpeedModel(enum.Enum):
    """Which model the low-speed standards use."""

    #: The one-track model with its tyres at 1 km/h (quasi-static; default).
    TYRE = "one-track tyre model at 1 km/h (quasi-static)"
    #: The zero-slip model with kinematic equivalent axles (option; error <= KINEMATIC_ERROR).
    KINEMATIC = "kinematic (zero slip, equivalent axles)"


def _drive_weights(model: OneTrackModel) -> np.ndarray:
    system = model.system
    loads = np.where(system.driven, system.axle_loads, 0.0)
    if loads.sum() <= 0.0:
        loads = system.axle_loads.copy()
    return loads / loads.sum()


def march(
    model: OneTrackModel,
    guide: Callable[[float, float], tuple[float, float, float]],
    *,
    guide_x: float,
    guide_y: float,
    x0: np.ndarray,
    distance: float,
    step: float = 0.1,
    gain: float = 2.0,
    tolerance: float = 1e-9,
) -> SimulationResult:
    """March the one-track model quasi-statically along a guide path.

    Parameters
    ----------
    model
        The one-track model.
    guide
        ``guide(x, y) -> (offset, nx, ny)``: signed offset of the guide point from the path [m]
        and the unit normal along which the offset is counted.
    guide_x, guide_y
        Guide point in the prime mover's axes, from its CoG [m].
    x0
        Initial state (positions used; speeds are solved for).
    distance
        Distance travelled by the prime mover [m].
    step
        Distance step [m].
    gain
        Path-return rate per metre travelled [1/m].
    tolerance
        Convergence bound of the equilibrium residual [g-units of acceleration].

    Returns
    -------
    SimulationResult
        Channels of the one-track model, time at :data:`LOW_SPEED`.

    Raises
    ------
    ManoeuvreFailed
        If the equilibrium cannot be found (Newton does not converge).
    """
    out = march_many(
        [MarchCase(model, guide, guide_x, guide_y, np.asarray(x0, dtype=float), distance)],
        step=step,
        gain=gain,
        tolerance=tolerance,
    )[0]
    if isinstance(out, ManoeuvreFailed):
        raise out
    return out


@dataclass(frozen=True, slots=True)
class MarchCase:
    """One member of :func:`march_many`: model, guide path, guide point [m], start state and
    the distance the prime mover travels [m]."""

    model: OneTrackModel
    guide: Callable[[float, float], tuple[float, float, float]]
    guide_x: float = field(metadata={"unit": "m"})
    guide_y: float = field(metadata={"unit": "m"})
    x0: np.ndarray
    distance: float = field(metadata={"unit": "m"})


def march_many(
    cases: Sequence[MarchCase],
    *,
    step: float = 0.1,
    gain: float = 2.0,
    tolerance: float = 1e-9,
) -> list[SimulationResult | ManoeuvreFailed]:
    """:func:`march` of several models of one structure in lock-step (one batch).

    Every member follows exactly the single march's algorithm (its own chord Jacobian, refactored
    when its Newton iteration stalls, its own convergence test); the arrays of all members are
    updated together, so the per-step cost of the numpy work is shared and only the equations
    are evaluated per member. A member that finds no equilibrium drops out with its
    :class:`ManoeuvreFailed`; the others go on. A member stops at its own distance: the march is
    causal, so its samples are those of its single march, whatever the others' distances.

    Returns
    -------
    list
        Per member its :class:`SimulationResult` or the :class:`ManoeuvreFailed` it ended with.
    """
    first = cases[0].model
    p = first.packed
    n, nq = p.n_units, first.nq
    n_steer, n_axles = p.n_steer, p.n_axles
    m = len(cases)
    for c in cases:
        other = c.model.packed
        if (other.n_units, other.n_steer, other.n_axles, c.model.nq) != (n, n_steer, n_axles, nq):
            raise ValueError("march_many needs models of one structure")
    arrays = [c.model.packed.arrays() for c in cases]
    dyns = [bound_dynamics(c.model, a) for c, a in zip(cases, arrays, strict=True)]
    unit_out = np.zeros((n, UNIT_OUT_SIZE))
    axle_out = np.zeros((p.n_axles, AXLE_OUT_SIZE))
    weights = np.array([_drive_weights(c.model) for c in cases])
    gx = np.array([c.guide_x for c in cases])
    gy = np.array([c.guide_y for c in cases])
    v = LOW_SPEED
    n_unknown = n + 3  # steer, drive force, vy_0, r_0, articulation rates
    velocity_slots = [nq + 1, nq + 2, *range(nq + 3, 2 * nq)]

    def assemble(q: np.ndarray, w: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.empty((len(k), 2 * nq))
        x[:, :nq] = q
        x[:, nq] = v
        x[:, velocity_slots] = w[:, 2:]
        u = np.zeros((len(k), n_steer + n_axles + 1))
        u[:, 0] = w[:, 0]
        u[:, n_steer : n_steer + n_axles] = w[:, 1:2] * weights[k]
        return x, u

    def residual(q: np.ndarray, w: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, u = assemble(q, w, k)
        dx = np.empty_like(x)
        for row, member in enumerate(k):
            dx[row] = dyns[member](x[row], u[row], unit_out, axle_out)
        psi = q[:, 2]
        c, s = np.cos(psi), np.sin(psi)
        px = q[:, 0] + gx[k] * c - gy[k] * s
        py = q[:, 1] + gx[k] * s + gy[k] * c
        normal = np.array(
            [cases[member].guide(a, b) for member, a, b in zip(k, px, py, strict=True)]
        )
        vpx = x[:, nq] - x[:, nq + 2] * gy[k]
        vpy = x[:, nq + 1] + x[:, nq + 2] * gx[k]
        vgx, vgy = vpx * c - vpy * s, vpx * s + vpy * c
        res = np.empty((len(k), n_unknown))
        res[:, :-1] = dx[:, nq:] / 9.80665  # generalised accelerations, in g-like units
        res[:, -1] = (vgx * normal[:, 1] + vgy * normal[:, 2] + gain * v * normal[:, 0]) / v
        return res, dx[:, :nq]

    scale = np.array([1e-4, 1e2, *([1e-4 * v] * (n + 1))])
    chord = np.zeros((m, n_unknown, n_unknown))  # inverses of the reused Newton Jacobians
    failed: dict[int, ManoeuvreFailed] = {}

    def factor(q: np.ndarray, w: np.ndarray, k: np.ndarray) -> np.ndarray:
        r0, _ = residual(q, w, k)
        jac = np.empty((len(k), n_unknown, n_unknown))
        for j in range(n_unknown):
            dw = w.copy()
            dw[:, j] += scale[j]
            jac[:, :, j] = (residual(q, dw, k)[0] - r0) / scale[j]
        # each chord is reused over many Newton steps: its inverse (a small dense matrix) makes
        # each step one product instead of a LAPACK call
        inverse = np.full_like(jac, np.nan)
        for row in range(len(k)):
            try:
                inverse[row] = np.linalg.inv(jac[row])
            except np.linalg.LinAlgError:
                pass  # NaN: this member's iteration cannot converge and it drops out
        return inverse

    def solve(
        q: np.ndarray, w: np.ndarray, k: np.ndarray, fresh: bool
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Equilibria of members ``k``; returns speeds, position rates and a converged mask."""
        out_w, out_qdot = w.copy(), np.zeros((len(k), nq))
        done = np.zeros(len(k), dtype=bool)
        for attempt in range(2):
            todo = np.flatnonzero(~done)
            if attempt == 1 or fresh:
                chord[k[todo]] = factor(q[todo], w[todo], k[todo])
            trial = w[todo].copy()
            for _ in range(6):
                if len(todo) == 0:
                    break
                res, qdot = residual(q[todo], trial, k[todo])
                ok = np.max(np.abs(res), axis=1) < tolerance
                out_w[todo[ok]], out_qdot[todo[ok]] = trial[ok], qdot[ok]
                done[todo[ok]] = True
                keep = ~ok
                todo, trial = todo[keep], trial[keep]
                trial = trial - np.einsum("kij,kj->ki", chord[k[todo]], res[keep])
            if done.all():
                break
        return out_w, out_qdot, done

    # Adams-Bashforth 2 in distance (one equilibrium per step), linear predictor of the speeds
    own_steps = np.array([int(np.ceil(c.distance / step)) for c in cases])
    n_steps = int(own_steps.max())
    dt = step / v
    q = np.array([np.asarray(c.x0[:nq], dtype=float) for c in cases])
    w_prev = w = np.zeros((m, n_unknown))
    qdot_prev: np.ndarray | None = None
    states = np.empty((m, n_steps + 1, 2 * nq))
    inputs = np.empty((m, n_steps + 1, n_steer + n_axles + 1))
    alive = np.arange(m)
    for i in range(n_steps + 1):
        guess = 2.0 * w - w_prev if i > 1 else w
        new_w, qdot, done = solve(q[alive], guess[alive], alive, fresh=i == 0)
        for member in alive[~done]:
            failed[int(member)] = ManoeuvreFailed(
                "no quasi-static equilibrium of the one-track model at 1 km/h"
            )
        w_prev = w
        w = w.copy()
        w[alive] = new_w
        x, u = assemble(q[alive], new_w, alive)
        states[alive, i], inputs[alive, i] = x, u
        full_qdot = np.zeros((m, nq))
        full_qdot[alive] = qdot
        if qdot_prev is None:
            q = q + dt * full_qdot
        else:
            q = q + dt * (1.5 * full_qdot - 0.5 * qdot_prev)
        qdot_prev = full_qdot
        alive = alive[done & (own_steps[alive] > i)]
        if len(alive) == 0:
            break
    time = np.arange(n_steps + 1) * dt
    return [
        failed[k]
        if k in failed
        else _result(
            c.model,
            time[: own_steps[k] + 1],
            states[k, : own_steps[k] + 1],
            inputs[k, : own_steps[k] + 1],
        )
        for k, c in enumerate(cases)
    ]


def _result(
    model: OneTrackModel, time: np.ndarray, states: np.ndarray, inputs: np.ndarray
) -> SimulationResult:
    from roadtrain.backends import to_numba

    p = model.packed
    arrays = p.arrays()
    units = np.zeros((len(time), p.n_units, UNIT_OUT_SIZE))
    axles = np.zeros((len(time), p.n_axles, AXLE_OUT_SIZE))
    poses = np.zeros((len(time), p.n_units, 3))
    pose = to_numba(unit_poses)
    dynamics = bound_dynamics(model, arrays)
    for i in range(len(time)):
        dynamics(states[i], inputs[i], units[i], axles[i])
        poses[i] = np.asarray(pose(states[i], p.unit_real))
    channels, unit_names = build_channels(model, time, states, inputs, units, axles, poses)
    return SimulationResult(
        time=time,
        channels=channels,
        units=unit_names,
        states=states,
        inputs=inputs,
        metadata={"model": LowSpeedModel.TYRE.value},
    )


def guide_point(model: Any) -> tuple[float, float]:
    """Outer (right) steer-tyre centre in the prime mover's axes from its CoG [m]."""
    system = model.system
    k = system.steered_axles[0]
    return float(system.axle_x[k]), -float(system.axle_half_track[k])


def steady_circle(
    model: OneTrackModel, radius: float, articulation: np.ndarray | None = None
) -> dict[str, float]:
    """Steady turning of the one-track model at 1 km/h with the steer-axle centre on ``radius``.

    Unknowns: steer, drive force, ``v_y``, ``r`` of the prime mover and the articulation angles
    (articulation rates zero); equations: every generalised acceleration zero and
    ``|v_P| = r R`` for the steer-axle centre P. Solved by Newton's method (scipy ``root``),
    from ``articulation`` (e.g. the kinematic steady state) [rad] or, failing that, by
    continuation from a wide circle.

    Returns
    -------
    dict
        ``offtracking`` = R minus the distance of the last unit's centre line from the turn
        centre [m], ``steer`` [rad], ``yaw_rate`` [rad/s] and ``residual`` (largest, in g).

    Raises
    ------
    ManoeuvreFailed
        If no steady state is found.
    """
    from scipy.optimize import root

    from roadtrain.backends import to_numba

    p = model.packed
    n, nq = p.n_units, model.nq
    arrays = p.arrays()
    dyn = bound_dynamics(model, arrays)
    unit_out = np.zeros((n, UNIT_OUT_SIZE))
    axle_out = np.zeros((p.n_axles, AXLE_OUT_SIZE))
    weights = _drive_weights(model)
    n_steer, n_axles = p.n_steer, p.n_axles
    v = LOW_SPEED
    xs, _ = guide_point(model)
    wheelbase_guess = max(abs(xs), 1.0)

    def assemble(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.zeros(2 * nq)
        x[3:nq] = z[4:]
        x[nq], x[nq + 1], x[nq + 2] = v, z[2], z[3]
        u = np.zeros(n_steer + n_axles + 1)
        u[0] = z[0]
        u[n_steer : n_steer + n_axles] = z[1] * 1e3 * weights
        return x, u

    def residual(z: np.ndarray) -> np.ndarray:
        x, u = assemble(z)
        dx = dyn(x, u, unit_out, axle_out)
        speed_p = np.hypot(v, z[2] + z[3] * xs)
        return np.concatenate([dx[nq:] / 9.80665, [(speed_p - z[3] * radius) / v]])

    def solve_at(r_target: float, z_start: np.ndarray) -> tuple[np.ndarray, float, str]:
        nonlocal radius
        radius = r_target
        sol = root(residual, z_start, method="hybr", options={"xtol": 1e-13})
        return sol.x, float(np.max(np.abs(residual(sol.x)))), str(sol.message)

    target = radius
    z = np.zeros(n + 3)
    z[0] = np.arcsin(min(0.9, wheelbase_guess / target))
    z[3] = v / target
    if articulation is not None:
        z[4:] = articulation
    z, worst, message = solve_at(target, z)
    if worst > 1e-9:  # continuation from a wide circle down to the target radius
        z = np.zeros(n + 3)
        for r_step in np.geomspace(20.0 * target, target, 25):
            z[3] = z[3] if z[3] else v / r_step
            z, worst, message = solve_at(float(r_step), z)
    if worst > 1e-9:
        raise ManoeuvreFailed(f"no steady low-speed turn of radius {target} m: {message}")
    sol_x = z
    x, _ = assemble(sol_x)
    vy, r = x[nq + 1], x[nq + 2]
    cx, cy = -vy / r, v / r  # instantaneous centre in the prime mover's axes (pose 0 at origin)
    pose = np.asarray(to_numba(unit_poses)(x, p.unit_real))
    px, py, psi = pose[n - 1]
    distance = abs(-(cx - px) * np.sin(psi) + (cy - py) * np.cos(psi))
    return {
        "offtracking": float(radius - distance),
        "steer": float(sol_x[0]),
        "yaw_rate": float(r),
        "residual": worst,
    }
