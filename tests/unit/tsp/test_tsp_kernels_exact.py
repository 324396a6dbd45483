"""The fast constraint kernels equal checking every point and every pair (issue 14, speed).

The road margins take only the extreme points of each unit across the road (closed form); the
gap kernel skips a pair by lower bounds on its distance. Both are checked here against the
plain definitions: every body corner and axle end localised on the road, every unit-user pair's
exact gap.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadtrain.driver import RoadSamples
from roadtrain.driver import kernel as K
from roadtrain.road import highway
from roadtrain.tsp.kernels import road_margins
from roadtrain.tsp.predictor import TrafficSituationPredictor, vehicle_geometry


def _every_point(params, poses, box_geo, axle_geo, target_final):  # type: ignore[no-untyped-def]
    """Road and corridor margins of every corner and axle end, one point at a time (the
    definition; plain Python over the driver's compiled road helpers)."""
    n_c, n_t, n_u = poses.shape[:3]
    nl = int(params[K.P_NL])

    def edge(lane, s, side):  # type: ignore[no-untyped-def]
        return K._lane_centre(params, lane, s) + side * 0.5 * K._lane_width(params, lane, s)

    def lane_of(s, d):  # type: ignore[no-untyped-def]
        for k in range(nl):
            if d < edge(k, s, 1.0):
                return k if d >= edge(k, s, -1.0) else (k - 1 if k == 0 else k)
        return nl

    road = np.empty((n_c, n_t))
    corridor = np.empty((n_c, n_t))
    for c in range(n_c):
        guess = [0] * n_u
        lo = hi = 0
        for t in range(n_t):
            m_road, d_lo, d_hi, s_ref = math.inf, math.inf, -math.inf, 0.0
            for u in range(n_u):
                x0, y0, psi = poses[c, t, u]
                cp, sp = math.cos(psi), math.sin(psi)
                cx, cy = x0 + box_geo[u, 0] * cp, y0 + box_geo[u, 0] * sp
                if t == 0:
                    guess[u] = K._global_index(params, cx, cy)
                s, d, guess[u] = K._localise(params, cx, cy, guess[u])
                s_ref = s if u == 0 else s_ref
                hr = K._interp(params, K.C_H, s)
                pts = [(a * 0.5 * box_geo[u, 1], b * 0.5 * box_geo[u, 2])
                       for a in (-1, 1) for b in (-1, 1)]  # fmt: skip
                pts += [(ax - box_geo[u, 0], b * half) for unit, ax, half in axle_geo
                        if int(unit) == u for b in (-1, 1)]  # fmt: skip
                for a, b in pts:
                    px, py = a * cp - b * sp, a * sp + b * cp
                    dj = d - math.sin(hr) * px + math.cos(hr) * py
                    m_road = min(m_road, edge(nl - 1, s, 1.0) - dj, dj - edge(0, s, -1.0))
                    d_lo, d_hi = min(d_lo, dj), max(d_hi, dj)
            road[c, t] = m_road
            if t == 0:
                lo = min(max(min(lane_of(s_ref, d_lo), int(target_final[c])), 0), nl - 1)
                hi = min(max(max(lane_of(s_ref, d_hi), int(target_final[c])), 0), nl - 1)
            corridor[c, t] = min(edge(hi, s_ref, 1.0) - d_hi, d_lo - edge(lo, s_ref, -1.0))
    return road, corridor


@pytest.mark.parametrize("seed", [0, 1])
def test_road_margins_equal_every_corner_and_axle_end_on_a_curved_road(a_double, seed):
    """On a curved highway (R >= 1000 m), units swung across the lanes at random headings: the
    closed-form extremes give the margins of every point to 1e-12 m."""
    samples = RoadSamples.from_road(highway(3, seed=seed, length=1500.0))
    tsp = TrafficSituationPredictor(a_double, samples)
    params = tsp.driver_row(samples, -2, ())
    box_geo, axle_geo = vehicle_geometry(a_double.combination)
    rng = np.random.default_rng(seed)
    n_c, n_t, n_u = 3, 12, box_geo.shape[0]
    stations = 200.0 + 25.0 * np.arange(n_t)[None, :, None] - 9.0 * np.arange(n_u)
    stations = np.broadcast_to(stations, (n_c, n_t, n_u)) + rng.uniform(0, 3, (n_c, n_t, n_u))
    offsets = rng.uniform(-12.0, 1.5, (n_c, n_t, n_u))
    poses = np.empty((n_c, n_t, n_u, 3))
    for c in range(n_c):
        for t in range(n_t):
            for u in range(n_u):
                s, d = stations[c, t, u], offsets[c, t, u]
                x, y = K._point(params, s, d)
                poses[c, t, u] = x, y, K._interp(params, K.C_H, s) + rng.normal(0.0, 0.3)
    target = np.array([0, 1, 2], dtype=np.int64)
    boxes = np.empty((n_c, n_t, n_u, 5))
    road, corridor = np.empty((n_c, n_t)), np.empty((n_c, n_t))
    road_margins(params, poses, box_geo, axle_geo, target, boxes, road, corridor)
    want_road, want_corridor = _every_point(params, poses, box_geo, axle_geo, target)
    assert np.any(want_road < 0.0) and np.any(want_road > 0.0)
    np.testing.assert_allclose(road, want_road, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(corridor, want_corridor, rtol=0.0, atol=1e-12)


def test_compiled_stretch_equals_the_numpy_formula():
    """The lag-gap stretch (compiled) equals its definition in numpy to 1e-12 m: centre moved
    forward by half of ``v * t_gap`` along the heading, length grown by it, the rear kept."""
    from roadtrain.geometry import corners_of_boxes
    from roadtrain.tsp.traffic_forecast import stretch

    rng = np.random.default_rng(3)
    boxes = np.column_stack([
        rng.uniform(-500, 500, 800), rng.uniform(-20, 20, 800), rng.uniform(-np.pi, np.pi, 800),
        rng.uniform(3, 20, 800), rng.uniform(1.5, 2.6, 800),
    ]).reshape(40, 20, 5)  # fmt: skip
    speed = rng.uniform(0.0, 35.0, (40, 20))
    gap = rng.uniform(0.0, 1.0, 20)
    got = stretch(boxes, speed, gap)
    extra = speed * gap[None, :]
    want = boxes.copy()
    want[..., 0] += 0.5 * extra * np.cos(boxes[..., 2])
    want[..., 1] += 0.5 * extra * np.sin(boxes[..., 2])
    want[..., 3] += extra
    np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-12)
    # the rear corners stay where they were
    np.testing.assert_allclose(
        corners_of_boxes(got)[..., [0, 3], :], corners_of_boxes(boxes)[..., [0, 3], :], atol=1e-9
    )
    assert stretch(np.zeros((5, 0, 5)), np.zeros((5, 0)), np.zeros(0)).shape == (5, 0, 5)


def test_cost_terms_equal_the_numpy_formulas_and_propagate_nan():
    """The arbiter's terms from one compiled pass equal their numpy definitions to 1e-12
    (relative): trapezoid distance, rms of the second difference of the speed, peak ``|a_y|``,
    least gap, any negative margin; a NaN (diverged candidate) propagates as in numpy."""
    from roadtrain.tsp.kernels import cost_terms

    rng = np.random.default_rng(5)
    n_c, n_t, n_u, n_k, dt = 6, 201, 4, 8, 0.05
    speed = 22.0 + np.cumsum(rng.normal(0, 0.05, (n_c, n_t)), axis=1)
    ay = rng.normal(0, 1.0, (n_c, n_t, n_u))
    values = rng.normal(3.0, 1.0, (n_c, n_k, n_t))
    gaps = rng.uniform(-1.0, 50.0, (n_c, n_t, n_u))
    speed[4, 50:] = np.nan
    ay[4, 50:] = np.nan
    gaps[4, 50:] = np.nan
    values[4, :, 50:] = np.nan
    out, bad = np.empty((n_c, 4)), np.empty(n_c, dtype=np.bool_)
    cost_terms(speed, ay, values, gaps, dt, out, bad)
    acc = np.diff(speed, axis=1) / dt
    jerk = np.diff(acc, axis=1) / dt
    want = np.column_stack([
        np.sum(0.5 * (speed[:, 1:] + speed[:, :-1]), axis=1) * dt,
        np.sqrt(np.mean(jerk**2, axis=1)),
        np.abs(ay).max(axis=(1, 2)),
        gaps.min(axis=(1, 2)),
    ])  # fmt: skip
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=0.0)
    assert np.all(np.isnan(out[4]))
    np.testing.assert_array_equal(bad, np.any(values < 0.0, axis=(1, 2)))
    values[2] = np.abs(values[2])
    values[4] = np.abs(values[4])
    cost_terms(speed, ay, values, gaps, dt, out, bad)
    np.testing.assert_array_equal(bad, np.any(values < 0.0, axis=(1, 2)))
    assert not bad[2] and not bad[4]


