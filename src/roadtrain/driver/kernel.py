"""Compiled hot path of the driver: ``driver_output`` / ``driver_update`` for the sim kernel.

Both functions follow the in-loop controller contract of :mod:`roadtrain.sim.kernel`:
``driver_update(t, x, params, state)`` runs once per output step and advances the driver's
memory (road localisation, delay line, steering integrator, jerk-limited acceleration, mode);
``driver_output(t, x, params, state, u)`` only reads ``state`` and writes the inputs (it is also
called at Runge-Kutta stages), so the driver acts as a zero-order hold over each step, like a
sampled human controller (the ACT-R driver updates every 50 ms, digest 1.1).

Lateral law (Salvucci & Gray 2004, digest 1.1), per update of length ``h``:
``phi_cmd += k_f (theta_f - theta_f') + k_n (theta_n - theta_n') + k_I clip(theta_n) h``
with delayed visual angles, then ``phi += (phi_cmd - phi)(1 - exp(-h / T_nm))`` and
``delta = phi / ratio``.

Longitudinal law: ``a_des = min(curve-speed control, time-headway following, tau-dot braking)``
(digest 1.2), then ``|da/dt| <= jerk``; the force is ``m a + resistances`` fed forward,
shared over the axles by static load.

Layouts of ``params`` (index constants ``P_*``; the road block holds ``6 + 2 n_lanes`` columns
of ``n`` samples: x, y, heading, curvature, grade [rad], lane-centre offsets (lanes right to
left), lane widths, and the index of the next sample with nonzero curvature, which lets the
curvature scans skip straight road exactly) and of ``state`` (``S_*``) are below; the road block's
own constants and its interpolation and localisation are in :mod:`roadtrain.driver.road_table`.
"""

from __future__ import annotations

import math

from roadtrain.driver.road_table import (
    C_GRADE,
    C_K,
    C_LANES,
    P_DS,
    P_N,
    P_NL,
    P_S0,
    _col,
    _global_index,
    _interp,
    _interp_at,
    _lane_centre,
    _lane_width,
    _localise,
    _locate,
    _next_curved,
    _point,
    _straight_between,
)
from roadtrain.driver.road_table import C_H as C_H
from roadtrain.driver.road_table import C_X as C_X
from roadtrain.driver.road_table import C_Y as C_Y
from roadtrain.driver.road_table import P_ROAD as P_ROAD
from roadtrain.jit import njit
from roadtrain.sim.controllers import add_allocated_force

__all__ = ["driver_output", "driver_update", "driver_hold", "HEADER", "STATE_SIZE", "MAX_LEADS"]

# --- params header ---------------------------------------------------------------------------
P_MASS, P_ROLL, P_DRAG, P_GRAV, P_NAX, P_FX0, P_STEER, P_NSTEER, P_GRADE_IN, P_NQ = range(5, 15)
P_EYE, P_FRONT, P_WEIGHTS, P_OT = range(15, 19)
(
    P_KF,
    P_KN,
    P_KI,
    P_NMAX,
    P_NEAR,
    P_FART,
    P_FARMIN,
    P_FARMODE,
    P_DELAY,
    P_LAG,
    P_RATIO,
    P_WMAX,
    P_WRATE,
    P_TLC,
    P_TABORT,
) = range(19, 34)
(
    P_VSET,
    P_ALAT,
    P_ADEC,
    P_AACC,
    P_DMAX,
    P_DEM,
    P_JMAX,
    P_JBRAKE,
    P_JEM,
    P_KV,
    P_TH,
    P_D0,
    P_KGAP,
    P_KREL,
    P_TAUDOT,
    P_TAUON,
    P_MARGIN,
) = range(34, 51)
# P_LEAD: number of lead objects; their rows (station of the rear [m], speed [m/s],
# acceleration [m/s^2], lane row or -1 for every lane) start at P_LEADS
P_LEAD, P_OT2, P_LENGTH = 51, 56, 57
P_NSW = 58
P_SW = 59  # MAX_SWITCHES pairs (time, mode)
P_LANE0 = P_SW + 2 * 8
MAX_LEADS = 16
LEAD_SIZE = 4
P_LEADS = P_LANE0 + 1
HEADER = P_LEADS + LEAD_SIZE * MAX_LEADS


