"""Equations of motion of the n-unit one-track model, written once (generic functions).

Formulation (thesis 4.3.2; the constrained Newton-Euler form equivalent to Lagrange's equations
with quasi-coordinates, i.e. Kane's method):

* generalised coordinates ``q = [X_1, Y_1, psi_1, theta_1 .. theta_{n-1}]`` (thesis eq. 4.18, with
  the articulation angles ``theta_i = psi_i - psi_{i+1}``); ``X_1, Y_1`` is unit 0's CoG;
* generalised speeds ``w = [v_x1, v_y1, r_1, dtheta_1 .. dtheta_{n-1}]``: the body velocities of
  unit 0 and the articulation rates;
* the body velocity of every unit ``i`` (CoG velocity in unit axes and yaw rate) is linear in
  ``w``, ``nu_i = J_i(theta) w``; it is propagated along the chain through the couplings
  (thesis eqs. 4.11-4.12: equal coupling-point velocities), and so are the velocity-product
  terms ``beta_i = dJ_i/dt w`` (thesis eqs. 4.13-4.14);
* Newton-Euler per unit in its own axes (thesis eqs. 4.8-4.10) projected on the admissible
  motions eliminates the coupling forces:
  ``sum_i J_i^T M_i J_i dw/dt = sum_i J_i^T (F_i - M_i beta_i - c_i)``, with
  ``M_i = diag(m_i, m_i, J_zi)`` and ``c_i = (-m_i r_i v_yi, m_i r_i v_xi, 0)``.

The state vector is ``x = [q, w]`` (length ``2 (n + 2)``); the input vector is
``u = [delta_0 .. delta_{ns-1}, F_x,0 .. F_x,na-1, grade]``: road-wheel steer angle of each
steered axle [rad], longitudinal (drive +, brake -) tyre force demand of each axle in its wheel
axes [N], and the road grade [rad] (positive uphill). Tyre vertical loads are the static axle
loads (no load transfer in the one-track model).
"""

from __future__ import annotations

from typing import Any

from roadtrain.backends import cos, fabs, fmax, generic, sin, sqrt, zeros1, zeros2
from roadtrain.jit import inline_callees
from roadtrain.models.layout import (
    A_FZ,
    A_X,
    AI_LAW,
    AI_STEER,
    S_DRAG,
    S_GRAVITY,
    S_ROLLING,
    S_V_EPS,
    U_FRONT,
    U_INERTIA,
    U_KIN_AXLE,
    U_MASS,
    U_REAR,
    UI_FIRST_AXLE,
    UI_LOCKED,
    UI_N_AXLES,
)
from roadtrain.tyre import axle_forces

__all__ = [
    "UNIT_OUT_SIZE",
    "AXLE_OUT_SIZE",
    "slip_denominator",
    "cholesky_solve_in_place",
    "input_layout",
    "body_forces",
    "mirror_lower",
    "unit_accelerations",
    "chain_rates",
    "one_track_dynamics",
    "one_track_rhs",
    "unit_poses",
    "kinematic_rhs",
]

#: Columns of ``unit_out``: v_x, v_y, r, dv_x/dt, dv_y/dt, dr/dt, a_x, a_y (unit axes, at the CoG).
UNIT_OUT_SIZE = 8
#: Columns of ``axle_out``: slip S_Y, F_x and F_y (wheel axes), F_z, steer angle.
AXLE_OUT_SIZE = 5


@generic
def slip_denominator(vx: Any, v_eps: Any) -> Any:
    """Regularised ``|v_x|`` [m/s] for the slip of a rolling wheel at any speed.

    ``|v_x| + v_eps (1 - |v_x| / (4 v_eps))^4`` below ``4 v_eps`` and exactly ``|v_x|`` above:
    at standstill it is ``v_eps`` (slip stays finite and tyre forces act as stiff dampers,
    which makes the motion kinematic); it grows monotonically, is continuously differentiable
    at ``v_x = 0`` (slope of the correction -1 cancels that of ``|v_x|``) and three times at
    ``4 v_eps``; and it costs a few multiplications, no ``exp``.
    """
    speed = fabs(vx)
    rest = fmax(1.0 - 0.25 * speed / v_eps, 0.0)
    rest2 = rest * rest
    return speed + v_eps * rest2 * rest2


