"""The two-point driver as an in-loop controller of :class:`roadtrain.sim.Simulation`.

>>> model = OneTrackModel(load_combination("a_double_6x4"))
>>> road = straight_road(n_lanes=2)
>>> driver = TwoPointDriver(model, road, lvc_driver(), lane_id=-2,
...                         schedule=ModeSchedule.of((2.0, DriverMode.LANE_CHANGE_LEFT)))
>>> run = driver.simulate(duration=30.0, speed=80 / 3.6)
>>> run.steering_wheel_angle    # [rad]

The road is sampled once into arrays (:class:`RoadSamples`) that the compiled driver reads; the
driver localises itself with a local nearest-sample search from an index kept in its state, so
a step costs microseconds (DESIGN.md section 4). Everything heavy stays in the kernel; this
module only packs parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from roadtrain.driver import kernel as K
from roadtrain.driver.batch import _system_of, run_batch, run_rows
from roadtrain.driver.kernel import _global_index, _localise
from roadtrain.driver.modes import MAX_SWITCHES, DriverMode, ModeSchedule
from roadtrain.driver.parameters import DriverParameters, FarPoint, lvc_driver
from roadtrain.errors import RoadtrainValidationError
from roadtrain.jit import njit
from roadtrain.models.system import System, VehicleModel
from roadtrain.quantities import check_finite, check_positive, quantity
from roadtrain.road import (
    Lane,
    LaneKind,
    LaneSection,
    Line,
    Marking,
    MarkingType,
    ReferenceLine,
    Road,
)
from roadtrain.sim import Simulation, SimulationResult
from roadtrain.sim.controllers import Ports

__all__ = [
    "LeadObject",
    "RoadSamples",
    "TwoPointDriver",
    "DriverRun",
    "straight_road",
    "offtracking_coefficients",
    "run_batch",
    "run_rows",
]


def straight_road(n_lanes: int = 2, *, length: float = 3000.0, lane_width: float = 3.5) -> Road:
    """A straight, flat one-way road: lanes ``-1`` (left, fast) to ``-n_lanes`` (right).

    The reference line is the left edge, as in :func:`roadtrain.road.highway`.
    """
    check_positive("length", length)
    broken = Marking(type=MarkingType.BROKEN, width=0.15)
    solid = Marking(type=MarkingType.SOLID, width=0.3)
    lanes = tuple(
        Lane.constant(-(i + 1), lane_width, marking=solid if i == n_lanes - 1 else broken)
        for i in range(n_lanes)
    )
    return Road(
        reference_line=ReferenceLine.chain([Line(length=length)]),
        lane_sections=(LaneSection(s=0.0, right=lanes, centre_marking=solid),),
        name=f"straight {n_lanes} lanes",
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class LeadObject:
    """A lead vehicle or obstacle moving along the road at constant acceleration.

    Parameters
    ----------
    position
        Station of its rear at ``t = 0`` [m].
    speed
        Speed at ``t = 0`` [m/s] (0: a stopped object).
    acceleration
        Constant acceleration [m/s^2]; a decelerating object stops and stays.
    lane_id
        Road lane it is in; ``0`` means it is relevant in every lane.
    """

    position: float = field(metadata={"unit": "m"})
    speed: float = quantity("m/s", default=0.0)
    acceleration: float = quantity("m/s^2", default=0.0)
    lane_id: int = 0

    def __post_init__(self) -> None:
        check_finite("position", self.position)
        check_finite("speed", self.speed)
        check_finite("acceleration", self.acceleration)
        if self.speed < 0.0:
            raise RoadtrainValidationError("speed", self.speed, "must be >= 0")

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Station of the rear [m] and speed [m/s] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        a, v0 = self.acceleration, self.speed
        if a < 0.0:
            t_stop = -v0 / a
            tc = np.minimum(t, t_stop)
        else:
            tc = t
        return self.position + v0 * tc + 0.5 * a * tc**2, np.maximum(v0 + a * tc, 0.0)


@dataclass(frozen=True, slots=True)
class RoadSamples:
    """A road sampled at a constant station step for the compiled driver.

    ``centre`` and ``width`` have one row per lane, ordered right to left; ``lane_ids`` gives
    the road lane id of each row.
    """

    s0: float = field(metadata={"unit": "m"})
    ds: float = field(metadata={"unit": "m"})
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    grade: np.ndarray
    lane_ids: tuple[int, ...]
    centre: np.ndarray
    width: np.ndarray

    @classmethod
    def from_road(
        cls,
        road: Road,
        *,
        ds: float = 1.0,
        s_start: float = 0.0,
        s_end: float | None = None,
        lane_ids: Sequence[int] | None = None,
    ) -> RoadSamples:
        """Sample ``road`` every ``ds`` [m] from ``s_start`` to ``s_end`` [m].

        ``lane_ids`` default: every driving lane of the first lane section.
        """
        check_positive("ds", ds)
        end = road.length if s_end is None else min(float(s_end), road.length)
        n = int(np.floor((end - s_start) / ds)) + 1
        if n < 3:
            raise RoadtrainValidationError("s_end", s_end, "needs at least three samples")
        s = s_start + ds * np.arange(n)
        x, y, h, k = road.reference_line.evaluate(s)
        if lane_ids is None:
            sec = road.lane_sections[0]
            lane_ids = [lane.id for lane in sec.lanes if lane.kind is LaneKind.DRIVING]
        centres = np.array([road.lane_centre_offset(i, s) for i in lane_ids])
        order = np.argsort(centres[:, 0])
        ids = tuple(int(lane_ids[i]) for i in order)
        centres = centres[order]
        widths = np.array([road.lane_width(i, s) for i in ids])
        if not np.all(np.isfinite(centres)) or not np.all(np.isfinite(widths)):
            raise RoadtrainValidationError("lane_ids", ids, "every lane must exist along the road")
        return cls(
            s0=float(s_start),
            ds=float(ds),
            x=x,
            y=y,
            heading=h,
            curvature=k,
            grade=np.arctan(road.grade(s)),
            lane_ids=ids,
            centre=centres,
            width=widths,
        )

    def window(self, s_start: float, s_end: float) -> RoadSamples:
        """The samples between stations ``s_start`` and ``s_end`` [m] (clamped to the sampled
        range; at least three samples): a short block for predictions over a few hundred metres,
        so that a batch does not copy the whole road per member (issue 14, prerequisite 7)."""
        check_finite("s_start", s_start)
        check_finite("s_end", s_end)
        if s_end <= s_start:
            raise RoadtrainValidationError("s_end", s_end, f"must exceed s_start = {s_start}")
        n = len(self.x)
        i0 = int(np.clip(np.floor((s_start - self.s0) / self.ds), 0, n - 3))
        i1 = int(np.clip(np.ceil((s_end - self.s0) / self.ds), i0 + 2, n - 1)) + 1
        cut = slice(i0, i1)
        return RoadSamples(
            s0=self.s0 + i0 * self.ds,
            ds=self.ds,
            x=self.x[cut],
            y=self.y[cut],
            heading=self.heading[cut],
            curvature=self.curvature[cut],
            grade=self.grade[cut],
            lane_ids=self.lane_ids,
            centre=self.centre[:, cut],
            width=self.width[:, cut],
        )

    @property
    def station(self) -> np.ndarray:
        """Station of each sample [m]."""
        return self.s0 + self.ds * np.arange(len(self.x))

    def lane_index(self, lane_id: int) -> int:
        """Row of road lane ``lane_id``."""
        if lane_id not in self.lane_ids:
            raise RoadtrainValidationError("lane_id", lane_id, f"not sampled; have {self.lane_ids}")
        return self.lane_ids.index(lane_id)

    def pack(self) -> np.ndarray:
        """The road block of the driver parameters (layout in :mod:`roadtrain.driver.kernel`)."""
        cols = [self.x, self.y, self.heading, self.curvature, self.grade]
        # index of the first sample at or after each one with nonzero curvature (n: none), so
        # that the kernel's curvature scans skip straight road without reading it
        n = len(self.x)
        curved = np.append(np.flatnonzero(np.asarray(self.curvature) != 0.0), n)
        next_curved = curved[np.searchsorted(curved, np.arange(n))]
        return np.concatenate(
            [*cols, self.centre.ravel(), self.width.ravel(), next_curved.astype(float)]
        ).astype(float)


def offtracking_coefficients(model: VehicleModel | System) -> tuple[float, float]:
    """Steady-state off-tracking of the last axle, ``OT = kappa (c0 - V^2 c2)`` [m].

    Bernard & Vanderploeg (SAE 800151), digest 6 item 3: ``c0 = (sum x_f^2 - sum x_r^2) / 2``
    [m^2] (low-speed, inboard) and ``c2 = sum (x_f - x_r) / CC / g`` [s^2] (high-speed,
    outboard), with ``x_f`` the front point (steered axle or front coupling) and ``x_r`` the rear
    coupling of each unit relative to its kinematic equivalent axle (+ ahead) and ``CC`` the
    cornering coefficient of the unit's unsteered axles [1/rad].
    """
    system = model if isinstance(model, System) else System(model)
    stiffness = system.cornering_stiffness
    loads = system.axle_loads
    kin_x = system.kinematic_axle_x
    front_x = system.front_coupling_x
    rear_x = system.rear_coupling_x
    units = system.axle_units
    unsteered = ~system.steered
    c0 = 0.0
    c2 = 0.0
    for i in range(system.n_units):
        kin = float(kin_x[i])
        x_f = (system.steer_axle_x if i == 0 else float(front_x[i])) - kin
        x_r = float(rear_x[i]) - kin if i < system.n_units - 1 else 0.0
        mine = (units == i) & unsteered
        cc = float(np.sum(stiffness[mine]) / np.sum(loads[mine]))
        c0 += 0.5 * (x_f**2 - x_r**2)
        c2 += (x_f - x_r) / cc / system.gravity
    return c0, c2


@njit(error_model="numpy")  # the inlined _localise: numpy division
def _frenet_track(params, xs, ys):  # type: ignore[no-untyped-def]
    n = xs.shape[0]
    s = np.empty(n)
    d = np.empty(n)
    idx = _global_index(params, xs[0], ys[0])
    for i in range(n):
        if not np.isfinite(xs[i]):
            s[i] = np.nan
            d[i] = np.nan
            continue
        s[i], d[i], idx = _localise(params, xs[i], ys[i], idx)
    return s, d


class TwoPointDriver:
    """Human-like driver (two-point steering, optic longitudinal control) for the sim kernel.

    Parameters
    ----------
    model
        A :class:`~roadtrain.models.OneTrackModel` (its packed data give mass, axles, eye).
    road
        A :class:`~roadtrain.road.Road` (sampled every 1 m) or prepared :class:`RoadSamples`.
    parameters
        Driver parameters (default :func:`lvc_driver`).
    lane_id
        Road lane the driver starts in.
    schedule
        Timed mode switches.
    lead
        Optional lead vehicle / obstacle.
    leads
        Lead vehicles / obstacles per lane (e.g. from an object list); the driver follows the
        nearest one ahead in its lane or in the lane it changes to (at most
        :data:`~roadtrain.driver.kernel.MAX_LEADS` together with ``lead``).
    """

    output = K.driver_output
    update = K.driver_update
    hold = K.driver_hold

    def __init__(
        self,
        model: VehicleModel | System,
        road: Road | RoadSamples,
        parameters: DriverParameters | None = None,
        *,
        lane_id: int,
        schedule: ModeSchedule | None = None,
        lead: LeadObject | None = None,
        leads: Sequence[LeadObject] = (),
    ) -> None:
        self.system = _system_of(model)
        self.model = self.system.model
        self.samples = road if isinstance(road, RoadSamples) else RoadSamples.from_road(road)
        self.parameters = parameters or lvc_driver()
        self.lane_id = int(lane_id)
        self.lane = self.samples.lane_index(self.lane_id)
        self.schedule = schedule or ModeSchedule()
        self.lead = lead
        self.leads = ((lead,) if lead is not None else ()) + tuple(leads)
        if len(self.leads) > K.MAX_LEADS:
            raise RoadtrainValidationError(
                "leads", len(self.leads), f"at most {K.MAX_LEADS} lead objects"
            )
        self._params = self._pack()
        self.ports = Ports(reads=self.system.state_names, writes=self.system.input_names)

    # --- Controller protocol ----------------------------------------------------------------
    def params(self) -> np.ndarray:
        """The packed parameter row (a fresh copy)."""
        return self._params.copy()

    def lane_change_feasible(self, mode: DriverMode, state: np.ndarray | None = None) -> bool:
        """Whether ``mode`` can be started from the driver state ``state`` (default: the
        initial state): a lane change needs a sampled lane on that side of the target lane
        (issue 14, prerequisite 5). Every other mode is feasible."""
        row = self.initial_state() if state is None else np.asarray(state, dtype=float)
        target = int(row[K.S_TARGET])
        if mode is DriverMode.LANE_CHANGE_LEFT:
            return target + 1 < len(self.samples.lane_ids)
        if mode is DriverMode.LANE_CHANGE_RIGHT:
            return target - 1 >= 0
        return True

    @staticmethod
    def infeasible(state: np.ndarray) -> bool:
        """Whether a lane change into a lane that does not exist was requested (the kernel
        flags it in the driver state and keeps the lane)."""
        return bool(np.asarray(state)[K.S_INFEASIBLE] > 0.5)

    def initial_state(
        self, mode: DriverMode = DriverMode.MAINTAIN_LANE, *, wheel_angle: float = 0.0
    ) -> np.ndarray:
        """Driver state at the start: in ``lane_id``; a mode other than maintain is applied at
        the first update (the state-vector mode interface, see :mod:`roadtrain.driver.modes`)."""
        state = np.zeros(K.STATE_SIZE)
        state[K.S_MODE] = int(mode)
        state[K.S_PENDING] = 0.0 if mode is DriverMode.MAINTAIN_LANE else 1.0
        state[K.S_ORIGIN] = self.lane
        state[K.S_TARGET] = self.lane
        state[K.S_SSW] = -1e12
        state[K.S_WCMD] = wheel_angle
        state[K.S_WHEEL] = wheel_angle
        state[K.S_HEAD] = -1.0
        return state

    # --- packing ------------------------------------------------------------------------------
    def _pack(self) -> np.ndarray:
        system = self.system
        if not system.capabilities.driver:
            raise RoadtrainValidationError(
                "model", system.model.name, "the driver needs the one-track model"
            )
        if not system.has_driven_axle:
            raise RoadtrainValidationError("model", system.combination.name, "has no driven axle")
        st, sp = self.parameters.steering, self.parameters.speed
        road = self.samples.pack()
        n_axles = system.n_axles
        steer = system.input_slice("steer")
        h = np.zeros(K.HEADER)
        h[K.P_N] = len(self.samples.x)
        h[K.P_NL] = len(self.samples.lane_ids)
        h[K.P_DS] = self.samples.ds
        h[K.P_S0] = self.samples.s0
        # the vehicle block: quantities and input/state indices resolved by name
        h[K.P_MASS] = system.total_mass
        h[K.P_ROLL] = system.constant_resistance
        h[K.P_DRAG] = system.drag_coefficient
        h[K.P_GRAV] = system.gravity
        h[K.P_NAX] = n_axles
        h[K.P_FX0] = system.input_slice("fx").start
        h[K.P_STEER] = system.input_index("steer")
        h[K.P_NSTEER] = steer.stop - steer.start
        h[K.P_GRADE_IN] = system.input_index("grade")
        h[K.P_NQ] = system.state_index("vx_0")
        h[K.P_EYE] = system.steer_axle_x + st.eye_ahead_of_front_axle
        h[K.P_FRONT] = float(system.body_front_x[0])
        c0, c2 = offtracking_coefficients(system)
        h[K.P_OT] = st.offtracking_compensation * c0
        h[K.P_OT2] = st.offtracking_compensation * c2
        h[K.P_LENGTH] = float(system.combination.total_length)
        for index, value in (
            (K.P_KF, st.k_far),
            (K.P_KN, st.k_near),
            (K.P_KI, st.k_integral),
            (K.P_NMAX, st.near_integral_limit),
            (K.P_NEAR, st.near_distance),
            (K.P_FART, st.far_time),
            (K.P_FARMIN, st.far_min_distance),
            (K.P_FARMODE, 1.0 if st.far_point is FarPoint.TANGENT else 0.0),
            (K.P_DELAY, st.reaction_time),
            (K.P_LAG, st.neuromuscular_lag),
            (K.P_RATIO, st.steering_ratio),
            (K.P_WMAX, st.max_wheel_angle),
            (K.P_WRATE, st.max_wheel_rate),
            (K.P_TLC, st.lane_change_time),
            (K.P_TABORT, st.abort_time),
            (K.P_VSET, sp.desired_speed),
            (K.P_ALAT, sp.comfort_lateral_acceleration * sp.curve_margin),
            (K.P_ADEC, sp.comfort_deceleration),
            (K.P_AACC, sp.max_acceleration),
            (K.P_DMAX, sp.max_deceleration),
            (K.P_DEM, sp.emergency_deceleration),
            (K.P_JMAX, sp.max_jerk),
            (K.P_JBRAKE, sp.brake_jerk),
            (K.P_JEM, sp.emergency_jerk),
            (K.P_KV, sp.speed_gain),
            (K.P_TH, sp.time_headway),
            (K.P_D0, sp.standstill_distance),
            (K.P_KGAP, sp.gap_gain),
            (K.P_KREL, sp.relative_speed_gain),
            (K.P_TAUDOT, sp.tau_dot_reference),
            (K.P_TAUON, sp.tau_onset_deceleration),
            (K.P_MARGIN, sp.stop_margin),
        ):
            h[index] = value
        h[K.P_LEAD] = len(self.leads)
        for j, lead in enumerate(self.leads):
            row = K.P_LEADS + K.LEAD_SIZE * j
            h[row] = lead.position
            h[row + 1] = lead.speed
            h[row + 2] = lead.acceleration
            h[row + 3] = -1 if lead.lane_id == 0 else self.samples.lane_index(lead.lane_id)
        sw = self.schedule.switches
        assert len(sw) <= MAX_SWITCHES
        h[K.P_NSW] = len(sw)
        for k, s in enumerate(sw):
            h[K.P_SW + 2 * k] = s.time
            h[K.P_SW + 2 * k + 1] = int(s.mode)
        h[K.P_LANE0] = self.lane
        weights = np.concatenate([system.drive_weights, system.brake_weights])
        h[K.P_WEIGHTS] = K.HEADER
        h[K.P_ROAD] = K.HEADER + 2 * n_axles
        return np.concatenate([h, weights, road]).astype(float)

    # --- convenience --------------------------------------------------------------------------
    def vehicle_state(
        self, speed: float, *, station: float = 20.0, offset: float = 0.0
    ) -> np.ndarray:
        """One-track state: straight running at ``speed`` [m/s] along the road at ``station``
        [m] (unit 0's CoG), ``offset`` [m] left of the start lane's centre."""
        smp = self.samples
        s = np.array([station])
        h = float(np.interp(s, smp.station, smp.heading)[0])
        x0 = float(np.interp(s, smp.station, smp.x)[0])
        y0 = float(np.interp(s, smp.station, smp.y)[0])
        d = float(np.interp(s, smp.station, smp.centre[self.lane])[0]) + offset
        return self.model.initial_state(
            speed, x=x0 - d * np.sin(h), y=y0 + d * np.cos(h), heading=h
        )

    def simulation(
        self,
        *,
        duration: float,
        speed: float,
        dt: float = 0.05,
        station: float = 20.0,
        offset: float = 0.0,
    ) -> Simulation:
        """A :class:`~roadtrain.sim.Simulation` with this driver in the loop."""
        return Simulation(
            self.model,
            duration=duration,
            dt=dt,
            initial_state=self.vehicle_state(speed, station=station, offset=offset),
            controller=self,
        )

    def simulate(
        self,
        *,
        duration: float,
        speed: float,
        dt: float = 0.05,
        station: float = 20.0,
        offset: float = 0.0,
    ) -> DriverRun:
        """Run the closed loop and return the result with driver channels."""
        result = self.simulation(
            duration=duration, speed=speed, dt=dt, station=station, offset=offset
        ).run()
        return DriverRun(result=result, driver=self)

    def frenet(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Station and left offset [m] of a *track* of points (consecutive points close)."""
        return _frenet_track(
            self._params, np.ascontiguousarray(x, float), np.ascontiguousarray(y, float)
        )


@dataclass(frozen=True, slots=True)
class DriverRun:
    """A closed-loop result and the driver that produced it."""

    result: SimulationResult
    driver: TwoPointDriver
    _cache: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def time(self) -> np.ndarray:
        """Time [s]."""
        return self.result.time

    @property
    def steering_wheel_angle(self) -> np.ndarray:
        """Steering-wheel angle [rad] (road-wheel angle times the steering ratio)."""
        steer = self.result[f"input_{self.driver.model.steer_input_name()}"]
        return np.asarray(steer) * self.driver.parameters.steering.steering_ratio

    def axle_offset(self, unit: int, axle: int) -> tuple[np.ndarray, np.ndarray]:
        """Station and left offset [m] of an axle centre from the road reference line."""
        key = f"{unit}_{axle}"
        if key not in self._cache:
            s, d = self.driver.frenet(self.result[f"axle_x_{key}"], self.result[f"axle_y_{key}"])
            self._cache[key] = np.stack([s, d])
        s, d = self._cache[key]
        return s, d

    def lane_centre(self, lane_id: int, station: np.ndarray) -> np.ndarray:
        """Offset of the centre of road lane ``lane_id`` [m] at ``station`` [m]."""
        smp = self.driver.samples
        return np.interp(station, smp.station, smp.centre[smp.lane_index(lane_id)])

    def speed(self) -> np.ndarray:
        """Longitudinal speed of unit 0 [m/s]."""
        return np.asarray(self.result["vx_0"])