# --- state ---------------------------------------------------------------------------------------
S_MODE, S_PENDING, S_NEXT, S_TLAST, S_INIT, S_IDX, S_ORIGIN, S_TARGET = range(8)
S_DELTA0, S_SSW, S_LSH, S_WCMD, S_WHEEL, S_THN, S_THF, S_ACC = range(8, 16)
S_TAU, S_GRADE, S_S, S_D, S_GAP, S_VT, S_HEAD, S_COUNT = range(16, 24)
S_THN_NOW, S_THF_NOW, S_FAR_S, S_LEAD_V, S_V, S_INFEASIBLE, S_LEAD_ID = range(24, 31)
S_HOLD = 31  # 1: stopped and braking, the brakes lock the combination (driver_hold)
S_BUF = 32
NBUF = 128
STATE_SIZE = S_BUF + 3 * NBUF

# mode numbers (DriverMode)
M_MAINTAIN, M_LC_LEFT, M_LC_RIGHT, M_ABORT_LEFT, M_ABORT_RIGHT, M_EMERGENCY = range(6)

_LOW_SPEED = 0.3  # [m/s] brake force fades out below this so a stopped truck stays put
#: [m/s, rad/s] below this on every rate, a braking combination is at rest and its brakes lock
#: it (static friction; :func:`driver_hold`)
V_HOLD = 0.01
_STEER_SPEED = 2.0  # [m/s] the integral term rests below this (ACT-R: no steering < 10 m/s)


@njit(error_model="numpy")
def _shape(tau):  # type: ignore[no-untyped-def]
    """Minimum-jerk transition 0 -> 1 over ``tau`` in [0, 1]."""
    if tau <= 0.0:
        return 0.0
    if tau >= 1.0:
        return 1.0
    return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))


@njit(inline="always", error_model="numpy")
def _lane_offset(params, state, s):  # type: ignore[no-untyped-def]
    """The driver's lane reference offset at station ``s`` (without off-tracking shift)."""
    target = int(state[S_TARGET])
    length = state[S_LSH]
    if length > 0.0:
        w = _shape((s - state[S_SSW]) / length)
    else:
        w = 1.0 if s >= state[S_SSW] else 0.0
    return _lane_centre(params, target, s) + state[S_DELTA0] * (1.0 - w)


@njit(inline="always", error_model="numpy")
def _reference(params, state, s):  # type: ignore[no-untyped-def]
    """Reference offset: the lane reference moved against the steady-state off-tracking
    ``kappa (c0 - v^2 c2)`` of the last axle (the driver centres the swept path)."""
    v = state[S_V]
    shift = params[P_OT] - v * v * params[P_OT2]
    out = _lane_offset(params, state, s)
    # off-tracking builds up over the combination's length: curvature averaged behind s (on
    # straight road the average is exactly 0 and is not formed)
    window = params[P_LENGTH]
    if shift != 0.0 and not _straight_between(params, s - window, s):
        n_avg = max(int(window / params[P_DS]), 1)
        acc = 0.0
        for j in range(n_avg + 1):
            acc += _interp(params, C_K, s - window * j / n_avg)
        out = out - shift * acc / (n_avg + 1)
    params, state = params, state  # one exit, arrays alive to it: no reference counting
    return out


@njit(error_model="numpy")
def _bearing(ex, ey, c, sn, px, py):  # type: ignore[no-untyped-def]
    dx = px - ex
    dy = py - ey
    return math.atan2(-sn * dx + c * dy, c * dx + sn * dy)