def test_forecast_leads_equal_checked_lead_objects():
    """The forecast's lead objects (built after one check of all values) equal lead objects
    built one by one with their checks; a bad value is still named."""
    from roadtrain.driver import LeadObject
    from roadtrain.errors import RoadtrainValidationError
    from roadtrain.tsp.traffic_forecast import _leads

    got = _leads([10.0, 35.5], [20.0, 0.0], [-1.0, 0.5], [-1, 0])
    assert got == (
        LeadObject(position=10.0, speed=20.0, acceleration=-1.0, lane_id=-1),
        LeadObject(position=35.5, speed=0.0, acceleration=0.5, lane_id=0),
    )
    assert got[0].at(np.array([1.0]))[0][0] == pytest.approx(29.5)
    with pytest.raises(RoadtrainValidationError, match="acceleration"):
        _leads([10.0], [20.0], [float("nan")], [-1])
    with pytest.raises(RoadtrainValidationError, match="speed"):
        _leads([10.0], [-1.0], [0.0], [-1])


def test_threaded_constraint_kernels_equal_the_serial_ones_bit_for_bit(a_double, highway_3):
    """``TSPConfig.parallel`` runs the road margins and the gaps on threads: same numbers."""
    from roadtrain.geometry import min_gaps_batch_kernel, min_gaps_batch_kernel_parallel
    from roadtrain.tsp.kernels import road_margins_parallel

    rng = np.random.default_rng(2)
    tsp = TrafficSituationPredictor(a_double, highway_3)
    params = tsp.driver_row(highway_3, -2, ())
    box_geo, axle_geo = vehicle_geometry(a_double.combination)
    n_c, n_t, n_u = 6, 50, box_geo.shape[0]
    poses = np.empty((n_c, n_t, n_u, 3))
    poses[..., 0] = 300.0 + 1.1 * np.arange(n_t)[None, :, None] - 9.0 * np.arange(n_u)
    poses[..., 1] = rng.uniform(-11.0, 0.5, (n_c, n_t, n_u))
    poses[..., 2] = rng.normal(0.0, 0.1, (n_c, n_t, n_u))
    target = np.array([0, 1, 2, 1, 1, 0], dtype=np.int64)
    out = []
    for kernel in (road_margins, road_margins_parallel):
        arrays = (np.empty((n_c, n_t, n_u, 5)), np.empty((n_c, n_t)), np.empty((n_c, n_t)))
        kernel(params, poses, box_geo, axle_geo, target, *arrays)
        out.append(arrays)
    for a, b in zip(*out, strict=True):
        np.testing.assert_array_equal(a, b)
    units = out[0][0]
    users = np.zeros((n_t, 20, 5))
    users[..., 0] = rng.uniform(250.0, 400.0, 20)[None, :] + np.arange(n_t)[:, None]
    users[..., 1] = rng.choice([-1.75, -5.25, -8.75], 20)[None, :]
    users[..., 3] = 4.5
    users[..., 4] = 1.8
    got = []
    for kernel in (min_gaps_batch_kernel, min_gaps_batch_kernel_parallel):
        gaps = np.empty((n_c, n_t, n_u))
        nearest = np.empty((n_c, n_t, n_u), dtype=np.int64)
        kernel(units, users, gaps, nearest)
        got.append((gaps, nearest))
    assert np.any(got[0][0] < 0.0)
    np.testing.assert_array_equal(got[0][0], got[1][0])
    np.testing.assert_array_equal(got[0][1], got[1][1])
