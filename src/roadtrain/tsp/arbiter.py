"""The arbiter: pick the feasible candidate of least cost, with hysteresis and a fallback.

Cost of a candidate (every term dimensionless, weights :class:`~roadtrain.tsp.CostWeights`)::

    J = w_p (V H - S) / (V H)                       progress lost against the desired speed V
      + w_c (max|a_y| / a_lim + rms(jerk) / 1 m/s^3)  comfort
      + w_m / (1 + g_min / 5 m)                     closeness of the nearest road user
      + w_lc [starts or aborts a lane change] - w_kr [changes right into the rightmost lane]
      - w_h [same manoeuvre as last cycle] - w_r [the requested manoeuvre]

``S`` is the distance the tractor covers over the horizon ``H``. A candidate is feasible when it
could be started and every margin is >= 0 at every step. With none feasible, the emergency
brake is chosen, and the choice is flagged ``violating`` when even it breaks a constraint.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roadtrain.tsp.candidates import Candidate, Manoeuvre
from roadtrain.tsp.config import CostWeights

__all__ = ["Choice", "choose"]

_CONTINUING = {
    Manoeuvre.LANE_CHANGE_LEFT: Manoeuvre.FOLLOW,
    Manoeuvre.LANE_CHANGE_RIGHT: Manoeuvre.FOLLOW,
}


@dataclass(frozen=True, slots=True)
class Choice:
    """The chosen candidate's index, every candidate's cost and feasibility, and whether the
    choice is the fallback (nothing feasible) and still violates a constraint."""

    index: int
    costs: NDArray[np.float64]
    feasible: NDArray[np.bool_]
    fallback: bool
    violating: bool


def choose(
    candidates: list[Candidate],
    *,
    violated: NDArray[np.bool_],
    infeasible: NDArray[np.bool_],
    progress: NDArray[np.float64],
    peak_lateral: NDArray[np.float64],
    rms_jerk: NDArray[np.float64],
    min_gap: NDArray[np.float64],
    ends_rightmost: NDArray[np.bool_],  # kept for callers; keep-right rewards a right change
    desired_distance: float,
    lateral_limit: float,
    weights: CostWeights,
    previous: Manoeuvre | None,
    requested: Manoeuvre | None = None,
) -> Choice:
    """Choose among ``candidates`` (arrays have one entry per candidate)."""
    w = weights
    names = tuple(c.manoeuvre for c in candidates)
    lane_changes, rights = _flags(names)
    feasible = np.array([c.feasible for c in candidates]) & ~violated & ~infeasible
    lost = np.maximum(desired_distance - progress, 0.0) / max(desired_distance, 1e-9)
    gap = np.where(np.isfinite(min_gap), np.maximum(min_gap, 0.0), 1e9)
    cost = (
        w.progress * lost
        + w.comfort * (peak_lateral / lateral_limit + rms_jerk)
        + w.margin / (1.0 + gap / 5.0)
        + w.lane_change * lane_changes
        - w.keep_right * (ends_rightmost & rights)
    )
    same = _CONTINUING.get(previous, previous) if previous is not None else None
    cost -= w.hysteresis * _is(names, same)
    if requested is not None:
        cost -= w.requested * _is(names, requested)
    costs = np.asarray(cost, dtype=float)
    if feasible.any():
        index = int(np.argmin(np.where(feasible, costs, np.inf)))
        return Choice(index, costs, feasible, fallback=False, violating=False)
    brake = names.index(Manoeuvre.EMERGENCY_BRAKE)
    return Choice(brake, costs, feasible, fallback=True, violating=bool(violated[brake]))


@functools.lru_cache(maxsize=256)
def _flags(names: tuple[Manoeuvre, ...]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Per candidate: 1.0 where it starts or aborts a lane change, and whether it changes
    right (read-only arrays, built once per set of manoeuvres)."""
    lane_changes = np.array([m.is_lane_change or m is Manoeuvre.ABORT for m in names], float)
    rights = np.array([m is Manoeuvre.LANE_CHANGE_RIGHT for m in names])
    lane_changes.flags.writeable = False
    rights.flags.writeable = False
    return lane_changes, rights


@functools.lru_cache(maxsize=1024)
def _is(names: tuple[Manoeuvre, ...], which: Manoeuvre | None) -> NDArray[np.float64]:
    """1.0 where the candidate's manoeuvre is ``which`` (read-only, built once per pair)."""
    out = np.array([m is which for m in names], dtype=float)
    out.flags.writeable = False
    return out
