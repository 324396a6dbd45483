"""The low-speed 90 degree turn (``low-speed-90-turn-v1``) and its path coordinates.

Definition (NTC low-speed swept path, recalled, digest 3.3, unverified; OpenPBS
``LowSpeedCurve``, digest 3.2): a left turn of 90 degrees whose guide point - the centre of the
outer (right) tyre of the steer axle - follows a straight approach, a circular arc of radius
R = 12.5 m and a straight exit, at low speed. Default model: the one-track model with its tyres
at 1 km/h in its quasi-static limit (:mod:`roadtrain.pbs.quasi_static`; tyre scrub of
multi-axle groups included, the guide point held on the path). Option
(``LowSpeedModel.KINEMATIC``): the zero-slip model (:class:`~roadtrain.models.KinematicModel`),
documented error against the tyre model ``quasi_static.KINEMATIC_ERROR``.

Kinematic path following (exact, no controller gains): for the guide point P at ``(L, -h)`` from the
prime mover's kinematic equivalent axle K (L equivalent wheelbase, h half track), zero lateral
slip of K gives, with ``beta = psi_path(s) - psi``,

    d psi / d s = sin(beta) / L,        ds/dt = v / (cos(beta) - (h/L) sin(beta)),
    tan(delta) = sin(beta) / (cos(beta) - (h/L) sin(beta)),

so P moves exactly along the path. This small ODE is integrated with scipy, and the resulting
steer history drives the n-unit kinematic model (tabulated input), whose trailers follow as
tractrices. The residual guide-point path error is reported.

Path coordinates (:func:`path_coordinates`): station ``s`` along the guide path (radial lines
in the arc, perpendiculars on the straights) and inward offset ``n`` (positive to the inside of
the turn, 0 on the guide path).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from roadtrain.models import KinematicModel, OneTrackModel
from roadtrain.pbs.common import ManoeuvreFailed
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.quasi_static import LOW_SPEED, LowSpeedModel, MarchCase, guide_point, march_many
from roadtrain.quantities import check_positive, quantity
from roadtrain.sim import Simulation, SimulationResult, Tabulated

__all__ = [
    "LOW_SPEED_TURN_ID",
    "LowSpeedTurn",
    "TurnRun",
    "run_low_speed_turns_tyre",
    "outline_points",
    "path_coordinates",
    "run_low_speed_turn",
    "run_low_speed_turn_tyre",
    "turn_run",
]

LOW_SPEED_TURN_ID = "low-speed-90-turn-v1"


@dataclass(frozen=True, slots=True, kw_only=True)
class LowSpeedTurn:
    """Settings of the 90 degree turn.

    Parameters
    ----------
    radius
        Radius of the guide point's arc [m] (12.5 m).
    approach
        Straight run of the guide point before the arc [m].
    exit_margin
        Straight run after the arc beyond the combination's length [m].
    speed
        Speed of the prime mover in the kinematic model [m/s] (time is only a parameter).
    dt
        Output step [s] (kinematic model).
    model
        Tyre model at 1 km/h (default) or the kinematic equivalent axle.
    step
        Distance step of the tyre-model march [m].
    """

    radius: float = quantity("m", default=12.5)
    approach: float = quantity("m", default=5.0)
    exit_margin: float = quantity("m", default=15.0)
    speed: float = quantity("m/s", default=1.0)
    dt: float = quantity("s", default=0.05)
    model: LowSpeedModel = LowSpeedModel.TYRE
    step: float = quantity("m", default=0.25)

    def __post_init__(self) -> None:
        for name in ("radius", "approach", "exit_margin", "speed", "dt", "step"):
            check_positive(name, getattr(self, name))

    def settings(self) -> dict[str, float | str]:
        """The settings as plain values."""
        return {
            "manoeuvre": LOW_SPEED_TURN_ID,
            "radius_m": self.radius,
            "guide_point": "outer steer-tyre centre",
            "turn_angle_deg": 90.0,
            "model": self.model.value,
            "speed_kmh": (LOW_SPEED if self.model is LowSpeedModel.TYRE else self.speed) * 3.6,
        }


def path_heading(s: np.ndarray | float, turn: LowSpeedTurn) -> np.ndarray:
    """Heading of the guide path at station ``s`` (0 at the arc start) [rad]."""
    return np.clip(np.asarray(s, dtype=float) / turn.radius, 0.0, np.pi / 2)


def path_coordinates(
    x: np.ndarray, y: np.ndarray, turn: LowSpeedTurn
) -> tuple[np.ndarray, np.ndarray]:
    """Station ``s`` and inward offset ``n`` of points (x, y) [m] (arc start at the origin,
    approach along +x, centre at (0, R), exit along +y at x = R)."""
    r = turn.radius
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    s = np.empty_like(x)
    n = np.empty_like(x)
    approach = (x < 0.0) & (y <= r)
    exit_ = y > r
    arc = ~approach & ~exit_
    s[approach], n[approach] = x[approach], y[approach]
    dx, dy = x[arc], r - y[arc]
    s[arc] = r * np.arctan2(dx, dy)
    n[arc] = r - np.hypot(dx, dy)
    s[exit_] = r * np.pi / 2 + (y[exit_] - r)
    n[exit_] = r - x[exit_]
    return s, n


@dataclass(frozen=True, slots=True)
class TurnRun:
    """A run of the turn: the kinematic result, the steer used and the guide-point error [m]."""

    turn: LowSpeedTurn
    result: SimulationResult
    steer: np.ndarray
    path_error: float = field(metadata={"unit": "m"})
    wheelbase: float = field(metadata={"unit": "m"})
    half_track: float = field(metadata={"unit": "m"})
    speed: float = field(default=1.0, metadata={"unit": "m/s"})


def _guide_geometry(model: KinematicModel) -> tuple[float, float, float]:
    system = model.system
    k = system.steered_axles[0]
    x_s = system.steer_axle_x
    return x_s, x_s - float(system.kinematic_axle_x[0]), float(system.axle_half_track[k])


def run_low_speed_turn(model: KinematicModel, turn: LowSpeedTurn) -> TurnRun:
    """Run the turn on the kinematic ``model``.

    Raises
    ------
    ManoeuvreFailed
        If the guide point cannot be kept on the path (steer beyond 80 degrees).
    """
    from scipy.integrate import solve_ivp

    x_s, wheelbase, half = _guide_geometry(model)
    length = model.combination.total_length
    s_end = turn.approach + turn.radius * np.pi / 2 + length + turn.exit_margin
    duration = float(np.ceil(s_end / turn.speed / turn.dt) * turn.dt)
    t = np.arange(int(round(duration / turn.dt)) + 1) * turn.dt
    ratio = half / wheelbase

    def rhs(_t: float, z: np.ndarray) -> np.ndarray:
        beta = path_heading(z[0] - turn.approach, turn) - z[1]
        denominator = np.cos(beta) - ratio * np.sin(beta)
        ds = turn.speed / denominator
        return np.array([ds, ds * np.sin(beta) / wheelbase])

    sol = solve_ivp(
        rhs, (0.0, duration), [0.0, 0.0], t_eval=t, max_step=0.5, rtol=1e-10, atol=1e-10
    )
    if not sol.success:
        raise ManoeuvreFailed(f"the guide-point path cannot be followed: {sol.message}")
    beta = path_heading(sol.y[0] - turn.approach, turn) - sol.y[1]
    steer = np.arctan2(np.sin(beta), np.cos(beta) - ratio * np.sin(beta))
    if np.max(np.abs(steer)) > np.radians(80.0):
        raise ManoeuvreFailed("the turn needs more than 80 degrees of steer")
    # unit 0's CoG so that the guide point starts at (-approach, 0), heading 0
    x0 = model.initial_state(x=-turn.approach - x_s, y=half)
    sim = Simulation(
        model,
        {
            "steer": Tabulated(times=tuple(t), values=tuple(steer)),
            "speed": Tabulated(times=(0.0, duration), values=(turn.speed, turn.speed)),
        },
        duration=duration,
        dt=turn.dt,
        initial_state=x0,
    )
    result = sim.run()
    if not result.completed:
        raise ManoeuvreFailed(f"the low-speed turn {result.message}")
    psi = result["yaw_0"]
    gx = result["x_0"] + x_s * np.cos(psi) + half * np.sin(psi)
    gy = result["y_0"] + x_s * np.sin(psi) - half * np.cos(psi)
    _, offset = path_coordinates(gx, gy, turn)
    return TurnRun(turn, result, steer, float(np.max(np.abs(offset))), wheelbase, half, turn.speed)


def outline_points(
    model: KinematicModel, result: SimulationResult, spacing: float = 0.2
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every body-outline point (sides sampled every ``spacing`` m) and every tyre centre over
    time: arrays ``x``, ``y`` of shape ``(n_samples, n_points)`` [m] and the unit of each point."""
    system = model.system
    body_front, body_rear, body_half = (
        system.body_front_x,
        system.body_rear_x,
        system.body_half_width,
    )
    axle_x, half_track = system.axle_x, system.axle_half_track
    xs, ys, owners = [], [], []
    for i in range(system.n_units):
        front, rear, half = body_front[i], body_rear[i], body_half[i]
        m = max(2, int(np.ceil((front - rear) / spacing)) + 1)
        along = np.linspace(rear, front, m)
        across = np.linspace(-half, half, max(2, int(np.ceil(2 * half / spacing)) + 1))
        bx = np.concatenate([along, along, np.full_like(across, front), np.full_like(across, rear)])
        by = np.concatenate([np.full_like(along, half), np.full_like(along, -half), across, across])
        for k in system.axles_of(i):
            ax, ht = axle_x[k], half_track[k]
            bx = np.concatenate([bx, [ax, ax]])
            by = np.concatenate([by, [ht, -ht]])
        psi = result[f"yaw_{i}"][:, None]
        c, s = np.cos(psi), np.sin(psi)
        xs.append(result[f"x_{i}"][:, None] + bx[None] * c - by[None] * s)
        ys.append(result[f"y_{i}"][:, None] + bx[None] * s + by[None] * c)
        owners.append(np.full(len(bx), i))
    return np.hstack(xs), np.hstack(ys), np.concatenate(owners)


