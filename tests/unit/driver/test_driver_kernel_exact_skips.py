"""The driver kernel's shortcuts change no result: the curvature scans skip straight road
(next-curved-sample column) and give the same run, bit for bit, as scanning every sample."""

from __future__ import annotations

import numpy as np

from roadtrain.driver import DriverMode, ModeSchedule, RoadSamples, TwoPointDriver
from roadtrain.driver import kernel as K
from roadtrain.driver.controller import run_rows
from roadtrain.road import Arc, Line, ReferenceLine


def _curvy_road():  # type: ignore[no-untyped-def]
    from roadtrain.driver import straight_road

    road = straight_road(2, length=900.0)
    # straight, left curve, straight, right curve, straight: scans cross both kinds of road
    line = ReferenceLine.chain(
        [Line(length=200.0), Arc(length=150.0, curvature=1 / 300.0), Line(length=150.0),
         Arc(length=150.0, curvature=-1 / 400.0), Line(length=250.0)]
    )  # fmt: skip
    return type(road)(reference_line=line, lane_sections=road.lane_sections, name="curvy")


def test_skipping_straight_samples_gives_the_same_run_bit_for_bit(a_double):
    samples = RoadSamples.from_road(_curvy_road())
    driver = TwoPointDriver(
        a_double, samples, lane_id=-2, schedule=ModeSchedule.of((3.0, DriverMode.LANE_CHANGE_LEFT))
    )
    row = driver.params()
    n, nl = int(row[K.P_N]), int(row[K.P_NL])
    column = int(row[K.P_ROAD]) + (K.C_LANES + 2 * nl) * n
    next_curved = row[column : column + n]
    curvature = samples.curvature
    # the column: first sample at or after each one with nonzero curvature
    for i in (0, 150, 199, 200, 260, 349, 350, 420, 899):
        later = np.flatnonzero(curvature[i:] != 0.0)
        assert next_curved[i] == (i + later[0] if later.size else n)
    brute = row.copy()
    brute[column : column + n] = np.arange(n)  # every sample scanned, as before the column
    x0 = np.stack([driver.vehicle_state(22.0)] * 2)
    states = np.stack([driver.initial_state()] * 2)
    out = run_rows(a_double, np.stack([row, brute]), x0, states, duration=40.0, dt=0.05)
    assert np.ptp(out["xs"][0, :, 0]) > 800.0  # it drove through both curves
    np.testing.assert_array_equal(out["xs"][0], out["xs"][1])
    np.testing.assert_array_equal(out["us"][0], out["us"][1])
    np.testing.assert_array_equal(states[0], states[1])


def test_kernel_snapshot_equals_the_state_a_shorter_run_leaves():
    """``snapshot_step = k``: the controller state after output step ``k``'s update, bit for bit
    what a run of ``k`` steps leaves (RK4 and Heun, recorded or not); out of range: an error."""
    import pytest

    from roadtrain.driver import straight_road
    from roadtrain.errors import RoadtrainValidationError
    from roadtrain.models import OneTrackModel
    from roadtrain.parameter_sets import load_combination
    from roadtrain.sim.kernel import Integrator

    model = OneTrackModel(load_combination("a_double_6x4"))
    samples = RoadSamples.from_road(straight_road(3, length=800.0))
    schedule = ModeSchedule.of((0.0, DriverMode.MAINTAIN_LANE), (0.5, DriverMode.LANE_CHANGE_LEFT))
    driver = TwoPointDriver(model, samples, lane_id=-2, schedule=schedule)
    rows = np.stack([driver.params()] * 2)
    x0s = np.stack([driver.vehicle_state(20.0, station=100.0)] * 2)
    init = np.stack([driver.initial_state()] * 2)
    for integrator in Integrator:
        for k in (1, 2, 17, 40):
            short = init.copy()
            run_rows(model, rows, x0s, short, duration=k * 0.05, dt=0.05, record=False,
                     parallel=False, integrator=integrator)  # fmt: skip
            for record in (True, False):
                got = run_rows(model, rows, x0s, init.copy(), duration=2.0, dt=0.05,
                               record=record, parallel=False, integrator=integrator,
                               snapshot_step=k)  # fmt: skip
                np.testing.assert_array_equal(got["snapshot"], short)
    with pytest.raises(RoadtrainValidationError, match="snapshot_step"):
        run_rows(model, rows, x0s, init.copy(), duration=1.0, dt=0.05, snapshot_step=21)


def test_one_location_for_several_columns_interpolates_bit_for_bit(a_double):
    """``_locate`` + ``_interp_at`` (one station located once for the x, y, heading and lane
    columns) equal ``_interp`` column by column, bit for bit, inside, on the samples and
    clamped beyond both ends."""
    samples = RoadSamples.from_road(_curvy_road())
    row = TwoPointDriver(a_double, samples, lane_id=-2).params()
    n = int(row[K.P_N])
    s0, ds = row[K.P_S0], row[K.P_DS]
    rng = np.random.default_rng(3)
    stations = np.concatenate([
        rng.uniform(s0 - 50.0, s0 + (n + 50) * ds, 400),
        s0 + ds * np.arange(0, n, 37, dtype=float),
        [s0, s0 + (n - 1) * ds, s0 - 1e-12, s0 + (n - 1) * ds + 1e-9],
    ])  # fmt: skip
    columns = [K.C_X, K.C_Y, K.C_H, K.C_K, K.C_LANES, K.C_LANES + 1]
    for s in stations:
        i, w = K._locate(row, float(s))
        for col in columns:
            got, want = K._interp_at(row, col, i, w), K._interp(row, col, float(s))
            assert np.float64(got).tobytes() == np.float64(want).tobytes()