@njit(inline="always", error_model="numpy")
def _far_angle(params, state, s_eye, ex, ey, c, sn, v):  # type: ignore[no-untyped-def]
    """Visual angle of the far point (preview point, or tangent point if asked and in view)."""
    near = params[P_NEAR]
    dist = max(params[P_FARMIN], v * params[P_FART], near + 1.0)
    s_far = s_eye + dist
    px, py = _point(params, s_far, _reference(params, state, s_far))
    theta = _bearing(ex, ey, c, sn, px, py)
    s_out = s_far
    if params[P_FARMODE] > 0.5:
        kappa = _interp(params, C_K, s_far)
        if abs(kappa) > 1e-4:
            side = 1.0 if kappa > 0.0 else -1.0
            target = int(state[S_TARGET])
            ds = params[P_DS]
            prev = math.inf
            s = s_eye + near
            limit = s_eye + 3.0 * dist
            while s < limit:
                d_edge = _reference(params, state, s) + side * 0.5 * _lane_width(params, target, s)
                qx, qy = _point(params, s, d_edge)
                b = side * _bearing(ex, ey, c, sn, qx, qy)
                if b > prev:
                    # the inner-edge bearing turned: the previous sample is the tangent point
                    theta = side * prev
                    s_out = s - ds
                    break
                prev = b
                s += ds
    params, state = params, state  # one exit (see _reference)
    return theta, s_out


@njit(error_model="numpy")
def _lead(params, t, j):  # type: ignore[no-untyped-def]
    """Station of lead object ``j``'s rear [m], its speed [m/s] and acceleration at ``t``."""
    row = P_LEADS + LEAD_SIZE * j
    s0 = params[row]
    v0 = params[row + 1]
    a = params[row + 2]
    if a < 0.0 and v0 + a * t <= 0.0:
        t_stop = -v0 / a
        return s0 + v0 * t_stop + 0.5 * a * t_stop * t_stop, 0.0, 0.0
    return s0 + v0 * t + 0.5 * a * t * t, v0 + a * t, a


@njit(inline="always", error_model="numpy")
def _switch(params, state, mode, s_near, v):  # type: ignore[no-untyped-def]
    """Apply mode ``mode``: move the lane targets and restart the reference shaping."""
    n_lanes = int(params[P_NL])
    target = int(state[S_TARGET])
    new = target
    time_shape = params[P_TLC]
    if mode == M_LC_LEFT or mode == M_LC_RIGHT:
        step = 1 if mode == M_LC_LEFT else -1
        if target + step < 0 or target + step >= n_lanes:
            # no lane there: the request is infeasible; reported, and the lane is kept
            state[S_INFEASIBLE] = 1.0
        else:
            new = target + step
            state[S_ORIGIN] = target
    elif mode == M_ABORT_LEFT or mode == M_ABORT_RIGHT:
        new = int(state[S_ORIGIN])
        time_shape = params[P_TABORT]
    state[S_MODE] = mode
    if new != target:
        old = _lane_offset(params, state, s_near)
        state[S_TARGET] = new
        state[S_DELTA0] = old - _lane_centre(params, new, s_near)
        state[S_SSW] = s_near
        state[S_LSH] = max(v, 1.0) * time_shape
    params, state = params, state  # arrays alive to the end (see _reference)


@njit(error_model="numpy")
def _delayed(state, t, delay):  # type: ignore[no-untyped-def]
    """Visual angles ``delay`` seconds ago from the ring buffer (linear interpolation)."""
    count = int(state[S_COUNT])
    head = int(state[S_HEAD])
    t_want = t - delay
    newer = head
    for back in range(count):
        k = (head - back) % NBUF
        tk = state[S_BUF + k]
        if tk <= t_want + 1e-12:
            if back == 0:
                return state[S_BUF + NBUF + k], state[S_BUF + 2 * NBUF + k]
            tn = state[S_BUF + newer]
            w = (t_want - tk) / (tn - tk) if tn > tk else 0.0
            thn = (1 - w) * state[S_BUF + NBUF + k] + w * state[S_BUF + NBUF + newer]
            thf = (1 - w) * state[S_BUF + 2 * NBUF + k] + w * state[S_BUF + 2 * NBUF + newer]
            return thn, thf
        newer = k
    k = (head - count + 1) % NBUF
    return state[S_BUF + NBUF + k], state[S_BUF + 2 * NBUF + k]


