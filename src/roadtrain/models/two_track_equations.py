"""Equations of motion of the n-unit two-track model with roll, written once (generic functions).

Formulation (docs/two_track.md; thesis 4.3.1, eqs. 4.7-4.14, in the Kane form of the one-track
model, :mod:`roadtrain.models.one_track_equations`):

* generalised coordinates ``q = [X_1, Y_1, psi_1, theta_1 .. theta_{n-1}, phi_0 .. phi_{G-1}]``
  and speeds ``w = [v_x1, v_y1, r_1, dtheta_1 .. dtheta_{n-1}, p_0 .. p_{G-1}]``: the one-track
  set plus one roll angle ``phi_g`` (positive about x forward, i.e. the top of the body moves to
  the right) and roll rate ``p_g`` per *roll-coupled group* ``g`` (units joined by fifth wheels
  share one roll angle; drawbars do not couple roll);
* ``v_x, v_y, r`` of a unit are the yaw-plane velocities of the point of its roll axis below the
  CoG; its sprung CoG, ``h'`` above the roll axis, moves laterally with ``v_y - h' p``;
* a coupling point at height ``h_c`` on a rolling body moves laterally with
  ``v_y + x_c r - (h_c - h_rc) p``: equating the coupling-point velocities of the two units
  (thesis eqs. 4.11-4.12) propagates ``J_i`` (and ``beta_i = dJ_i/dt w``, eqs. 4.13-4.14)
  along the chain *including the roll columns*, so the coupling forces vanish from the equations
  and their roll moments are still accounted for;
* per unit ``nu_i = (v_x, v_y, r, p)`` with the (small-roll) mass matrix
  ``[[m, 0, 0, 0], [0, m, 0, -m_s h'], [0, 0, J_z, 0], [0, -m_s h', 0, I_x + m_s h'^2]]`` and the
  velocity-product terms ``c_i = (-m r v_y + m_s h' r p, m r v_x, 0, -m_s h' r v_x)``; the
  generalised roll force is ``m_s g h' phi - sum_k M_k`` with the suspension moment of axle k,
  ``M_k = k_k phi + c_k p``, saturated where a wheel lifts off (below);
* tyre forces per wheel (thesis eq. 4.7 per wheel; eq. 4.10 yaw moment including
  ``(F_XR - F_XL) b / 2``); wheel load ``F_z = W/2 -+ dF`` (left/right) with the lateral load
  transfer of axle k (free body of the non-rolling axle):
  ``dF_k t_k = M_k + h_rc F_y,k + m_u (h_u - h_rc) a_y``. The last two terms use the axle force
  at the static load split (``F_y,k`` at ``W/2`` per wheel) and ``a_y = r v_x``: exact in steady
  state with linear tyres, an explicit approximation otherwise (no algebraic loop);
* lift-off: ``M_k`` is clipped so that ``|dF_k| <= W_k / 2``; a clipped axle no longer resists
  roll (the body then rolls over if every axle of its group is clipped).

The state is ``x = [q_yaw, w_yaw, phi_g.., p_g..]``: the one-track state ``[q, w]`` first, the
``G`` roll angles and ``G`` roll rates appended. Inputs are those of the one-track model,
``u = [delta.., F_x.. (per axle, split equally between its wheels), grade]``.
"""

from __future__ import annotations

from typing import Any

from roadtrain.backends import cos, fmax, fmin, generic, select, sin, zeros1, zeros2
from roadtrain.models.layout import (
    A_FZ,
    A_HALF_TRACK,
    A_X,
    AI_LAW,
    AI_STEER,
    U_FRONT,
    U_INERTIA,
    U_MASS,
    U_REAR,
    UI_FIRST_AXLE,
    UI_N_AXLES,
)
from roadtrain.models.one_track_equations import (
    AXLE_OUT_SIZE,
    UNIT_OUT_SIZE,
    body_forces,
    chain_rates,
    cholesky_solve_in_place,
    input_layout,
    mirror_lower,
    propagate_coupling,
    slip_denominator,
    unit_accelerations,
)
from roadtrain.tyre import (
    P_COMBINED_SLIP,
    P_CORNERING_COEFFICIENT,
    P_CORNERING_STIFFNESS_CONSTANT,
    P_CURVATURE_FACTOR,
    P_FRICTION_LATERAL,
    P_FRICTION_LOAD_SENSITIVITY,
    P_FRICTION_LONGITUDINAL,
    P_NOMINAL_LOAD,
    P_SHAPE_FACTOR,
    axle_forces,
    cornering_stiffness_at,
    friction_ellipse,
    friction_ellipse_scaled,
    load_dependent_friction,
    magic_formula_lateral,
)

