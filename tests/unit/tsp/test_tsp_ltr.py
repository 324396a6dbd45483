"""Issue 14: the LTR replay option. The chosen candidate's inputs replayed on the two-track model
give each roll-coupled group's load transfer ratio; in a steady turn it equals the quasi-static
roll balance of the same lateral acceleration (docs/two_track.md, "Static rollover threshold":
``LTR = sum_k (M_k + (h_rc W_k + m_u (h_u - h_rc) g) a_y/g) / (t_k/2) / sum_k W_k`` with the
suspension moment ``M_k = min(k_k phi, ...)`` at the quasi-static roll angle ``phi``) within the
3 % by which the dynamic model meets the quasi-static procedure (measured 0.1-1.5 % here)."""

from __future__ import annotations

import numpy as np
import pytest
from tsp_support import no_users

from roadtrain.driver import TwoPointDriver
from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel
from roadtrain.models.layout import A_HALF_TRACK
from roadtrain.models.rollover import _groups  # the quasi-static roll balance (test oracle)
from roadtrain.models.two_track import TwoTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.tsp import TrafficSituationPredictor
from roadtrain.tsp.ltr import LTR_LIMIT, LoadTransferCheck, replay_load_transfer
from roadtrain.units import G

V80 = 80.0 / 3.6


def _quasi_static_ltr(combination, model, group, ay_g):
    grp = _groups(combination, G)[group]
    phi = grp.equilibrium(ay_g)
    moment = np.minimum(grp.stiffness * phi, grp.limits(ay_g))
    half = model.packed.axle_real[grp.axles, A_HALF_TRACK]
    return float(np.sum((moment + grp.geometric * ay_g) / half) / np.sum(grp.capacity / half))


@pytest.mark.parametrize("name", ["tractor_semitrailer_6x2", "a_double_6x4"])
@pytest.mark.parametrize("steer", [0.008, 0.018])
def test_steady_turn_ltr_is_the_quasi_static_closed_form(name, steer):
    combination = load_combination(name)
    one, two = OneTrackModel(combination), TwoTrackModel(combination)
    x0 = np.asarray(one.initial_state(V80), dtype=float)
    inputs = np.zeros((601, one.n_inputs))  # 30 s of a constant road-wheel angle
    inputs[:, 0] = steer
    replay = replay_load_transfer(two, one, x0, inputs, 0.05)
    out = two.outputs(replay.times[-1], replay.states[-1], inputs[-1])
    assert abs(out["roll_rate_0"]) < 1e-3  # steady (the speed fades slowly, fx = 0)
    for g, members in enumerate(replay.groups):
        ay_g = float(np.mean([out[f"ay_{i}"] for i in members])) / G
        assert 0.05 < ay_g < 0.16
        expected = _quasi_static_ltr(combination, two, g, ay_g)
        assert replay.ltr[-1, g] == pytest.approx(expected, rel=0.03), g
        # the replay reports the model's own group channel (left turn: load to the right)
        assert replay.ltr[-1, g] > 0.0 and replay.ltr[-1, g] == pytest.approx(
            out[f"ltr_group_{g}"], abs=1e-12
        )
    # the step steer overshoots the steady value: the peak is over the replay, not its end
    assert np.all(replay.peak >= np.abs(replay.ltr[-1]))
    assert replay.margin == pytest.approx(LTR_LIMIT - replay.peak.max())
    rows = replay.table()
    assert [r["group"] for r in rows] == list(range(len(replay.groups)))


def test_mirrored_steer_mirrors_the_load_transfer():
    combination = load_combination("a_double_6x4")
    one, two = OneTrackModel(combination), TwoTrackModel(combination)
    x0 = np.asarray(one.initial_state(V80), dtype=float)
    inputs = np.zeros((201, one.n_inputs))
    inputs[:, 0] = 0.01 * np.sin(np.linspace(0.0, 2.0 * np.pi, 201))
    left = replay_load_transfer(two, one, x0, inputs, 0.05)
    inputs[:, 0] *= -1.0
    right = replay_load_transfer(two, one, x0, inputs, 0.05)
    np.testing.assert_allclose(right.ltr, -left.ltr, atol=1e-9)
    assert left.ok and left.peak.shape == (2,)


def test_bad_replay_inputs_are_clear_errors():
    combination = load_combination("a_double_6x4")
    one, two = OneTrackModel(combination), TwoTrackModel(combination)
    x0 = np.asarray(one.initial_state(V80), dtype=float)
    good = np.zeros((11, one.n_inputs))
    with pytest.raises(RoadtrainValidationError, match="limit"):
        replay_load_transfer(two, one, x0, good, 0.05, limit=1.5)
    with pytest.raises(RoadtrainValidationError, match="inputs"):
        replay_load_transfer(two, one, x0, good[:, :3], 0.05)
    with pytest.raises(RoadtrainValidationError, match="two_track"):
        replay_load_transfer(one, one, x0, good, 0.05)
    with pytest.raises(RoadtrainValidationError, match="every"):
        LoadTransferCheck(one, dt=0.05, every=0)


def test_check_replays_the_chosen_candidate_of_a_cycle(a_double, highway_3):
    driver = TwoPointDriver(a_double, highway_3, lane_id=-2)
    x0 = driver.vehicle_state(V80, station=100.0)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    cycle = tsp.predict(x0, tsp.initial_driver_state(-2, x0), no_users(), now=0.0)
    check = LoadTransferCheck(a_double, dt=tsp.config.dt, every=2)
    for k in range(3):
        check(0.1 * k, cycle)
    assert len(check.replays) == 2  # cycles 1 and 3
    direct = replay_load_transfer(
        check.two_track, a_double, cycle.states[cycle.choice.index, 0],
        cycle.inputs[cycle.choice.index], tsp.config.dt,
    )  # fmt: skip
    np.testing.assert_array_equal(check.replays[0].ltr, direct.ltr)
    summary = check.summary()
    # an empty highway: the choice is at most a lane change (keep right), far within the limit
    assert summary["ltr_cycles_over_limit"] == 0
    assert check.manoeuvres[0] == cycle.chosen.manoeuvre.value
    assert max(summary["ltr_peak_per_group"]) < 0.3