@generic
def cholesky_solve_in_place(a: Any, b: Any) -> Any:
    """Solve ``a z = b`` for a symmetric positive definite ``a`` by Cholesky factorisation.

    Works in place to keep the kernel free of allocations: the lower triangle of ``a`` is
    overwritten by the factor ``L`` (with ``1 / L_ii`` stored on the diagonal, so the whole solve
    needs only ``n`` divisions) and ``b`` by the solution, which is also returned.
    """
    n = b.shape[0]
    for i in range(n):
        for j in range(i + 1):
            acc = a[i, j]
            for k in range(j):
                acc = acc - a[i, k] * a[j, k]
            if i == j:
                a[i, i] = 1.0 / sqrt(acc)
            else:
                a[i, j] = acc * a[j, j]
    for i in range(n):
        acc = b[i]
        for k in range(i):
            acc = acc - a[i, k] * b[k]
        b[i] = acc * a[i, i]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for k in range(i + 1, n):
            acc = acc - a[k, i] * b[k]
        b[i] = acc * a[i, i]
    return b


@generic
def propagate_coupling(
    jac: Any,
    i: Any,
    n_yaw: Any,
    n_active: Any,
    roll_base: Any,
    beta: Any,
    c: Any,
    s: Any,
    cr: Any,
    cf: Any,
    dtheta: Any,
    hx: Any,
    hy: Any,
    roll_prev: Any,
    arm_r: Any,
    roll_here: Any,
    arm_f: Any,
) -> Any:
    """Rows ``3i .. 3i+2`` of the chain Jacobian from those of unit ``i - 1`` (in place).

    The velocity of unit ``i`` in its own axes follows from that of unit ``i - 1`` across
    coupling ``i - 1``: the rear coupling point of unit ``i - 1`` (``cr`` ahead of its CoG, at
    roll arm ``arm_r`` above the roll axis), rotated by the articulation ``theta``
    (``c, s = cos, sin theta``), then back to the CoG of unit ``i`` (``cf`` behind the front
    coupling point, roll arm ``arm_f``); thesis eqs. 4.11-4.14 (Kane's generalised speeds
    ``w``): ``nu_i = J_i w + beta_i``.

    Parameters
    ----------
    jac
        ``(3 n, n_w + 1)`` Jacobian rows of every unit; column ``beta`` holds ``beta_i``.
    i
        The unit (``>= 1``).
    n_yaw, n_active
        Yaw columns ``0 .. n_yaw - 1`` and, beyond them, roll columns ``roll_base ..`` up to
        ``n_active`` columns in all: the columns where ``J_i`` can be non-zero.
    roll_base
        First roll column (the one-track model has none: ``n_active == n_yaw``).
    beta
        Column of the velocity-dependent term ``beta``.
    c, s, cr, cf, dtheta
        ``cos theta``, ``sin theta`` [-], coupling positions from the CoGs [m], articulation
        rate [rad/s].
    hx, hy
        Velocity of the coupling point in the axes of unit ``i - 1`` [m/s].
    roll_prev, arm_r, roll_here, arm_f
        Roll columns of units ``i - 1`` and ``i`` (``-1``: none) and the coupling's heights
        above their roll axes [m].
    """
    for idx in range(n_active):
        if idx < n_yaw:
            j = idx
        else:
            j = roll_base + idx - n_yaw
        jx = jac[3 * (i - 1), j]
        jy = jac[3 * (i - 1) + 1, j] + cr * jac[3 * (i - 1) + 2, j]
        jr = jac[3 * (i - 1) + 2, j]
        if j == 3 + i - 1:
            jr = jr - 1.0
        if j == roll_prev:
            jy = jy - arm_r
        jac[3 * i, j] = c * jx - s * jy
        jac[3 * i + 1, j] = s * jx + c * jy - cf * jr
        if j == roll_here:
            jac[3 * i + 1, j] = jac[3 * i + 1, j] + arm_f
        jac[3 * i + 2, j] = jr
    bx = jac[3 * (i - 1), beta]
    by = jac[3 * (i - 1) + 1, beta] + cr * jac[3 * (i - 1) + 2, beta]
    br = jac[3 * (i - 1) + 2, beta]
    jac[3 * i, beta] = c * bx - s * by + dtheta * (-s * hx - c * hy)
    jac[3 * i + 1, beta] = s * bx + c * by + dtheta * (c * hx - s * hy) - cf * br
    jac[3 * i + 2, beta] = br
    return jac