@njit(error_model="numpy")
def _push(state, t, thn, thf):  # type: ignore[no-untyped-def]
    head = (int(state[S_HEAD]) + 1) % NBUF
    state[S_HEAD] = head
    state[S_COUNT] = min(state[S_COUNT] + 1, NBUF)
    state[S_BUF + head] = t
    state[S_BUF + NBUF + head] = thn
    state[S_BUF + 2 * NBUF + head] = thf


@njit(inline="always", error_model="numpy")
def _nearest_lane(params, s, d):  # type: ignore[no-untyped-def]
    best = math.inf
    lane = 0
    i, w = _locate(params, s)
    for k in range(int(params[P_NL])):
        e = abs(d - _interp_at(params, C_LANES + k, i, w))
        if e < best:
            best = e
            lane = k
    return lane


@njit(inline="always", error_model="numpy")
def _acceleration_demand(params, state, t, s_front, v, lane_now):  # type: ignore[no-untyped-def]
    """Desired acceleration [m/s^2] and the jerk limit that applies [m/s^3]."""
    if int(state[S_MODE]) == M_EMERGENCY:
        a_des, jerk = -params[P_DEM], params[P_JEM]
    else:
        a_des, jerk = _following_demand(params, state, t, s_front, v, lane_now)
    params, state = params, state  # one exit (see _reference)
    return a_des, jerk


@njit(inline="always", error_model="numpy")
def _following_demand(params, state, t, s_front, v, lane_now):  # type: ignore[no-untyped-def]
    """:func:`_acceleration_demand` outside the emergency brake: curve speed, following and
    tau-dot braking."""
    # curve speed with anticipatory, comfortable deceleration (sqrt profile ahead of curves)
    alat = params[P_ALAT]
    adec = params[P_ADEC]
    v_target = params[P_VSET]
    preview = v * v / (2.0 * adec) + 50.0
    n = int(params[P_N])
    ds = params[P_DS]
    i0 = int(state[S_IDX])
    lag = v / params[P_KV]  # distance the P-controller trails its target by
    steps = int(preview / ds) + 1
    # the samples i0 .. i0 + steps - 1 with nonzero curvature (straight ones are skipped)
    i = _next_curved(params, i0) if i0 >= 0 else i0
    while i < i0 + steps:
        if i >= n:
            break
        kappa = abs(_col(params, C_K, i))
        here = i
        i = _next_curved(params, i + 1) if i + 1 >= 0 else i + 1
        if kappa > 1e-6:
            dist = params[P_S0] + here * ds - s_front - lag
            vc2 = alat / kappa + 2.0 * adec * max(dist, 0.0)
            if vc2 < v_target * v_target:
                v_target = math.sqrt(vc2)
    state[S_VT] = v_target
    a_des = params[P_KV] * (v_target - v)
    a_des = min(a_des, params[P_AACC])
    a_des = max(a_des, -2.0 * adec)
    jerk = params[P_JMAX]
    # lead objects: the nearest one ahead in the lane the driver is in or steers to is
    # followed (time headway) and braked for (tau-dot); after a lane change is crossed the
    # origin lane's leader drops out
    state[S_GAP] = math.inf
    state[S_LEAD_ID] = -1.0
    best = math.inf
    chosen = -1
    target_now = int(state[S_TARGET])
    for j in range(int(params[P_LEAD])):
        lead_lane = int(params[P_LEADS + LEAD_SIZE * j + 3])
        if lead_lane >= 0 and lead_lane != lane_now and lead_lane != target_now:
            continue
        s_j, _, _ = _lead(params, t, j)
        gap_j = s_j - s_front
        if gap_j > -1.0 and gap_j < best:
            best = gap_j
            chosen = j
    if chosen >= 0:
        s_lead, v_lead, a_lead = _lead(params, t, chosen)
        gap = s_lead - s_front
        state[S_LEAD_V] = v_lead
        state[S_LEAD_ID] = chosen
        state[S_GAP] = gap
        if v_lead >= 1.0:
            d_des = max(params[P_D0], params[P_TH] * v)
            a_f = params[P_KGAP] * (gap - d_des) + params[P_KREL] * (v_lead - v)
            a_des = min(a_des, a_f)
        closing = v - v_lead
        d_eff = gap - params[P_MARGIN]
        if closing > 0.05 and d_eff > 0.05:
            # Lee (1976): tau-dot = -1 + D d / v_c^2 held at the reference
            d_req = (1.0 + params[P_TAUDOT]) * closing * closing / d_eff
            if state[S_TAU] < 0.5 and d_req >= params[P_TAUON]:
                state[S_TAU] = 1.0
            if state[S_TAU] > 0.5:
                a_des = min(a_des, min(a_lead, 0.0) - d_req)
                jerk = params[P_JBRAKE]
        elif state[S_TAU] > 0.5 and v_lead < 0.5 and d_eff <= 0.05:
            a_des = -params[P_DMAX]  # hold at the stop
            jerk = params[P_JBRAKE]
        elif closing <= 0.0 and v_lead >= 0.5:
            state[S_TAU] = 0.0
    a_des = max(a_des, -params[P_DMAX])
    params, state = params, state  # one exit (see _reference)
    return a_des, jerk


