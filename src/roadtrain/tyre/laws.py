"""Tyre force laws as generic functions (run on NumPy, numba and CasADi).

Every function here is decorated with :func:`roadtrain.backends.generic` and uses only the
backend primitives, so the *same* lines serve vectorised NumPy evaluation, the numba kernels
(:func:`roadtrain.backends.to_numba`) and CasADi expression graphs
(:func:`roadtrain.backends.to_casadi`). Nothing here divides by a quantity that may be zero
without a ``fmax`` guard, and nothing evaluates a square root of a negative number, because with
NumPy both branches of a ``select`` are evaluated and a warning would be raised.

Conventions (ISO 8855, thesis section 4.2):

* lateral slip ``S_Y = v_y / |v_x| = tan(alpha)`` (thesis eq. 4.3); the lateral force opposes it,
  ``F_Y = -C_alpha * S_Y`` in the linear range, so a positive slip gives a *negative* force
  (thesis eq. 4.4 defines ``C_Y = -dF_Y/dS_Y``; eq. 4.5 is printed without the minus sign);
* longitudinal slip ``S_X`` (thesis section 4.2.1) with ``F_X = C_X * S_X`` in the linear range
  (thesis eqs. 4.1, 4.2);
* every force refers to the vertical load ``fz`` that is passed (per tyre, or a whole axle in
  the one-track model) and scales with it; ``fz <= 0`` (a lifted wheel) gives no force.

Load dependencies used throughout (documented choices):

* cornering stiffness is affine in load, ``C_alpha = c1 * max(Fz, 0) + c0``
  (:func:`cornering_stiffness_at`); ``c1`` is the cornering coefficient [1/rad] (OpenPBS uses
  ``c1 = 5.5`` per axle, ``c0 = 0``), ``c0`` a load-independent part [N/rad] used only by a
  fixed-stiffness linear tyre;
* the friction coefficient is ``mu = mu0 + mu1 * (Fz - Fz0) / Fz0`` clipped at zero
  (:func:`load_dependent_friction`), the ``dfz`` term of Pacejka's Magic Formula.

The kernel entry point is :func:`axle_forces`, which takes a law code (:data:`LAW_LINEAR`,
:data:`LAW_BRUSH`, :data:`LAW_MAGIC_FORMULA`) and a packed parameter row of length
:data:`TYRE_PARAM_SIZE` laid out by the ``P_*`` index constants.
"""

from __future__ import annotations

from typing import Any

from roadtrain.backends import atan, fabs, fmax, fmin, generic, select, sin, sqrt

__all__ = [
    "TYRE_PARAM_SIZE",
    "LAW_LINEAR",
    "LAW_BRUSH",
    "LAW_MAGIC_FORMULA",
    "COMBINED_NONE",
    "COMBINED_FRICTION_ELLIPSE",
    "COMBINED_SCALED_ELLIPSE",
    "P_CORNERING_COEFFICIENT",
    "P_CORNERING_STIFFNESS_CONSTANT",
    "P_FRICTION_LATERAL",
    "P_FRICTION_LONGITUDINAL",
    "P_SHAPE_FACTOR",
    "P_CURVATURE_FACTOR",
    "P_FRICTION_LOAD_SENSITIVITY",
    "P_NOMINAL_LOAD",
    "P_COMBINED_SLIP",
    "cornering_stiffness_at",
    "load_dependent_friction",
    "linear_lateral",
    "linear_longitudinal",
    "brush_force",
    "brush_lateral",
    "brush_longitudinal",
    "magic_formula",
    "magic_formula_lateral",
    "magic_formula_longitudinal",
    "friction_ellipse",
    "friction_ellipse_scaled",
    "pure_lateral_force",
    "axle_forces",
]

# --- law codes (the ``law`` argument of :func:`axle_forces`) -----------------------------------
LAW_LINEAR = 0
LAW_BRUSH = 1
LAW_MAGIC_FORMULA = 2