__all__ = [
    "U_SPRUNG_MASS",
    "U_ROLL_ARM",
    "U_ROLL_INERTIA",
    "U_FRONT_ARM",
    "U_REAR_ARM",
    "U_ROLL_CENTRE",
    "TWO_TRACK_UNIT_REAL_SIZE",
    "UI_ROLL_GROUP",
    "TWO_TRACK_UNIT_INT_SIZE",
    "A_ROLL_STIFFNESS",
    "A_ROLL_DAMPING",
    "A_ROLL_CENTRE",
    "A_UNSPRUNG_ARM",
    "A_DEGRESSION",
    "TWO_TRACK_AXLE_REAL_SIZE",
    "WHEEL_OUT_SIZE",
    "ROLL_OUT_SIZE",
    "wheel_forces",
    "two_track_core",
    "two_track_dynamics",
    "two_track_rhs",
    "two_track_history",
]

# unit_real columns appended to the one-track layout (roadtrain.models.layout)
U_SPRUNG_MASS = 8  # m_s [kg]
U_ROLL_ARM = 9  # h' = h_s - h_rc [m]
U_ROLL_INERTIA = 10  # I_x + m_s h'^2 about the roll axis [kg m^2]
U_FRONT_ARM = 11  # front coupling height above the roll axis [m]
U_REAR_ARM = 12  # rear coupling height above the roll axis [m]
U_ROLL_CENTRE = 13  # roll-axis height h_rc [m]
TWO_TRACK_UNIT_REAL_SIZE = 14
# unit_int column appended
UI_ROLL_GROUP = 3  # after the one-track columns of models.layout
TWO_TRACK_UNIT_INT_SIZE = 4
# axle_real columns appended
A_ROLL_STIFFNESS = 3  # k [N m/rad]
A_ROLL_DAMPING = 4  # c [N m s/rad]
A_ROLL_CENTRE = 5  # h_rc of the axle's unit [m]
A_UNSPRUNG_ARM = 6  # m_u (h_u - h_rc) [kg m]
A_DEGRESSION = 7  # cornering-stiffness load degression eps [-]
TWO_TRACK_AXLE_REAL_SIZE = 8

#: Columns of ``wheel_out`` (per axle): F_z left, right [N]; F_y left, right; F_x left, right
#: (wheel axes) [N]; S_Y left, right [-]; lift-off flag left, right (1: lifted).
WHEEL_OUT_SIZE = 10
#: Columns of ``roll_out`` (per unit): roll angle [rad], roll rate [rad/s], roll acceleration
#: [rad/s^2], lateral acceleration of the sprung CoG [m/s^2].
ROLL_OUT_SIZE = 4


