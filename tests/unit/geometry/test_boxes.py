"""Oriented-box gaps against shapely, closed forms and invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadtrain.errors import RoadtrainValidationError
from roadtrain.geometry import (
    OrientedBox,
    box_gap,
    boxes_overlap,
    corners_of_boxes,
    lateral_half_extent,
    lateral_margins,
    min_gaps,
    nearest_users,
    nearest_users_batch,
    pairwise_gaps,
)

#: Agreement with the oracle [m] (the issue's acceptance: within 1e-9 m of touching).
TOL = 1e-9


def _random_boxes(rng: np.random.Generator, n: int, spread: float) -> np.ndarray:
    boxes = np.empty((n, 5))
    boxes[:, 0:2] = rng.uniform(-spread, spread, (n, 2))
    boxes[:, 2] = rng.uniform(-math.pi, math.pi, n)
    boxes[:, 3] = rng.uniform(0.3, 20.0, n)
    boxes[:, 4] = rng.uniform(0.3, 3.0, n)
    return boxes


def _gaps_of_pairs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return pairwise_gaps(a[:, None, :], b[:, None, :])[:, 0, 0]


def _sat_depth_from_corners(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least separating translation over the four edge normals, ``min(max A - min B,
    max B - min A)`` of the projected corners (independent of the kernel's frame algebra)."""
    ca, cb = corners_of_boxes(a), corners_of_boxes(b)
    depth = np.full(a.shape[0], np.inf)
    for corners in (ca, cb):
        for k in range(2):
            edge = corners[:, k + 1] - corners[:, k]
            normal = np.stack((-edge[:, 1], edge[:, 0]), axis=1)
            normal /= np.linalg.norm(normal, axis=1, keepdims=True)
            pa = np.einsum("nij,nj->ni", ca, normal)
            pb = np.einsum("nij,nj->ni", cb, normal)
            overlap = np.minimum(pa.max(1) - pb.min(1), pb.max(1) - pa.min(1))
            depth = np.minimum(depth, overlap)
    return depth


def test_agrees_with_shapely_on_10000_random_pairs() -> None:
    shapely = pytest.importorskip("shapely")
    rng = np.random.default_rng(20261215)
    n = 10_000
    a = _random_boxes(rng, n, 6.0)
    b = _random_boxes(rng, n, 6.0)
    # a few exactly touching pairs (axis-aligned, shared edge) among them
    a[:50, 2] = 0.0
    b[:50, 2] = 0.0
    b[:50, 0] = a[:50, 0] + 0.5 * (a[:50, 3] + b[:50, 3])
    b[:50, 1] = a[:50, 1]
    gap = _gaps_of_pairs(a, b)
    pa = shapely.polygons(corners_of_boxes(a))
    pb = shapely.polygons(corners_of_boxes(b))
    intersects = shapely.intersects(pa, pb)
    distance = shapely.distance(pa, pb)
    assert 0.2 < intersects.mean() < 0.8  # both cases well represented
    disagree = intersects != (gap <= 0.0)
    assert np.all(np.abs(gap[disagree]) <= TOL)
    apart = ~intersects
    np.testing.assert_allclose(gap[apart], distance[apart], rtol=0.0, atol=TOL)
    overlap = intersects & (gap <= 0.0)
    np.testing.assert_allclose(
        -gap[overlap], _sat_depth_from_corners(a[overlap], b[overlap]), rtol=0.0, atol=1e-9
    )
    overlaps = np.array([boxes_overlap(a[i], b[i]) for i in range(200)])
    np.testing.assert_array_equal(overlaps, gap[:200] <= 0.0)