# --- combined-slip codes (stored as a float in ``params[P_COMBINED_SLIP]``) ---------------------
COMBINED_NONE = 0
COMBINED_FRICTION_ELLIPSE = 1
COMBINED_SCALED_ELLIPSE = 2

# --- layout of the packed parameter row ---------------------------------------------------------
P_CORNERING_COEFFICIENT = 0  # c1 [1/rad]: C_alpha = c1 * Fz + c0
P_CORNERING_STIFFNESS_CONSTANT = 1  # c0 [N/rad]
P_FRICTION_LATERAL = 2  # mu0_y [-] at the nominal load
P_FRICTION_LONGITUDINAL = 3  # mu0_x [-] at the nominal load
P_SHAPE_FACTOR = 4  # Magic Formula C [-] (lateral)
P_CURVATURE_FACTOR = 5  # Magic Formula E [-] (lateral)
P_FRICTION_LOAD_SENSITIVITY = 6  # mu1 [-]: mu = mu0 + mu1 * (Fz - Fz0) / Fz0
P_NOMINAL_LOAD = 7  # Fz0 [N] (> 0)
P_COMBINED_SLIP = 8  # combined-slip code (COMBINED_*)
TYRE_PARAM_SIZE = 10  # one spare slot (index 9) keeps room for a later parameter

# Smallest divisor used where a load-derived quantity may be zero [N]. Quantities divided by it
# are themselves zero in that case, so the guard only prevents 0/0.
_GUARD = 1.0e-12


# --- load dependencies --------------------------------------------------------------------------
@generic
def cornering_stiffness_at(coefficient: Any, constant: Any, fz: Any) -> Any:
    """Load-dependent cornering stiffness ``C_alpha = c1 * max(Fz, 0) + c0``.

    Parameters
    ----------
    coefficient
        Cornering coefficient ``c1`` [1/rad] (cornering stiffness per unit vertical load).
    constant
        Load-independent cornering stiffness ``c0`` [N/rad].
    fz
        Vertical load [N].

    Returns
    -------
    Cornering stiffness [N/rad] (thesis eq. 4.4).
    """
    return coefficient * fmax(fz, 0.0) + constant


@generic
def load_dependent_friction(mu0: Any, mu1: Any, fz: Any, fz0: Any) -> Any:
    """Friction coefficient ``mu = max(mu0 + mu1 * (Fz - Fz0) / Fz0, 0)``.

    The ``dfz`` load dependency of the Magic Formula peak factor (Pacejka, *Tyre and Vehicle
    Dynamics*, 3rd ed., sec. 4.3.2), written additively; ``mu1 < 0`` makes the friction fall
    with load, as it does for real tyres.

    Parameters
    ----------
    mu0
        Friction coefficient at the nominal load [-].
    mu1
        Load sensitivity [-] (change of ``mu`` per unit relative load change).
    fz
        Vertical load [N].
    fz0
        Nominal vertical load ``Fz0`` [N] (> 0).

    Returns
    -------
    Friction coefficient [-], never negative.
    """
    return fmax(mu0 + mu1 * (fz - fz0) / fmax(fz0, _GUARD), 0.0)


# --- linear ---------------------------------------------------------------------------------------
@generic
def linear_lateral(slip_y: Any, stiffness: Any) -> Any:
    """Linear lateral tyre force ``F_Y = -C_alpha * S_Y`` (thesis eqs. 4.4, 4.5, ISO 8855 sign).

    Parameters
    ----------
    slip_y
        Lateral slip ``S_Y = tan(alpha)`` [-] (thesis eq. 4.3).
    stiffness
        Cornering stiffness ``C_alpha`` [N/rad].

    Returns
    -------
    Lateral force [N]; negative for positive slip.
    """
    return -stiffness * slip_y