# driver_update's callees that LLVM leaves out of line (_global_index, _localise, _switch,
# _far_angle, _nearest_lane, _acceleration_demand) are inlined by numba (inline="always"): an
# out-of-line call keeps its status check, an exception exit that does not release the
# arguments, so numba's reference-count pruning keeps an atomic increment and decrement of x,
# params and state on every step (~5 % of the candidate kernel). Inlined, there are none.
@njit(error_model="numpy")
def driver_update(t, x, params, state):  # type: ignore[no-untyped-def]
    """Advance the driver by one output step (see the module docstring)."""
    nq = int(params[P_NQ])
    psi = x[2]
    c = math.cos(psi)
    sn = math.sin(psi)
    ex = x[0] + params[P_EYE] * c
    ey = x[1] + params[P_EYE] * sn
    v = x[nq]
    state[S_V] = v
    first = state[S_INIT] < 0.5
    if first:
        state[S_IDX] = _global_index(params, ex, ey)
        state[S_TLAST] = t
    h = t - state[S_TLAST]
    s_eye, d_eye, idx = _localise(params, ex, ey, int(state[S_IDX]))
    state[S_IDX] = idx
    state[S_S] = s_eye
    state[S_D] = d_eye
    s_near = s_eye + params[P_NEAR]
    # timed and requested mode switches
    while int(state[S_NEXT]) < int(params[P_NSW]):
        k = int(state[S_NEXT])
        if t + 1e-9 < params[P_SW + 2 * k]:
            break
        _switch(params, state, int(params[P_SW + 2 * k + 1]), s_near, v)
        state[S_NEXT] = k + 1
    if state[S_PENDING] > 0.5:
        state[S_PENDING] = 0.0
        _switch(params, state, int(state[S_MODE]), s_near, v)
    # visual angles now, then as perceived after the reaction time
    pnx, pny = _point(params, s_near, _reference(params, state, s_near))
    theta_n = _bearing(ex, ey, c, sn, pnx, pny)
    theta_f, s_far = _far_angle(params, state, s_eye, ex, ey, c, sn, v)
    state[S_THN_NOW] = theta_n
    state[S_THF_NOW] = theta_f
    state[S_FAR_S] = s_far
    _push(state, t, theta_n, theta_f)
    thn, thf = _delayed(state, t, params[P_DELAY])
    if first:
        state[S_THN] = thn
        state[S_THF] = thf
        state[S_INIT] = 1.0
    # two-point steering law (Salvucci & Gray 2004)
    nmax = params[P_NMAX]
    integral = min(max(thn, -nmax), nmax) * h if v > _STEER_SPEED else 0.0
    dphi = params[P_KF] * (thf - state[S_THF]) + params[P_KN] * (thn - state[S_THN])
    dphi += params[P_KI] * integral
    rate = params[P_WRATE] * h
    dphi = min(max(dphi, -rate), rate) if h > 0.0 else 0.0
    wmax = params[P_WMAX]
    state[S_WCMD] = min(max(state[S_WCMD] + dphi, -wmax), wmax)
    state[S_THN] = thn
    state[S_THF] = thf
    state[S_WHEEL] += (state[S_WCMD] - state[S_WHEEL]) * (1.0 - math.exp(-h / params[P_LAG]))
    # longitudinal
    s_front = s_eye - params[P_EYE] + params[P_FRONT]
    lane_now = _nearest_lane(params, s_eye, d_eye)
    a_des, jerk = _acceleration_demand(params, state, t, s_front, v, lane_now)
    step = jerk * h
    state[S_ACC] += min(max(a_des - state[S_ACC], -step), step)
    state[S_GRADE] = _interp(params, C_GRADE, s_eye - params[P_EYE])
    state[S_TLAST] = t
    # standstill lock: braking (the demand beyond the grade force is negative, see
    # driver_output) with every rate below V_HOLD
    braking = params[P_MASS] * state[S_ACC] + params[P_ROLL] + params[P_DRAG] * v * abs(v) < 0.0
    still = braking
    for j in range(nq, x.shape[0]):
        if abs(x[j]) >= V_HOLD:
            still = False
    state[S_HOLD] = 1.0 if still else 0.0
    x, params, state = x, params, state  # arrays alive to the end (see _reference)


