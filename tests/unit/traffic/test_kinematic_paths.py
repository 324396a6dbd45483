"""The compiled constant-velocity / constant-acceleration lane paths equal the numpy formulas of
:func:`roadtrain.traffic.prediction.predict` bit for bit (independent figure: that function,
``s = s0 + v0 te + a te^2 / 2`` with ``te = min(t, -v0 / a)``), with lane changes under way,
braking to standstill, and the box forecast built on them unchanged."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from roadtrain.driver import straight_road
from roadtrain.traffic import EmulatedTraffic, random_population
from roadtrain.traffic.prediction import PredictionModel, predict
from roadtrain.traffic.predictors import (
    ConstantAccelerationPredictor,
    ConstantVelocityPredictor,
    kinematic_paths,
    overall_lengths,
)


def _snapshots():  # type: ignore[no-untyped-def]
    road = straight_road(3, length=3000.0)
    for seed in range(3):
        tr = EmulatedTraffic(road, random_population(road, 30, seed, s_range=(100.0, 2000.0)),
                             dt=0.1)  # fmt: skip
        for k in range(40):
            tr.step()
            if k % 8 == 0:
                yield tr.snapshot(), tr.table


@pytest.mark.parametrize("accelerate", [True, False])
def test_kinematic_paths_equal_predict_bit_for_bit(accelerate: bool) -> None:
    model = (
        PredictionModel.CONSTANT_ACCELERATION if accelerate else PredictionModel.CONSTANT_VELOCITY
    )
    changing = 0
    for snap, table in _snapshots():
        # hard braking (stops within the horizon) and the snapshot's own accelerations
        braking = dataclasses.replace(snap, acceleration=np.full(snap.size, -3.0))
        for sn in (snap, braking):
            a = predict(sn, table, horizon=10.0, dt=0.05, model=model)
            b = kinematic_paths(sn, table, horizon=10.0, dt=0.05, accelerate=accelerate)
            assert b.model is a.model
            for name in ("times", "s", "d", "speed"):
                assert np.array_equal(getattr(a, name), getattr(b, name)), name
        changing += int(np.sum(snap.target_lane != snap.lane))
        assert np.array_equal(overall_lengths(snap.shapes), snap.lengths)
    assert changing > 0  # lane changes under way were covered
    if accelerate:
        assert np.min(b.speed) == 0.0  # standstill reached and held


def test_predictors_share_the_kinematic_path() -> None:
    snap, table = next(_snapshots())
    cases = (
        (ConstantVelocityPredictor, PredictionModel.CONSTANT_VELOCITY),
        (ConstantAccelerationPredictor, PredictionModel.CONSTANT_ACCELERATION),
    )
    for cls, model in cases:
        got = cls().predict(snap, table, horizon=4.0, dt=0.1)
        want = predict(snap, table, horizon=4.0, dt=0.1, model=model)
        assert got.paths.model is model
        assert np.array_equal(got.paths.s, want.s) and np.array_equal(got.paths.d, want.d)
        assert got.boxes.shape == (want.s.shape[1], got.owner.size, 5)