@generic
def wheel_forces(
    law: int,
    params: Any,
    slip_y: Any,
    fx_demand: Any,
    fz: Any,
    fz_static: Any,
    degression: Any,
) -> tuple[Any, Any]:
    """Longitudinal and lateral force of one wheel in its wheel axes [N].

    The tyre parameter rows are stated for a whole axle (one-track form, e.g. the nominal load
    ``Fz0`` of the friction load sensitivity), so each wheel is evaluated as *half an axle at
    twice its load*: ``F = 0.5 * F_axle(S_Y, 2 F_x, 2 F_z)``. At the static split the two wheels
    then give exactly the one-track axle force. On top of the law's own load dependence
    (cornering stiffness ``c1 Fz + c0``, friction ``mu0 + mu1 (Fz - Fz0) / Fz0``), the cornering
    stiffness is degressive in load, ``C(Fz) = C_law(Fz) max(1 - eps (Fz / Fz_static - 1), 0)``
    (local exponent ``d ln C / d ln Fz = 1 - eps`` at the static load), so that lateral load
    transfer lowers an axle's cornering stiffness by ``eps (dF / W)^2`` (docs/two_track.md).

    Parameters
    ----------
    law
        Tyre law code (:mod:`roadtrain.tyre.laws`).
    params
        Packed tyre parameter row of the axle.
    slip_y
        Lateral slip ``S_Y`` of the wheel [-] (thesis eq. 4.3).
    fx_demand
        Longitudinal force demand of the wheel [N] (drive +, brake -).
    fz
        Vertical load of the wheel [N].
    fz_static
        Static vertical load of the wheel [N] (> 0).
    degression
        ``eps`` [-].

    Returns
    -------
    (fx, fy)
        Wheel-axes forces [N], combined slip by the row's rule (thesis eq. 4.6).
    """
    factor = fmax(1.0 - degression * (fz / fz_static - 1.0), 0.0)
    fz_axle = 2.0 * fz
    fx_axle = 2.0 * fx_demand
    if law == 2:
        stiffness = factor * cornering_stiffness_at(
            params[P_CORNERING_COEFFICIENT], params[P_CORNERING_STIFFNESS_CONSTANT], fz_axle
        )
        mu_y = load_dependent_friction(
            params[P_FRICTION_LATERAL],
            params[P_FRICTION_LOAD_SENSITIVITY],
            fz_axle,
            params[P_NOMINAL_LOAD],
        )
        fy = magic_formula_lateral(
            slip_y, fz_axle, stiffness, params[P_SHAPE_FACTOR], mu_y, params[P_CURVATURE_FACTOR]
        )
        mode = params[P_COMBINED_SLIP]
        if mode == 0.0:
            return 0.5 * fx_axle, 0.5 * fy
        mu_x = load_dependent_friction(
            params[P_FRICTION_LONGITUDINAL],
            params[P_FRICTION_LOAD_SENSITIVITY],
            fz_axle,
            params[P_NOMINAL_LOAD],
        )
        if mode == 1.0:
            fxc, fyc = friction_ellipse(fx_axle, fy, mu_x, mu_y, fz_axle)
        else:
            fxc, fyc = friction_ellipse_scaled(fx_axle, fy, mu_x, mu_y, fz_axle)
        return 0.5 * fxc, 0.5 * fyc
    # linear and brush laws depend on C * S_Y only: scaling the slip scales the stiffness exactly
    fxa, fya = axle_forces(law, params, factor * slip_y, fx_axle, fz_axle)
    return 0.5 * fxa, 0.5 * fya