@njit(error_model="numpy")
def driver_hold(t, x, params, state):  # type: ignore[no-untyped-def]
    """Whether the brakes hold the combination at rest this step (the kernel's standstill lock,
    :func:`roadtrain.sim.kernel.kernel_for`): set by :func:`driver_update` when the driver
    brakes and every rate of ``x`` is below :data:`V_HOLD`. A stopped truck with its brakes
    applied is held by static friction (the one-track model has none: its braked wheels only
    fade the brake force out, ``_LOW_SPEED``), and a held step costs no integration, where
    the explicit scheme would sub-step ~19 times (tyre lag at ``v_eps``)."""
    return state[S_HOLD] > 0.5


@njit(error_model="numpy")
def driver_output(t, x, params, state, u):  # type: ignore[no-untyped-def]
    """Write steering, axle forces and road grade into ``u`` (reads ``state`` only)."""
    nq = int(params[P_NQ])
    v = x[nq]
    for k in range(int(params[P_NSTEER])):
        u[k] = 0.0
    u[int(params[P_STEER])] = state[S_WHEEL] / params[P_RATIO]
    mass = params[P_MASS]
    grade = state[S_GRADE]
    force = mass * state[S_ACC] + params[P_ROLL] + params[P_DRAG] * v * abs(v)
    force += mass * params[P_GRAV] * math.sin(grade)
    n_axles = int(params[P_NAX])
    first = int(params[P_FX0])
    hold = mass * params[P_GRAV] * math.sin(grade)
    rest = force - hold
    if rest < 0.0:
        # braking: the brakes fade their deceleration out below _LOW_SPEED and oppose motion
        # either way, so at standstill they hold the grade force (static brake friction) and a
        # stopped combination stays put on a grade instead of rolling back
        force = hold + min(max(v / _LOW_SPEED, -1.0), 1.0) * rest
    for k in range(n_axles):
        u[first + k] = 0.0
    # the one allocation of a force demand to the axles (roadtrain.sim.controllers)
    add_allocated_force(u, first, n_axles, force, params, int(params[P_WEIGHTS]))
    u[int(params[P_GRADE_IN])] = grade


@njit(error_model="numpy")
def lead_position(params, t, j=0):  # type: ignore[no-untyped-def]
    """Station of lead object ``j``'s rear [m] and its speed [m/s] at ``t`` (for results)."""
    s, v, _ = _lead(params, t, j)
    return s, v
