"""Real-time iteration (RTI): one sequential-quadratic-programming step per sample.

Diehl's real-time iteration for the receding-horizon problem: instead of iterating IPOPT to
convergence at every sample, the NLP of :class:`~roadtrain.ocp.cornering.CorneringProblem` is
linearised once about the previous plan shifted along the road (the initial-state bound set to
the measured state), and one QP is solved for the step ``dx``::

    min_dx  1/2 dx^T H dx + grad f^T dx
    s.t.    lbg - g(x) <= J_g(x) dx <= ubg - g(x),   lbx - x <= dx <= ubx - x

with the Gauss-Newton Hessian ``H = sum_k 2 J_r,k^T J_r,k + eps I`` (``eps``:
``GN_REGULARISATION``) of the least-squares stage costs
(:class:`~roadtrain.ocp.structured.StageFunctions`; positive semi-definite, so any convex QP
solver applies). Linearisation, assembly and the QP are one pre-built CasADi ``Function``
(stage functions mapped over the horizon, scattered into the sparse patterns, the QP solver
called inside), so a step is a single call with no Python in the loop.

QP solvers (:class:`QpSolver`): OSQP (ADMM, sparse) and qrqp (CasADi's active-set, sparse QR).
HPIPM is not offered: its CasADi interface detects the stage structure from the variable order
(``x_0, u_0, x_1, ...``), and this NLP orders all states before all controls.
"""

from __future__ import annotations

import enum
import time
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.ocp.cornering import (
    CorneringProblem,
    CorneringSolution,
    Limits,
    ObjectiveWeights,
    SolverStats,
)

__all__ = ["QpSolver", "RealTimeIteration"]


class QpSolver(enum.Enum):
    """The QP solver of the real-time iteration (all bundled with CasADi)."""

    OSQP = "osqp"
    QRQP = "qrqp"


def _qp_options(solver: QpSolver) -> dict[str, Any]:
    if solver is QpSolver.OSQP:
        return {
            "osqp": {
                "verbose": False,
                "eps_abs": 1e-5,
                "eps_rel": 1e-5,
                "max_iter": 4000,
                "polish": True,
            },
            "warm_start_primal": True,
            "error_on_fail": False,
        }
    return {"print_iter": False, "print_header": False, "error_on_fail": False}


class RealTimeIteration:
    """One SQP step per sample on a structured :class:`CorneringProblem`.

    Parameters
    ----------
    problem
        The horizon problem (built with ``structured=True``, the default).
    qp_solver
        The QP solver.
    """

    def __init__(self, problem: CorneringProblem, qp_solver: QpSolver = QpSolver.OSQP) -> None:
        import casadi as ca

        if not isinstance(problem, CorneringProblem) or not problem.structured:
            raise RoadtrainValidationError(
                "problem", type(problem).__name__, "must be a structured CorneringProblem"
            )
        if not isinstance(qp_solver, QpSolver):
            raise RoadtrainValidationError("qp_solver", qp_solver, "must be a QpSolver")
        self.problem = problem
        self.qp_solver = qp_solver
        nlp = problem.nlp
        lay = nlp.layout
        x, p = nlp.x, nlp.p
        h, grad, g, jac = nlp.rti_data
        self.qp = ca.conic(
            "rti_qp",
            qp_solver.value,
            {"h": h.sparsity(), "a": jac.sparsity()},
            _qp_options(qp_solver),
        )
        lbx, ubx = ca.MX.sym("lbx", lay.nx), ca.MX.sym("ubx", lay.nx)
        lbg, ubg = ca.MX.sym("lbg", lay.ng), ca.MX.sym("ubg", lay.ng)
        sol = self.qp(h=h, g=grad, a=jac, lba=lbg - g, uba=ubg - g, lbx=lbx - x, ubx=ubx - x)
        self.step_function = ca.Function(
            "rti_step",
            [x, p, lbx, ubx, lbg, ubg],
            [x + sol["x"], sol["cost"]],
            ["x", "p", "lbx", "ubx", "lbg", "ubg"],
            ["x_next", "qp_cost"],
        )

    def step(
        self,
        weights: ObjectiveWeights,
        *,
        limits: Limits | None = None,
        guess: CorneringSolution | None = None,
        start: float | None = None,
        start_state: np.ndarray | None = None,
        speed_reference: np.ndarray | None = None,
    ) -> CorneringSolution:
        """One real-time iteration from ``guess`` (arguments as
        :meth:`CorneringProblem.solve`); the result is the updated plan."""
        pb = self.problem
        limits = limits or Limits()
        weights, x0, p, bounds = pb.nlp_inputs(
            weights,
            limits=limits,
            guess=guess,
            start=start,
            start_state=start_state,
            speed_reference=speed_reference,
        )
        started, cpu = time.perf_counter(), time.process_time()
        out = self.step_function(x0, p, bounds["lbx"], bounds["ubx"], bounds["lbg"], bounds["ubg"])
        elapsed, cpu = time.perf_counter() - started, time.process_time() - cpu
        xv = np.asarray(out[0]).ravel()
        ok = bool(np.all(np.isfinite(xv)))
        stats = SolverStats(
            success=ok,
            status="rti step" if ok else "rti step: non-finite QP solution",
            iterations=1,
            solve_time=elapsed,
            objective=float(out[1]),
            solver=f"rti-{self.qp_solver.value}",
            cpu_time=cpu,
        )
        if not ok:
            xv = x0
        z, w = pb.unpack(xv)
        return pb._solution(weights, z, w, stats, limits)
