"""Linearisation of the two-track model: exact Jacobians, and its yaw modes next to the one-track
model's (the roll modes come on top)."""

from __future__ import annotations

import numpy as np
from finite_differences import fd_jacobians

from roadtrain.models import OneTrackModel, Resistance, linearise
from roadtrain.models.two_track import TwoTrackModel
from roadtrain.parameter_sets import load_combination

NO_RESISTANCE = Resistance(rolling_coefficient=0.0, drag_area=0.0)


def test_two_track_linearisation_equals_finite_differences() -> None:
    model = TwoTrackModel(load_combination("tractor_semitrailer_6x2"), resistance=NO_RESISTANCE)
    speed = 20.0
    lin = linearise(model, speed)
    assert "roll_group_0" in lin.state_names and "roll_rate_group_0" in lin.state_names
    x0 = model.initial_state(speed)
    u0 = np.zeros(model.n_inputs)
    keep = [model.state_names.index(s) for s in lin.state_names]
    a_fd, _ = fd_jacobians(model, x0, u0, [])
    np.testing.assert_allclose(lin.a, a_fd[np.ix_(keep, keep)], atol=1e-5 * np.max(np.abs(lin.a)))


def test_two_track_yaw_modes_are_close_to_the_one_track_modes() -> None:
    """Roll adds modes (roll coupling shifts the yaw modes a little); the least-damped yaw/
    articulation mode of the two models agrees within 10 % in frequency."""
    combination = load_combination("tractor_semitrailer_6x2")
    speed = 22.0
    lin_one = linearise(OneTrackModel(combination, resistance=NO_RESISTANCE), speed)
    lin_two = linearise(TwoTrackModel(combination, resistance=NO_RESISTANCE), speed)
    assert lin_two.a.shape[0] == lin_one.a.shape[0] + 2  # roll angle and roll rate
    one, two = lin_one.modes(), lin_two.modes()
    # a loaded semitrailer's roll mode lies around 1-2 Hz, well above the yaw modes
    assert any(1.0 < m.frequency < 2.5 for m in two)
    oscillatory = [m for m in one if m.frequency > 0]
    target = min(oscillatory, key=lambda m: m.damping_ratio)
    nearest = min(
        (m for m in two if m.frequency > 0), key=lambda m: abs(m.frequency - target.frequency)
    )
    assert abs(nearest.frequency - target.frequency) < 0.1 * target.frequency
