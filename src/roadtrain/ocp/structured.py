"""Stage-wise derivatives of the multiple-shooting NLP, assembled into IPOPT's sparse matrices.

The cornering NLP is a chain of stages: stage ``k`` couples the scaled node state ``z_k``, the
interval's control ``w_k`` and the next node state ``z_{k+1}`` (``2 nz + nw`` numbers) through
its cost (trapezoidal integrands and the time step), its shooting defect and the path
constraints of node ``k``; a terminal stage holds the path constraints of the last node. So the
Jacobian of the constraints is block-banded and the Hessian of the Lagrangian is block
tridiagonal with dense ``(2 nz + nw)``-square blocks.

CasADi's automatic derivatives of the ``MX`` graph (``Function.map`` of the shooting and path
functions) treat the NLP as one function: the exact Hessian is found by colouring the whole
``974``-variable problem and sweeping the ``MX`` graph once per colour, ~2 s per Hessian for the
300 m, 60-interval problem (measured, 16 calls: 36 s of a 48 s solve). Here the derivatives are
taken once, symbolically, of one stage (``SX``: gradient, dense Jacobian, upper triangle of
``sigma * cost + lambda . g``), evaluated for all stages by ``Function.map`` and scattered into
the global sparse patterns by constant 0/1 matrices (overlapping Hessian entries of neighbouring
stages summed). The values are the exact derivatives of the same NLP, so IPOPT follows the same
iterates; only the cost of the evaluations changes (:mod:`benchmarks.bench_ocp`).

The Gauss-Newton variant (:meth:`StageFunctions.gauss_newton`) writes the stage cost as
``w_t dt + |r|^2`` with residuals ``r`` (square roots of the weighted integrand terms times half
the time step) and returns the full block ``2 J_r^T J_r``: positive semi-definite, the Hessian
used by the real-time iteration (:mod:`roadtrain.ocp.rti`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roadtrain.ocp.spatial import SpatialModel

__all__ = [
    "GN_REGULARISATION",
    "StageFunctions",
    "StageLayout",
    "StructuredNlp",
    "automatic_nlp",
    "scatter_matrix",
]

#: Levenberg-Marquardt term added to the Gauss-Newton Hessian (scaled variables) [-].
GN_REGULARISATION = 1e-6


@dataclass(frozen=True)
class StageLayout:
    """Where stage ``k``'s inputs and constraints sit in the global NLP vectors.

    ``stage_vars`` is ``(2 nz + nw, N)``: global indices of ``[z_k, w_k, z_{k+1}]``;
    ``term_vars`` ``(nz + nw,)``: of ``[z_N, w_{N-1}]``; ``stage_rows`` ``(nz + n_path, N)``:
    global constraint rows of ``[defect_k, path_k]``; ``term_rows`` ``(n_path,)``: of
    ``path_N``.
    """

    stage_vars: np.ndarray
    term_vars: np.ndarray
    stage_rows: np.ndarray
    term_rows: np.ndarray
    nx: int
    ng: int


def layout(nz: int, nw: int, n_path: int, n: int) -> StageLayout:
    """The layout of ``x = [vec(z) (nz, N+1), vec(w) (nw, N)]`` and
    ``g = [vec(defects) (nz, N), vec(path) (n_path, N+1)]`` (column-major)."""
    k = np.arange(n)
    zi = np.arange(nz)[:, None]
    wi = np.arange(nw)[:, None]
    z_k = k * nz + zi
    z_next = (k + 1) * nz + zi
    w_k = nz * (n + 1) + k * nw + wi
    stage_vars = np.vstack([z_k, w_k, z_next])
    term_vars = np.concatenate(
        [n * nz + np.arange(nz), nz * (n + 1) + (n - 1) * nw + np.arange(nw)]
    )
    pi = np.arange(n_path)[:, None]
    stage_rows = np.vstack([k * nz + zi, nz * n + k * n_path + pi])
    term_rows = nz * n + n * n_path + np.arange(n_path)
    return StageLayout(
        stage_vars=stage_vars,
        term_vars=term_vars,
        stage_rows=stage_rows,
        term_rows=term_rows,
        nx=nz * (n + 1) + nw * n,
        ng=nz * n + n_path * (n + 1),
    )


def scatter_matrix(rows: np.ndarray, cols: np.ndarray, nrow: int, ncol: int) -> tuple[Any, Any]:
    """Global sparsity of the triplets ``(rows, cols)`` and the 0/1 matrix ``M`` that sums the
    triplet values into its nonzeros (``nz_global = M @ values``, duplicates added)."""
    import casadi as ca

    key = np.asarray(cols, dtype=np.int64) * nrow + np.asarray(rows, dtype=np.int64)
    unique, target = np.unique(key, return_inverse=True)
    sparsity = ca.Sparsity.triplet(
        nrow, ncol, [int(v) for v in unique % nrow], [int(v) for v in unique // nrow]
    )
    m = ca.DM(
        ca.Sparsity.triplet(len(unique), len(key), [int(v) for v in target], list(range(len(key)))),
        1.0,
    )
    return sparsity, m


class StageFunctions:
    """The stage and terminal functions of the cornering NLP and their derivatives (``SX``).

    Stage parameters ``q_k = [weights, cd_k, cp_k, cd_{k+1}, cp_{k+1}, vref_k, vref_{k+1},
    ds]``; terminal parameters ``[cd_N, cp_N]``. Inputs are the scaled variables.
    """

    def __init__(
        self,
        spatial: SpatialModel,
        substeps: int,
        scale_z: np.ndarray,
        scale_w: np.ndarray,
        n_weights: int,
        compiled: bool = False,
    ) -> None:
        import casadi as ca

        sp = spatial
        nz, nw = sp.nz, sp.nw
        ncd, ncp = sp.frame.n_interval_coefficients, sp.frame.n_node_coefficients
        self.nz, self.nw, self.n_path = nz, nw, sp.n_path
        self.na = 2 * nz + nw
        a = ca.SX.sym("a", self.na)
        weights = ca.SX.sym("weights", n_weights)
        cd0, cp0 = ca.SX.sym("cd0", ncd), ca.SX.sym("cp0", ncp)
        cd1, cp1 = ca.SX.sym("cd1", ncd), ca.SX.sym("cp1", ncp)
        v0, v1, ds = ca.SX.sym("v0"), ca.SX.sym("v1"), ca.SX.sym("ds")
        q = ca.vertcat(weights, cd0, cp0, cd1, cp1, v0, v1, ds)
        self.nq = int(q.shape[0])
        sz, sw = ca.DM(scale_z), ca.DM(scale_w)
        z0 = a[:nz] * sz
        w = a[nz : nz + nw] * sw
        z1 = a[nz + nw :] * sz
        shoot = sp.shooting(substeps)
        defect = (shoot(z0, w, cd0, ds) - z1) / sz
        path0 = sp.path(z0, w, cd0, cp0)
        i0 = sp.integrands(z0, w, cd0, cp0, v0)
        i1 = sp.integrands(z1, w, cd1, cp1, v1)
        dt = z1[sp.i_t] - z0[sp.i_t]
        cost = weights[0] * dt + ca.dot(weights[1:], 0.5 * (i0 + i1)) * dt
        g = ca.vertcat(defect, path0)
        sigma = ca.SX.sym("sigma")
        lam = ca.SX.sym("lam", nz + sp.n_path)
        grad = ca.gradient(cost, a)
        jac = ca.jacobian(g, a)
        hess = ca.triu(ca.hessian(sigma * cost + ca.dot(lam, g), a)[0])
        # Gauss-Newton: cost = w_t dt + |r|^2, r = sqrt(w_i dt / 2) * (terms at both ends)
        # (the integrands are squares; their roots come from the same expressions)
        r0 = _roots(sp, z0, w, cd0, cp0, v0)
        r1 = _roots(sp, z1, w, cd1, cp1, v1)
        # (sqrt of the weight apart from sqrt of the time step: a zero weight has no derivative)
        wr = ca.vertcat(
            *[ca.sqrt(weights[1 + i]) * ca.DM.ones(m) for i, m in enumerate(_ROOT_SIZES)]
        )
        root_dt = ca.sqrt(0.5 * ca.fmax(dt, 1e-6))
        res = ca.vertcat(wr * root_dt * r0, wr * root_dt * r1)
        jr = ca.jacobian(res, a)
        gn = 2.0 * ca.mtimes(jr.T, jr)
        self.jac_sparsity = jac.sparsity()
        self.hess_sparsity = hess.sparsity()
        self.gn_sparsity = gn.sparsity()
        self.eval = ca.Function("stage", [a, q], [cost, g])
        # the cost and the constraints apart: IPOPT asks for f and g in separate calls, and a
        # call of ``eval`` for one of them runs the whole stage (RK4 and the lane projection
        # for the cost alone)
        self.cost_eval = ca.Function("stage_cost", [a, q], [cost])
        self.constraint_eval = ca.Function("stage_g", [a, q], [g])
        self.gradient = ca.Function("stage_grad", [a, q], [cost, grad])
        self.jacobian = ca.Function("stage_jac", [a, q], [g, _nonzeros(jac)])
        self.hessian = ca.Function("stage_hess", [a, q, sigma, lam], [_nonzeros(hess)])
        self.gauss_newton = ca.Function("stage_gn", [a, q], [_nonzeros(gn)])
        # everything one real-time iteration needs, in one function (shared subexpressions)
        self.rti: Any = ca.Function(
            "stage_rti", [a, q], [cost, grad, g, _nonzeros(jac), _nonzeros(gn)]
        )
        self.residual_check = ca.Function("stage_res", [a, q], [weights[0] * dt + ca.sumsqr(res)])
        # terminal stage: path constraints of the last node with the last interval's control
        b = ca.SX.sym("b", nz + nw)
        qt = ca.vertcat(cd1, cp1)
        zt = b[:nz] * sz
        wt = b[nz:] * sw
        path_t = sp.path(zt, wt, cd1, cp1)
        jac_t = ca.jacobian(path_t, b)
        lam_t = ca.SX.sym("lam_t", sp.n_path)
        hess_t = ca.triu(ca.hessian(ca.dot(lam_t, path_t), b)[0])
        self.nb = nz + nw
        self.nqt = int(qt.shape[0])
        self.term_jac_sparsity = jac_t.sparsity()
        self.term_hess_sparsity = hess_t.sparsity()
        self.term_eval = ca.Function("term", [b, qt], [path_t])
        self.term_jacobian = ca.Function("term_jac", [b, qt], [path_t, _nonzeros(jac_t)])
        self.term_hessian = ca.Function("term_hess", [b, qt, lam_t], [_nonzeros(hess_t)])
        #: whether the first-order and Gauss-Newton functions run as compiled C
        self.compiled = False
        self._spatial, self._substeps, self._n_weights = sp, substeps, n_weights
        self._scale_z, self._scale_w = np.asarray(scale_z), np.asarray(scale_w)
        if compiled:
            self._compile()

    #: The functions :meth:`_compile` replaces (the exact Hessians stay ``SX``).
    COMPILED = (
        "eval",
        "cost_eval",
        "constraint_eval",
        "gradient",
        "jacobian",
        "gauss_newton",
        "term_eval",
        "term_jacobian",
    )

    def _compile(self) -> None:
        """Replace :attr:`COMPILED` (and :attr:`rti`) by ``MX`` compositions of four small
        compiled pieces (:mod:`roadtrain.ocp.composed`); without a compiler nothing changes."""
        from roadtrain.ocp.compiled import compile_functions
        from roadtrain.ocp.composed import StagePieces, compose_stage

        sx = StagePieces(self._spatial).functions
        pieces = compile_functions(sx)
        if all(a is b for a, b in zip(pieces, sx, strict=True)):
            return
        sparsities = {
            "jac": self.jac_sparsity,
            "gn": self.gn_sparsity,
            "term_jac": self.term_jac_sparsity,
        }
        functions = compose_stage(
            self._spatial,
            self._substeps,
            self._scale_z,
            self._scale_w,
            self._n_weights,
            sparsities,
            pieces,
        )
        for name, function in functions.items():
            setattr(self, name, function)
        self.compiled = True


def _map(function: Any, n: int, threads: int) -> Any:
    """``function`` mapped over ``n`` stages, serially or on ``threads`` threads."""
    return function.map(n, "thread", threads) if threads > 1 else function.map(n)


def _nonzeros(m: Any) -> Any:
    """The structural nonzeros of an ``SX`` matrix as a column (column-major order)."""
    import casadi as ca

    return ca.vertcat(*m.nonzeros())


#: Sizes of the root terms of the integrands (|a_f|, |j_f|, steer rate, jerk request, offset,
#: speed error), in the order of :attr:`SpatialModel.integrands`.
_ROOT_SIZES = (2, 2, 1, 1, 1, 1)


def _roots(sp: SpatialModel, z: Any, w: Any, cd: Any, cp: Any, vref: Any) -> Any:
    """The terms whose squares make :attr:`SpatialModel.integrands` (same order)."""
    return sp.integrand_roots(z, w, cd, cp, vref)


class StructuredNlp:
    """Global NLP functions (``f``, ``g``, ``grad_f``, ``jac_g``, ``hess_lag``) from the stages.

    ``stage_inputs(x)`` and ``stage_parameters(p)`` are ``MX`` maps from the global vectors;
    :meth:`options` gives the ``nlpsol`` options that install the structured derivatives.
    ``threads > 1`` evaluates the stages on that many threads (``Function.map`` with the
    ``thread`` parallelisation: the same values, bit for bit; it pays on an idle machine only).
    """

    def __init__(
        self,
        stages: StageFunctions,
        lay: StageLayout,
        n: int,
        x: Any,
        p: Any,
        stage_q: Any,
        term_q: Any,
        threads: int = 1,
    ) -> None:
        import casadi as ca

        self.stages, self.layout, self.n = stages, lay, n
        st = stages
        a = ca.reshape(x[[int(i) for i in lay.stage_vars.ravel(order="F")]], st.na, n)
        b = x[[int(i) for i in lay.term_vars]]
        # f and g from separate maps (IPOPT evaluates them in separate calls)
        cost = _map(st.cost_eval, n, threads)(a, stage_q)
        gs = _map(st.constraint_eval, n, threads)(a, stage_q)
        gt = st.term_eval(b, term_q)
        nz = st.nz
        self.f = ca.sum2(cost)
        self.g = ca.vertcat(ca.vec(gs[:nz, :]), ca.vec(gs[nz:, :]), gt)
        self.x, self.p = x, p
        # gradient: stage gradients summed into x
        grad_rows = lay.stage_vars.ravel(order="F")
        sp_grad, m_grad = scatter_matrix(grad_rows, np.zeros_like(grad_rows), lay.nx, 1)
        # (the value outputs of the derivative functions, not a second pass of ``eval``)
        cost_gr, gr = _map(st.gradient, n, threads)(a, stage_q)
        g_jac, jnz = _map(st.jacobian, n, threads)(a, stage_q)
        grad = ca.MX(sp_grad, ca.mtimes(ca.MX(m_grad), ca.vec(gr)))
        self.grad_f = ca.Function(
            "nlp_grad_f", [x, p], [ca.sum2(cost_gr), ca.densify(grad)], ["x", "p"], ["f", "grad"]
        )
        # Jacobian of the constraints: each stage's rows are its own
        r_loc, c_loc = st.jac_sparsity.get_triplet()
        rt_loc, ct_loc = st.term_jac_sparsity.get_triplet()
        rows = np.concatenate(
            [lay.stage_rows[r_loc, k] for k in range(n)] + [lay.term_rows[rt_loc]]
        )
        cols = np.concatenate(
            [lay.stage_vars[c_loc, k] for k in range(n)] + [lay.term_vars[ct_loc]]
        )
        sp_jac, m_jac = scatter_matrix(rows, cols, lay.ng, lay.nx)
        gt_jac, jtnz = st.term_jacobian(b, term_q)
        jac_g = ca.MX(sp_jac, ca.mtimes(ca.MX(m_jac), ca.vertcat(ca.vec(jnz), jtnz)))
        g_of_jac = ca.vertcat(ca.vec(g_jac[:nz, :]), ca.vec(g_jac[nz:, :]), gt_jac)
        self.jac_g = ca.Function("nlp_jac_g", [x, p], [g_of_jac, jac_g], ["x", "p"], ["g", "jac"])
        self.jac_sparsity = sp_jac
        # Hessian of the Lagrangian: upper triangle, neighbouring stages' blocks summed
        lam_f = ca.MX.sym("lam_f")
        lam_g = ca.MX.sym("lam_g", lay.ng)
        lam = ca.reshape(
            lam_g[[int(i) for i in lay.stage_rows.ravel(order="F")]], nz + st.n_path, n
        )
        lam_t = lam_g[[int(i) for i in lay.term_rows]]
        hnz = _map(st.hessian, n, threads)(a, stage_q, ca.repmat(lam_f, 1, n), lam)
        htnz = st.term_hessian(b, term_q, lam_t)
        self.hessian_sparsity, self._m_hess = self._triu(st.hess_sparsity, st.term_hess_sparsity)
        hess = ca.MX(
            self.hessian_sparsity, ca.mtimes(ca.MX(self._m_hess), ca.vertcat(ca.vec(hnz), htnz))
        )
        self.hess_lag = ca.Function(
            "nlp_hess_l", [x, p, lam_f, lam_g], [hess], ["x", "p", "lam_f", "lam_g"], ["hess"]
        )
        self.a, self.b = a, b
        self.stage_q, self.term_q = stage_q, term_q
        # Gauss-Newton Hessian: full symmetric stage blocks, neighbours summed, + eps I
        r_loc, c_loc = st.gn_sparsity.get_triplet()
        rows = np.concatenate([lay.stage_vars[r_loc, k] for k in range(n)] + [np.arange(lay.nx)])
        cols = np.concatenate([lay.stage_vars[c_loc, k] for k in range(n)] + [np.arange(lay.nx)])
        sp_gn, m_gn = scatter_matrix(rows, cols, lay.nx, lay.nx)
        gn = _map(st.gauss_newton, n, threads)(a, stage_q)
        values = ca.vertcat(ca.vec(gn), ca.DM.ones(lay.nx) * GN_REGULARISATION)
        #: the full symmetric Gauss-Newton Hessian of the cost (``MX`` of ``x`` and ``p``)
        self.gn_hessian = ca.MX(sp_gn, ca.mtimes(ca.MX(m_gn), values))
        self.gn_hess_lag = ca.Function(
            "nlp_hess_l",
            [x, p, lam_f, lam_g],
            [lam_f * ca.triu(self.gn_hessian)],
            ["x", "p", "lam_f", "lam_g"],
            ["hess"],
        )
        # the data of one real-time iteration from a single pass over the stages
        if st.rti is not None:
            _, r_grad, r_g, r_jac, r_gn = _map(st.rti, n, threads)(a, stage_q)
        else:
            _, r_grad = _map(st.gradient, n, threads)(a, stage_q)
            r_g, r_jac = _map(st.jacobian, n, threads)(a, stage_q)
            r_gn = gn
        r_gt, r_jt = st.term_jacobian(b, term_q)
        #: ``(H_gn, grad f, g, J_g)`` as ``MX`` of ``x`` and ``p`` (:mod:`roadtrain.ocp.rti`)
        self.rti_data = (
            ca.MX(sp_gn, ca.mtimes(ca.MX(m_gn), ca.vertcat(ca.vec(r_gn), values[-lay.nx :]))),
            ca.densify(ca.MX(sp_grad, ca.mtimes(ca.MX(m_grad), ca.vec(r_grad)))),
            ca.vertcat(ca.vec(r_g[:nz, :]), ca.vec(r_g[nz:, :]), r_gt),
            ca.MX(sp_jac, ca.mtimes(ca.MX(m_jac), ca.vertcat(ca.vec(r_jac), r_jt))),
        )

    def _triu(self, stage_sp: Any, term_sp: Any) -> tuple[Any, Any]:
        lay, n = self.layout, self.n
        r_loc, c_loc = stage_sp.get_triplet()
        rt_loc, ct_loc = term_sp.get_triplet()
        gi = np.concatenate([lay.stage_vars[r_loc, k] for k in range(n)] + [lay.term_vars[rt_loc]])
        gj = np.concatenate([lay.stage_vars[c_loc, k] for k in range(n)] + [lay.term_vars[ct_loc]])
        return scatter_matrix(np.minimum(gi, gj), np.maximum(gi, gj), lay.nx, lay.nx)

    def options(self, gauss_newton: bool = False) -> dict[str, Any]:
        """``nlpsol`` options installing the structured derivatives (the Gauss-Newton Hessian
        of the cost instead of the exact Hessian of the Lagrangian if ``gauss_newton``)."""
        hess = self.gn_hess_lag if gauss_newton else self.hess_lag
        return {"grad_f": self.grad_f, "jac_g": self.jac_g, "hess_lag": hess}


def automatic_nlp(
    sp: SpatialModel,
    substeps: int,
    zs: Any,
    ws: Any,
    parameters: tuple[Any, Any, Any, Any],
    ds: float,
    scale_z: np.ndarray,
    scale_w: np.ndarray,
) -> tuple[Any, Any]:
    """Cost and constraints of the same NLP as one ``MX`` graph (``Function.map`` of the
    shooting, path and integrand functions) for CasADi's automatic derivatives.

    ``zs``, ``ws``: scaled node states ``(nz, N+1)`` and controls ``(nw, N)``; ``parameters``:
    ``(weights, cd, cp, vref)``. The cost integrals use the trapezoidal rule on the nodes (time
    steps from the time state; each interval's own control at both of its ends).
    """
    import casadi as ca

    weights, cd, cp, vref = parameters
    n = int(ws.shape[1])
    z = zs * ca.DM(scale_z)
    w = ws * ca.DM(scale_w)
    zf = sp.shooting(substeps).map(n)(z[:, :n], w, cd[:, :n], ds)
    defects = (zf - z[:, 1:]) / ca.DM(scale_z)
    w_nodes = ca.horzcat(w, w[:, n - 1])
    path = sp.path.map(n + 1)(z, w_nodes, cd, cp)
    t_f = z[sp.i_t, n] - z[sp.i_t, 0]
    integrand_map = sp.integrands.map(n)
    at_start = integrand_map(z[:, :n], w, cd[:, :n], cp[:, :n], vref[:, :n])
    at_end = integrand_map(z[:, 1:], w, cd[:, 1:], cp[:, 1:], vref[:, 1:])
    dt = z[sp.i_t, 1:] - z[sp.i_t, :n]
    q_sum = ca.mtimes(0.5 * (at_start + at_end), dt.T)
    cost = weights[0] * t_f + ca.dot(weights[1:], q_sum)
    return cost, ca.vertcat(ca.vec(defects), ca.vec(path))
