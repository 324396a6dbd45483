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

QP solvers (:class:`QpSolver`): OSQP (ADMM, sparse) and qrqp (CasADi's active-set, sparse QR)
on the sparse QP in all variables; or qpOASES (dense active set) on the *condensed* QP
(:func:`condensed_qp`): the linearised shooting defects ``dz_{k+1} = A_k dz_k + B_k dw_k + c_k``
(``dz_0`` fixed by the initial-state bound) eliminate the states, ``dx = T dw + t``, leaving
``nw N`` unknowns (24 for 12 intervals) with ``H_c = T^T H T``, ``g_c = T^T (H t + grad f)``
and the path and state bounds as dense general constraints (those with a finite bound:
:func:`condensed_rows`). The elimination is exact, so both
forms have the same solution; the condensed one is solved to the active-set's precision (the
sparse OSQP stops at its ADMM tolerance) and ~10x faster. HPIPM is not offered: its CasADi
interface detects the stage structure from the variable order (``x_0, u_0, x_1, ...``), and
this NLP orders all states before all controls.

qpOASES prints its copyright banner whenever a solver's memory is made (its print level is
applied only afterwards): :func:`c_stdout_silenced` sends the standard output (descriptor 1 and
``sys.stdout``) to the null device around the construction and the first call, so command-line
output stays clean.
"""

from __future__ import annotations

import contextlib
import ctypes
import enum
import os
import sys
import time
from collections.abc import Iterator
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

__all__ = ["QpSolver", "RealTimeIteration", "c_stdout_silenced"]


@contextlib.contextmanager
def c_stdout_silenced() -> Iterator[None]:
    """Discard everything written to the standard output inside the block: by C libraries on
    file descriptor 1 and through Python's ``sys.stdout`` (CasADi's Python bindings route the
    messages of its plugins, qpOASES' banner among them, through ``sys.stdout``)."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            try:
                with contextlib.redirect_stdout(null):
                    yield
            finally:
                libc.fflush(None)  # C stdio buffers, before descriptor 1 is restored
                os.dup2(saved, 1)
    finally:
        os.close(saved)


class QpSolver(enum.Enum):
    """The QP solver of the real-time iteration (all bundled with CasADi)."""

    OSQP = "osqp"  #: sparse QP, ADMM
    QRQP = "qrqp"  #: sparse QP, CasADi's active set
    QPOASES = "qpoases"  #: condensed dense QP, qpOASES (states eliminated)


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
    if solver is QpSolver.QPOASES:
        return {
            "printLevel": "none",
            "sparse": False,
            "hessian_type": "posdef",
            "error_on_fail": False,
        }
    return {"print_iter": False, "print_header": False, "error_on_fail": False}


def condensed_rows(
    problem: CorneringProblem,
    lbx: np.ndarray,
    ubx: np.ndarray,
    lbg: np.ndarray,
    ubg: np.ndarray,
) -> np.ndarray:
    """Indices of the condensed QP's general constraints (the path constraints of every node,
    then the state bounds of nodes 1..N) with at least one finite bound. A row with two infinite
    bounds constrains nothing; the A-double's MPC has 132 of them in 1026 (the states other than
    speed, steer angle and acceleration request)."""
    nz, n = problem.spatial.nz, problem.options.intervals
    nzv = nz * (n + 1)
    path = slice(nz * n, None)
    lower = np.concatenate([np.asarray(lbg)[path], np.asarray(lbx)[nz:nzv]])
    upper = np.concatenate([np.asarray(ubg)[path], np.asarray(ubx)[nz:nzv]])
    return np.flatnonzero(np.isfinite(lower) | np.isfinite(upper))


def condensed_qp(
    problem: CorneringProblem,
    x: Any,
    lbx: Any,
    ubx: Any,
    lbg: Any,
    ubg: Any,
    rows: np.ndarray | None = None,
) -> tuple[dict[str, Any], Any, Any]:
    """The QP of one real-time iteration with the states eliminated (module docstring).

    ``rows``: the general constraints kept (:func:`condensed_rows`; ``None``: all). Returns the
    ``conic`` arguments in the step of the controls ``dw`` (scaled) and ``(T, t)`` with
    ``dx = T dw + t`` (``MX``).
    """
    import casadi as ca

    nlp = problem.nlp
    lay, n = nlp.layout, problem.options.intervals
    nz, nw = problem.spatial.nz, problem.spatial.nw
    h, grad, g, jac = nlp.rti_data
    nzv, nu = nz * (n + 1), nw * n
    tz, vz = ca.MX(nz, nu), lbx[:nz] - x[:nz]  # dz_0: the initial-state bound
    blocks, offsets = [tz], [vz]
    for k in range(n):
        defect = list(range(k * nz, (k + 1) * nz))
        a = jac[defect, list(range(k * nz, (k + 1) * nz))]
        b = jac[defect, list(range(nzv + k * nw, nzv + (k + 1) * nw))]
        select = ca.DM(
            ca.Sparsity.triplet(nw, nu, list(range(nw)), list(range(k * nw, (k + 1) * nw))), 1.0
        )
        # (d defect_k / d z_{k+1} = -I in the scaled variables)
        tz = ca.mtimes(a, tz) + ca.mtimes(b, select)
        vz = g[defect] + ca.mtimes(a, vz)
        blocks.append(tz)
        offsets.append(vz)
    t_mat = ca.vertcat(*blocks, ca.DM.eye(nu))
    t_vec = ca.vertcat(*offsets, ca.DM.zeros(nu))
    h_c = ca.mtimes(t_mat.T, ca.mtimes(h, t_mat))
    g_c = ca.mtimes(t_mat.T, ca.mtimes(h, t_vec) + grad)
    path = list(range(nz * n, lay.ng))
    j_path = jac[path, :]
    a_c = ca.vertcat(ca.mtimes(j_path, t_mat), ca.vertcat(*blocks[1:]))
    c = ca.vertcat(ca.mtimes(j_path, t_vec) + g[path], ca.vertcat(*offsets[1:]))
    lba = ca.vertcat(lbg[path], lbx[nz:nzv] - x[nz:nzv]) - c
    uba = ca.vertcat(ubg[path], ubx[nz:nzv] - x[nz:nzv]) - c
    if rows is not None:
        keep = [int(i) for i in rows]
        a_c, lba, uba = a_c[keep, :], lba[keep], uba[keep]
    args = {
        "h": ca.densify(0.5 * (h_c + h_c.T)),
        "g": g_c,
        "a": ca.densify(a_c),
        "lba": lba,
        "uba": uba,
        "lbx": lbx[nzv:] - x[nzv:],
        "ubx": ubx[nzv:] - x[nzv:],
    }
    return args, t_mat, t_vec


