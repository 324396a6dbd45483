"""The batch machinery of the sensitivity test is exact: the lock-step march equals single
marches, the lane change's intermediate path equals the channel it replaces, and a batch equals
``assess()`` per variant."""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain import pbs
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.pbs.batch import assess_batch, single_blas_thread
from roadtrain.pbs.lane_change import first_axle_path
from roadtrain.pbs.low_speed_turn import (
    LowSpeedTurn,
    run_low_speed_turn_tyre,
    run_low_speed_turns_tyre,
)
from roadtrain.pbs.sensitivity import build_variant
from roadtrain.sim import Simulation, SpeedHold, Tabulated

from .vehicles import single_axle_semi


def _variants():  # type: ignore[no-untyped-def]
    c = load_combination("a_double_6x4")
    return c, [
        build_variant(c, "payload", 0.1).combination,
        build_variant(c, "cornering-stiffness", -0.1).combination,
        build_variant(c, "coupling-position", 0.1, 1).combination,
    ]


def test_lock_step_march_equals_single_marches() -> None:
    c, varied = _variants()
    models = [OneTrackModel(x) for x in (c, *varied)]
    turn = LowSpeedTurn()
    batch = run_low_speed_turns_tyre(models, turn)
    for model, run in zip(models, batch, strict=True):
        single = run_low_speed_turn_tyre(model, turn)
        assert not isinstance(run, Exception)
        assert len(run.result.time) == len(single.result.time)  # own distance each
        np.testing.assert_array_equal(run.result.states, single.result.states)


def test_first_axle_path_is_the_channel() -> None:
    model = OneTrackModel(single_axle_semi())
    t = np.arange(0, 601) * 0.01
    steer = 0.01 * np.sin(2 * np.pi * 0.4 * t)
    sim = Simulation(
        model,
        {"steer": Tabulated(times=tuple(t), values=tuple(steer))},
        duration=6.0,
        dt=0.01,
        speed_hold=SpeedHold(target_speed=25.0),
    )
    np.testing.assert_array_equal(first_axle_path(sim), sim.run()["axle_y_0_0"])


def test_batch_equals_assess_per_variant() -> None:
    c = single_axle_semi()
    items = [
        (c, 0.0),
        (build_variant(c, "cog-height", 0.1).combination, 0.0),  # shares the models of c
        (c, 0.25),  # a speed variant: shares the low-speed turn of c
        (build_variant(c, "payload", -0.1).combination, 0.0),
        (build_variant(c, "cornering-stiffness", 0.1).combination, 0.0),  # shares the SRT of c
    ]
    ids = ["rearward-amplification", "yaw-damping", "tail-swing"]
    batch = assess_batch(items, "ntc", standards=ids)
    for (combination, offset), report in zip(items, batch, strict=True):
        ref = pbs.assess(combination, "ntc", speed_offset=offset, standards=ids)
        for got, want in zip(report, ref, strict=True):
            assert got.status is want.status and got.level == want.level
            assert got.value == pytest.approx(want.value, rel=1e-9)
            if want.limit is not None:  # the RA limit follows each variant's own SRT
                assert got.limit is not None
                assert got.limit.levels == pytest.approx(want.limit.levels, rel=1e-12)


def test_single_blas_thread_restores() -> None:
    from roadtrain.pbs.batch import _openblas_handles

    handles = _openblas_handles()
    before = [int(get()) for get, _ in handles]
    a = np.random.default_rng(0).random((60, 60))
    reference = np.linalg.svd(a, compute_uv=False)
    with single_blas_thread():
        assert all(int(get()) == 1 for get, _ in handles)
        with single_blas_thread():  # nested (or another thread's block): still one thread
            pass
        assert all(int(get()) == 1 for get, _ in handles)
        inside = np.linalg.svd(a, compute_uv=False)
    assert [int(get()) for get, _ in handles] == before
    np.testing.assert_allclose(inside, reference, rtol=1e-12)


def test_shared_models_give_every_standard_of_assess() -> None:
    """A CoG-height variant shares the nominal's models and runs: every standard still equals
    its own ``assess()`` (the shared parts read nothing the variant changes)."""
    c = single_axle_semi()
    higher = build_variant(c, "cog-height", 0.2).combination
    batch = assess_batch([(c, 0.0), (higher, 0.0)], "ntc")
    for combination, report in zip((c, higher), batch, strict=True):
        ref = pbs.assess(combination, "ntc")
        for got, want in zip(report, ref, strict=True):
            assert (got.standard, got.status, got.level) == (want.standard, want.status, want.level)
            if want.value is None:
                assert got.value is None
            else:
                assert got.value == pytest.approx(want.value, rel=1e-9, abs=1e-12), want.standard