@generic
def linear_longitudinal(slip_x: Any, stiffness: Any) -> Any:
    """Linear longitudinal tyre force ``F_X = C_X * S_X`` (thesis eq. 4.2).

    Parameters
    ----------
    slip_x
        Longitudinal slip ``S_X`` [-].
    stiffness
        Longitudinal slip stiffness ``C_X`` [N] (thesis eq. 4.1).

    Returns
    -------
    Longitudinal force [N].
    """
    return stiffness * slip_x


# --- brush ----------------------------------------------------------------------------------------
@generic
def brush_force(slip: Any, stiffness: Any, mu: Any, fz: Any) -> Any:
    """Brush-model force with a parabolic pressure distribution, positive along the slip.

    With the friction limit ``F_max = mu * Fz`` and ``z = C * s / (3 F_max)`` (so ``|z| = 1`` at
    the full-sliding slip ``s_sl = 3 mu Fz / C``)::

        F = 3 F_max (z - z |z| + z^3 / 3)          for |z| < 1
          = C s - C^2 |s| s / (3 mu Fz) + C^3 s^3 / (27 mu^2 Fz^2)
        F = F_max sign(s)                           for |z| >= 1

    (Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed., sec. 3.2, pure slip with ``theta = C / (3 mu
    Fz)``). Clipping ``z`` to ``[-1, 1]`` gives both pieces in one continuous, differentiable
    expression. ``Fz <= 0`` or ``mu <= 0`` gives zero force without dividing by zero.

    Parameters
    ----------
    slip
        Theoretical slip [-] (``tan(alpha)`` laterally, ``S_X`` longitudinally).
    stiffness
        Slip stiffness at zero slip [N/rad or N].
    mu
        Friction coefficient [-].
    fz
        Vertical load [N].

    Returns
    -------
    Force [N], same sign as ``slip``, magnitude at most ``mu * Fz``.
    """
    limit = fmax(mu * fz, 0.0)
    z = stiffness * slip / (3.0 * fmax(limit, _GUARD))
    zc = fmin(fmax(z, -1.0), 1.0)
    return 3.0 * limit * (zc - zc * fabs(zc) + zc * zc * zc / 3.0)


@generic
def brush_lateral(slip_y: Any, stiffness: Any, mu: Any, fz: Any) -> Any:
    """Lateral brush-model tyre force (parabolic pressure, isotropic friction).

    ``F_Y = -C tan a + C^2 |tan a| tan a / (3 mu Fz) - C^3 tan^3 a / (27 mu^2 Fz^2)`` for
    ``|tan a| < tan a_sl = 3 mu Fz / C`` and ``F_Y = -mu Fz sign(a)`` beyond (Pacejka, *Tyre and
    Vehicle Dynamics*, 3rd ed., sec. 3.2; ISO 8855 sign, thesis eqs. 4.3, 4.4).

    Parameters
    ----------
    slip_y
        Lateral slip ``S_Y = tan(alpha)`` [-].
    stiffness
        Cornering stiffness ``C_alpha`` [N/rad].
    mu
        Friction coefficient [-].
    fz
        Vertical load [N]; ``fz <= 0`` gives zero force.

    Returns
    -------
    Lateral force [N]; negative for positive slip, ``|F_Y| <= mu Fz``.
    """
    return -brush_force(slip_y, stiffness, mu, fz)


@generic
def brush_longitudinal(slip_x: Any, stiffness: Any, mu: Any, fz: Any) -> Any:
    """Longitudinal brush-model tyre force (Pacejka 3rd ed., sec. 3.2; thesis eq. 4.1).

    The same parabolic-pressure expression as :func:`brush_lateral` in the theoretical
    longitudinal slip ``S_X``, with the sign of the slip (``F_X = C_X S_X`` for small slip).

    Parameters
    ----------
    slip_x
        Longitudinal (theoretical) slip ``S_X`` [-].
    stiffness
        Longitudinal slip stiffness ``C_X`` [N].
    mu
        Friction coefficient [-].
    fz
        Vertical load [N]; ``fz <= 0`` gives zero force.

    Returns
    -------
    Longitudinal force [N], ``|F_X| <= mu Fz``.
    """
    return brush_force(slip_x, stiffness, mu, fz)


