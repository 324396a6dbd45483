"""The one chain propagation shared by the one-track and two-track equations (issue 9).

:func:`~roadtrain.models.one_track_equations.propagate_coupling` maps the Jacobian rows of unit
``i - 1`` to those of unit ``i``. Checked against the rigid-body condition it encodes: for any
generalised speeds ``w``, the coupling point has one velocity, whether seen from the towing unit
(``cr`` ahead of its CoG, ``arm_r`` above its roll axis) or from the towed unit (``cf``,
``arm_f``) after rotating by the articulation angle, and the towed unit's yaw rate is the towing
unit's less the articulation rate. With zero roll arms and no roll columns it is the one-track
case; both models use this function, so their chains cannot drift apart.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.models.one_track_equations import propagate_coupling


@pytest.mark.parametrize("roll", [False, True])
def test_coupling_point_has_one_velocity(roll: bool) -> None:
    rng = np.random.default_rng(3)
    n, i = 3, 2
    nq = n + 2
    n_groups = 2 if roll else 0
    nw = nq + n_groups
    jac = np.zeros((3 * n, nw + 1))
    # arbitrary rows of unit i - 1 over its active columns (yaw 0 .. 2 + (i - 1), roll columns)
    active_prev = list(range(3 + i - 1)) + list(range(nq, nw))
    for j in active_prev:
        jac[3 * (i - 1) : 3 * i, j] = rng.normal(size=3)
    theta, cr, cf = 0.4, -3.1, 5.2
    arm_r, arm_f = (0.7, 0.45) if roll else (0.0, 0.0)
    roll_prev, roll_here = (nq, nq + 1) if roll else (-1, -1)
    c, s = np.cos(theta), np.sin(theta)
    n_yaw = 3 + i
    propagate_coupling(
        jac, i, n_yaw, n_yaw + n_groups, nq, nw, c, s, cr, cf, 0.0, 0.0, 0.0,
        roll_prev, arm_r, roll_here, arm_f,
    )  # fmt: skip
    for _ in range(5):
        w = rng.normal(size=nw)
        vx0, vy0, r0 = jac[3 * (i - 1) : 3 * i, :nw] @ w
        vx1, vy1, r1 = jac[3 * i : 3 * i + 1 + 2, :nw] @ w
        p_prev = w[roll_prev] if roll else 0.0
        p_here = w[roll_here] if roll else 0.0
        # coupling point in the towing unit's axes, from either side
        towing = np.array([vx0, vy0 + cr * r0 - arm_r * p_prev])
        towed = np.array([vx1, vy1 + cf * r1 - arm_f * p_here])
        back = np.array([[c, s], [-s, c]]) @ towed  # towed-unit axes -> towing-unit axes
        np.testing.assert_allclose(back, towing, rtol=0, atol=1e-12)
        assert r1 == pytest.approx(r0 - w[3 + i - 1], abs=1e-12)


def test_velocity_term_rotates_the_coupling_point_velocity() -> None:
    """``beta``: the part of the towed unit's acceleration not proportional to dw/dt; from a
    zero ``beta`` of the towing unit only the articulation rate term remains,
    ``dtheta * dR/dtheta h`` (the rotating frame), and no yaw acceleration."""
    n, i, nq = 2, 1, 4
    jac = np.zeros((3 * n, nq + 1))
    jac[0:3, 0:3] = np.eye(3)
    theta, dtheta, hx, hy = 0.3, 0.2, 20.0, 1.5
    c, s = np.cos(theta), np.sin(theta)
    propagate_coupling(
        jac, i, 3 + i, 3 + i, nq, nq, c, s, -3.0, 4.0, dtheta, hx, hy, -1, 0.0, -1, 0.0
    )
    np.testing.assert_allclose(
        jac[3:6, nq], [dtheta * (-s * hx - c * hy), dtheta * (c * hx - s * hy), 0.0], atol=1e-15
    )
