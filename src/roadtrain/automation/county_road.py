"""County-road driving with two strategies, the driver model and the MPC (thesis 5.2, papers 1-2).

Both strategies drive the same stretch of ``road.county_road(seed)`` in the right lane with the
one-track A-double; both are measured from the simulation channels alone:

* lane clearance: the smallest distance of any axle centre or body corner to the lane borders
  (negative: out of the lane);
* the largest |a_y| of every unit's CoG;
* the front axle's acceleration and jerk (``a_f = (a_x - r^2 l_f, a_y + dr/dt l_f)``; jerk by
  central differences of the recorded channel);
* the largest deceleration before curves (the thesis's drivers complained about harsh ones):
  braking where the road 150 m ahead bends more sharply than at the vehicle (|kappa| above
  1/600 m there, below it here).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel
from roadtrain.ocp.adapter import VehicleAdapter
from roadtrain.ocp.mpc import MpcSettings, MpcSolver, MpcTrajectoryGenerator
from roadtrain.ocp.road_frame import RoadFrame
from roadtrain.parameter_sets import load_combination
from roadtrain.road import Road, county_road

__all__ = ["CountyRoadDrive", "DriveMetrics", "Strategy", "comparison_table", "drive_county_road"]

#: Curvature above which a stretch counts as a curve [1/m].
CURVE_CURVATURE = 1.0 / 600.0
#: Look-ahead for "before a curve" [m].
CURVE_PREVIEW = 150.0


class Strategy(enum.Enum):
    """How the vehicle is driven."""

    DRIVER = "driver"  #: the two-point driver model (:mod:`roadtrain.driver`)
    MPC = "mpc"  #: the receding-horizon optimal control (:mod:`roadtrain.ocp.mpc`)


@dataclass(frozen=True)
class DriveMetrics:
    """The comparison figures of one drive (module docstring)."""

    lane_clearance: float = field(metadata={"unit": "m"})
    max_lateral_acceleration: tuple[float, ...] = field(metadata={"unit": "m/s^2"})
    max_front_axle_jerk: float = field(metadata={"unit": "m/s^3"})
    rms_front_axle_jerk: float = field(metadata={"unit": "m/s^3"})
    max_deceleration_before_curves: float = field(metadata={"unit": "m/s^2"})
    mean_speed: float = field(metadata={"unit": "m/s"})


@dataclass(frozen=True)
class CountyRoadDrive:
    """One strategy's drive: channels along time and its metrics."""

    strategy: Strategy
    seed: int
    time: np.ndarray = field(metadata={"unit": "s"})
    station: np.ndarray = field(metadata={"unit": "m"})
    offset: np.ndarray = field(metadata={"unit": "m"})  # of unit 0's CoG, left positive
    front_axle_ax: np.ndarray = field(metadata={"unit": "m/s^2"})
    front_axle_ay: np.ndarray = field(metadata={"unit": "m/s^2"})
    metrics: DriveMetrics


def drive_county_road(
    strategy: Strategy,
    seed: int = 0,
    *,
    start: float = 0.0,
    length: float = 600.0,
    speed: float = 19.44,
    combination: str = "a_double_6x4",
    mpc: MpcSettings | None = None,
    mpc_solver: MpcSolver = MpcSolver.IPOPT,
) -> CountyRoadDrive:
    """Drive ``length`` [m] of ``county_road(seed)`` from ``start`` with ``strategy``.

    Parameters
    ----------
    strategy
        Driver model or MPC.
    seed
        County-road seed.
    start, length
        Stretch driven [m].
    speed
        Cruise speed [m/s] (70 km/h); both strategies slow for curves on their own.
    combination
        Shipped combination name.
    mpc
        MPC settings (default: :class:`MpcSettings` at ``speed`` with ``mpc_solver``).
    mpc_solver
        How the default MPC settings solve each step (IPOPT or the real-time iteration).
    """
    if not isinstance(strategy, Strategy):
        raise RoadtrainValidationError("strategy", strategy, "must be a Strategy")
    if not length > 0.0:
        raise RoadtrainValidationError("length", length, "must be > 0")
    road = county_road(seed)
    model = OneTrackModel(load_combination(combination))
    if strategy is Strategy.DRIVER:
        channels = _drive_with_driver(model, road, start, length, speed)
    else:
        if not isinstance(mpc_solver, MpcSolver):
            raise RoadtrainValidationError("mpc_solver", mpc_solver, "must be an MpcSolver")
        settings = mpc or MpcSettings(cruise_speed=speed, solver=mpc_solver)
        run = MpcTrajectoryGenerator(model, road, settings).run(start=start, length=length)
        channels = {name: run.channel(name) for name in _names(model)}
    return _measure(strategy, seed, model, road, channels)