# --- Magic Formula --------------------------------------------------------------------------------
@generic
def magic_formula(x: Any, stiffness: Any, shape: Any, curvature: Any, peak: Any) -> Any:
    """Magic Formula ``y = D sin(C atan(B x - E (B x - atan(B x))))`` with ``B = K / (C D)``.

    The stiffness factor ``B`` is chosen so that the slope at zero, ``B C D``, equals the stated
    slip stiffness ``K`` (Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed., sec. 4.3.1).

    Parameters
    ----------
    x
        Slip variable [-] (slip angle in rad, or longitudinal slip).
    stiffness
        Slope at zero ``K = B C D`` [N/rad or N].
    shape
        Shape factor ``C`` [-] (> 0).
    curvature
        Curvature factor ``E`` [-] (<= 1).
    peak
        Peak value ``D`` [N]; negative values are treated as zero.

    Returns
    -------
    Force [N], same sign as ``x``.
    """
    d = fmax(peak, 0.0)
    b = stiffness / (shape * fmax(d, _GUARD))
    bx = b * x
    return d * sin(shape * atan(bx - curvature * (bx - atan(bx))))


@generic
def magic_formula_lateral(
    slip_y: Any,
    fz: Any,
    cornering_stiffness: Any,
    shape_factor: Any,
    friction_coefficient: Any,
    curvature_factor: Any,
) -> Any:
    """Pure-slip lateral Magic Formula force, ``F_Y = -D sin(C atan(B a - E (B a - atan(B a))))``.

    The slip variable is the slip angle ``a = atan(S_Y)`` (thesis eq. 4.3), ``D = mu Fz`` and
    ``B = C_alpha / (C D)``, so ``dF_Y/dS_Y = -C_alpha`` at zero slip (thesis eq. 4.4; Pacejka,
    *Tyre and Vehicle Dynamics*, 3rd ed., sec. 4.3.2). For ``C >= 1`` the peak ``|F_Y|`` is
    ``mu Fz`` provided the argument reaches ``pi / 2`` before ``a = pi / 2``.

    Parameters
    ----------
    slip_y
        Lateral slip ``S_Y = tan(alpha)`` [-].
    fz
        Vertical load [N]; ``fz <= 0`` gives zero force.
    cornering_stiffness
        Cornering stiffness ``C_alpha`` [N/rad] at this load.
    shape_factor
        Shape factor ``C`` [-].
    friction_coefficient
        Peak friction coefficient ``mu`` [-] at this load (``D = mu Fz``).
    curvature_factor
        Curvature factor ``E`` [-].

    Returns
    -------
    Lateral force [N]; negative for positive slip.
    """
    peak = friction_coefficient * fmax(fz, 0.0)
    return -magic_formula(atan(slip_y), cornering_stiffness, shape_factor, curvature_factor, peak)


@generic
def magic_formula_longitudinal(
    slip_x: Any,
    fz: Any,
    longitudinal_stiffness: Any,
    shape_factor: Any,
    friction_coefficient: Any,
    curvature_factor: Any,
) -> Any:
    """Pure-slip longitudinal Magic Formula, ``F_X = D sin(C atan(B S - E (B S - atan(B S))))``.

    ``D = mu Fz`` and ``B = C_X / (C D)`` so that ``dF_X/dS_X = C_X`` at zero slip (thesis eq.
    4.1; Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed., sec. 4.3.2).

    Parameters
    ----------
    slip_x
        Longitudinal slip ``S_X`` [-].
    fz
        Vertical load [N]; ``fz <= 0`` gives zero force.
    longitudinal_stiffness
        Longitudinal slip stiffness ``C_X`` [N] at this load.
    shape_factor
        Shape factor ``C`` [-].
    friction_coefficient
        Peak friction coefficient ``mu`` [-] at this load.
    curvature_factor
        Curvature factor ``E`` [-].

    Returns
    -------
    Longitudinal force [N], same sign as the slip.
    """
    peak = friction_coefficient * fmax(fz, 0.0)
    return magic_formula(slip_x, longitudinal_stiffness, shape_factor, curvature_factor, peak)