class RealTimeIteration:
    """One SQP step per sample on a structured :class:`CorneringProblem`.

    Parameters
    ----------
    problem
        The horizon problem (built with ``structured=True``, the default).
    qp_solver
        The QP solver.
    """

    def __init__(self, problem: CorneringProblem, qp_solver: QpSolver = QpSolver.QPOASES) -> None:

        if not isinstance(problem, CorneringProblem) or not problem.structured:
            raise RoadtrainValidationError(
                "problem", type(problem).__name__, "must be a structured CorneringProblem"
            )
        if not isinstance(qp_solver, QpSolver):
            raise RoadtrainValidationError("qp_solver", qp_solver, "must be a QpSolver")
        self.problem = problem
        self.qp_solver = qp_solver
        #: the condensed QP's kept general constraints (:func:`condensed_rows`), from the
        #: default limits' bounds; a step whose bounds are finite elsewhere rebuilds the QP
        self.rows: np.ndarray | None = None
        if qp_solver is QpSolver.QPOASES:
            self.rows = condensed_rows(problem, **problem._bounds(Limits()))
        self._build()

    def _build(self) -> None:
        """The step function (linearisation, condensing, QP) for :attr:`rows`."""
        import casadi as ca

        problem, qp_solver = self.problem, self.qp_solver
        nlp = problem.nlp
        lay = nlp.layout
        x, p = nlp.x, nlp.p
        lbx, ubx = ca.MX.sym("lbx", lay.nx), ca.MX.sym("ubx", lay.nx)
        lbg, ubg = ca.MX.sym("lbg", lay.ng), ca.MX.sym("ubg", lay.ng)
        if qp_solver is QpSolver.QPOASES:
            args, t_mat, t_vec = condensed_qp(problem, x, lbx, ubx, lbg, ubg, self.rows)
            with c_stdout_silenced():  # qpOASES' banner (module docstring)
                self.qp = ca.conic(
                    "rti_qp",
                    qp_solver.value,
                    {"h": args["h"].sparsity(), "a": args["a"].sparsity()},
                    _qp_options(qp_solver),
                )
            sol = self.qp(**args)
            step = ca.mtimes(t_mat, sol["x"]) + t_vec
        else:
            h, grad, g, jac = nlp.rti_data
            self.qp = ca.conic(
                "rti_qp",
                qp_solver.value,
                {"h": h.sparsity(), "a": jac.sparsity()},
                _qp_options(qp_solver),
            )
            sol = self.qp(h=h, g=grad, a=jac, lba=lbg - g, uba=ubg - g, lbx=lbx - x, ubx=ubx - x)
            step = sol["x"]
        with c_stdout_silenced():
            self.step_function = ca.Function(
                "rti_step",
                [x, p, lbx, ubx, lbg, ubg],
                [x + step, sol["cost"]],
                ["x", "p", "lbx", "ubx", "lbg", "ubg"],
                ["x_next", "qp_cost"],
            )
        self._first_call = True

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
        nz = pb.spatial.nz
        if self.qp_solver is QpSolver.QPOASES and not np.array_equal(
            bounds["lbx"][:nz], bounds["ubx"][:nz]
        ):
            raise RoadtrainValidationError(
                "start_state",
                "free entries",
                "the condensed QP eliminates the states from a fixed initial state",
            )
        if self.rows is not None:
            rows = condensed_rows(pb, **bounds)
            if not np.array_equal(rows, self.rows):
                self.rows = rows
                self._build()
        started, cpu = time.perf_counter(), time.process_time()
        # the QP's memory (and qpOASES' banner) is made on the first call
        quiet = c_stdout_silenced() if self._first_call else contextlib.nullcontext()
        with quiet:
            out = self.step_function(
                x0, p, bounds["lbx"], bounds["ubx"], bounds["lbg"], bounds["ubg"]
            )
        self._first_call = False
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
