"""Receding-horizon (MPC) trajectory generator, closed loop on the simulated vehicle.

Every ``step`` seconds the generator solves a spatial problem over the next ``horizon_time``
(at the reference speed) of road: min-jerk of the front axle with least-squares tracking of the
lane centre and of a speed profile, under the cornering constraints (every axle and body corner
in the lane, friction ellipse per axle, last-unit lateral acceleration, actuator limits),
warm-started from the previous plan shifted along the road. The plan's steer angle and axle
forces drive the one-track model in the compiled simulation kernel for one step (the plant); the
plant's state, projected onto the road, starts the next plan.

Speed profile: the cruise speed, capped in curves at ``sqrt(a_y,comfort / |kappa|)`` and
approached with at most ``comfort_deceleration``: ``v_ref(s) = min_{s' >= s}
sqrt(v_cap(s')^2 + 2 b (s' - s))`` (so the slowing starts before the curve, not in it).

Solvers (:class:`MpcSolver`): full IPOPT each step (stage-wise Hessian, exact or Gauss-Newton,
:mod:`roadtrain.ocp.structured`), warm-started from the shifted plan and its shifted
multipliers; or the real-time iteration (:mod:`roadtrain.ocp.rti`): one Gauss-Newton QP per
step on the linearisation about the shifted plan (condensed, qpOASES, by default; the first plan
of a run comes from IPOPT). The stage functions are composed from compiled pieces by
default (:mod:`roadtrain.ocp.composed`; the ``SX`` interpreter where no C compiler is found).

Plants (:class:`Plant`): the one-track model the plan uses, or the two-track model with roll and
load transfer of the same combination (thesis 4.3.1), driven by the same steer angle and
per-axle force demands (split equally between each axle's wheels).
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel, TwoTrackModel
from roadtrain.ocp.cornering import (
    CorneringOptions,
    CorneringProblem,
    CorneringSolution,
    Hessian,
    Limits,
    ObjectiveWeights,
    OptimisationFailed,
)
from roadtrain.ocp.rti import QpSolver, RealTimeIteration
from roadtrain.quantities import check_positive, quantity
from roadtrain.road import Road
from roadtrain.sim import Simulation, SimulationResult, Tabulated

__all__ = [
    "MpcRun",
    "MpcSettings",
    "MpcSolver",
    "MpcTrajectoryGenerator",
    "Plant",
    "QpSolver",
    "speed_profile",
]


class MpcSolver(enum.Enum):
    """How each MPC step is solved."""

    IPOPT = "ipopt"  #: IPOPT to convergence, warm-started from the shifted plan
    RTI = "rti"  #: one Gauss-Newton QP about the shifted plan (real-time iteration)


class Plant(enum.Enum):
    """The simulated vehicle the plans drive."""

    ONE_TRACK = "one-track"  #: the planning model itself
    TWO_TRACK = "two-track"  #: the two-track model with roll and load transfer


@dataclass(frozen=True, slots=True, kw_only=True)
class MpcSettings:
    """Horizon, update period, references and weights of the MPC."""

    horizon_time: float = quantity("s", default=6.0, doc="horizon at the cruise speed")
    intervals: int = 20
    step: float = quantity("s", default=0.5, doc="period of re-planning")
    cruise_speed: float = quantity("m/s", default=16.67, doc="speed on straights")
    comfort_lateral_acceleration: float = quantity(
        "m/s^2", default=1.5, doc="a_y that caps the speed in curves"
    )
    comfort_deceleration: float = quantity(
        "m/s^2", default=0.5, doc="largest planned deceleration of the speed profile"
    )
    jerk_weight: float = quantity("s^5/m^2", default=1.0, doc="weight of int |j_f|^2 dt")
    offset_weight: float = quantity("1/(m^2 s)", default=2.0, doc="lane-centre tracking")
    speed_weight: float = quantity("s/m^2", default=0.5, doc="speed tracking")
    substeps: int = 2
    solver: MpcSolver = MpcSolver.IPOPT
    hessian: Hessian = Hessian.EXACT
    qp_solver: QpSolver = QpSolver.QPOASES
    plant: Plant = Plant.ONE_TRACK
    #: stage functions composed from compiled pieces (:mod:`roadtrain.ocp.composed`; the
    #: ``SX`` interpreter where no C compiler is found or with ``ROADTRAIN_OCP_COMPILE=0``).
    #: The first build of a combination compiles its pieces (~15-20 s on a busy 2-core
    #: machine), then they are cached on disk.
    compiled: bool = True
    #: carry IPOPT's multipliers (shifted) to the next step with the primal plan
    warm_multipliers: bool = True
    #: threads that evaluate the stage functions (1: serial; the same values bit for bit,
    #: faster only when the machine has idle cores)
    threads: int = 1

    def __post_init__(self) -> None:
        for name in ("compiled", "warm_multipliers"):
            if not isinstance(getattr(self, name), bool):
                raise RoadtrainValidationError(name, getattr(self, name), "must be True or False")
        for name, kind in (
            ("solver", MpcSolver),
            ("qp_solver", QpSolver),
            ("plant", Plant),
            ("hessian", Hessian),
        ):
            if not isinstance(getattr(self, name), kind):
                raise RoadtrainValidationError(
                    name, getattr(self, name), f"must be a {kind.__name__}"
                )
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or self.threads < 1:
            raise RoadtrainValidationError("threads", self.threads, "must be an integer >= 1")
        if (
            isinstance(self.substeps, bool)
            or not isinstance(self.substeps, int)
            or self.substeps < 1
        ):
            raise RoadtrainValidationError("substeps", self.substeps, "must be an integer >= 1")
        for name in (
            "horizon_time",
            "step",
            "cruise_speed",
            "comfort_lateral_acceleration",
            "comfort_deceleration",
        ):
            check_positive(name, getattr(self, name))
        if self.horizon_time < 5.0:
            raise RoadtrainValidationError("horizon_time", self.horizon_time, "must be >= 5 s")
        if (
            isinstance(self.intervals, bool)
            or not isinstance(self.intervals, int)
            or (self.intervals < 4)
        ):
            raise RoadtrainValidationError("intervals", self.intervals, "must be an integer >= 4")

    def weights(self) -> ObjectiveWeights:
        """The least-squares objective."""
        return ObjectiveWeights(
            jerk=self.jerk_weight, offset=self.offset_weight, speed=self.speed_weight
        )


def speed_profile(
    curvature: np.ndarray,
    station: np.ndarray,
    cruise: float,
    lateral_acceleration: float,
    deceleration: float,
) -> np.ndarray:
    """``v_ref`` [m/s] at ``station`` (module docstring); ``curvature`` [1/m] on the same grid."""
    cap = np.minimum(cruise, np.sqrt(lateral_acceleration / np.maximum(np.abs(curvature), 1e-9)))
    v2 = cap**2
    # backward pass: v(s)^2 <= v(s + ds)^2 + 2 b ds
    for i in range(len(station) - 2, -1, -1):
        v2[i] = min(v2[i], v2[i + 1] + 2.0 * deceleration * (station[i + 1] - station[i]))
    return np.sqrt(v2)


@dataclass(frozen=True)
class MpcRun:
    """A closed-loop MPC drive: the plant's result per step and the solver figures."""

    segments: tuple[SimulationResult, ...]
    solve_times: np.ndarray = field(metadata={"unit": "s"})
    cpu_times: np.ndarray = field(metadata={"unit": "s"})
    iterations: np.ndarray = field(metadata={"unit": "-"})
    failures: int
    start: float = field(metadata={"unit": "m"})

    def channel(self, name: str) -> np.ndarray:
        """One channel over the whole drive (time made continuous)."""
        parts = []
        offset = 0.0
        for k, seg in enumerate(self.segments):
            values = np.asarray(seg[name], dtype=float)
            if name == "time":
                values = values + offset
                offset = float(values[-1])
            parts.append(values if k == 0 else values[1:])
        return np.concatenate(parts)


