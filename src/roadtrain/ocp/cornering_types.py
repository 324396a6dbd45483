"""The definitions of a cornering problem and its answer: objectives, weights, limits, options,
solver figures and the solution (thesis 5.2, paper 1).

Split from :mod:`roadtrain.ocp.cornering` (which re-exports every name here): these typed, frozen
records carry no CasADi and are shared by the transcription (:class:`CorneringProblem`), the MPC
and the real-time iteration.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from roadtrain.errors import RoadtrainError, RoadtrainValidationError
from roadtrain.quantities import check_nonnegative, check_positive, quantity

__all__ = [
    "N_WEIGHTS",
    "CorneringOptions",
    "CorneringSolution",
    "Hessian",
    "Limits",
    "Objective",
    "ObjectiveWeights",
    "OptimisationFailed",
    "SolverStats",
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
