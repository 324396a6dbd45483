"""The compiled scans of the validity guards against the same quantities in plain numpy,
on random blocks with non-finite samples (a diverged run is judged on its finite ones)."""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.sim.guard_scans import (
    peak_abs,
    peak_horizontal_acceleration,
    slip_scan,
    worst_ratio,
)


def _block(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    a = rng.normal(size=shape)
    a[rng.random(shape) < 0.05] = np.nan
    a[rng.random(shape) < 0.02] = np.inf
    return a


def test_scans_equal_numpy_on_finite_samples() -> None:
    rng = np.random.default_rng(11)
    slip, fz = _block(rng, (301, 7)), 1e4 * _block(rng, (301, 7))
    ok = np.isfinite(slip) & np.isfinite(fz)
    np.testing.assert_array_equal(
        peak_abs(slip), np.where(np.isfinite(slip), np.abs(slip), 0.0).max(axis=0)
    )
    s, f, mask, peaks, counts = slip_scan(slip, fz)
    np.testing.assert_array_equal(mask, ok.T)
    np.testing.assert_array_equal(s, np.where(ok, np.abs(slip), 0.0).T)
    np.testing.assert_array_equal(f, np.where(ok, np.maximum(fz, 0.0), 0.0).T)
    np.testing.assert_array_equal(peaks, s.max(axis=1))
    np.testing.assert_array_equal(counts, ok.sum(axis=0))
    stiffness = 5.0 * f
    worst, ratio, demand = worst_ratio(stiffness, s, f, mask, 0.84)
    expected = np.where(mask, stiffness * s / (0.84 * f + 1.0), -np.inf)
    np.testing.assert_array_equal(worst, np.argmax(expected, axis=1))
    np.testing.assert_array_equal(ratio, expected.max(axis=1))
    np.testing.assert_array_equal(demand, (stiffness * s)[np.arange(7), worst])


def test_horizontal_acceleration_is_newtons_second_law() -> None:
    rng = np.random.default_rng(5)
    yaw, ax, ay = (rng.normal(size=(200, 3)) for _ in range(3))
    ax[17, 1] = np.nan
    masses = np.array([9000.0, 30000.0, 25000.0])
    fx = (masses * (ax * np.cos(yaw) - ay * np.sin(yaw))).sum(axis=1)
    fy = (masses * (ax * np.sin(yaw) + ay * np.cos(yaw))).sum(axis=1)
    acc = np.hypot(fx, fy) / masses.sum()
    assert np.isclose(peak_horizontal_acceleration(yaw, ax, ay, masses), np.nanmax(acc))
    assert peak_horizontal_acceleration(yaw[:0], ax[:0], ay[:0], masses) == -1.0


def test_vectorised_jackknife_search_equals_the_angle_by_angle_test() -> None:
    """The limit searched over all angles at once = the first angle (0.5 deg steps) at which
    shapely finds the two rectangles intersecting with positive area (within one step: the
    two judge exact touching differently), on random box pairs."""
    pytest.importorskip("shapely")
    from shapely import affinity
    from shapely.geometry import box

    from roadtrain.sim.validity import _box_pair_limit

    rng = np.random.default_rng(2)
    for _ in range(12):
        towing_front, towing_half = rng.uniform(1.0, 6.0), rng.uniform(0.9, 1.4)
        towed_rear, towed_half = -rng.uniform(4.0, 14.0), rng.uniform(0.9, 1.4)
        towing_rear, towed_front = -rng.uniform(0.5, 3.0), rng.uniform(0.2, 0.9)
        limit = _box_pair_limit(
            towing_front, towing_rear, towing_half, towed_front, towed_rear, towed_half
        )
        a = box(max(towing_rear, towed_front), -towing_half, towing_front, towing_half)
        b0 = box(towed_rear, -towed_half, min(towed_front, towing_rear), towed_half)
        expected = np.pi
        for deg in np.arange(0.5, 180.0, 0.5):
            b = affinity.rotate(b0, deg, origin=(0.0, 0.0))
            if a.intersection(b).area > 1e-9:
                expected = np.radians(deg)
                break
        assert abs(limit - expected) <= np.radians(0.5) + 1e-12
