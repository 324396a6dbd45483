"""The fused constraint pass equals the separate kernels it replaces, bit for bit.

Independent figures: the driver's own localisation (``driver.kernel._localise``) and road
heading; numpy's cos and sin; :func:`roadtrain.tsp.constraints.check` followed by
:func:`roadtrain.tsp.kernels.cost_terms` on the same candidates and road users (the path of main
before the fused pass); the threaded kernels against the serial ones.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadtrain.driver import RoadSamples
from roadtrain.driver import kernel as K
from roadtrain.road import highway
from roadtrain.tsp import Situation, TrafficSituationPredictor, TSPConfig, forecast_users
from roadtrain.tsp.constraints import check
from roadtrain.tsp.kernels import (
    _localise_frame,
    _localise_heading,
    cost_terms,
    road_margins,
    road_margins_trig,
    road_margins_trig_parallel,
)
from roadtrain.tsp.predictor import vehicle_geometry


@pytest.mark.parametrize("seed", [0, 3])
def test_localise_frame_is_the_driver_localisation_with_the_road_frame(a_double, seed):
    samples = RoadSamples.from_road(highway(3, seed=seed, length=1500.0))
    params = TrafficSituationPredictor(a_double, samples).driver_row(samples, -2, ())
    rng = np.random.default_rng(seed)
    n = int(params[K.P_N])
    for _ in range(400):
        s = rng.uniform(0.0, 1500.0)
        x, y = K._point(params, s, rng.uniform(-12.0, 3.0))
        guess = int(rng.integers(-5, n + 5))
        want = K._localise(params, x, y, guess)
        got = _localise_frame(params, x, y, guess)
        assert got[:3] == want  # station, offset, sample: the same bits
        h = K._interp(params, K.C_H, want[0])
        assert got[3] == math.sin(h) and got[4] == math.cos(h)


@pytest.mark.parametrize("seed", [0, 3])
def test_localise_heading_reuses_the_last_headings_trig_only_when_it_is_the_same(a_double, seed):
    """Points along a road (straight and curved pieces) localised in turn, each given the last
    heading with its sine and cosine, equal the driver's localisation, and the sine and cosine
    returned are those of the heading found."""
    samples = RoadSamples.from_road(highway(3, seed=seed, length=1500.0))
    params = TrafficSituationPredictor(a_double, samples).driver_row(samples, -2, ())
    rng = np.random.default_rng(seed)
    h_prev, sh_prev, ch_prev = math.nan, 0.0, 1.0
    reused = 0
    for s in np.sort(rng.uniform(0.0, 1500.0, 600)):
        x, y = K._point(params, s, rng.uniform(-12.0, 3.0))
        guess = int(round(s))
        s_got, d, i, h, sh, ch = _localise_heading(params, x, y, guess, h_prev, sh_prev, ch_prev)
        assert (s_got, d, i) == K._localise(params, x, y, guess)
        assert h == K._interp(params, K.C_H, s_got)
        assert sh == math.sin(h) and ch == math.cos(h)
        reused += h == h_prev
        h_prev, sh_prev, ch_prev = h, sh, ch
    assert reused > 0  # the straight pieces repeat the heading


def test_road_margins_trig_gives_the_headings_cos_and_sin(a_double, highway_3):
    rng = np.random.default_rng(5)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    params = tsp.driver_row(highway_3, -2, ())
    box_geo, axle_geo = vehicle_geometry(a_double.combination)
    n_c, n_t, n_u = 5, 40, box_geo.shape[0]
    poses = np.empty((n_c, n_t, n_u, 3))
    poses[..., 0] = 300.0 + 1.1 * np.arange(n_t)[None, :, None] - 9.0 * np.arange(n_u)
    poses[..., 1] = rng.uniform(-11.0, 0.5, (n_c, n_t, n_u))
    poses[..., 2] = rng.normal(0.0, 0.1, (n_c, n_t, n_u))
    poses[1:, 0] = poses[0, 0]  # the candidates start from one state (the shared search)
    poses[4, 0, 2, 0] += 0.25  # ... but one does not: searched on its own
    target = np.array([0, 1, 2, 1, 0], dtype=np.int64)
    ref = (np.empty((n_c, n_t, n_u, 5)), np.empty((n_c, n_t)), np.empty((n_c, n_t)))
    road_margins(params, poses, box_geo, axle_geo, target, *ref)
    for kernel in (road_margins_trig, road_margins_trig_parallel):
        boxes, road, corridor = np.empty_like(ref[0]), np.empty_like(ref[1]), np.empty_like(ref[2])
        trig = np.empty((2, n_c, n_t, n_u))
        kernel(params, poses, box_geo, axle_geo, target, boxes, trig, road, corridor)
        np.testing.assert_array_equal(boxes, ref[0])
        np.testing.assert_array_equal(road, ref[1])
        np.testing.assert_array_equal(corridor, ref[2])
        np.testing.assert_array_equal(trig[0], np.cos(boxes[..., 2]))
        np.testing.assert_array_equal(trig[1], np.sin(boxes[..., 2]))


@pytest.mark.parametrize("time_gap", [0.5, 0.0])
def test_fused_margins_and_terms_equal_check_then_cost_terms(a_double, time_gap):
    """A random 3-lane situation with 20 road users: the predictor's margins, gaps, nearest
    users and the arbiter's terms equal those of ``check`` and ``cost_terms`` on the same
    candidates (user boxes stretched as the predictor does)."""
    from roadtrain.driver import TwoPointDriver, straight_road
    from roadtrain.traffic import EmulatedTraffic, random_population

    road = straight_road(3, length=3000.0)
    samples = RoadSamples.from_road(road)
    tsp = TrafficSituationPredictor(a_double, samples, config=TSPConfig(time_gap=time_gap))
    cfg = tsp.config
    from roadtrain.tsp.scenarios import _subset

    pop = random_population(road, 20, 4, s_range=(300.0, 1400.0))
    traffic = EmulatedTraffic(road, _subset(pop, np.abs(pop.s - 510.0) > 40.0), dt=0.1)
    x = TwoPointDriver(a_double, samples, lane_id=-2).vehicle_state(22.0, station=500.0)
    state = tsp.initial_driver_state(-2, x)
    users = forecast_users(traffic.snapshot(), traffic.table, samples, horizon=cfg.horizon,
                           dt=cfg.dt, subject_front=503.0, time_gap=0.5)  # fmt: skip
    assert users.cos is not None
    np.testing.assert_array_equal(users.cos, np.cos(users.boxes[..., 2]))
    res = tsp.predict(x, state, users)
    # the path before the fused pass, from the same candidates
    cands, base, rows, states, x0s, offset = tsp._prepare(Situation(x, state, users))
    user_boxes = users.boxes
    if time_gap > 0.0:
        user_boxes = tsp._lag_gap(users.boxes, users.speed, res.boxes[0, :1])
    from roadtrain.tsp.lag_gap import lag_gap_margins

    target_final = res.next_states[:, K.S_TARGET].astype(np.int64)
    starts = np.array([c.manoeuvre.is_lane_change for c in cands])
    lag, _ = lag_gap_margins(base, res.boxes, users.boxes, users.speed, target_final,
                             cfg.lag_time_gap, users.time_gap, starts)  # fmt: skip
    road_m = res.margins.values[:, 1] + cfg.edge_margin
    corridor = res.margins.values[:, 2] + cfg.edge_margin
    # the recorded outputs of the candidates are those the predictor checked
    from roadtrain.driver.controller import run_rows

    raw = run_rows(tsp.system, rows, x0s, states, duration=cfg.horizon, dt=cfg.dt,
                   integrator=cfg.integrator, snapshot_step=cfg.cycle_steps)  # fmt: skip
    np.testing.assert_array_equal(raw["xs"], res.states)
    # road margins recomputed independently (so that the edge-margin addition is not trusted)
    boxes = np.empty_like(res.boxes)
    road2, corr2 = np.empty_like(road_m), np.empty_like(corridor)
    road_margins(base, raw["poses"], tsp.box_geo, tsp.axle_geo, target_final, boxes, road2, corr2)
    np.testing.assert_array_equal(boxes, res.boxes)
    want = check(
        units_out=raw["units"], axles_out=raw["axles"], inputs=raw["us"], unit_boxes=boxes,
        road=road2, corridor=corr2, users=user_boxes, dt=cfg.dt,
        lateral_limit=tsp.lateral_limit, gap_margin=cfg.gap_margin,
        edge_margin=cfg.edge_margin, max_steer=cfg.max_steer,
        max_steer_rate=cfg.max_steer_rate, friction=cfg.friction,
        comfortable_deceleration=cfg.comfortable_deceleration, lag_gap=lag,
    )  # fmt: skip
    np.testing.assert_array_equal(res.margins.values, want.values)
    np.testing.assert_array_equal(res.margins.unit_gaps, want.unit_gaps)
    np.testing.assert_array_equal(res.margins.nearest, want.nearest)
    assert np.isfinite(want.unit_gaps).any()
    terms = np.empty((len(cands), 4))
    broken = np.empty(len(cands), dtype=np.bool_)
    cost_terms(np.ascontiguousarray(raw["xs"][:, :, a_double.nq]),
               np.ascontiguousarray(raw["units"][..., 7]), want.values, want.unit_gaps, cfg.dt,
               terms, broken)  # fmt: skip
    # the arbiter on those terms: the same costs, feasibility and choice
    from roadtrain.tsp.arbiter import choose

    again = choose(
        cands, violated=broken | (raw["status"] != 0), infeasible=res.infeasible,
        progress=terms[:, 0], peak_lateral=terms[:, 2], rms_jerk=terms[:, 1],
        min_gap=terms[:, 3], ends_rightmost=res.next_states[:, K.S_TARGET] < 0.5,
        desired_distance=tsp.parameters.speed.desired_speed * cfg.horizon,
        lateral_limit=tsp.lateral_limit, weights=cfg.weights, previous=None,
    )  # fmt: skip
    np.testing.assert_array_equal(again.costs, res.choice.costs)
    np.testing.assert_array_equal(again.feasible, res.choice.feasible)
    assert again.index == res.choice.index
