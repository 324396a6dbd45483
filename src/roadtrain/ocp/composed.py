"""Stage functions composed in ``MX`` from four small compiled pieces (a cold build of seconds).

Compiling a whole stage (:class:`roadtrain.ocp.structured.StageFunctions`: RK4 of the A-double's
equations, the path constraints and every derivative in one ``SX`` graph) takes minutes of C
compilation. Here only four small functions of the unscaled node state ``z`` and control ``w``
(``y = [z, w]``) are generated and compiled (:func:`roadtrain.ocp.compiled.compile_functions`),
each with its Jacobian with respect to ``y`` (structurally sparse):

* ``ocp_rhs``: the spatial right-hand side ``f = dz/ds`` (:attr:`SpatialModel.dynamics`);
* ``ocp_node``: the points in the node's tangent frame, the friction usage per axle and the last
  unit's lateral acceleration (:attr:`SpatialModel.node_values`);
* ``ocp_lane``: one point's right and left lane margins with their gradient in the point's
  coordinates (:func:`roadtrain.ocp.road_frame.project`), mapped over the points: the projection
  is compiled once instead of once per point;
* ``ocp_roots``: the root terms of the cost integrands (:attr:`SpatialModel.integrand_roots`).

Each is also compiled without its Jacobian (``_value``: the stage value, evaluated in IPOPT's
line searches, needs none). The stage is then composed in ``MX`` by the chain rule, with no
symbolic differentiation of the composition: RK4 with its forward sensitivity ``S = dz/da``
(each step ``k_i = f(z_i)``, ``dk_i/da = J_f(z_i) [S_i; dw/da]``, the same weights on ``S`` as
on ``z``), the path constraints ``dm/da = (dm/dp) (dp/dy) (dy/da)``, the trapezoidal cost and
its gradient (``d|r|^2 = 2 r^T J_r``) and the Gauss-Newton block ``2 J_res^T J_res`` with the
product rule on ``sqrt(dt / 2)``. The values and derivatives are those of the ``SX`` stage to
round-off (test), the outputs in its sparsity (the nonzeros picked from the dense blocks). One
combined function (``stage_rti``) gives a real-time iteration all its data from one pass.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roadtrain.ocp.road_frame import node_lane, project
from roadtrain.ocp.spatial import SpatialModel

__all__ = ["PIECES", "StagePieces", "compose_stage"]

#: Names of the compiled pieces.
PIECES = (
    "ocp_rhs",
    "ocp_node",
    "ocp_lane",
    "ocp_roots",
    "ocp_rhs_value",
    "ocp_node_value",
    "ocp_roots_value",
)

#: Sizes of the root terms of the integrands (as :data:`roadtrain.ocp.structured._ROOT_SIZES`).
ROOT_SIZES = (2, 2, 1, 1, 1, 1)


class StagePieces:
    """The four ``SX`` pieces of a spatial model (uncompiled; :func:`compose_stage` compiles)."""

    def __init__(self, sp: SpatialModel) -> None:
        import casadi as ca

        nz, nw = sp.nz, sp.nw
        ncd, ncp = sp.frame.n_interval_coefficients, sp.frame.n_node_coefficients
        z, w = ca.SX.sym("z", nz), ca.SX.sym("w", nw)
        u, v = ca.SX.sym("u"), ca.SX.sym("v")
        cd, cp = ca.SX.sym("cd", ncd), ca.SX.sym("cp", ncp)
        y = ca.vertcat(z, w)
        f = sp.dynamics(z, w, u, cd)
        node = sp.node_values(z, w, cd, cp)
        roots = sp.integrand_roots(z, w, cd, cp, v)
        px, py = ca.SX.sym("px"), ca.SX.sym("py")
        sigma, d = project(cp, px, py)
        right, left = node_lane(cp, sigma)
        margins = ca.vertcat(d - right, left - d)
        jl = ca.jacobian(margins, ca.vertcat(px, py))
        # the Jacobians keep their structural sparsity (A-double: 52 % of the right-hand side's
        # entries, 24 % of the node values', 41 % of the roots'), so the products of the
        # composition run over their nonzeros only
        self.functions = [
            ca.Function("ocp_rhs", [z, w, u, cd], [f, ca.jacobian(f, y)]),
            ca.Function("ocp_node", [z, w, cd, cp], [node, ca.jacobian(node, y)]),
            # gradient as [dr/dpx, dr/dpy, dl/dpx, dl/dpy]
            ca.Function("ocp_lane", [cp, px, py], [margins, ca.densify(ca.vec(jl.T))]),
            ca.Function("ocp_roots", [z, w, cd, cp, v], [roots, ca.jacobian(roots, y)]),
            # values only (the stage value and the line searches need no Jacobians)
            ca.Function("ocp_rhs_value", [z, w, u, cd], [f]),
            ca.Function("ocp_node_value", [z, w, cd, cp], [node]),
            ca.Function("ocp_roots_value", [z, w, cd, cp, v], [roots]),
        ]


def compose_stage(
    sp: SpatialModel,
    substeps: int,
    scale_z: np.ndarray,
    scale_w: np.ndarray,
    n_weights: int,
    sparsities: dict[str, Any],
    pieces: list[Any],
) -> dict[str, Any]:
    """``MX`` stage functions with the signatures of :class:`StageFunctions`' ``eval``,
    ``cost_eval``, ``constraint_eval``, ``gradient``, ``jacobian``, ``gauss_newton``, ``rti``,
    ``term_eval`` and ``term_jacobian`` from the (compiled) ``pieces`` (order of :data:`PIECES`).

    ``sparsities``: the ``SX`` stage's ``jac``, ``gn`` and ``term_jac`` sparsity patterns (the
    outputs are their nonzeros in storage order).
    """
    import casadi as ca

    rhs, node, lane, roots, rhs_v, node_v, roots_v = pieces
    nz, nw = sp.nz, sp.nw
    ny = nz + nw
    na = 2 * nz + nw
    ncd, ncp = sp.frame.n_interval_coefficients, sp.frame.n_node_coefficients
    n_points = sp.n_points
    sz, sw = np.asarray(scale_z, dtype=float), np.asarray(scale_w, dtype=float)
    a = ca.MX.sym("a", na)
    q = ca.MX.sym("q", n_weights + 2 * (ncd + ncp) + 3)
    offsets = np.cumsum([0, n_weights, ncd, ncp, ncd, ncp, 1, 1, 1])
    weights, cd0, cp0, cd1, cp1, v0, v1, ds = (
        q[int(offsets[i]) : int(offsets[i + 1])] for i in range(8)
    )
    # constant maps from a = [z0, w, z1] (scaled) to the unscaled y0 = [z0, w], y1 = [z1, w]
    p0 = np.zeros((ny, na))
    p0[:nz, :nz] = np.diag(sz)
    p0[nz:, nz : nz + nw] = np.diag(sw)
    p1 = np.zeros((ny, na))
    p1[:nz, nz + nw :] = np.diag(sz)
    p1[nz:, nz : nz + nw] = np.diag(sw)
    z0 = a[:nz] * ca.DM(sz)
    w = a[nz : nz + nw] * ca.DM(sw)
    z1 = a[nz + nw :] * ca.DM(sz)

    # RK4 with its forward sensitivity
    h = ds / substeps
    # (the constant maps as sparse matrices: a dense DM stores its zeros, and every product
    # with it would run over them: 1.6x the stage's Jacobian arithmetic)
    p0_s, p1_s = _sparse(p0), _sparse(p1)
    zk, sk = z0, ca.MX(_sparse(p0[:nz]))
    dw = _sparse(p0[nz:])
    uk = 0.0
    for _ in range(substeps):
        k1, j1 = rhs(zk, w, uk, cd0)
        d1 = ca.mtimes(j1, ca.vertcat(sk, dw))
        k2, j2 = rhs(zk + 0.5 * h * k1, w, uk + 0.5 / substeps, cd0)
        d2 = ca.mtimes(j2, ca.vertcat(sk + 0.5 * h * d1, dw))
        k3, j3 = rhs(zk + 0.5 * h * k2, w, uk + 0.5 / substeps, cd0)
        d3 = ca.mtimes(j3, ca.vertcat(sk + 0.5 * h * d2, dw))
        k4, j4 = rhs(zk + h * k3, w, uk + 1.0 / substeps, cd0)
        d4 = ca.mtimes(j4, ca.vertcat(sk + h * d3, dw))
        zk = zk + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        sk = sk + h / 6.0 * (d1 + 2 * d2 + 2 * d3 + d4)
        uk = uk + 1.0 / substeps
    inv_sz = ca.DM(1.0 / sz)
    defect = (zk - z1) * inv_sz
    j_defect = ca.mtimes(ca.diag(inv_sz), sk - _sparse(p1[:nz]))

    def path(zn: Any, wn: Any, cd: Any, cp: Any) -> tuple[Any, Any]:
        """Path constraints at a node and their Jacobian with respect to ``[z, w]``."""
        values, jv = node(zn, wn, cd, cp)
        px, py = values[:n_points], values[n_points : 2 * n_points]
        m, gm = lane.map(n_points)(ca.repmat(cp, 1, n_points), px.T, py.T)
        jx, jy = jv[:n_points, :], jv[n_points : 2 * n_points, :]
        j_right = ca.repmat(gm[0, :].T, 1, ny) * jx + ca.repmat(gm[1, :].T, 1, ny) * jy
        j_left = ca.repmat(gm[2, :].T, 1, ny) * jx + ca.repmat(gm[3, :].T, 1, ny) * jy
        rest = values[2 * n_points :]
        return (
            ca.vertcat(m[0, :].T, m[1, :].T, rest),
            ca.vertcat(j_right, j_left, jv[2 * n_points :, :]),
        )

    def path_value(zn: Any, wn: Any, cd: Any, cp: Any) -> Any:
        values = node_v(zn, wn, cd, cp)
        m = lane.map(n_points)(
            ca.repmat(cp, 1, n_points), values[:n_points].T, values[n_points : 2 * n_points].T
        )[0]
        return ca.vertcat(m[0, :].T, m[1, :].T, values[2 * n_points :])

    path0, jp0 = path(z0, w, cd0, cp0)
    g = ca.vertcat(defect, path0)
    j_g = ca.vertcat(j_defect, ca.mtimes(jp0, p0_s))

    # trapezoidal cost from the roots of the integrands
    group = np.zeros((len(ROOT_SIZES), sum(ROOT_SIZES)))
    start = 0
    for i, size in enumerate(ROOT_SIZES):
        group[i, start : start + size] = 1.0
        start += size
    gm_ = ca.DM(group)
    r0, jr0 = roots(z0, w, cd0, cp0, v0)
    r1, jr1 = roots(z1, w, cd1, cp1, v1)
    i0, i1 = ca.mtimes(gm_, r0**2), ca.mtimes(gm_, r1**2)
    it = sp.i_t
    dt = z1[it] - z0[it]
    ddt = np.zeros(na)
    ddt[nz + nw + it] = sz[it]
    ddt[it] = -sz[it]
    wi = weights[1:]
    mean = ca.dot(wi, 0.5 * (i0 + i1))
    cost = weights[0] * dt + mean * dt
    wr2 = ca.mtimes(gm_.T, wi)  # each root's weight
    grad_y0 = ca.mtimes(jr0.T, 2.0 * wr2 * r0)
    grad_y1 = ca.mtimes(jr1.T, 2.0 * wr2 * r1)
    grad = (weights[0] + mean) * ca.DM(ddt) + 0.5 * dt * (
        ca.mtimes(ca.DM(p0.T), grad_y0) + ca.mtimes(ca.DM(p1.T), grad_y1)
    )
    # Gauss-Newton block (as StageFunctions: sqrt of each weight apart from sqrt(dt / 2))
    wr = ca.mtimes(gm_.T, ca.sqrt(wi))
    root_dt = ca.sqrt(0.5 * ca.fmax(dt, 1e-6))
    d_root = ca.if_else(dt > 1e-6, 0.25 / root_dt, 0.0) * _sparse(ddt[None, :])
    jres0 = ca.repmat(wr, 1, na) * (root_dt * ca.mtimes(jr0, p0_s) + ca.mtimes(r0, d_root))
    jres1 = ca.repmat(wr, 1, na) * (root_dt * ca.mtimes(jr1, p1_s) + ca.mtimes(r1, d_root))
    jres = ca.vertcat(jres0, jres1)
    gn = 2.0 * ca.mtimes(jres.T, jres)

    # the value alone from the value pieces
    zv, uv = z0, 0.0
    for _ in range(substeps):
        k1 = rhs_v(zv, w, uv, cd0)
        k2 = rhs_v(zv + 0.5 * h * k1, w, uv + 0.5 / substeps, cd0)
        k3 = rhs_v(zv + 0.5 * h * k2, w, uv + 0.5 / substeps, cd0)
        k4 = rhs_v(zv + h * k3, w, uv + 1.0 / substeps, cd0)
        zv = zv + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        uv = uv + 1.0 / substeps
    g_value = ca.vertcat((zv - z1) * inv_sz, path_value(z0, w, cd0, cp0))
    iv0 = ca.mtimes(gm_, roots_v(z0, w, cd0, cp0, v0) ** 2)
    iv1 = ca.mtimes(gm_, roots_v(z1, w, cd1, cp1, v1) ** 2)
    cost_value = weights[0] * dt + ca.dot(wi, 0.5 * (iv0 + iv1)) * dt

    jac_nz = _pick(j_g, sparsities["jac"])
    gn_nz = _pick(gn, sparsities["gn"])
    out = {
        "eval": ca.Function("stage", [a, q], [cost_value, g_value]),
        "cost_eval": ca.Function("stage_cost", [a, q], [cost_value]),
        "constraint_eval": ca.Function("stage_g", [a, q], [g_value]),
        "gradient": ca.Function("stage_grad", [a, q], [cost, grad]),
        "jacobian": ca.Function("stage_jac", [a, q], [g, jac_nz]),
        "gauss_newton": ca.Function("stage_gn", [a, q], [gn_nz]),
        "rti": ca.Function("stage_rti", [a, q], [cost, grad, g, jac_nz, gn_nz]),
    }
    # terminal stage: path constraints of the last node, b = [z_N, w_{N-1}] scaled
    b = ca.MX.sym("b", ny)
    qt = ca.MX.sym("qt", ncd + ncp)
    scale_b = np.concatenate([sz, sw])
    path_t, jpt = path(b[:nz] * ca.DM(sz), b[nz:] * ca.DM(sw), qt[:ncd], qt[ncd:])
    jt = ca.mtimes(jpt, ca.diag(ca.DM(scale_b)))
    value_t = path_value(b[:nz] * ca.DM(sz), b[nz:] * ca.DM(sw), qt[:ncd], qt[ncd:])
    out["term_eval"] = ca.Function("term", [b, qt], [value_t])
    out["term_jacobian"] = ca.Function(
        "term_jac", [b, qt], [path_t, _pick(jt, sparsities["term_jac"])]
    )
    return out


def _sparse(m: np.ndarray) -> Any:
    """The constant matrix ``m`` as a ``DM`` holding its nonzero entries only."""
    import casadi as ca

    cols, rows = np.nonzero(m.T)  # column-major, the order of a DM's nonzeros
    pattern = ca.Sparsity.triplet(
        m.shape[0], m.shape[1], [int(r) for r in rows], [int(c) for c in cols]
    )
    return ca.DM(pattern, [float(v) for v in m[rows, cols]])


def _pick(dense: Any, sparsity: Any) -> Any:
    """The entries of the ``MX`` matrix ``dense`` at ``sparsity``'s nonzeros (storage order)."""
    import casadi as ca

    rows, cols = sparsity.get_triplet()
    nrow = int(dense.shape[0])
    index = [int(c) * nrow + int(r) for r, c in zip(rows, cols, strict=True)]
    return ca.vec(dense)[index]