@inline_callees  # the numba-only path's speed: see roadtrain.jit.inline_callees
@generic
def input_layout(u: Any, axle_real: Any, scalars: Any) -> Any:
    """What both models read first from the inputs and the scalars: the number of axles and of
    steered axles, gravity [m/s^2], the rolling coefficient [-], the slip regularisation speed
    [m/s] and the sine of the grade input (the last element of ``u``) [-]."""
    n_axles = axle_real.shape[0]
    n_steer = u.shape[0] - n_axles - 1
    gravity = scalars[S_GRAVITY]
    rolling = scalars[S_ROLLING]
    v_eps = scalars[S_V_EPS]
    grade = u[n_steer + n_axles]
    sin_grade = sin(grade)
    return n_axles, n_steer, gravity, rolling, v_eps, sin_grade


@generic
def body_forces(i: Any, mass: Any, gravity: Any, sin_grade: Any, vx: Any, scalars: Any) -> Any:
    """External force on unit ``i`` before its tyres, in its axes [N, N, N m]: the grade's
    weight component and, on unit 0, the aerodynamic drag ``c_d v_x |v_x|`` (thesis eq. 4.8)."""
    fx = -mass * gravity * sin_grade
    fy = 0.0 * vx
    mz = 0.0 * vx
    if i == 0:
        fx = fx - scalars[S_DRAG] * vx * fabs(vx)
    return fx, fy, mz


@generic
def mirror_lower(matrix: Any, size: Any) -> Any:
    """Copy the lower triangle of the square ``matrix`` (first ``size`` rows) onto the upper."""
    for a in range(size):
        for b in range(a + 1, size):
            matrix[a, b] = matrix[b, a]
    return matrix


@generic
def unit_accelerations(jac: Any, dw: Any, i: Any, col: Any, n_terms: Any, unit_out: Any) -> Any:
    """``dnu_i/dt = J_i dw/dt + beta_i`` of unit ``i`` (``beta_i`` in column ``col`` of
    ``jac``, ``J_i`` non-zero in its first ``n_terms`` columns) into ``unit_out[i, 3:8]``: the
    body accelerations and the CoG accelerations ``a_x = dv_x/dt - r v_y``,
    ``a_y = dv_y/dt + r v_x``."""
    dvx = jac[3 * i, col]
    dvy = jac[3 * i + 1, col]
    dr = jac[3 * i + 2, col]
    for j in range(n_terms):
        dvx = dvx + jac[3 * i, j] * dw[j]
        dvy = dvy + jac[3 * i + 1, j] * dw[j]
        dr = dr + jac[3 * i + 2, j] * dw[j]
    unit_out[i, 3] = dvx
    unit_out[i, 4] = dvy
    unit_out[i, 5] = dr
    unit_out[i, 6] = dvx - unit_out[i, 2] * unit_out[i, 1]
    unit_out[i, 7] = dvy + unit_out[i, 2] * unit_out[i, 0]
    return unit_out


@generic
def chain_rates(x: Any, dw: Any, nq: Any, dx: Any) -> Any:
    """The chain's part of ``dx/dt`` into ``dx[:2 nq]``: unit 0's CoG velocity in the earth
    frame, the yaw and articulation rates, and the generalised accelerations ``dw``."""
    psi = x[2]
    dx[0] = x[nq] * cos(psi) - x[nq + 1] * sin(psi)
    dx[1] = x[nq] * sin(psi) + x[nq + 1] * cos(psi)
    for j in range(2, nq):
        dx[j] = x[nq + j]
    for j in range(nq):
        dx[nq + j] = dw[j]
    return dx


