"""The candidates' default scheme, Heun's rule at 0.05 s, against a 0.01 s RK4 reference.

Issue 14 takes the 0.05 s prediction step from the project's own measurement (peak lateral
acceleration within 0.13 % of 0.01 s with RK4). Heun's rule (second order, two evaluations of
the equations per step instead of four) must be as good: its peak lateral acceleration of the
last unit and its lateral offsets are compared with RK4 at 0.01 s, next to RK4's own error at
0.05 s, on a straight and a curved highway, for every candidate of a cycle.
"""

from __future__ import annotations

import numpy as np
import pytest
from tsp_support import no_users

from roadtrain.driver import RoadSamples
from roadtrain.driver.controller import run_rows
from roadtrain.road import highway
from roadtrain.tsp import Integrator, Situation, TrafficSituationPredictor, TSPConfig
from roadtrain.tsp.predictor import vehicle_geometry

V = 22.0


def _runs(model, samples):  # type: ignore[no-untyped-def]
    tsp = TrafficSituationPredictor(model, samples)
    driver_state = tsp.initial_driver_state(-2, tsp.driver.vehicle_state(V, station=500.0))
    x = tsp.driver.vehicle_state(V, station=500.0)
    cands, _, rows, states, x0s, _ = tsp._prepare(Situation(x, driver_state, no_users()))
    out = {}
    for key, dt, scheme in (
        ("heun", 0.05, Integrator.HEUN),
        ("rk4", 0.05, Integrator.RK4),
        ("reference", 0.01, Integrator.RK4),
    ):
        out[key] = run_rows(
            tsp.system, rows, x0s, states.copy(), duration=10.0, dt=dt, parallel=False,
            integrator=scheme,
        )  # fmt: skip
    return tsp, cands, out


def _offsets(tsp, poses):  # type: ignore[no-untyped-def]
    """Left offset [m] of every unit's CoG from the road's reference line."""
    _, d = tsp.driver.frenet(poses[..., 0].ravel(), poses[..., 1].ravel())
    return np.asarray(d).reshape(poses.shape[:-1])


@pytest.mark.parametrize("seed", [None, 3])
def test_heun_at_005_is_as_close_to_rk4_at_001_as_rk4_at_005(a_double, highway_3, seed):
    """Every candidate (maintain variants, both lane changes, emergency brake): the peak
    ``|a_y|`` of the last unit within 1 % of the 0.01 s RK4 reference (measured: <= 0.63 %,
    RK4 at 0.05 s <= 0.65 %; the issue's 0.13 % was one manoeuvre) and never more than 0.1 %
    (points) further from it than RK4 at 0.05 s; every unit's lateral offset from the road
    within 1 cm (measured <= 5.7 mm, RK4 5.5 mm). Peaks below 0.2 m/s^2 (straight-road
    maintain, emergency brake) are compared in absolute terms, 0.01 m/s^2."""
    samples = highway_3 if seed is None else RoadSamples.from_road(highway(3, seed=seed))
    tsp, cands, runs = _runs(a_double, samples)
    assert len(cands) >= 6
    ref = runs["reference"]
    peak_ref = np.abs(ref["units"][:, ::5, -1, 7]).max(axis=1)
    assert peak_ref.max() > 0.35  # a lane change or a curve: something to be accurate about
    error = {}
    d_ref = _offsets(tsp, ref["poses"][:, ::5])
    for key in ("heun", "rk4"):
        peak = np.abs(runs[key]["units"][:, :, -1, 7]).max(axis=1)
        big = peak_ref > 0.2
        error[key] = np.where(big, np.abs(peak / np.where(big, peak_ref, 1.0) - 1.0), 0.0)
        np.testing.assert_allclose(peak[~big], peak_ref[~big], atol=0.01)
        lateral = np.abs(_offsets(tsp, runs[key]["poses"]) - d_ref).max()
        assert lateral < 0.01, (key, lateral)
    assert np.all(error["heun"] < 0.01), error["heun"]
    assert np.all(error["heun"] <= error["rk4"] + 0.001), (error["heun"], error["rk4"])


def test_heun_is_the_default_and_rk4_an_option(a_double, highway_3):
    """The predictor integrates with the configured scheme: its default prediction equals the
    Heun run of the same rows, an RK4 predictor the RK4 run, and the two differ (so the option
    is not ignored), by less than 1 cm in any unit's position."""
    x = TrafficSituationPredictor(a_double, highway_3).driver.vehicle_state(V, station=500.0)
    got = {}
    for scheme in (Integrator.HEUN, Integrator.RK4):
        tsp = TrafficSituationPredictor(a_double, highway_3, config=TSPConfig(integrator=scheme))
        state = tsp.initial_driver_state(-2, x)
        got[scheme] = tsp.predict(x, state, no_users())
        cands, _, rows, states, x0s, _ = tsp._prepare(Situation(x, state, no_users()))
        raw = run_rows(tsp.system, rows, x0s, states, duration=10.0, dt=0.05, parallel=False,
                       integrator=scheme)  # fmt: skip
        np.testing.assert_array_equal(got[scheme].states, raw["xs"])
    assert TSPConfig().integrator is Integrator.HEUN
    heun, rk4 = got[Integrator.HEUN], got[Integrator.RK4]
    assert not np.array_equal(heun.states, rk4.states)
    assert np.abs(heun.boxes[..., :2] - rk4.boxes[..., :2]).max() < 0.01
    assert len(vehicle_geometry(a_double.combination)[0]) == heun.boxes.shape[2]


def test_integrator_must_be_an_integrator():
    from roadtrain.errors import RoadtrainValidationError

    with pytest.raises(RoadtrainValidationError, match="integrator"):
        TSPConfig(integrator="heun")  # type: ignore[arg-type]