# --- combined slip ------------------------------------------------------------------------------
@generic
def friction_ellipse(fx: Any, fy: Any, mu_x: Any, mu_y: Any, fz: Any) -> tuple[Any, Any]:
    """Limit a force pair to the friction ellipse, longitudinal demand first (thesis eq. 4.6).

    ``F_X`` is clipped to ``+-mu_x Fz``; then ``F_Y`` is clipped to what is left,
    ``+-mu_y Fz sqrt(1 - (F_X / (mu_x Fz))^2)``, so that
    ``(F_X / (mu_x Fz))^2 + (F_Y / (mu_y Fz))^2 <= 1``. With ``mu_x = mu_y = mu`` this is the
    friction circle of thesis eq. 4.6. Force pairs inside the ellipse are returned unchanged.

    Parameters
    ----------
    fx
        Longitudinal force demand [N].
    fy
        Lateral force from the pure-slip law [N].
    mu_x
        Longitudinal friction coefficient [-].
    mu_y
        Lateral friction coefficient [-].
    fz
        Vertical load [N]; ``fz <= 0`` gives ``(0, 0)``.

    Returns
    -------
    (fx, fy)
        The limited forces [N].
    """
    fx_max = fmax(mu_x * fz, 0.0)
    fy_max = fmax(mu_y * fz, 0.0)
    fx_out = fmin(fmax(fx, -fx_max), fx_max)
    ratio = fx_out / fmax(fx_max, _GUARD)
    fy_lim = fy_max * sqrt(fmax(1.0 - ratio * ratio, 0.0))
    fy_out = fmin(fmax(fy, -fy_lim), fy_lim)
    return fx_out, fy_out


@generic
def friction_ellipse_scaled(fx: Any, fy: Any, mu_x: Any, mu_y: Any, fz: Any) -> tuple[Any, Any]:
    """Scale a force pair proportionally onto the friction ellipse when outside (thesis eq. 4.6).

    With ``n^2 = (F_X / (mu_x Fz))^2 + (F_Y / (mu_y Fz))^2`` both forces are multiplied by
    ``1 / sqrt(max(n^2, 1))``: unchanged inside the ellipse, on its boundary (same direction)
    outside. Working with ``n^2`` keeps the CasADi derivative finite at zero force.

    Parameters
    ----------
    fx
        Longitudinal force demand [N].
    fy
        Lateral force from the pure-slip law [N].
    mu_x
        Longitudinal friction coefficient [-].
    mu_y
        Lateral friction coefficient [-].
    fz
        Vertical load [N]; ``fz <= 0`` gives ``(0, 0)``.

    Returns
    -------
    (fx, fy)
        The limited forces [N].
    """
    fx_max = fmax(mu_x * fz, 0.0)
    fy_max = fmax(mu_y * fz, 0.0)
    gx = fx / fmax(fx_max, _GUARD)
    gy = fy / fmax(fy_max, _GUARD)
    loaded = select(fz > 0.0, 1.0, 0.0)
    scale = loaded / sqrt(fmax(gx * gx + gy * gy, 1.0))
    return fx * scale, fy * scale