@generic
def one_track_dynamics(
    x: Any,
    u: Any,
    unit_real: Any,
    unit_int: Any,
    axle_real: Any,
    axle_int: Any,
    tyre_params: Any,
    scalars: Any,
    unit_out: Any,
    axle_out: Any,
) -> Any:
    """Time derivative of the one-track state; fills ``unit_out`` and ``axle_out``.

    Parameters
    ----------
    x
        State ``[X_1, Y_1, psi_1, theta_1.., v_x1, v_y1, r_1, dtheta_1..]`` [m, rad, m/s, rad/s].
    u
        Inputs ``[delta.., F_x.., grade]`` [rad, N, rad] (module docstring).
    unit_real, unit_int, axle_real, axle_int, tyre_params, scalars
        The packed combination (:mod:`roadtrain.models.layout`).
    unit_out, axle_out
        Output buffers ``(n_units, UNIT_OUT_SIZE)`` and ``(n_axles, AXLE_OUT_SIZE)``.

    Returns
    -------
    dx/dt, same layout as ``x``.
    """
    n = unit_real.shape[0]
    nq = n + 2
    n_axles, n_steer, gravity, rolling, v_eps, sin_grade = input_layout(u, axle_real, scalars)

    mass_matrix = zeros2(nq, nq)
    forcing = zeros1(nq)
    # rows 3i..3i+2: J_i (v_x, v_y, r rows of unit i); column nq holds beta_i
    jac = zeros2(3 * n, nq + 1)

    # unit 0: nu_0 = (v_x1, v_y1, r_1) = first three generalised speeds
    for a in range(3):
        jac[a, a] = 1.0
    vx = x[nq]
    vy = x[nq + 1]
    r = x[nq + 2]
    for i in range(n):
        if i > 0:
            # coupling i-1: rear point of unit i-1 -> axes of unit i -> CoG of unit i
            cr = unit_real[i - 1, U_REAR]
            cf = unit_real[i, U_FRONT]
            theta = x[3 + i - 1]
            dtheta = x[nq + 3 + i - 1]
            c = cos(theta)
            s = sin(theta)
            hx = vx
            hy = vy + cr * r
            # J_i depends on the first 3 + i generalised speeds only (columns beyond are zero)
            propagate_coupling(
                jac, i, 3 + i, 3 + i, nq, nq, c, s, cr, cf, dtheta, hx, hy, -1, 0.0, -1, 0.0
            )
            r = r - dtheta
            vx = c * hx - s * hy
            vy = s * hx + c * hy - cf * r
        mass = unit_real[i, U_MASS]
        inertia = unit_real[i, U_INERTIA]
        unit_out[i, 0] = vx
        unit_out[i, 1] = vy
        unit_out[i, 2] = r

        # external forces on unit i, in its axes, about its CoG
        fx, fy, mz = body_forces(i, mass, gravity, sin_grade, vx, scalars)
        first = unit_int[i, UI_FIRST_AXLE]
        for k in range(first, first + unit_int[i, UI_N_AXLES]):
            lx = axle_real[k, A_X]
            fz = axle_real[k, A_FZ]
            steer_index = axle_int[k, AI_STEER]
            vxa = vx
            vya = vy + r * lx
            if steer_index >= 0:
                # wheel axes of a steered axle (thesis eq. 4.7)
                delta = u[steer_index]
                cd = cos(delta)
                sd = sin(delta)
                vxw = cd * vxa + sd * vya
                vyw = -sd * vxa + cd * vya
            else:
                delta = 0.0 * vx
                vxw = vxa
                vyw = vya
            inverse = 1.0 / slip_denominator(vxw, v_eps)
            slip_y = vyw * inverse
            demand = u[n_steer + k] - rolling * fz * vxw * inverse
            fxw, fyw = axle_forces(axle_int[k, AI_LAW], tyre_params[k], slip_y, demand, fz)
            if steer_index >= 0:
                fxb = cd * fxw - sd * fyw
                fyb = sd * fxw + cd * fyw
            else:
                fxb = fxw
                fyb = fyw
            fx = fx + fxb
            fy = fy + fyb
            mz = mz + lx * fyb
            axle_out[k, 0] = slip_y
            axle_out[k, 1] = fxw
            axle_out[k, 2] = fyw
            axle_out[k, 3] = fz
            axle_out[k, 4] = delta

        # Kane projection: M += J^T diag(m, m, I) J ; Q += J^T (F - M beta - c)
        gx = fx - mass * jac[3 * i, nq] + mass * r * vy
        gy = fy - mass * jac[3 * i + 1, nq] - mass * r * vx
        gr = mz - inertia * jac[3 * i + 2, nq]
        for a in range(3 + i):
            jxa = jac[3 * i, a]
            jya = jac[3 * i + 1, a]
            jra = jac[3 * i + 2, a]
            forcing[a] = forcing[a] + jxa * gx + jya * gy + jra * gr
            for b in range(a + 1):
                value = mass * (jxa * jac[3 * i, b] + jya * jac[3 * i + 1, b])
                value = value + inertia * jra * jac[3 * i + 2, b]
                mass_matrix[a, b] = mass_matrix[a, b] + value
    mirror_lower(mass_matrix, nq)
    for i in range(n):
        if unit_int[i, UI_LOCKED] != 0:
            # locked coupling (C-dolly): its articulation rate stays zero (d2theta/dt2 = 0),
            # the coupling then transmits the yaw moment as a reaction. Unit 0 has no front
            # coupling: its flag prescribes the speed (dv_x1/dt = 0), the constraint force
            # acting along v_x1 on unit 0 (the same elimination, on generalised speed 0)
            a = 3 + i - 1 if i > 0 else 0
            for b in range(nq):
                mass_matrix[a, b] = 0.0 * mass_matrix[a, b]
                mass_matrix[b, a] = 0.0 * mass_matrix[b, a]
            mass_matrix[a, a] = 1.0 + 0.0 * mass_matrix[a, a]
            forcing[a] = 0.0 * forcing[a]

    dw = cholesky_solve_in_place(mass_matrix, forcing)

    # accelerations of every unit: dnu_i/dt = J_i dw/dt + beta_i
    for i in range(n):
        unit_accelerations(jac, dw, i, nq, 3 + i, unit_out)

    return chain_rates(x, dw, nq, zeros1(2 * nq))