@generic
def two_track_core(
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
    wheel_out: Any,
    roll_out: Any,
) -> Any:
    """Time derivative of the two-track state; fills all four output buffers.

    Parameters
    ----------
    x
        State ``[X_1, Y_1, psi_1, theta.., v_x1, v_y1, r_1, dtheta.., phi_g.., p_g..]``
        [m, rad, m/s, rad/s].
    u
        Inputs ``[delta.., F_x.., grade]`` [rad, N, rad].
    unit_real, unit_int, axle_real, axle_int, tyre_params, scalars
        The packed combination with the two-track columns (:mod:`roadtrain.models.two_track`).
    unit_out, axle_out
        ``(n_units, UNIT_OUT_SIZE)`` and ``(n_axles, AXLE_OUT_SIZE)`` buffers with the one-track
        meaning (axle forces are the sums over the axle's two wheels, ``F_z`` the axle total).
    wheel_out, roll_out
        ``(n_axles, WHEEL_OUT_SIZE)`` and ``(n_units, ROLL_OUT_SIZE)`` buffers.

    Returns
    -------
    dx/dt, same layout as ``x``.
    """
    n = unit_real.shape[0]
    nq = n + 2
    n_groups = (x.shape[0] - 2 * nq) // 2
    nw = nq + n_groups
    n_axles, n_steer, gravity, rolling, v_eps, sin_grade = input_layout(u, axle_real, scalars)

    mass_matrix = zeros2(nw, nw)
    forcing = zeros1(nw)
    # rows 3i..3i+2: J_i (v_x, v_y, r of unit i); column nw holds beta_i
    jac = zeros2(3 * n, nw + 1)
    for a in range(3):
        jac[a, a] = 1.0
    vx = x[nq]
    vy = x[nq + 1]
    r = x[nq + 2]
    for i in range(n):
        g = unit_int[i, UI_ROLL_GROUP]
        col_p = nq + g
        # J_i is non-zero only in the yaw columns 0 .. 2 + i and the roll columns nq .. nq + g
        n_yaw = 3 + i
        n_active = n_yaw + g + 1
        if i > 0:
            # coupling i-1 at height h_c: rear point of unit i-1 -> axes of unit i (eqs. 4.11-4.14)
            g_prev = unit_int[i - 1, UI_ROLL_GROUP]
            p_prev = x[2 * nq + n_groups + g_prev]
            p_here = x[2 * nq + n_groups + g]
            cr = unit_real[i - 1, U_REAR]
            arm_r = unit_real[i - 1, U_REAR_ARM]
            cf = unit_real[i, U_FRONT]
            arm_f = unit_real[i, U_FRONT_ARM]
            theta = x[3 + i - 1]
            dtheta = x[nq + 3 + i - 1]
            c = cos(theta)
            s = sin(theta)
            hx = vx
            hy = vy + cr * r - arm_r * p_prev
            # the one-track propagation with the roll columns and the coupling's roll arms
            propagate_coupling(
                jac,
                i,
                n_yaw,
                n_active,
                nq,
                nw,
                c,
                s,
                cr,
                cf,
                dtheta,
                hx,
                hy,
                nq + g_prev,
                arm_r,
                col_p,
                arm_f,
            )
            r = r - dtheta
            vx = c * hx - s * hy
            vy = s * hx + c * hy - cf * r + arm_f * p_here
        mass = unit_real[i, U_MASS]
        inertia = unit_real[i, U_INERTIA]
        sprung = unit_real[i, U_SPRUNG_MASS]
        arm = unit_real[i, U_ROLL_ARM]
        mu = sprung * arm
        roll_inertia = unit_real[i, U_ROLL_INERTIA]
        phi = x[2 * nq + g]
        p = x[2 * nq + n_groups + g]
        unit_out[i, 0] = vx
        unit_out[i, 1] = vy
        unit_out[i, 2] = r

        fx, fy, mz = body_forces(i, mass, gravity, sin_grade, vx, scalars)
        # gravity on the displaced sprung CoG (destabilising), suspension moments subtracted below
        mroll = mu * gravity * phi
        first = unit_int[i, UI_FIRST_AXLE]
        for k in range(first, first + unit_int[i, UI_N_AXLES]):
            lx = axle_real[k, A_X]
            load = axle_real[k, A_FZ]
            half = axle_real[k, A_HALF_TRACK]
            law = axle_int[k, AI_LAW]
            steer_index = axle_int[k, AI_STEER]
            if steer_index >= 0:
                delta = u[steer_index]
            else:
                delta = 0.0 * vx
            cd = cos(delta)
            sd = sin(delta)
            demand = u[n_steer + k]
            vya = vy + r * lx
            # axle force at the static load split: the geometric (roll-centre) load transfer
            vxw0 = cd * vx + sd * vya
            vyw0 = -sd * vx + cd * vya
            den0 = slip_denominator(vxw0, v_eps)
            slip0 = vyw0 / den0
            fxw0, fyw0 = axle_forces(
                law, tyre_params[k], slip0, demand - rolling * load * vxw0 / den0, load
            )
            fy_static_split = sd * fxw0 + cd * fyw0
            # lateral load transfer of axle k (positive: load to the right wheel)
            geometric = (
                axle_real[k, A_ROLL_CENTRE] * fy_static_split
                + axle_real[k, A_UNSPRUNG_ARM] * r * vx
            )
            limit = load * half
            spring = axle_real[k, A_ROLL_STIFFNESS] * phi + axle_real[k, A_ROLL_DAMPING] * p
            moment = fmin(fmax(spring, -limit - geometric), limit - geometric)
            mroll = mroll - moment
            transfer = (moment + geometric) / (2.0 * half)
            fz_left = fmax(0.5 * load - transfer, 0.0)
            fz_right = fmax(0.5 * load + transfer, 0.0)
            lifted_left = select(transfer >= 0.5 * load * (1.0 - 1e-9), 1.0, 0.0)
            lifted_right = select(-transfer >= 0.5 * load * (1.0 - 1e-9), 1.0, 0.0)
            fz_half = fmax(0.5 * load, 1.0)
            fxw_sum = 0.0 * vx
            fyw_sum = 0.0 * vx
            for side in range(2):
                if side == 0:
                    yw = half
                    fzw = fz_left
                else:
                    yw = -half
                    fzw = fz_right
                vxa = vx - r * yw
                vxw = cd * vxa + sd * vya
                vyw = -sd * vxa + cd * vya
                den = slip_denominator(vxw, v_eps)
                slip = vyw / den
                fxw, fyw = wheel_forces(
                    law,
                    tyre_params[k],
                    slip,
                    0.5 * demand - rolling * fzw * vxw / den,
                    fzw,
                    fz_half,
                    axle_real[k, A_DEGRESSION],
                )
                fxb = cd * fxw - sd * fyw
                fyb = sd * fxw + cd * fyw
                fx = fx + fxb
                fy = fy + fyb
                mz = mz + lx * fyb - yw * fxb
                fxw_sum = fxw_sum + fxw
                fyw_sum = fyw_sum + fyw
                wheel_out[k, 2 + side] = fyw
                wheel_out[k, 4 + side] = fxw
                wheel_out[k, 6 + side] = slip
            wheel_out[k, 0] = fz_left
            wheel_out[k, 1] = fz_right
            wheel_out[k, 8] = lifted_left
            wheel_out[k, 9] = lifted_right
            axle_out[k, 0] = slip0
            axle_out[k, 1] = fxw_sum
            axle_out[k, 2] = fyw_sum
            axle_out[k, 3] = fz_left + fz_right
            axle_out[k, 4] = delta

        # Kane projection with nu = (v_x, v_y, r, p): M += J^T M_i J ; Q += J^T (F - M_i b - c_i)
        gx = fx - mass * jac[3 * i, nw] + mass * r * vy - mu * r * p
        gy = fy - mass * jac[3 * i + 1, nw] - mass * r * vx
        gr = mz - inertia * jac[3 * i + 2, nw]
        gp = mroll + mu * jac[3 * i + 1, nw] + mu * r * vx
        forcing[col_p] = forcing[col_p] + gp
        for ia in range(n_active):
            if ia < n_yaw:
                a = ia
            else:
                a = nq + ia - n_yaw
            jxa = jac[3 * i, a]
            jya = jac[3 * i + 1, a]
            jra = jac[3 * i + 2, a]
            forcing[a] = forcing[a] + jxa * gx + jya * gy + jra * gr
            for ib in range(ia + 1):
                if ib < n_yaw:
                    b = ib
                else:
                    b = nq + ib - n_yaw
                value = mass * (jxa * jac[3 * i, b] + jya * jac[3 * i + 1, b])
                value = value + inertia * jra * jac[3 * i + 2, b]
                if b == col_p:
                    value = value - mu * jya
                if a == col_p:
                    value = value - mu * jac[3 * i + 1, b]
                if a == col_p and b == col_p:
                    value = value + roll_inertia
                mass_matrix[a, b] = mass_matrix[a, b] + value
    mirror_lower(mass_matrix, nw)

    dw = cholesky_solve_in_place(mass_matrix, forcing)

    for i in range(n):
        g = unit_int[i, UI_ROLL_GROUP]
        unit_accelerations(jac, dw, i, nw, nw, unit_out)
        roll_out[i, 0] = x[2 * nq + g]
        roll_out[i, 1] = x[2 * nq + n_groups + g]
        roll_out[i, 2] = dw[nq + g]
        roll_out[i, 3] = unit_out[i, 7] - unit_real[i, U_ROLL_ARM] * dw[nq + g]

    dx = chain_rates(x, dw, nq, zeros1(2 * nq + 2 * n_groups))
    for g in range(n_groups):
        dx[2 * nq + g] = x[2 * nq + n_groups + g]
        dx[2 * nq + n_groups + g] = dw[nq + g]
    return dx


