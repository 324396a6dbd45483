"""Cornering problems: min-time, min-acceleration and min-jerk driving along a road.

Thesis 5.2 (paper 1): a one-track A-double through a curve with the objectives opt 1 (final
time), opt 2 (acceleration vector of the tractor's front axle) and opt 3 (its jerk vector).

Transcription: direct multiple shooting in the station s (:mod:`roadtrain.ocp.spatial`), RK4
with ``substeps`` steps per interval, piecewise-constant steer rate and jerk request. The
shooting and path functions are ``SX`` functions of one interval, called for all intervals
through ``Function.map`` on ``MX`` decision variables, so the NLP (IPOPT, exact Hessian) is
built in a fraction of a second and its derivatives stay structured; ``expand=True`` turns the
whole NLP into one ``SX`` graph (faster evaluations, slower build), which the benchmark
compares.

Constraints at every node: every axle centre and body corner between the lane borders (less a
margin), the friction ellipse of every axle ``(F_x / mu_x F_z)^2 + (F_y / mu_y F_z)^2 <= 1``
(thesis eq. 4.6), the lateral acceleration of the last unit (thesis 4.5.2), bounds on speed,
steer angle, steer rate, acceleration and jerk request.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainError, RoadtrainValidationError
from roadtrain.models import OneTrackModel
from roadtrain.ocp.adapter import VehicleAdapter
from roadtrain.ocp.road_frame import RoadFrame
from roadtrain.ocp.spatial import SpatialModel
from roadtrain.ocp.structured import StageFunctions, StructuredNlp, automatic_nlp, layout
from roadtrain.quantities import check_nonnegative, check_positive, quantity
from roadtrain.road import Road

__all__ = [
    "CorneringOptions",
    "CorneringProblem",
    "CorneringSolution",
    "Hessian",
    "Limits",
    "Objective",
    "ObjectiveWeights",
    "OptimisationFailed",
    "SolverStats",
    "solve_cornering",
]


class OptimisationFailed(RoadtrainError):
    """The solver did not converge; ``stats`` says how it ended (status, iterations)."""

    def __init__(self, message: str, stats: SolverStats) -> None:
        self.stats = stats
        super().__init__(message)


#: Length of :meth:`ObjectiveWeights.vector`.
N_WEIGHTS = 7


class Hessian(enum.Enum):
    """How IPOPT gets second derivatives."""

    EXACT = "exact"  #: CasADi's exact Hessian of the Lagrangian
    LIMITED_MEMORY = "limited-memory"  #: L-BFGS (no second derivatives built)
    #: Gauss-Newton Hessian of the least-squares stage costs (constraint curvature left out;
    #: structured problems only): cheap, positive semi-definite, for tracking costs (MPC)
    GAUSS_NEWTON = "gauss-newton"


class Objective(enum.Enum):
    """The three objectives of thesis 5.2 (paper 1)."""

    MIN_TIME = "min-time"  #: opt 1: final time
    MIN_ACCELERATION = "min-acceleration"  #: opt 2: integral of |a_f|^2 dt, front axle
    MIN_JERK = "min-jerk"  #: opt 3: integral of |j_f|^2 dt, front axle

    def weights(self) -> ObjectiveWeights:
        """The pure objective as weights."""
        if self is Objective.MIN_TIME:
            # stronger regularisation: time alone leaves the steer rate bang-bang (chattering
            # on the grid); 1 s/rad^2 costs a smooth curve's steering ~1e-3 s
            return ObjectiveWeights(time=1.0, steer_rate=1.0, jerk_request=1e-2)
        if self is Objective.MIN_ACCELERATION:
            return ObjectiveWeights(acceleration=1.0)
        return ObjectiveWeights(jerk=1.0)


@dataclass(frozen=True, slots=True, kw_only=True)
class ObjectiveWeights:
    """A weighted mixture ``w_t t_f + w_a int |a_f|^2 dt + w_j int |j_f|^2 dt`` plus small
    regularisation ``int (w_sr steer_rate^2 + w_jr jerk_request^2) dt``."""

    time: float = quantity("1/s", default=0.0, doc="weight of the final time")
    acceleration: float = quantity("s^3/m^2", default=0.0, doc="weight of int |a_f|^2 dt")
    jerk: float = quantity("s^5/m^2", default=0.0, doc="weight of int |j_f|^2 dt")
    steer_rate: float = quantity("s/rad^2", default=1e-3, doc="regularisation of steer rate")
    jerk_request: float = quantity("s^5/m^2", default=1e-4, doc="regularisation of jerk request")
    offset: float = quantity("1/(m^2 s)", default=0.0, doc="weight of int (n - n_lane)^2 dt")
    speed: float = quantity("s/m^2", default=0.0, doc="weight of int (v - v_ref)^2 dt")

    def __post_init__(self) -> None:
        for name in ("time", "acceleration", "jerk", "steer_rate", "jerk_request"):
            check_nonnegative(name, getattr(self, name))
        check_nonnegative("offset", self.offset)
        check_nonnegative("speed", self.speed)
        main = (self.time, self.acceleration, self.jerk, self.offset, self.speed)
        if not any(value > 0.0 for value in main):
            raise RoadtrainValidationError(
                "weights", main, "one of time, acceleration, jerk, offset, speed must be > 0"
            )

    def vector(self) -> np.ndarray:
        """``[time, acceleration, jerk, steer_rate, jerk_request, offset, speed]``."""
        return np.array(
            [
                self.time,
                self.acceleration,
                self.jerk,
                self.steer_rate,
                self.jerk_request,
                self.offset,
                self.speed,
            ]
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class Limits:
    """Constraints of the cornering problem."""

    max_steer: float = quantity("rad", default=0.5, doc="road-wheel steer angle bound")
    max_steer_rate: float = quantity("rad/s", default=0.3, doc="road-wheel steer rate bound")
    max_acceleration: float = quantity("m/s^2", default=2.0, doc="largest acceleration request")
    max_deceleration: float = quantity("m/s^2", default=6.0, doc="largest braking request")
    max_jerk: float = quantity("m/s^3", default=5.0, doc="bound on |jerk request|")
    max_last_unit_lateral_acceleration: float = quantity(
        "m/s^2", default=2.94, doc="|a_y| of the last unit (0.3 g, thesis 4.5.2)"
    )
    min_speed: float = quantity("m/s", default=2.0, doc="lowest speed (s must advance)")
    max_speed: float = quantity("m/s", default=22.2, doc="speed limit (80 km/h)")
    lane_margin: float = quantity("m", default=0.0, doc="clearance to the lane borders")
    friction_usage: float = quantity("-", default=1.0, doc="fraction of the friction ellipse")

    def __post_init__(self) -> None:
        for name in (
            "max_steer",
            "max_steer_rate",
            "max_acceleration",
            "max_deceleration",
            "max_jerk",
            "max_last_unit_lateral_acceleration",
            "min_speed",
            "friction_usage",
        ):
            check_positive(name, getattr(self, name))
        check_nonnegative("lane_margin", self.lane_margin)
        if not self.max_speed > self.min_speed:
            raise RoadtrainValidationError("max_speed", self.max_speed, "must be > min_speed")


@dataclass(frozen=True, slots=True, kw_only=True)
class CorneringOptions:
    """Boundary conditions and discretisation.

    ``end_speed``, ``final_time`` and ``min_mean_speed`` are off when 0. The start is straight
    running on the lane centre at ``entry_speed`` with zero acceleration request unless
    ``free_entry_acceleration``.
    """

    entry_speed: float = quantity("m/s", default=16.67, doc="speed at the start (60 km/h)")
    end_speed: float = quantity("m/s", default=0.0, doc="fixed speed at the end (0: free)")
    end_acceleration_zero: bool = False
    free_entry_acceleration: bool = False
    final_time: float = quantity("s", default=0.0, doc="fixed final time (0: free)")
    min_mean_speed: float = quantity(
        "m/s", default=0.0, doc="t_f <= length / min_mean_speed (0: no limit)"
    )
    start: float = quantity("m", default=0.0, doc="station of the start")
    length: float = quantity("m", default=0.0, doc="length driven (0: to the end of the road)")
    intervals: int = 60
    substeps: int = 2
    tolerance: float = quantity("-", default=1e-6, doc="IPOPT tol")
    max_iterations: int = 500

    def __post_init__(self) -> None:
        check_positive("entry_speed", self.entry_speed)
        for name in ("end_speed", "final_time", "min_mean_speed", "start", "length"):
            check_nonnegative(name, getattr(self, name))
        for name in ("intervals", "substeps", "max_iterations"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise RoadtrainValidationError(name, value, "must be an integer >= 1")
        check_positive("tolerance", self.tolerance)


@dataclass(frozen=True)
class SolverStats:
    """How a solve ended."""

    success: bool
    status: str
    iterations: int
    solve_time: float = field(metadata={"unit": "s"})
    objective: float = field(metadata={"unit": "-"})
    solver: str = "ipopt"
    cpu_time: float = field(default=0.0, metadata={"unit": "s"})  # process time of the solve


@dataclass(frozen=True)
class CorneringSolution:
    """A solved cornering problem: node values along the station grid.

    ``states`` and ``controls`` are ``(nz, N+1)`` and ``(nw, N)`` with the names in
    ``state_names`` / ``control_names``; ``outputs`` holds derived channels per node (front-axle
    acceleration ``(2, N+1)`` [m/s^2] and jerk [m/s^3], last-unit lateral acceleration,
    friction usage per axle, lateral offset and station of every checked point [m]).
    """

    objective: ObjectiveWeights
    station: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    outputs: dict[str, np.ndarray]
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    point_names: tuple[str, ...]
    lane_right: np.ndarray
    lane_left: np.ndarray
    stats: SolverStats
    limits: Limits
    #: IPOPT's ``(lam_x, lam_g)`` of the scaled NLP (warm start of the next MPC step)
    multipliers: tuple[np.ndarray, np.ndarray] | None = field(default=None, metadata={"unit": "-"})

    def state(self, name: str) -> np.ndarray:
        """One state along the nodes."""
        return np.asarray(self.states[self.state_names.index(name)])

    @property
    def time(self) -> np.ndarray:
        """Time at the nodes [s]."""
        return self.state("time")

    @property
    def final_time(self) -> float:
        """Time taken [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def speed(self) -> np.ndarray:
        """Longitudinal speed of unit 0 [m/s]."""
        return self.state("vx_0")

    def jerk_integral(self) -> float:
        """``int |j_f|^2 dt`` [m^2/s^5] by the trapezoidal rule on the nodes."""
        j = self.outputs["front_axle_jerk"]
        return float(np.trapezoid(np.sum(j**2, axis=0), self.time))

    def acceleration_integral(self) -> float:
        """``int |a_f|^2 dt`` [m^2/s^3] by the trapezoidal rule on the nodes."""
        a = self.outputs["front_axle_acc"]
        return float(np.trapezoid(np.sum(a**2, axis=0), self.time))

    def lane_clearance(self) -> np.ndarray:
        """Smallest distance of any checked point to either lane border, per node [m]."""
        return np.asarray(np.min(self.outputs["lane_clearance"], axis=0))


class CorneringProblem:
    """The transcribed NLP for one road stretch and grid; solve it for any objective.

    Parameters
    ----------
    model
        The one-track model of the combination.
    road
        The road.
    options
        Boundary conditions and discretisation (the grid is fixed at construction).
    lane_id
        The lane driven.
    expand
        Build the NLP as one ``SX`` graph (IPOPT's ``expand`` option).
    hessian
        The second derivatives (:class:`Hessian`; exact by default).
    structured
        Stage-wise derivatives (:mod:`roadtrain.ocp.structured`).
    compiled
        Compose the stage functions from compiled pieces (:mod:`roadtrain.ocp.composed`,
        structured problems; the first build of a combination compiles for ~15-20 s, then the
        pieces are cached); the ``SX`` interpreter where no C compiler is found, with
        ``ROADTRAIN_OCP_COMPILE=0`` or ``compiled=False``.
    """

    def __init__(
        self,
        model: OneTrackModel,
        road: Road,
        options: CorneringOptions | None = None,
        *,
        lane_id: int = -1,
        expand: bool = False,
        hessian: Hessian | None = None,
        structured: bool = True,
        compiled: bool = True,
    ) -> None:
        import casadi as ca

        self.options = options or CorneringOptions()
        o = self.options
        self.adapter = VehicleAdapter(model)
        self.frame = RoadFrame(road, lane_id)
        self.spatial = SpatialModel(self.adapter, self.frame)
        sp = self.spatial
        length = o.length if o.length > 0.0 else road.length - o.start
        if o.start + length > road.length + 1e-9:
            raise RoadtrainValidationError(
                "length", length, f"start + length must not pass the road end {road.length:g} m"
            )
        self.length = float(length)
        n = o.intervals
        self.station = o.start + np.linspace(0.0, length, n + 1)
        ds = length / n
        self.scale_z = self._state_scale()
        self.scale_w = np.array([0.05, 1.0])
        fr = self.frame
        self.road_parameters = np.concatenate(
            [
                fr.interval_coefficients(self.station, ds).T.ravel(order="F"),
                fr.node_coefficients(self.station).T.ravel(order="F"),
            ]
        )
        ncd, ncp = fr.n_interval_coefficients, fr.n_node_coefficients
        nx = sp.nz * (n + 1) + sp.nw * n
        x = ca.MX.sym("x", nx)
        p = ca.MX.sym("p", N_WEIGHTS + (ncd + ncp + 1) * (n + 1))
        zs = ca.reshape(x[: sp.nz * (n + 1)], sp.nz, n + 1)
        ws = ca.reshape(x[sp.nz * (n + 1) :], sp.nw, n)
        weights = p[:N_WEIGHTS]
        i0 = N_WEIGHTS
        cd = ca.reshape(p[i0 : i0 + ncd * (n + 1)], ncd, n + 1)
        i0 += ncd * (n + 1)
        cp = ca.reshape(p[i0 : i0 + ncp * (n + 1)], ncp, n + 1)
        i0 += ncp * (n + 1)
        vref = ca.reshape(p[i0:], 1, n + 1)
        self._n_defect = sp.nz * n
        self.nx = nx
        if hessian == Hessian.GAUSS_NEWTON and not structured:
            raise RoadtrainValidationError(
                "hessian", hessian.value, "the Gauss-Newton Hessian needs structured=True"
            )
        self.structured = structured and hessian != Hessian.LIMITED_MEMORY
        solver_options: dict[str, Any] = {"print_time": False}
        if self.structured:
            stages = StageFunctions(
                sp, o.substeps, self.scale_z, self.scale_w, N_WEIGHTS, compiled=compiled
            )
            self.stages = stages
            stage_q = ca.vertcat(
                ca.repmat(weights, 1, n),
                cd[:, :n],
                cp[:, :n],
                cd[:, 1:],
                cp[:, 1:],
                vref[:, :n],
                vref[:, 1:],
                ca.DM.ones(1, n) * ds,
            )
            term_q = ca.vertcat(cd[:, n], cp[:, n])
            nlp_s = StructuredNlp(
                stages, layout(sp.nz, sp.nw, sp.n_path, n), n, x, p, stage_q, term_q
            )
            self.nlp = nlp_s
            cost, g = nlp_s.f, nlp_s.g
            solver_options.update(nlp_s.options(gauss_newton=hessian == Hessian.GAUSS_NEWTON))
            if stages.compiled:
                # compiled stages have no CasADi derivatives: no parametric sensitivities
                solver_options["calc_lam_p"] = False
        else:
            cost, g = automatic_nlp(
                sp, o.substeps, zs, ws, (weights, cd, cp, vref), ds, self.scale_z, self.scale_w
            )
            solver_options["expand"] = expand
        nlp: dict[str, Any] = {"x": x, "f": cost, "g": g, "p": p}
        ipopt: dict[str, Any] = {
            "tol": o.tolerance,
            "max_iter": o.max_iterations,
            "print_level": 0,
            "sb": "yes",
            "mu_strategy": "adaptive",
        }
        if hessian == Hessian.LIMITED_MEMORY:
            ipopt["hessian_approximation"] = "limited-memory"
        solver_options["ipopt"] = ipopt
        self.solver = ca.nlpsol("cornering", "ipopt", nlp, solver_options)  # type: ignore[arg-type]
        # warm start (primal and multipliers, MPC): built on first use
        self._nlp, self._solver_options = nlp, solver_options
        self._warm_solver: Any = None
        self.outputs_map = sp.outputs.map(n + 1)
        self._cd = fr.interval_coefficients(self.station, ds).T
        self._cp = fr.node_coefficients(self.station).T

    def _state_scale(self) -> np.ndarray:
        sp = self.spatial
        scale = np.full(sp.nz, 0.1)
        scale[sp.i_n] = 1.0
        scale[sp.i_vx] = 10.0
        scale[sp.i_vx + 1] = 0.5
        scale[sp.i_t] = 10.0
        scale[sp.i_steer] = 0.05
        scale[sp.i_acc] = 1.0
        return scale

    # --- bounds -----------------------------------------------------------------------------
    def _bounds(self, limits: Limits) -> dict[str, np.ndarray]:
        sp, o = self.spatial, self.options
        n = o.intervals
        inf = np.inf
        lbz = np.full((sp.nz, n + 1), -inf)
        ubz = np.full((sp.nz, n + 1), inf)
        lbz[sp.i_vx], ubz[sp.i_vx] = limits.min_speed, limits.max_speed
        lbz[sp.i_steer], ubz[sp.i_steer] = -limits.max_steer, limits.max_steer
        lbz[sp.i_acc], ubz[sp.i_acc] = -limits.max_deceleration, limits.max_acceleration
        # start: straight running on the lane centre at the entry speed, clock at 0
        start = np.zeros(sp.nz)
        start[sp.i_n] = float(self.frame.lane_centre(self.station[0]))
        start[sp.i_vx] = o.entry_speed
        start[sp.i_steer] = float(self.frame.curvature(self.station[0]) * sp.kinematic_wheelbase)
        lbz[:, 0] = ubz[:, 0] = start
        if o.free_entry_acceleration:
            lbz[sp.i_acc, 0], ubz[sp.i_acc, 0] = -limits.max_deceleration, limits.max_acceleration
        if o.end_speed > 0.0:
            lbz[sp.i_vx, n] = ubz[sp.i_vx, n] = o.end_speed
        if o.end_acceleration_zero:
            lbz[sp.i_acc, n] = ubz[sp.i_acc, n] = 0.0
        if o.final_time > 0.0:
            lbz[sp.i_t, n] = ubz[sp.i_t, n] = o.final_time
        elif o.min_mean_speed > 0.0:
            ubz[sp.i_t, n] = self.length / o.min_mean_speed
        lbw = np.tile([[-limits.max_steer_rate], [-limits.max_jerk]], (1, n))
        ubw = -lbw
        npts, nax = sp.n_points, sp.n_axles
        lbh = np.concatenate(
            [
                np.full(2 * npts, limits.lane_margin),
                np.full(nax, -inf),
                [-limits.max_last_unit_lateral_acceleration],
            ]
        )
        ubh = np.concatenate(
            [
                np.full(2 * npts, inf),
                np.full(nax, limits.friction_usage),
                [limits.max_last_unit_lateral_acceleration],
            ]
        )
        sz = self.scale_z[:, None]
        sw = self.scale_w[:, None]
        lbx = np.concatenate([(lbz / sz).ravel(order="F"), (lbw / sw).ravel(order="F")])
        ubx = np.concatenate([(ubz / sz).ravel(order="F"), (ubw / sw).ravel(order="F")])
        lbg = np.concatenate([np.zeros(self._n_defect), np.tile(lbh, n + 1)])
        ubg = np.concatenate([np.zeros(self._n_defect), np.tile(ubh, n + 1)])
        return {"lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}

    def initial_guess(self) -> np.ndarray:
        """Lane-centre running at the entry speed, steered kinematically (scaled NLP vector)."""
        sp, o = self.spatial, self.options
        speed = o.entry_speed
        if o.final_time > 0.0:
            speed = self.length / o.final_time
        z = sp.straight_guess(self.station, speed)
        w = np.zeros((sp.nw, o.intervals))
        return np.concatenate(
            [
                (z / self.scale_z[:, None]).ravel(order="F"),
                (w / self.scale_w[:, None]).ravel(order="F"),
            ]
        )

    # --- solve ------------------------------------------------------------------------------
    def solve(
        self,
        objective: Objective | ObjectiveWeights,
        *,
        limits: Limits | None = None,
        guess: CorneringSolution | None = None,
        start: float | None = None,
        start_state: np.ndarray | None = None,
        speed_reference: np.ndarray | None = None,
        multipliers: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> CorneringSolution:
        """Solve for ``objective``; raises :class:`OptimisationFailed` unless IPOPT converges.

        ``start`` moves the grid to begin at that station [m] (same length and intervals),
        ``start_state`` replaces the straight-running start (spatial state, time entry reset to
        0), ``speed_reference`` gives ``v_ref`` [m/s] per node for the speed-tracking term.
        ``multipliers`` (``(lam_x, lam_g)`` of the scaled NLP, e.g. a previous solution's,
        shifted) warm-start IPOPT's duals too (``warm_start_init_point``). All serve the
        receding-horizon use (:mod:`roadtrain.ocp.mpc`).
        """
        weights, x0, p, bounds = self.nlp_inputs(
            objective,
            limits=limits,
            guess=guess,
            start=start,
            start_state=start_state,
            speed_reference=speed_reference,
        )
        limits = limits or Limits()
        solver, extra = self.solver, {}
        if multipliers is not None:
            solver = self._warm()
            extra = {"lam_x0": multipliers[0], "lam_g0": multipliers[1]}
        started, cpu = time.perf_counter(), time.process_time()
        sol = solver(x0=x0, p=p, **bounds, **extra)
        elapsed, cpu = time.perf_counter() - started, time.process_time() - cpu
        st = solver.stats()
        stats = SolverStats(
            success=bool(st["success"]),
            status=str(st["return_status"]),
            iterations=int(st.get("iter_count", -1)),
            solve_time=elapsed,
            objective=float(sol["f"]),
            cpu_time=cpu,
        )
        if not stats.success:
            raise OptimisationFailed(
                f"IPOPT did not converge for {weights}: {stats.status} after "
                f"{stats.iterations} iterations ({elapsed:.2f} s); infeasible limits or too "
                "coarse a grid are the usual causes",
                stats,
            )
        z, w = self.unpack(np.asarray(sol["x"]).ravel())
        lam = (np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel())
        return self._solution(weights, z, w, stats, limits, lam)

    def _warm(self) -> Any:
        """The IPOPT solver for warm starts from primal and dual values (MPC settings)."""
        import casadi as ca

        if self._warm_solver is None:
            options = dict(self._solver_options)
            options["ipopt"] = {
                **options["ipopt"],
                "warm_start_init_point": "yes",
                "warm_start_bound_push": 1e-6,
                "warm_start_slack_bound_push": 1e-6,
                "warm_start_mult_bound_push": 1e-6,
                "mu_init": 1e-4,
            }
            self._warm_solver = ca.nlpsol("cornering_warm", "ipopt", self._nlp, options)
        return self._warm_solver

    def nlp_inputs(
        self,
        objective: Objective | ObjectiveWeights,
        *,
        limits: Limits | None = None,
        guess: CorneringSolution | None = None,
        start: float | None = None,
        start_state: np.ndarray | None = None,
        speed_reference: np.ndarray | None = None,
    ) -> tuple[ObjectiveWeights, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Weights, scaled initial guess, parameter vector and bounds of one solve (the
        arguments as for :meth:`solve`)."""
        if isinstance(objective, Objective):
            weights = objective.weights()
        elif isinstance(objective, ObjectiveWeights):
            weights = objective
        else:
            raise RoadtrainValidationError(
                "objective", objective, "must be an Objective or ObjectiveWeights"
            )
        limits = limits or Limits()
        if not isinstance(limits, Limits):
            raise RoadtrainValidationError("limits", limits, "must be Limits")
        sp, o = self.spatial, self.options
        if start is not None:
            self._move(float(start))
        n = o.intervals
        vref = (
            np.full(n + 1, o.entry_speed)
            if speed_reference is None
            else np.asarray(speed_reference, dtype=float).ravel()
        )
        if vref.shape != (n + 1,) or not np.all(np.isfinite(vref)):
            raise RoadtrainValidationError(
                "speed_reference", vref.shape, f"must be {n + 1} finite speeds (one per node)"
            )
        x0 = self.initial_guess() if guess is None else self._pack(guess.states, guess.controls)
        bounds = self._bounds(limits)
        if start_state is not None:
            z0 = np.asarray(start_state, dtype=float).copy()
            z0[sp.i_t] = 0.0
            bounds["lbx"][: sp.nz] = bounds["ubx"][: sp.nz] = z0 / self.scale_z
        p = np.concatenate([weights.vector(), self.road_parameters, vref])
        return weights, x0, p, bounds

    def unpack(self, xv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """States ``(nz, N+1)`` and controls ``(nw, N)`` in SI from a scaled NLP vector."""
        sp, n = self.spatial, self.options.intervals
        nzv = sp.nz * (n + 1)
        z = xv[:nzv].reshape((sp.nz, n + 1), order="F") * self.scale_z[:, None]
        w = xv[nzv:].reshape((sp.nw, n), order="F") * self.scale_w[:, None]
        return z, w

    def _move(self, start: float) -> None:
        """Put the grid at ``start`` (recomputes the road parameters)."""
        fr = self.frame
        ds = self.length / self.options.intervals
        self.station = start + np.linspace(0.0, self.length, self.options.intervals + 1)
        self._cd = fr.interval_coefficients(self.station, ds).T
        self._cp = fr.node_coefficients(self.station).T
        self.road_parameters = np.concatenate(
            [self._cd.ravel(order="F"), self._cp.ravel(order="F")]
        )

    def _pack(self, z: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.concatenate(
            [
                (z / self.scale_z[:, None]).ravel(order="F"),
                (w / self.scale_w[:, None]).ravel(order="F"),
            ]
        )

    def _solution(
        self,
        weights: ObjectiveWeights,
        z: np.ndarray,
        w: np.ndarray,
        stats: SolverStats,
        limits: Limits,
        multipliers: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> CorneringSolution:
        sp = self.spatial
        w_nodes = np.hstack([w, w[:, -1:]])
        out = np.asarray(self.outputs_map(z, w_nodes, self._cd, self._cp))
        outputs = {name: out[a:b] for name, (a, b) in sp.output_layout.items()}
        right, left = self.frame.lane_borders(self.station)
        return CorneringSolution(
            objective=weights,
            station=self.station.copy(),
            states=z,
            controls=w,
            outputs=outputs,
            state_names=tuple(sp.state_names),
            control_names=tuple(sp.control_names),
            point_names=tuple(self.adapter.point_names()),
            lane_right=right,
            lane_left=left,
            stats=stats,
            limits=limits,
            multipliers=multipliers,
        )


def solve_cornering(
    model: OneTrackModel,
    road: Road,
    objective: Objective | ObjectiveWeights,
    *,
    options: CorneringOptions | None = None,
    limits: Limits | None = None,
    lane_id: int = -1,
) -> CorneringSolution:
    """Build and solve one cornering problem (see :class:`CorneringProblem`)."""
    return CorneringProblem(model, road, options, lane_id=lane_id).solve(objective, limits=limits)