@generic
def one_track_rhs(
    x: Any,
    u: Any,
    unit_real: Any,
    unit_int: Any,
    axle_real: Any,
    axle_int: Any,
    tyre_params: Any,
    scalars: Any,
) -> Any:
    """``dx/dt = f(x, u)`` of the one-track model (pure: allocates its own output buffers)."""
    unit_out = zeros2(unit_real.shape[0], UNIT_OUT_SIZE)
    axle_out = zeros2(axle_real.shape[0], AXLE_OUT_SIZE)
    return one_track_dynamics(
        x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out, axle_out
    )


@generic
def unit_poses(x: Any, unit_real: Any) -> Any:
    """CoG position and heading of every unit, ``(n, 3)`` rows ``[X, Y, psi]`` [m, m, rad].

    Thesis eqs. 4.21-4.25: each CoG follows from the previous one through the coupling point.
    Works for the one-track and the kinematic state (both start ``[X_1, Y_1, psi_1, theta..]``).
    """
    n = unit_real.shape[0]
    poses = zeros2(n, 3)
    px = x[0]
    py = x[1]
    psi = x[2]
    poses[0, 0] = px
    poses[0, 1] = py
    poses[0, 2] = psi
    for i in range(1, n):
        cr = unit_real[i - 1, U_REAR]
        cf = unit_real[i, U_FRONT]
        hx = px + cr * cos(psi)
        hy = py + cr * sin(psi)
        psi = psi - x[3 + i - 1]
        px = hx - cf * cos(psi)
        py = hy - cf * sin(psi)
        poses[i, 0] = px
        poses[i, 1] = py
        poses[i, 2] = psi
    return poses


@generic
def kinematic_rhs(
    x: Any,
    u: Any,
    unit_real: Any,
    unit_int: Any,
    axle_real: Any,
    axle_int: Any,
    tyre_params: Any,
    scalars: Any,
) -> Any:
    """Zero-slip (kinematic) n-unit model: ``dx/dt`` for ``x = [X_1, Y_1, psi_1, theta..]``.

    Inputs ``u = [delta, v]``: road-wheel angle of the first steered axle [rad] and the
    longitudinal speed of unit 0 [m/s]. Every unit's kinematic equivalent axle (digest 5.5,
    ``unit_real[:, U_KIN_AXLE]``) and the steered axle move without lateral slip, so
    ``r_0 = v tan(delta) / (x_s - x_e)`` and a towed unit turns with
    ``r_{i+1} = v_y,hitch / (x_hitch - x_e)`` (tractrix, digest 6.6).
    """
    n = unit_real.shape[0]
    n_axles = axle_real.shape[0]
    steer_x = 0.0
    for k in range(n_axles):
        if axle_int[k, AI_STEER] == 0:
            steer_x = axle_real[k, A_X]
    delta = u[0]
    vx = u[1]
    x_e = unit_real[0, U_KIN_AXLE]
    r = vx * sin(delta) / cos(delta) / (steer_x - x_e)
    vy = -r * x_e
    dx = zeros1(n + 2)
    psi = x[2]
    dx[0] = vx * cos(psi) - vy * sin(psi)
    dx[1] = vx * sin(psi) + vy * cos(psi)
    dx[2] = r
    for i in range(1, n):
        cr = unit_real[i - 1, U_REAR]
        cf = unit_real[i, U_FRONT]
        theta = x[3 + i - 1]
        c = cos(theta)
        s = sin(theta)
        hx = vx
        hy = vy + cr * r
        vhx = c * hx - s * hy
        vhy = s * hx + c * hy
        x_e = unit_real[i, U_KIN_AXLE]
        r_next = vhy / (cf - x_e)
        if unit_int[i, UI_LOCKED] != 0:
            r_next = r  # locked coupling (C-dolly): no articulation
        dx[3 + i - 1] = r - r_next
        r = r_next
        vx = vhx
        vy = -r * x_e
    return dx