class MpcTrajectoryGenerator:
    """The MPC on a road (see the module docstring).

    Parameters
    ----------
    model
        The one-track model (plan and plant).
    road
        The road.
    settings
        Horizon, references and weights.
    limits
        The constraints.
    lane_id
        The lane driven.
    """

    def __init__(
        self,
        model: OneTrackModel,
        road: Road,
        settings: MpcSettings | None = None,
        limits: Limits | None = None,
        *,
        lane_id: int = -1,
    ) -> None:
        self.settings = settings or MpcSettings()
        self.limits = limits or Limits()
        st = self.settings
        self.horizon_length = st.horizon_time * st.cruise_speed
        options = CorneringOptions(
            entry_speed=st.cruise_speed,
            length=min(self.horizon_length, road.length),
            intervals=st.intervals,
            substeps=st.substeps,
            tolerance=1e-5,
            max_iterations=200,
        )
        self.problem = CorneringProblem(
            model,
            road,
            options,
            lane_id=lane_id,
            hessian=st.hessian,
            compiled=st.compiled,
            threads=st.threads,
        )
        self.model = model
        self.rti = (
            RealTimeIteration(self.problem, st.qp_solver) if st.solver is MpcSolver.RTI else None
        )
        self.plant: OneTrackModel | TwoTrackModel = (
            TwoTrackModel(model.combination) if st.plant is Plant.TWO_TRACK else model
        )
        self.road = road
        self._shoot = self.problem.spatial.shooting(st.substeps)
        grid = np.arange(0.0, road.length + 1.0, 1.0)
        self._grid = grid
        self._vref = speed_profile(
            self.problem.frame.curvature(grid),
            grid,
            st.cruise_speed,
            st.comfort_lateral_acceleration,
            st.comfort_deceleration,
        )

    def reference_speed(self, s: np.ndarray) -> np.ndarray:
        """The speed profile [m/s] at stations ``s``."""
        return np.interp(s, self._grid, self._vref)

    def spatial_state(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        """Station [m] and spatial state of the plant state ``x`` (steer and request set 0)."""
        sp = self.problem.spatial
        s, d = self.road.to_frenet(np.array([x[0]]), np.array([x[1]]))
        z = np.zeros(sp.nz)
        nu = self.problem.adapter.n_units
        z[sp.i_n] = float(d[0])
        z[sp.i_xi] = float(np.angle(np.exp(1j * (x[2] - self.road.heading(s)[0]))))
        z[2 : 2 + nu - 1] = x[3 : 3 + nu - 1]
        nq = self.problem.adapter.nq
        z[sp.i_vx : sp.i_vx + 3 + nu - 1] = x[nq : nq + 3 + nu - 1]
        return float(s[0]), z

    def plan(
        self, s0: float, z0: np.ndarray, guess: CorneringSolution | None = None
    ) -> CorneringSolution:
        """One MPC step: the plan from station ``s0`` and spatial state ``z0``."""
        pb = self.problem
        start = min(s0, self.road.length - pb.length)
        offsets = np.linspace(0.0, pb.length, pb.options.intervals + 1)
        vref = self.reference_speed(start + offsets)
        shifted = None if guess is None else _shift(guess, start, offsets, pb.spatial.n_path)
        if shifted is not None and guess is not None:
            shifted = self._extend(shifted, float(guess.station[-1]))
        if self.rti is not None and shifted is not None:
            return self.rti.step(
                self.settings.weights(),
                limits=self.limits,
                guess=shifted,
                start=start,
                start_state=z0,
                speed_reference=vref,
            )
        warm = self.settings.warm_multipliers and shifted is not None
        return pb.solve(
            self.settings.weights(),
            limits=self.limits,
            guess=shifted,
            start=start,
            start_state=z0,
            speed_reference=vref,
            multipliers=shifted.multipliers if warm and shifted is not None else None,
        )

    def _extend(self, shifted: CorneringSolution, end: float) -> CorneringSolution:
        """The shifted plan's nodes beyond the previous plan's ``end`` [m] integrated from the
        node before them with the planning RK4, instead of the previous plan's last node held:
        a held offset and heading error are far from the dynamics where the road curves, and
        the last interval's defect was then the start point's largest infeasibility (0.17-0.59,
        scaled, on county road 0's curve entries). The interval's control is the jerk request
        held and the steer rate (within its limit) that reaches the road's kinematic steer
        angle ``kappa l`` at the node."""
        pb = self.problem
        beyond = [int(i) for i in np.flatnonzero(shifted.station > end + 1e-9) if i > 0]
        if not beyond:
            return shifted
        states = shifted.states.copy()
        controls = shifted.controls.copy()
        sp = pb.spatial
        ds = pb.length / pb.options.intervals
        for i in beyond:
            cd = pb.frame.interval_coefficients(shifted.station[i - 1 : i], ds)[0]
            # steer towards the road's kinematic steer angle at the node (limited rate)
            target = float(pb.frame.curvature(shifted.station[i : i + 1])[0]) * (
                sp.kinematic_wheelbase
            )
            dt = ds / max(float(states[sp.i_vx, i - 1]), 1.0)
            rate = (target - float(states[sp.i_steer, i - 1])) / dt
            limit = self.limits.max_steer_rate
            controls[0, i - 1] = min(max(rate, -limit), limit)
            states[:, i] = np.asarray(
                self._shoot(states[:, i - 1], controls[:, i - 1], cd, ds)
            ).ravel()
        return dataclasses.replace(shifted, states=states, controls=controls)

    def run(self, *, start: float = 0.0, length: float = 300.0) -> MpcRun:
        """Drive ``length`` [m] of road closed loop from ``start`` on the lane centre."""
        st = self.settings
        frame = self.problem.frame
        s0 = float(start)
        d0 = float(frame.lane_centre(np.array([s0]))[0])
        x0, y0 = self.road.to_global(s0, d0)
        v0 = float(self.reference_speed(np.array([s0]))[0])
        x = self.plant.initial_state(
            v0, x=float(x0), y=float(y0), heading=float(self.road.heading(s0))
        )
        steer, acc = 0.0, 0.0
        segments: list[SimulationResult] = []
        times: list[float] = []
        cpus: list[float] = []
        iters: list[int] = []
        failures = 0
        guess: CorneringSolution | None = None
        s = s0
        sp = self.problem.spatial
        while s < s0 + length and s < self.road.length - self.problem.length:
            s, z = self.spatial_state(x)
            z[sp.i_steer], z[sp.i_acc] = steer, acc
            try:
                guess = self.plan(s, z, guess)
                times.append(guess.stats.solve_time)
                cpus.append(guess.stats.cpu_time)
                iters.append(guess.stats.iterations)
            except OptimisationFailed as exc:
                failures += 1
                times.append(exc.stats.solve_time)
                cpus.append(exc.stats.cpu_time)
                iters.append(exc.stats.iterations)
                if guess is None:
                    raise
            result = self._apply(guess, x)
            segments.append(result)
            x = np.asarray(result.states[-1], dtype=float).copy()
            steer = float(np.interp(st.step, guess.time, guess.state("steer")))
            acc = float(np.interp(st.step, guess.time, guess.state("acceleration_request")))
        return MpcRun(
            segments=tuple(segments),
            solve_times=np.array(times),
            cpu_times=np.array(cpus),
            iterations=np.array(iters),
            failures=failures,
            start=s0,
        )

    def _apply(self, plan: CorneringSolution, x: np.ndarray) -> SimulationResult:
        """The plant: the plan's steer and axle forces for one step through the kernel."""
        t = plan.time - plan.time[0]
        inputs: dict[str, Any] = {
            self.plant.steer_input_name(): Tabulated(
                times=tuple(t), values=tuple(plan.state("steer"))
            )
        }
        forces = plan.outputs["axle_force_input"]
        n_axles = self.problem.adapter.n_axles
        for k, name in enumerate(self.plant.input_names[1 : 1 + n_axles]):
            inputs[name] = Tabulated(times=tuple(t), values=tuple(forces[k]))
        inputs["grade"] = Tabulated(
            times=tuple(t), values=tuple(self.problem.frame.grade_angle(plan.station))
        )
        sim = Simulation(self.plant, inputs, duration=self.settings.step, dt=0.01, initial_state=x)
        return sim.run()


def _shift(
    previous: CorneringSolution, start: float, offsets: np.ndarray, n_path: int
) -> CorneringSolution:
    """The previous plan re-sampled on the new grid (held at its end beyond it), and its
    multipliers with it (node rows at the nodes, interval rows at the interval starts)."""
    s_new = start + offsets
    states = np.vstack([np.interp(s_new, previous.station, row) for row in previous.states])
    states[previous.state_names.index("time")] -= states[previous.state_names.index("time"), 0]
    mid = s_new[:-1]
    controls = np.vstack([np.interp(mid, previous.station[:-1], row) for row in previous.controls])
    multipliers = None
    if previous.multipliers is not None:
        nz, nw = previous.states.shape[0], previous.controls.shape[0]
        n = previous.controls.shape[1]
        lam_x, lam_g = previous.multipliers

        def resample(values: np.ndarray, rows: int, nodes: bool) -> np.ndarray:
            grid, new = (previous.station, s_new) if nodes else (previous.station[:-1], mid)
            table = values.reshape((rows, -1), order="F")
            return np.vstack([np.interp(new, grid, row) for row in table]).ravel(order="F")

        nzv, ndef = nz * (n + 1), nz * n
        multipliers = (
            np.concatenate([resample(lam_x[:nzv], nz, True), resample(lam_x[nzv:], nw, False)]),
            np.concatenate(
                [resample(lam_g[:ndef], nz, False), resample(lam_g[ndef:], n_path, True)]
            ),
        )
    return CorneringSolution(
        objective=previous.objective,
        station=s_new,
        states=states,
        controls=controls,
        outputs=previous.outputs,
        state_names=previous.state_names,
        control_names=previous.control_names,
        point_names=previous.point_names,
        lane_right=previous.lane_right,
        lane_left=previous.lane_left,
        stats=previous.stats,
        limits=previous.limits,
        multipliers=multipliers,
    )
