"""The linearisation is built once per model structure and evaluated per combination.

Independent figures: a central finite difference of the model's own right-hand side (the
Jacobian of the nonlinear equations at the same equilibrium), and the count of CasADi graphs
built (a second combination of the same structure builds none).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from roadtrain.models import OneTrackModel
from roadtrain.models import linear as linear_module
from roadtrain.models.linear import linearise
from roadtrain.parameter_sets import load_combination


def _heavier(scale: float):  # type: ignore[no-untyped-def]
    """The A-double with its semitrailers' mass and yaw inertia scaled and CoGs moved 0.3 m."""
    base = load_combination("a_double_6x4")
    units = list(base.units)
    for i in (1, 3):
        u = units[i]
        units[i] = dataclasses.replace(
            u, mass=u.mass * scale, yaw_inertia=u.yaw_inertia * scale, cog_x=u.cog_x + 0.3
        )
    return dataclasses.replace(base, units=tuple(units))


def test_second_combination_of_a_structure_builds_no_graph() -> None:
    linearise(OneTrackModel(_heavier(1.0)), 25.0)
    built = len(linear_module._JACOBIANS)
    lin = linearise(OneTrackModel(_heavier(0.6)), 22.0)
    assert len(linear_module._JACOBIANS) == built
    assert lin.speed == 22.0


def test_state_matrix_equals_finite_difference_of_the_rhs_for_a_variant() -> None:
    model = OneTrackModel(_heavier(0.7))
    speed = 24.0
    linearise(OneTrackModel(_heavier(1.1)), speed)  # the structure's graph built by another
    lin = linearise(model, speed)
    x0 = model.initial_state(speed)
    u0 = linear_module._equilibrium_inputs(model, speed)
    keep = [k for k in range(model.n_states) if k not in (0, model.nq)]
    h = 1e-6
    fd = np.empty((len(keep), len(keep)))
    for j, k in enumerate(keep):
        dx = np.zeros(model.n_states)
        dx[k] = h
        column = (model.rhs(0.0, x0 + dx, u0) - model.rhs(0.0, x0 - dx, u0)) / (2 * h)
        fd[:, j] = column[keep]
    scale = np.maximum(np.abs(lin.a), 1.0)
    assert np.max(np.abs(lin.a - fd) / scale) < 1e-6