def test_gap_is_symmetric_and_invariant_under_rigid_motion() -> None:
    rng = np.random.default_rng(7)
    a = _random_boxes(rng, 2000, 10.0)
    b = _random_boxes(rng, 2000, 10.0)
    gap = _gaps_of_pairs(a, b)
    np.testing.assert_allclose(_gaps_of_pairs(b, a), gap, rtol=0.0, atol=1e-12)
    angle, shift = 0.83, np.array([1234.5, -987.6])
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])

    def moved(boxes: np.ndarray) -> np.ndarray:
        out = boxes.copy()
        out[:, 0:2] = boxes[:, 0:2] @ rot.T + shift
        out[:, 2] = boxes[:, 2] + angle
        return out

    np.testing.assert_allclose(_gaps_of_pairs(moved(a), moved(b)), gap, rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("dx, dy", [(9.0, 0.3), (-7.5, 1.0), (0.5, 3.2), (1.0, -4.0)])
def test_axis_aligned_closed_form_separated_on_one_axis(dx: float, dy: float) -> None:
    la, wa, lb, wb = 6.0, 2.5, 4.5, 1.8
    a = OrientedBox(0.0, 0.0, 0.0, la, wa)
    b = OrientedBox(dx, dy, 0.0, lb, wb)
    ex, ey = abs(dx) - 0.5 * (la + lb), abs(dy) - 0.5 * (wa + wb)
    assert (ex > 0.0) != (ey > 0.0)  # separated on exactly one axis
    assert box_gap(a, b) == pytest.approx(max(ex, ey), abs=1e-12)
    # a heading of pi describes the same rectangle
    flipped = OrientedBox(dx, dy, math.pi, lb, wb)
    assert box_gap(a, flipped) == pytest.approx(max(ex, ey), abs=1e-12)


def test_axis_aligned_corner_to_corner_distance() -> None:
    a = OrientedBox(0.0, 0.0, 0.0, 4.0, 2.0)
    b = OrientedBox(7.0, 5.0, 0.0, 2.0, 2.0)  # corner (2, 1) faces corner (6, 4)
    assert box_gap(a, b) == pytest.approx(math.hypot(4.0, 3.0), abs=1e-12)


def test_rotated_corner_against_a_face() -> None:
    side, g = 2.0, 0.37
    a = OrientedBox(0.0, 0.0, 0.0, 2.0, 2.0)
    b = OrientedBox(1.0 + side / math.sqrt(2.0) + g, 0.2, math.pi / 4.0, side, side)
    assert box_gap(a, b) == pytest.approx(g, abs=1e-12)


def test_penetration_depth_closed_form() -> None:
    a = OrientedBox(0.0, 0.0, 0.0, 6.0, 2.0)
    b = OrientedBox(4.5, 0.4, 0.0, 4.0, 2.0)  # overlap 0.5 m along x, 1.6 m along y
    assert box_gap(a, b) == pytest.approx(-0.5, abs=1e-12)
    assert boxes_overlap(a, b)
    same = OrientedBox(0.0, 0.0, 0.3, 6.0, 2.0)
    rotated_same = OrientedBox(0.0, 0.0, 0.3, 6.0, 2.0)
    assert box_gap(same, rotated_same) == pytest.approx(-2.0, abs=1e-12)  # the width


def test_touching_boxes_have_zero_gap() -> None:
    a = OrientedBox(0.0, 0.0, 0.0, 4.0, 2.0)
    b = OrientedBox(4.0, 1.0, 0.0, 4.0, 2.0)
    assert box_gap(a, b) == pytest.approx(0.0, abs=1e-15)
    assert boxes_overlap(a, b)


def test_min_gaps_matches_pairwise_and_handles_no_users() -> None:
    rng = np.random.default_rng(3)
    t_n, u_n, n_n = 30, 4, 20
    units = _random_boxes(rng, t_n * u_n, 40.0).reshape(t_n, u_n, 5)
    users = _random_boxes(rng, t_n * n_n, 40.0).reshape(t_n, n_n, 5)
    every = pairwise_gaps(units, users)
    assert every.shape == (t_n, u_n, n_n)
    gaps, index = nearest_users(units, users)
    np.testing.assert_array_equal(gaps, every.min(axis=2))
    np.testing.assert_array_equal(index, every.argmin(axis=2))
    np.testing.assert_array_equal(min_gaps(units, users), gaps)
    none = min_gaps(units, np.zeros((t_n, 0, 5)))
    assert none.shape == (t_n, u_n) and np.all(np.isposinf(none))
    assert pairwise_gaps(units, np.zeros((t_n, 0, 5))).shape == (t_n, u_n, 0)


def test_corners_are_counter_clockwise_from_rear_right() -> None:
    box = OrientedBox(1.0, 2.0, 0.5, 4.0, 2.0)
    c = box.corners()
    x, y = c[:, 0], c[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(8.0, abs=1e-12)
    rear_right = np.array([1.0, 2.0]) + np.array(
        [-2.0 * math.cos(0.5) + math.sin(0.5), -2.0 * math.sin(0.5) - math.cos(0.5)]
    )
    np.testing.assert_allclose(c[0], rear_right, atol=1e-12)
    batch = corners_of_boxes(np.tile(box.as_array(), (3, 2, 1)))
    assert batch.shape == (3, 2, 4, 2)
    np.testing.assert_allclose(batch[2, 1], c, atol=0.0)


def test_lateral_helpers() -> None:
    assert lateral_half_extent(4.0, 2.0, 0.0) == pytest.approx(1.0)
    assert lateral_half_extent(4.0, 2.0, math.pi / 2) == pytest.approx(2.0)
    # rotated box: the half extent is where the corners reach
    box = OrientedBox(0.0, 0.0, 0.2, 10.0, 2.5)
    reach = np.max(box.corners()[:, 1])
    assert lateral_half_extent(10.0, 2.5, 0.2) == pytest.approx(reach, abs=1e-12)
    np.testing.assert_allclose(lateral_margins([0.0, 1.5, -2.5], -1.75, 1.75), [1.75, 0.25, -0.75])


@pytest.mark.parametrize(
    "box, field",
    [
        ([0.0, 0.0, 0.0, -1.0, 2.0], "a.length"),
        ([0.0, 0.0, 0.0, 1.0, 0.0], "a.width"),
        ([np.nan, 0.0, 0.0, 1.0, 2.0], "a.x"),
        ([0.0, 0.0, np.inf, 1.0, 2.0], "a.heading"),
    ],
)
def test_bad_boxes_are_named(box: list[float], field: str) -> None:
    with pytest.raises(RoadtrainValidationError) as err:
        box_gap(box, [0.0, 0.0, 0.0, 1.0, 1.0])
    assert field.split(".")[1] in str(err.value) and err.value.field.startswith("a[")


def test_bad_arrays_are_named() -> None:
    units = np.ones((5, 2, 5))
    with pytest.raises(RoadtrainValidationError, match="users.shape"):
        min_gaps(units, np.ones((4, 3, 5)))
    with pytest.raises(RoadtrainValidationError, match="units.shape"):
        min_gaps(np.ones((5, 2, 4)), np.ones((5, 3, 5)))
    bad = np.ones((5, 3, 5))
    bad[2, 1, 4] = -1.0
    with pytest.raises(RoadtrainValidationError, match=r"users\[2, 1\]\.width"):
        pairwise_gaps(units, bad)
    with pytest.raises(RoadtrainValidationError, match="length"):
        OrientedBox(0.0, 0.0, 0.0, 0.0, 1.0)


_coord = st.floats(-50.0, 50.0)
_size = st.floats(0.1, 25.0)
_angle = st.floats(-4.0, 4.0)


@settings(max_examples=200, deadline=None)
@given(_coord, _coord, _angle, _size, _size, _coord, _coord, _angle, _size, _size)
def test_gap_never_exceeds_centre_distance_bound(  # type: ignore[no-untyped-def]
    ax, ay, ah, al, aw, bx, by, bh, bl, bw
) -> None:
    a, b = [ax, ay, ah, al, aw], [bx, by, bh, bl, bw]
    g = box_gap(a, b)
    centre = math.hypot(bx - ax, by - ay)
    lower = centre - 0.5 * math.hypot(al, aw) - 0.5 * math.hypot(bl, bw)
    upper = centre - 0.5 * min(al, aw) - 0.5 * min(bl, bw)  # inscribed circles
    assert g >= min(lower, 0.0) - 1e-9 or g <= 0.0
    assert g <= max(upper, 0.0) + 1e-9
    assert g == pytest.approx(box_gap(b, a), abs=1e-12)


def test_a_trailer_overlap_at_one_step_is_flagged_there_only() -> None:
    """Issue 14 acceptance 2 at the geometry level: a car beside the second semitrailer of an
    A-double overlaps it by 0.1 m at one step; the tractor is clear all the time."""
    t = np.arange(201) * 0.05
    lengths, backs = (6.0, 13.6, 2.5, 13.6), (0.0, 4.5, 18.6, 19.6)
    units = np.zeros((t.size, 4, 5))
    for u, (length, back) in enumerate(zip(lengths, backs, strict=True)):
        units[:, u, 0] = 20.0 * t - back - 0.5 * length
        units[:, u, 3], units[:, u, 4] = length, 2.55
    car = np.zeros((t.size, 1, 5))
    car[:, 0, 0] = units[:, 3, 0]  # alongside the second semitrailer
    car[:, 0, 1] = -(0.5 * 2.55 + 0.5 * 1.8 + 1.0)  # 1 m to its right
    car[:, 0, 3], car[:, 0, 4] = 4.6, 1.8
    car[120, 0, 1] = -(0.5 * 2.55 + 0.5 * 1.8 - 0.1)  # 0.1 m into it at step 120
    gaps, index = nearest_users(units, car)
    assert np.flatnonzero(gaps[:, 3] <= 0.0).tolist() == [120]
    assert gaps[120, 3] == pytest.approx(-0.1, abs=1e-12)
    assert np.all(gaps[:, :3] > 0.0) and np.all(gaps[:, 0] > 10.0)
    np.testing.assert_allclose(np.delete(gaps[:, 3], 120), 1.0, atol=1e-12)
    assert index[120, 3] == 0


def test_batch_broad_phase_equals_checking_every_pair() -> None:
    """The broad phase of :func:`nearest_users_batch` (circumscribed circles against the best
    gap so far) skips only pairs that cannot be nearest: the gaps and the nearest user equal
    the least and first argmin of every pair's exact gap (:func:`pairwise_gaps`), bit for bit,
    on scenes with overlaps, near misses and far users."""
    rng = np.random.default_rng(7)
    n_c, n_t, n_u, n_n = 5, 30, 4, 25
    units = _random_boxes(rng, n_c * n_t * n_u, 30.0).reshape(n_c, n_t, n_u, 5)
    users = _random_boxes(rng, n_t * n_n, 60.0).reshape(n_t, n_n, 5)
    users[:, 3] = users[:, 2]  # a duplicate user: ties go to the lower index
    gaps, nearest = nearest_users_batch(units, users)
    assert np.any(gaps < 0.0) and np.any(gaps > 5.0)
    for c in range(n_c):
        every = pairwise_gaps(units[c], users)
        np.testing.assert_array_equal(gaps[c], every.min(axis=2))
        np.testing.assert_array_equal(nearest[c], every.argmin(axis=2))
        single, index = nearest_users(units[c], users)
        np.testing.assert_array_equal(gaps[c], single)
        np.testing.assert_array_equal(nearest[c], index)
    empty, none = nearest_users_batch(units, np.zeros((n_t, 0, 5)))
    assert np.all(np.isinf(empty)) and np.all(none == -1)
    with pytest.raises(RoadtrainValidationError, match="users.shape"):
        nearest_users_batch(units, users[:-1])


def test_batch_gaps_of_a_vehicle_in_traffic_equal_every_pair_and_nan_gives_no_gap() -> None:
    """A 4-unit vehicle driving through a queue of cars (the TSP case, where the vehicle-wide
    bound skips most users): bit for bit the least of every pair's gap and its first argmin.
    Steps where the vehicle's boxes are NaN (a diverged candidate) give ``+inf`` and -1."""
    from roadtrain.geometry import min_gaps_batch_kernel

    rng = np.random.default_rng(11)
    n_c, n_t, n_n = 3, 60, 24
    t = np.arange(n_t) * 0.5
    units = np.zeros((n_c, n_t, 4, 5))
    for u, (back, length) in enumerate([(0.0, 6.0), (7.0, 13.6), (21.0, 3.0), (25.0, 13.6)]):
        units[:, :, u, 0] = 22.0 * t[None, :] - back
        units[:, :, u, 1] = (
            np.linspace(0.0, 3.5, n_t)[None, :] * np.array([0.0, 1.0, -1.0])[:, None]
        )
        units[:, :, u, 2] = rng.normal(0.0, 0.05, (n_c, n_t))
        units[:, :, u, 3] = length
        units[:, :, u, 4] = 2.55
    users = np.zeros((n_t, n_n, 5))
    start = rng.uniform(-200.0, 600.0, n_n)
    speed = rng.uniform(15.0, 30.0, n_n)
    users[:, :, 0] = start[None, :] + speed[None, :] * t[:, None]
    users[:, :, 1] = rng.choice([-3.5, 0.0, 3.5], n_n)[None, :]
    users[:, :, 3] = rng.uniform(4.0, 18.0, n_n)[None, :]
    users[:, :, 4] = 2.0
    units[1, 40:] = np.nan
    gaps = np.empty((n_c, n_t, 4))
    nearest = np.empty((n_c, n_t, 4), dtype=np.int64)
    min_gaps_batch_kernel(units, users, gaps, nearest)
    assert np.any(gaps < 0.0) and np.any(gaps > 20.0)
    for c in range(n_c):
        steps = slice(0, 40) if c == 1 else slice(None)
        every = pairwise_gaps(units[c, steps], users[steps])
        np.testing.assert_array_equal(gaps[c, steps], every.min(axis=2))
        np.testing.assert_array_equal(nearest[c, steps], every.argmin(axis=2))
    assert np.all(np.isinf(gaps[1, 40:])) and np.all(nearest[1, 40:] == -1)
