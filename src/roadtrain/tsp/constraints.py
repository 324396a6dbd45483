"""Motion constraints of a long vehicle, checked at every prediction step with signed margins.

Every constraint gives a margin per candidate and step, in its own unit, positive when met:

========================  =======  =================================================================
name                      unit     margin
========================  =======  =================================================================
``lateral_acceleration``  m/s^2    limit - max over units of ``|a_y|`` at the unit's CoG
``road_edge``             m        least distance of each body corner and axle end inside the road
``lane_corridor``         m        the same inside the lanes the candidate may use
``traffic_gap``           m        least gap of every unit's body to every road user box - margin
``steering_angle``        rad      limit - ``|delta|`` (road-wheel angle)
``steering_rate``         rad/s    limit - ``|d delta / dt|``
``friction``              -        ``1 - max over axles of sqrt(F_x^2 + F_y^2) / (mu F_z)``
``follower_braking``      m/s^2    comfortable limit - hardest braking the candidate imposes on
                                   another road user (conditioned IDM; else the limit itself)
``lag_gap``               s        time gap of the road user beside or behind in the target lane
                                   when the rearmost unit enters it - the least lag gap, at that
                                   step only (:mod:`roadtrain.tsp.lag_gap`; else ``+inf``)
========================  =======  =================================================================

The gaps are exact oriented-box gaps (separating-axis theorem, :mod:`roadtrain.geometry`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roadtrain.geometry import min_gaps_batch_kernel, min_gaps_batch_kernel_parallel
from roadtrain.tsp.kernels import fill_margins

__all__ = ["CONSTRAINTS", "Margins", "check"]

FloatArray = NDArray[np.float64]

#: Constraint names, in the order of the margin array's second axis.
CONSTRAINTS = (
    "lateral_acceleration",
    "road_edge",
    "lane_corridor",
    "traffic_gap",
    "steering_angle",
    "steering_rate",
    "friction",
    "follower_braking",
    "lag_gap",
)
UNITS = ("m/s^2", "m", "m", "m", "rad", "rad/s", "-", "m/s^2", "s")

_AY = 7  # unit_out column of the lateral acceleration (models.one_track_equations)
_FX, _FY, _FZ = 1, 2, 3  # axle_out columns


@dataclass(frozen=True, slots=True)
class Margins:
    """Signed margins ``values (C, K, T)`` of ``C`` candidates, ``K`` constraints, ``T`` steps,
    and each unit's gap to the nearest road user ``unit_gaps (C, T, U)`` [m] with that user's
    box index ``nearest (C, T, U)``."""

    values: FloatArray
    unit_gaps: FloatArray
    nearest: NDArray[np.int64]

    def minimum(self) -> FloatArray:
        """Least margin of each candidate and constraint over the horizon, ``(C, K)``."""
        return np.asarray(np.min(self.values, axis=2))

    def violated(self) -> NDArray[np.bool_]:
        """Whether each candidate breaks any constraint at any step, ``(C,)``."""
        return np.asarray(np.any(self.values < 0.0, axis=(1, 2)))

    def first_violation(self) -> NDArray[np.int64]:
        """First violating step of each candidate and constraint, ``(C, K)`` (-1: none)."""
        bad = self.values < 0.0
        first = np.argmax(bad, axis=2)
        return np.where(bad.any(axis=2), first, -1).astype(np.int64)


def check(
    *,
    units_out: FloatArray,
    axles_out: FloatArray,
    inputs: FloatArray,
    unit_boxes: FloatArray,
    road: FloatArray,
    corridor: FloatArray,
    users: FloatArray,
    dt: float,
    lateral_limit: float,
    gap_margin: float,
    edge_margin: float,
    max_steer: float,
    max_steer_rate: float,
    friction: float,
    imposed_braking: FloatArray | None = None,
    comfortable_deceleration: float = 2.0,
    parallel: bool = False,
    lag_gap: FloatArray | None = None,
) -> Margins:
    """Margins of every candidate at every step (shapes: ``C`` candidates, ``T`` steps).

    Parameters
    ----------
    units_out, axles_out
        Recorded model outputs ``(C, T, U, .)`` and ``(C, T, A, .)``.
    inputs
        Model inputs ``(C, T, n_inputs)``; input 0 is the road-wheel angle [rad].
    unit_boxes
        Unit body boxes ``(C, T, U, 5)``.
    road, corridor
        Corner and axle-end margins to the road edges and the lane corridor ``(C, T)`` [m].
    users
        Road user boxes ``(T, N, 5)``, or per candidate ``(C, T, N, 5)``.
    imposed_braking
        Hardest deceleration each candidate imposes on another road user at each step
        ``(C, T)`` [m/s^2] (none: 0), against ``comfortable_deceleration`` [m/s^2].
    parallel
        Gaps of the candidates on numba's threads (the same numbers).
    lag_gap
        Lag-gap margins ``(C, T)`` [s] (:func:`roadtrain.tsp.lag_gap.lag_gap_margins`; none:
        ``+inf``, the constraint does not bind).
    """
    n_c, n_t, n_u = unit_boxes.shape[:3]
    values = np.empty((n_c, len(CONSTRAINTS), n_t))
    gaps = np.full((n_c, n_t, n_u), np.inf)
    nearest = np.full((n_c, n_t, n_u), -1, dtype=np.int64)
    units = np.ascontiguousarray(unit_boxes, dtype=float)
    if users.ndim == 4:
        for c in range(n_c):  # road users that react to each candidate
            if users.shape[2] > 0:
                min_gaps_batch_kernel(
                    units[c : c + 1],
                    np.ascontiguousarray(users[c], dtype=float),
                    gaps[c : c + 1],
                    nearest[c : c + 1],
                )
    elif users.shape[1] > 0:
        # every candidate in one compiled call (broad phase, then the exact gap; a diverged
        # candidate's NaN boxes give +inf here and are flagged by the kernel status)
        kernel = min_gaps_batch_kernel_parallel if parallel else min_gaps_batch_kernel
        kernel(units, np.ascontiguousarray(users, dtype=float), gaps, nearest)
    limits = np.array(
        [lateral_limit, gap_margin, edge_margin, max_steer, max_steer_rate, friction, dt]
    )
    fill_margins(
        np.ascontiguousarray(units_out),
        np.ascontiguousarray(axles_out),
        np.ascontiguousarray(inputs[..., 0]),
        np.ascontiguousarray(road),
        np.ascontiguousarray(corridor),
        gaps,
        limits,
        values,
    )
    braking = np.zeros((n_c, n_t)) if imposed_braking is None else imposed_braking
    values[:, 7] = comfortable_deceleration - braking
    values[:, 8] = np.inf if lag_gap is None else lag_gap
    return Margins(values=values, unit_gaps=gaps, nearest=nearest)
