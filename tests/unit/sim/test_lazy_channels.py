"""Result channels built on first access (issue 9: building the 165 channels was 28 % of a run).

The lazy :class:`~roadtrain.models.channels.Channels` must give exactly what an eager build
gives; the figures are checked against the rigid-body geometry of the combination (axle and
body-corner positions from the unit pose and the combination's own dimensions), and the
vectorised validity guards against a direct per-axle evaluation of the same rules.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from roadtrain.models import OneTrackModel
from roadtrain.models.channels import Channels
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import Simulation, SingleSine, SpeedHold, validity


@pytest.fixture(scope="module")
def model() -> OneTrackModel:
    return OneTrackModel(load_combination("a_double_6x4"))


@pytest.fixture(scope="module")
def result(model: OneTrackModel):  # type: ignore[no-untyped-def]
    sim = Simulation(
        model,
        {"steer": SingleSine(amplitude=0.03, frequency=0.4, start=1.0)},
        duration=6.0,
        speed_hold=SpeedHold(target_speed=20.0),
    )
    return sim.run()


def test_channels_are_computed_only_when_read(result) -> None:  # type: ignore[no-untyped-def]
    channels = result.channels
    assert isinstance(channels, Channels)
    fresh = Channels(channels._groups)  # same names, nothing computed yet
    assert len(fresh._values) == 0 and len(fresh) == len(channels) > 150
    fresh["corner_x_1_fl"]
    # the unit's corners are one group: 8 values computed, nothing else
    assert sorted(fresh._values) == sorted(
        f"corner_{a}_1_{c}" for c in ("fl", "fr", "rl", "rr") for a in "xy"
    )
    with pytest.raises(KeyError):
        channels["no_such_channel"]
    assert "x_0" in channels and "no_such_channel" not in channels
    assert list(channels) == list(result.units)  # every channel has its unit, same order


def test_axle_and_corner_positions_follow_the_combination_geometry(  # type: ignore[no-untyped-def]
    model: OneTrackModel, result
) -> None:
    combination = model.combination
    for i, unit in enumerate(combination.units):
        x, y, psi = result[f"x_{i}"], result[f"y_{i}"], result[f"yaw_{i}"]
        cog = unit.cog_x
        for k, axle in enumerate(unit.axles):
            ahead = axle.position - cog  # axle ahead of the CoG [m] (positions from the first axle)
            np.testing.assert_allclose(
                result[f"axle_x_{i}_{k}"], x + ahead * np.cos(psi), rtol=0, atol=1e-9
            )
            np.testing.assert_allclose(
                result[f"axle_y_{i}_{k}"], y + ahead * np.sin(psi), rtol=0, atol=1e-9
            )
        fl = np.stack([result[f"corner_x_{i}_fl"], result[f"corner_y_{i}_fl"]])
        fr = np.stack([result[f"corner_x_{i}_fr"], result[f"corner_y_{i}_fr"]])
        rl = np.stack([result[f"corner_x_{i}_rl"], result[f"corner_y_{i}_rl"]])
        # a rigid box of the unit's width and length at every sample
        np.testing.assert_allclose(np.hypot(*(fl - fr)), unit.body_width, atol=1e-9)
        np.testing.assert_allclose(
            np.hypot(*(fl - rl)), unit.body_front - unit.body_rear, atol=1e-9
        )


def test_pickled_channels_are_a_plain_dict(result) -> None:  # type: ignore[no-untyped-def]
    restored = pickle.loads(pickle.dumps(result))
    assert type(restored.channels) is dict
    assert restored.channels.keys() == result.channels.keys()
    for name, values in result.channels.items():
        np.testing.assert_array_equal(restored.channels[name], values)
    frame = result.to_dataframe()
    assert list(frame.columns) == list(result.channels)


def _direct_guards(model: OneTrackModel, channels) -> list[str]:  # type: ignore[no-untyped-def]
    """The tyre and friction rules of :mod:`roadtrain.sim.validity` axle by axle, unit by unit
    (independent of its vectorised form): the worst linear-tyre ratio ``C |S| / (1.05 mu Fz + 1)``
    per axle and the combination's horizontal acceleration."""
    ratios = []
    for i, unit in enumerate(model.combination.units):
        for k, axle in enumerate(unit.axles):
            s = np.abs(channels[f"slip_{i}_{k}"])
            f = np.maximum(channels[f"fz_{i}_{k}"], 0.0)
            mu = axle.tyre.friction_coefficient
            demand = axle.tyre.cornering_stiffness(f) * s
            ratios.append(float(np.max(demand / (1.05 * mu * f + 1.0))))
    fx = sum(
        u.mass
        * (
            channels[f"ax_{i}"] * np.cos(channels[f"yaw_{i}"])
            - channels[f"ay_{i}"] * np.sin(channels[f"yaw_{i}"])
        )
        for i, u in enumerate(model.combination.units)
    )
    fy = sum(
        u.mass
        * (
            channels[f"ax_{i}"] * np.sin(channels[f"yaw_{i}"])
            + channels[f"ay_{i}"] * np.cos(channels[f"yaw_{i}"])
        )
        for i, u in enumerate(model.combination.units)
    )
    acc = float(np.max(np.hypot(fx, fy))) / model.combination.total_mass
    mu_max = max(a.tyre.friction_coefficient for u in model.combination.units for a in u.axles)
    out = []
    if max(ratios) > 1.0:
        out.append(f"tyre {sum(r > 1.0 for r in ratios)}")
    if acc > 1.05 * mu_max * 9.81:
        out.append("friction")
    return out


@pytest.mark.parametrize("amplitude", [0.03, 0.5])
def test_vectorised_guards_agree_with_the_direct_rules(
    model: OneTrackModel, amplitude: float
) -> None:
    assert all("Linear" in type(a.tyre).__name__ for u in model.combination.units for a in u.axles)
    sim = Simulation(
        model,
        {"steer": SingleSine(amplitude=amplitude, frequency=0.4, start=1.0)},
        duration=4.0,
        speed_hold=SpeedHold(target_speed=20.0),
    )
    result = sim.run()
    if not result.completed:
        pytest.skip("diverged")
    found = validity.check_channels(model, dict(result.channels), True)
    assert list(result.violations) == found  # lazy mapping and plain dict: same verdict
    direct = _direct_guards(model, result.channels)
    tyre = [v for v in found if v.startswith("tyre slip")]
    assert bool(tyre) == any(d.startswith("tyre") for d in direct)
    if tyre:
        count = int(next(d for d in direct if d.startswith("tyre")).split()[1])
        assert f"on {count} axle(s)" in tyre[0]
    assert any("horizontal acceleration" in v for v in found) == ("friction" in direct)
    assert (amplitude > 0.1) == bool(tyre)  # the large input leaves the range, the small not
    assert math.isfinite(float(np.max(result["ay_0"])))