# --- kernel dispatch ----------------------------------------------------------------------------
@generic
def pure_lateral_force(law: int, params: Any, slip_y: Any, fz: Any) -> Any:
    """Pure-slip lateral force of one tyre (or one-track axle) from its packed parameter row.

    Parameters
    ----------
    law
        Law code: :data:`LAW_LINEAR`, :data:`LAW_BRUSH` or :data:`LAW_MAGIC_FORMULA`.
    params
        Packed parameters, length :data:`TYRE_PARAM_SIZE` (layout: the ``P_*`` constants).
    slip_y
        Lateral slip ``S_Y = tan(alpha)`` [-] (thesis eq. 4.3).
    fz
        Vertical load [N]; ``fz <= 0`` gives zero force for every law.

    Returns
    -------
    Lateral force [N] (ISO 8855: negative for positive slip).
    """
    stiffness = cornering_stiffness_at(
        params[P_CORNERING_COEFFICIENT], params[P_CORNERING_STIFFNESS_CONSTANT], fz
    )
    if law == 0:
        # "No load, no force" also for a fixed (load-independent) stiffness.
        return linear_lateral(slip_y, select(fz > 0.0, stiffness, 0.0))
    mu_y = load_dependent_friction(
        params[P_FRICTION_LATERAL],
        params[P_FRICTION_LOAD_SENSITIVITY],
        fz,
        params[P_NOMINAL_LOAD],
    )
    if law == 1:
        return brush_lateral(slip_y, stiffness, mu_y, fz)
    if law == 2:
        return magic_formula_lateral(
            slip_y, fz, stiffness, params[P_SHAPE_FACTOR], mu_y, params[P_CURVATURE_FACTOR]
        )
    raise ValueError("unknown tyre law code (expected 0, 1 or 2)")


@generic
def axle_forces(law: int, params: Any, slip_y: Any, fx_demand: Any, fz: Any) -> tuple[Any, Any]:
    """Longitudinal and lateral force of one tyre (or one-track axle): the kernel entry point.

    Computes the pure-slip lateral force with the law (:func:`pure_lateral_force`), then applies
    the combined-slip rule coded in ``params[P_COMBINED_SLIP]`` (thesis eq. 4.6):
    :data:`COMBINED_NONE` passes ``fx_demand`` through, :data:`COMBINED_FRICTION_ELLIPSE` uses
    :func:`friction_ellipse` (longitudinal priority), :data:`COMBINED_SCALED_ELLIPSE` uses
    :func:`friction_ellipse_scaled`. The law and the combined-slip mode are chosen with ``if``
    (they are numbers on every backend), so the kernel pays only for the law it uses.

    Parameters
    ----------
    law
        Law code: :data:`LAW_LINEAR`, :data:`LAW_BRUSH` or :data:`LAW_MAGIC_FORMULA`.
    params
        Packed parameters, length :data:`TYRE_PARAM_SIZE` (layout: the ``P_*`` constants).
    slip_y
        Lateral slip ``S_Y = tan(alpha)`` [-] (thesis eq. 4.3).
    fx_demand
        Requested longitudinal force [N] (drive positive, brake negative).
    fz
        Vertical load [N] (the actual load; may differ from the static load).

    Returns
    -------
    (fx, fy)
        Longitudinal and lateral force [N] in the wheel frame.
    """
    fy_pure = pure_lateral_force(law, params, slip_y, fz)
    mode = params[P_COMBINED_SLIP]
    if mode == 0.0:
        # No combined slip: the pure-slip laws stand (the cheap path of the kernel).
        return fx_demand, fy_pure
    mu_x = load_dependent_friction(
        params[P_FRICTION_LONGITUDINAL],
        params[P_FRICTION_LOAD_SENSITIVITY],
        fz,
        params[P_NOMINAL_LOAD],
    )
    mu_y = load_dependent_friction(
        params[P_FRICTION_LATERAL],
        params[P_FRICTION_LOAD_SENSITIVITY],
        fz,
        params[P_NOMINAL_LOAD],
    )
    if mode == 1.0:
        return friction_ellipse(fx_demand, fy_pure, mu_x, mu_y, fz)
    return friction_ellipse_scaled(fx_demand, fy_pure, mu_x, mu_y, fz)
