"""Intelligent Driver Model (Treiber, Hennecke and Helbing 2000; Treiber and Kesting, *Traffic
Flow Dynamics*, Springer 2013, ch. 11.3).

``a_IDM = a [1 - (v/v0)^delta - (s*(v, dv)/s)^2]`` with the desired gap
``s* = s0 + max(0, v T + v dv / (2 sqrt(a b)))`` (eq. 11.17-11.18), ``s`` the bumper-to-bumper gap
and ``dv = v - v_leader`` the approach rate. The formula is written once, with numpy operations
that work on scalars and arrays alike, and compiled by numba for the traffic kernels from these same
functions, so the kernels and the public function cannot disagree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from roadtrain.quantities import check_positive, quantity

__all__ = [
    "IDMParameters",
    "idm_acceleration",
    "idm_equilibrium_gap",
    "idm_formula",
    "idm_braking_scale",
    "idm_free_term",
    "idm_given_free_term",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True, kw_only=True)
class IDMParameters:
    """Parameters of one IDM driver (Treiber and Kesting 2013, table 11.2 for the defaults).

    Parameters
    ----------
    desired_speed
        ``v0`` [m/s].
    time_headway
        ``T`` [s].
    minimum_gap
        ``s0`` [m], the gap kept at standstill.
    max_acceleration
        ``a`` [m/s^2].
    comfortable_deceleration
        ``b`` [m/s^2], positive.
    exponent
        ``delta`` [-], 4 as usual.
    """

    desired_speed: float = quantity("m/s", default=33.3)
    time_headway: float = quantity("s", default=1.5)
    minimum_gap: float = quantity("m", default=2.0)
    max_acceleration: float = quantity("m/s^2", default=1.0)
    comfortable_deceleration: float = quantity("m/s^2", default=1.5)
    exponent: float = quantity("1", default=4.0)

    def __post_init__(self) -> None:
        for name in (
            "desired_speed",
            "time_headway",
            "minimum_gap",
            "max_acceleration",
            "comfortable_deceleration",
            "exponent",
        ):
            check_positive(name, getattr(self, name))


def idm_free_term(v, v0, delta):  # type: ignore[no-untyped-def]
    """The free-road term ``(v/v0)^delta`` [-] of the IDM (eq. 11.17).

    It depends on the driver and its own speed only, so the traffic kernel computes it once per
    road user and step and reuses it for every leader it asks about (car following and MOBIL).
    """
    return (v / v0) ** delta


def idm_braking_scale(a, b):  # type: ignore[no-untyped-def]
    """``2 sqrt(a b)`` [m/s^2] of the desired gap (eq. 11.18); a driver constant."""
    return 2.0 * np.sqrt(a * b)


def idm_given_free_term(v, gap, dv, free, t_headway, s0, a, scale):  # type: ignore[no-untyped-def]
    """IDM acceleration [m/s^2] given the free-road term ``free = (v/v0)^delta`` and the
    braking scale ``scale = 2 sqrt(a b)`` (eq. 11.17-11.18)."""
    s_star = s0 + np.maximum(0.0, v * t_headway + v * dv / scale)
    return a * (1.0 - free - (s_star / gap) ** 2)


def idm_formula(v, gap, dv, v0, t_headway, s0, a, b, delta):  # type: ignore[no-untyped-def]
    """IDM acceleration, the one source for numpy and numba (see the module docstring).

    Composed of :func:`idm_free_term`, :func:`idm_braking_scale` and
    :func:`idm_given_free_term`, which the kernels compile (the same floating-point operations in
    the same order, so the results are identical).
    """
    free = idm_free_term(v, v0, delta)
    return idm_given_free_term(v, gap, dv, free, t_headway, s0, a, idm_braking_scale(a, b))


def idm_acceleration(
    speed: ArrayLike,
    gap: ArrayLike,
    approach_rate: ArrayLike,
    params: IDMParameters,
) -> FloatArray:
    """IDM acceleration [m/s^2] (Treiber and Kesting 2013, eq. 11.17).

    Parameters
    ----------
    speed
        Own speed ``v`` [m/s].
    gap
        Bumper-to-bumper gap to the leader ``s`` [m] (``inf`` on a free road; must be > 0).
    approach_rate
        ``dv = v - v_leader`` [m/s], positive when closing in.
    params
        The driver's parameters.
    """
    return np.asarray(
        idm_formula(
            np.asarray(speed, dtype=float),
            np.asarray(gap, dtype=float),
            np.asarray(approach_rate, dtype=float),
            params.desired_speed,
            params.time_headway,
            params.minimum_gap,
            params.max_acceleration,
            params.comfortable_deceleration,
            params.exponent,
        )
    )


def idm_equilibrium_gap(speed: ArrayLike, params: IDMParameters) -> FloatArray:
    """Steady-state gap [m] at ``speed`` [m/s] behind a leader at the same speed.

    ``s_e(v) = (s0 + v T) / sqrt(1 - (v/v0)^delta)`` (Treiber and Kesting 2013, eq. 11.21).
    """
    v = np.asarray(speed, dtype=float)
    check_positive("desired_speed", params.desired_speed)
    return np.asarray(
        (params.minimum_gap + v * params.time_headway)
        / np.sqrt(1.0 - (v / params.desired_speed) ** params.exponent)
    )