@generic
def two_track_dynamics(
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
    """Kernel-signature form of :func:`two_track_core` (the wheel and roll buffers are local)."""
    n_axles = axle_real.shape[0]
    scratch = zeros2(n_axles + unit_real.shape[0], WHEEL_OUT_SIZE)
    wheel_out = scratch[:n_axles, :]
    roll_out = scratch[n_axles:, :ROLL_OUT_SIZE]
    return two_track_core(
        x,
        u,
        unit_real,
        unit_int,
        axle_real,
        axle_int,
        tyre_params,
        scalars,
        unit_out,
        axle_out,
        wheel_out,
        roll_out,
    )


@generic
def two_track_rhs(
    x: Any,
    u: Any,
    unit_real: Any,
    unit_int: Any,
    axle_real: Any,
    axle_int: Any,
    tyre_params: Any,
    scalars: Any,
) -> Any:
    """``dx/dt = f(x, u)`` of the two-track model (pure: allocates its own buffers)."""
    unit_out = zeros2(unit_real.shape[0], UNIT_OUT_SIZE)
    axle_out = zeros2(axle_real.shape[0], AXLE_OUT_SIZE)
    return two_track_dynamics(
        x, u, unit_real, unit_int, axle_real, axle_int, tyre_params, scalars, unit_out, axle_out
    )


@generic
def two_track_history(
    xs: Any,
    us: Any,
    unit_real: Any,
    unit_int: Any,
    axle_real: Any,
    axle_int: Any,
    tyre_params: Any,
    scalars: Any,
) -> Any:
    """``wheel_out`` and ``roll_out`` of every sample of a run, as rows of one matrix.

    Row ``t`` holds ``wheel_out`` (``n_axles * WHEEL_OUT_SIZE`` values, axle by axle), then
    ``roll_out`` (``n_units * ROLL_OUT_SIZE`` values, unit by unit) for state ``xs[t]`` and
    input ``us[t]``.
    """
    n_t = xs.shape[0]
    n = unit_real.shape[0]
    n_axles = axle_real.shape[0]
    out = zeros2(n_t, n_axles * WHEEL_OUT_SIZE + n * ROLL_OUT_SIZE)
    unit_out = zeros2(n, UNIT_OUT_SIZE)
    axle_out = zeros2(n_axles, AXLE_OUT_SIZE)
    # the wheel and roll buffers are views of one scratch matrix, as in two_track_dynamics: the
    # same argument types, so numba compiles two_track_core once for the kernel and this history
    # (separate C-contiguous buffers would be a second signature, a second ~20 s compilation)
    scratch = zeros2(n_axles + n, WHEEL_OUT_SIZE)
    wheel_out = scratch[:n_axles, :]
    roll_out = scratch[n_axles:, :ROLL_OUT_SIZE]
    for t in range(n_t):
        two_track_core(
            xs[t],
            us[t],
            unit_real,
            unit_int,
            axle_real,
            axle_int,
            tyre_params,
            scalars,
            unit_out,
            axle_out,
            wheel_out,
            roll_out,
        )
        for k in range(n_axles):
            for c in range(WHEEL_OUT_SIZE):
                out[t, k * WHEEL_OUT_SIZE + c] = wheel_out[k, c]
        for i in range(n):
            for c in range(ROLL_OUT_SIZE):
                out[t, n_axles * WHEEL_OUT_SIZE + i * ROLL_OUT_SIZE + c] = roll_out[i, c]
    return out