def _guide_offset(x: float, y: float, turn: LowSpeedTurn) -> tuple[float, float, float]:
    """Outward offset of (x, y) from the guide path and its gradient (unit normal)."""
    r = turn.radius
    if y > r:  # exit straight x = R
        return x - r, 1.0, 0.0
    if x < 0.0:  # approach straight y = 0
        return -y, 0.0, -1.0
    dx, dy = x, y - r
    d = float(np.hypot(dx, dy))
    return d - r, dx / d, dy / d


def run_low_speed_turn_tyre(model: OneTrackModel, turn: LowSpeedTurn) -> TurnRun:
    """Run the turn on the one-track ``model`` with its tyres at 1 km/h (quasi-static march).

    Raises
    ------
    ManoeuvreFailed
        If no equilibrium is found along the path.
    """
    out = run_low_speed_turns_tyre([model], turn)[0]
    if isinstance(out, ManoeuvreFailed):
        raise out
    return out


def run_low_speed_turns_tyre(
    models: Sequence[OneTrackModel], turn: LowSpeedTurn
) -> list[TurnRun | ManoeuvreFailed]:
    """:func:`run_low_speed_turn_tyre` of several models of one structure, marched as one batch
    (:func:`~roadtrain.pbs.quasi_static.march_many`; each member's run is that of the single
    march; members of other total lengths stop at their own distances).

    Returns
    -------
    list
        Per model its :class:`TurnRun` or the :class:`ManoeuvreFailed` it ended with.
    """
    cases = []
    for model in models:
        gx, gy = guide_point(model)
        length = model.combination.total_length
        distance = turn.approach + turn.radius * np.pi / 2 + length + turn.exit_margin
        x0 = model.initial_state(x=-turn.approach - gx, y=-gy)
        cases.append(
            MarchCase(
                model, lambda x, y: _guide_offset(x, y, turn), float(gx), float(gy), x0, distance
            )
        )
    marched = dict(enumerate(march_many(cases, step=turn.step)))
    out: list[TurnRun | ManoeuvreFailed] = []
    for k, model in enumerate(models):
        result = marched[k]
        if isinstance(result, ManoeuvreFailed):
            out.append(result)
            continue
        gx, gy = cases[k].guide_x, cases[k].guide_y
        psi = result["yaw_0"]
        px = result["x_0"] + gx * np.cos(psi) - gy * np.sin(psi)
        py = result["y_0"] + gx * np.sin(psi) + gy * np.cos(psi)
        _, offset = path_coordinates(px, py, turn)
        steer = result.inputs[:, 0]
        if np.max(np.abs(steer)) > np.radians(80.0):
            out.append(ManoeuvreFailed("the turn needs more than 80 degrees of steer"))
            continue
        wheelbase = gx - float(model.system.kinematic_axle_x[0])
        out.append(
            TurnRun(turn, result, steer, float(np.max(np.abs(offset))), wheelbase, -gy, LOW_SPEED)
        )
    return out


def turn_run(assessment: Assessment) -> TurnRun:
    """The (cached) 90 degree turn of ``assessment`` (model: ``assessment.low_speed_model``)."""
    turn = LowSpeedTurn(model=assessment.low_speed_model)
    if turn.model is LowSpeedModel.TYRE:
        return assessment.cached(
            ("low-speed-turn", turn), lambda: run_low_speed_turn_tyre(assessment.one_track, turn)
        )
    return assessment.cached(
        ("low-speed-turn", turn), lambda: run_low_speed_turn(assessment.kinematic, turn)
    )