def _names(model: OneTrackModel) -> list[str]:
    adapter = VehicleAdapter(model)
    names = ["time", "x_0", "y_0", "vx_0", "ax_0", "ay_0", "yaw_rate_0", "yaw_acc_0"]
    names += [f"ay_{i}" for i in range(model.n_units)]
    for point in adapter.point_names():
        kind, rest = point.split("_", 1)
        names += [f"{kind}_x_{rest}", f"{kind}_y_{rest}"]
    return names


def _drive_with_driver(
    model: OneTrackModel, road: Road, start: float, length: float, speed: float
) -> dict[str, np.ndarray]:
    from roadtrain.driver import TwoPointDriver, lvc_driver

    driver = TwoPointDriver(model, road, lvc_driver(desired_speed=speed), lane_id=-1)
    duration = round(length / speed * 1.3 / 0.05) * 0.05
    run = driver.simulate(duration=duration, speed=speed, station=max(start, 20.0))
    result = run.result
    s, _ = road.to_frenet(result["x_0"], result["y_0"])
    keep = s <= start + length
    return {name: np.asarray(result[name])[keep] for name in _names(model)}


def _measure(
    strategy: Strategy,
    seed: int,
    model: OneTrackModel,
    road: Road,
    ch: dict[str, np.ndarray],
) -> CountyRoadDrive:
    adapter = VehicleAdapter(model)
    frame = RoadFrame(road, -1)
    t = ch["time"]
    s, d = road.to_frenet(ch["x_0"], ch["y_0"])
    clearance = np.inf
    for point in adapter.point_names():
        kind, rest = point.split("_", 1)
        sp, dp = road.to_frenet(ch[f"{kind}_x_{rest}"], ch[f"{kind}_y_{rest}"])
        right, left = frame.lane_borders(sp)
        clearance = min(clearance, float(np.min(np.minimum(dp - right, left - dp))))
    lf = adapter.front_axle_x
    ax_f = ch["ax_0"] - ch["yaw_rate_0"] ** 2 * lf
    ay_f = ch["ay_0"] + ch["yaw_acc_0"] * lf
    jerk = np.hypot(np.gradient(ax_f, t), np.gradient(ay_f, t))
    here = np.abs(frame.curvature(s))
    ahead = np.max(
        np.abs(frame.curvature(s[:, None] + np.linspace(0.0, CURVE_PREVIEW, 16)[None, :])), axis=1
    )
    before = (here < CURVE_CURVATURE) & (ahead >= CURVE_CURVATURE)
    decel = float(np.max(-ch["ax_0"][before], initial=0.0))
    metrics = DriveMetrics(
        lane_clearance=clearance,
        max_lateral_acceleration=tuple(
            float(np.max(np.abs(ch[f"ay_{i}"]))) for i in range(model.n_units)
        ),
        max_front_axle_jerk=float(np.max(jerk)),
        rms_front_axle_jerk=float(np.sqrt(np.mean(jerk**2))),
        max_deceleration_before_curves=max(decel, 0.0),
        mean_speed=float((s[-1] - s[0]) / (t[-1] - t[0])),
    )
    return CountyRoadDrive(
        strategy=strategy,
        seed=seed,
        time=t,
        station=s,
        offset=d,
        front_axle_ax=ax_f,
        front_axle_ay=ay_f,
        metrics=metrics,
    )


def comparison_table(drives: list[CountyRoadDrive]) -> str:
    """A markdown table of the drives' metrics."""
    rows = [
        "| strategy | seed | lane clearance [m] | max a_y last unit [m/s^2] | max jerk [m/s^3] "
        "| rms jerk [m/s^3] | max decel before curves [m/s^2] | mean speed [km/h] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for dr in drives:
        m = dr.metrics
        rows.append(
            f"| {dr.strategy.value} | {dr.seed} | {m.lane_clearance:.2f} "
            f"| {m.max_lateral_acceleration[-1]:.2f} | {m.max_front_axle_jerk:.2f} "
            f"| {m.rms_front_axle_jerk:.2f} | {m.max_deceleration_before_curves:.2f} "
            f"| {3.6 * m.mean_speed:.1f} |"
        )
    return "\n".join(rows)
