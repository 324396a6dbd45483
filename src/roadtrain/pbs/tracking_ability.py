"""Tracking ability on a straight path (TASP) and straight-line off-tracking (SLO) on crossfall.

Manoeuvre ``crossfall-steady-straight-v1``: straight running on a road with crossfall phi (NTC
3 %, recalled, digest 3.3, unverified; OpenPBS 0.05 rad, digest 3.2). The one-track model has no
road-bank input yet (models/ change needed), so the steady state is solved directly, in the
linear range: every unit crabs at a small heading psi_i to the direction of travel (no yaw rate),
each axle k carries ``F_k = C_k (psi_i + delta_k)`` (C_k its cornering stiffness at its static
load, delta_k the steer), coupling j passes a lateral force Q_j, and per unit the lateral forces
balance the downhill weight component ``m_i g sin(phi)`` and the moments about the CoG vanish:
2n linear equations for psi_0..psi_{n-1}, delta and Q_0..Q_{n-2}.

* TASP = lateral extent (outermost minus innermost) of all body corners in that steady state.
  The NTC's road-roughness profile is not modelled (noted in the result).
* SLO = lateral offset of the last unit's rearmost axle from the steer axle's path [m]
  (positive downhill).

Limits (NTC TASP, recalled, digest 3.3, unverified): L1 2.9 m, L2 3.0 m, L3 3.1 m, L4 3.3 m.
SLO: no limit found (thesis section 4.4 lists it; definition as above is a working definition).
"""

from __future__ import annotations

import math

import numpy as np

from roadtrain.pbs.common import Scheme, StandardInfo, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.limits import standard_info
from roadtrain.units import G
from roadtrain.vehicle import Combination, static_loads

__all__ = ["INFO_SLO", "INFO_TASP", "assess", "assess_slo", "crossfall_steady_state"]

MANOEUVRE_ID = "crossfall-steady-straight-v1"

INFO_TASP = standard_info(
    standard="tracking-ability-straight-path",
    name="Tracking ability on a straight path",
    manoeuvre=MANOEUVRE_ID,
    unit="m",
    method="method: without road roughness; steady crab on crossfall, linear tyres",
)
INFO_SLO = StandardInfo(
    standard="straight-line-offtracking",
    name="Straight-line off-tracking (crossfall)",
    manoeuvre=MANOEUVRE_ID,
    unit="m",
    citation="thesis section 4.4 (SLO listed, definition not found): working definition, "
    "last-axle offset from the steer-axle path on crossfall",
)

_CROSSFALL = {Scheme.NTC: math.atan(0.03), Scheme.SWEDEN: 0.05}


def crossfall_steady_state(combination: Combination, crossfall: float) -> dict[str, object]:
    """Steady straight running on ``crossfall`` [rad] (linear tyres, small angles).

    Returns
    -------
    dict
        ``psi`` (unit headings to the travel direction [rad]), ``steer`` [rad], ``coupling_forces``
        [N], ``corners_y`` (lateral position of every body corner [m]), ``axles_y`` (of every axle
        centre, unit by unit [m]).
    """
    units, couplings = combination.units, combination.couplings
    n = len(units)
    loads = static_loads(combination)
    n_unknown = 2 * n  # psi (n), delta (1), Q (n - 1)
    a = np.zeros((2 * n, n_unknown))
    rhs = np.zeros(2 * n)
    i_delta = n
    for i, unit in enumerate(units):
        row_f, row_m = 2 * i, 2 * i + 1
        for k, axle in enumerate(unit.axles):
            c = float(axle.tyre.cornering_stiffness(loads.axle_loads[i][k]))
            lever = axle.position - unit.cog_x
            a[row_f, i] += c
            a[row_m, i] += c * lever
            if i == 0 and axle.steered:
                a[row_f, i_delta] += c
                a[row_m, i_delta] += c * lever
        if i > 0:  # Q_{i-1} acts on this unit's front coupling
            q = n + 1 + (i - 1)
            a[row_f, q] += 1.0
            a[row_m, q] += couplings[i - 1].towed_x - unit.cog_x
        if i < n - 1:  # -Q_i at the rear coupling
            q = n + 1 + i
            a[row_f, q] -= 1.0
            a[row_m, q] -= couplings[i].towing_x - unit.cog_x
        rhs[row_f] = unit.mass * G * math.sin(crossfall)
    sol = np.linalg.solve(a, rhs)
    psi = sol[:n]
    # place the units: hitch chain in travel axes (x along travel, y left)
    px, py = 0.0, 0.0  # unit 0 reference point (first axle)
    corners: list[float] = []
    axles: list[float] = []
    for i, unit in enumerate(units):
        if i > 0:
            coupling = couplings[i - 1]
            hx = px + coupling.towing_x * math.cos(psi[i - 1])
            hy = py + coupling.towing_x * math.sin(psi[i - 1])
            px = hx - coupling.towed_x * math.cos(psi[i])
            py = hy - coupling.towed_x * math.sin(psi[i])
        body_front, body_rear, width = unit.body_box("the swept path")
        half = 0.5 * width
        for bx in (body_front, body_rear):
            for by in (half, -half):
                corners.append(py + bx * math.sin(psi[i]) + by * math.cos(psi[i]))
        for axle in unit.axles:
            axles.append(py + axle.position * math.sin(psi[i]))
    return {
        "psi": psi,
        "steer": float(sol[i_delta]),
        "coupling_forces": sol[n + 1 :],
        "corners_y": np.array(corners),
        "axles_y": np.array(axles),
    }


def _state(assessment: Assessment) -> tuple[float, dict[str, object]]:
    phi = _CROSSFALL[assessment.scheme]
    state = assessment.cached(
        ("crossfall", phi), lambda: crossfall_steady_state(assessment.combination, phi)
    )
    return phi, state


def assess(assessment: Assessment) -> StandardResult:
    """TASP (without road roughness)."""
    phi, state = _state(assessment)
    corners = np.asarray(state["corners_y"])
    return INFO_TASP.judge(
        assessment.scheme,
        float(corners.max() - corners.min()),
        settings={"manoeuvre": MANOEUVRE_ID, "crossfall_rad": phi, "road_roughness": "none"},
        extra={"steer_rad": float(state["steer"])},  # type: ignore[arg-type]
        message="steady state on crossfall, no road roughness (models need a bank input)",
    )


def assess_slo(assessment: Assessment) -> StandardResult:
    """Straight-line off-tracking on crossfall (working definition)."""
    phi, state = _state(assessment)
    axles = np.asarray(state["axles_y"])
    return INFO_SLO.judge(
        assessment.scheme,
        float(axles[0] - axles[-1]),
        settings={"manoeuvre": MANOEUVRE_ID, "crossfall_rad": phi},
        message="working definition (no source found): positive = downhill",
    )
