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

The records of a problem and its answer (objectives, weights, limits, options, solver figures,
the solution) are defined in :mod:`roadtrain.ocp.cornering_types` and re-exported here.

IPOPT warm starts (:meth:`CorneringProblem.solve` with multipliers, the MPC) run MUMPS without
its permuting scaling and scaling (``mumps_permuting_scaling = mumps_scaling = 0``): on the
MPC's warm steps the iterates are the same (closed-loop path equal to 1e-14 m over 24 steps,
same iteration counts) and a step costs ~20 % less (``benchmarks/bench_ocp.py``).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel
from roadtrain.ocp.adapter import VehicleAdapter
from roadtrain.ocp.cornering_types import (
    N_WEIGHTS,
    CorneringOptions,
    CorneringSolution,
    Hessian,
    Limits,
    Objective,
    ObjectiveWeights,
    OptimisationFailed,
    SolverStats,
)
from roadtrain.ocp.road_frame import RoadFrame
from roadtrain.ocp.spatial import SpatialModel
from roadtrain.ocp.structured import StageFunctions, StructuredNlp, automatic_nlp, layout
from roadtrain.road import Road

__all__ = [
    "N_WEIGHTS",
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
    threads
        Threads that evaluate the stages (structured problems; 1: serial). The values are the
        same bit for bit; more than one pays only on an otherwise idle machine.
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
        threads: int = 1,
    ) -> None:
        import casadi as ca

        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise RoadtrainValidationError("threads", threads, "must be an integer >= 1")
        self.threads = threads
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
                stages, layout(sp.nz, sp.nw, sp.n_path, n), n, x, p, stage_q, term_q, threads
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

    def warm_ipopt_options(self) -> dict[str, Any]:
        """IPOPT's options for warm starts from primal and dual values (MPC settings)."""
        return {
            **self._solver_options["ipopt"],
            "warm_start_init_point": "yes",
            "warm_start_bound_push": 1e-6,
            "warm_start_slack_bound_push": 1e-6,
            "warm_start_mult_bound_push": 1e-6,
            "mu_init": 1e-4,
            # (module docstring: same iterates, ~20 % less time per warm step)
            "mumps_permuting_scaling": 0,
            "mumps_scaling": 0,
            # the gradient-based scaling leaves this scaled NLP as it is (every gradient under
            # nlp_scaling_max_gradient = 100: same iterates bit for bit, tested) but costs a
            # gradient and a constraint Jacobian per solve
            "nlp_scaling_method": "none",
        }

    def _warm(self) -> Any:
        """The IPOPT solver for warm starts (:meth:`warm_ipopt_options`), built on first use."""
        import casadi as ca

        if self._warm_solver is None:
            options = {**self._solver_options, "ipopt": self.warm_ipopt_options()}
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
