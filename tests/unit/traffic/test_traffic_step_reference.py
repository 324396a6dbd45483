"""The faster traffic step reproduces the step it replaced, and its parts equal their references.

``tests/reference/traffic/step_reference.npz`` holds the states of two seeded scenes every 100
steps over 1000 steps, written with the step of commit ``cdf3b1e`` (a full ``argsort`` per step,
the IDM evaluated whole for every leader, one compiled call per step): a dense ring with many
lane changes, and an open road with a subject LVC and every kind of scripted event. The current
step (order kept from step to step, free-road term and braking scale computed once, several steps
per compiled call) must give the same states.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadtrain.road import highway
from roadtrain.traffic import Boundary, EmulatedTraffic, SubjectVehicle, random_population
from roadtrain.traffic.idm import idm_formula
from roadtrain.traffic.neighbours import sort_by_station

_REFERENCE = Path(__file__).parents[2] / "reference" / "traffic"
sys.path.insert(0, str(_REFERENCE))
import make_step_reference as scenes  # noqa: E402

sys.path.remove(str(_REFERENCE))


@pytest.mark.parametrize("scene", ["ring", "open"])
def test_step_reproduces_the_reference_states_over_1000_steps(scene: str) -> None:
    want = np.load(_REFERENCE / "step_reference.npz")
    make = scenes.ring_scene if scene == "ring" else scenes.open_scene
    got = scenes.record(*make())
    for field in scenes.FIELDS:
        ref = want[f"{scene}_{field}"]
        if ref.dtype.kind == "f":
            np.testing.assert_allclose(got[field], ref, rtol=0.0, atol=1e-12, err_msg=field)
        else:
            np.testing.assert_array_equal(got[field], ref, err_msg=field)
    # the scene exercised what it is for: lane changes (and, open, events and leavers)
    assert np.count_nonzero(np.diff(want[f"{scene}_lane"], axis=0)) > 100


def _ring(n: int = 120) -> EmulatedTraffic:
    road = highway(4, seed=1, length=6000.0)
    return EmulatedTraffic(road, random_population(road, n, 3), dt=0.1, boundary=Boundary.RING)


@pytest.mark.parametrize("with_subject", [False, True])
def test_run_in_one_call_equals_single_steps(with_subject: bool) -> None:
    a, b = _ring(), _ring()
    subject = None
    if with_subject:
        road = a.road
        d = float(road.lane_centre_offset(-3, 0.0))
        subject = SubjectVehicle.on_road(road.reference_line, s=500.0, d=d, speed=20.0,
                                         lengths=(6.0, 13.6, 2.5, 13.6))  # fmt: skip
    a.run(400, subject)
    for _ in range(400):
        b.step(subject)
    assert a.steps == b.steps == 400
    assert a.time == pytest.approx(b.time, abs=1e-12)
    for field in scenes.FIELDS:
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.integers(0, 40), min_size=0, max_size=80),  # coarse stations: many ties
    st.randoms(use_true_random=False),
)
def test_incremental_sort_equals_the_stable_argsort(coarse: list[int], rnd) -> None:  # type: ignore[no-untyped-def]
    stations = np.array(coarse, dtype=float) * 2.5
    order = np.arange(stations.size, dtype=np.int64)
    rnd.shuffle(order)  # any starting order (the previous step's is almost sorted)
    sort_by_station(stations, order)
    np.testing.assert_array_equal(order, np.argsort(stations, kind="stable"))
    # and from the sorted order after small moves
    stations += np.array([rnd.uniform(-3.0, 3.0) for _ in range(stations.size)])
    sort_by_station(stations, order)
    np.testing.assert_array_equal(order, np.argsort(stations, kind="stable"))


def test_idm_formula_equals_the_one_line_formula_bit_for_bit() -> None:
    """The split free-road term and braking scale change no bit (eq. 11.17-11.18 in one line)."""
    rng = np.random.default_rng(5)
    v, gap, dv = rng.uniform(0, 40, 500), rng.uniform(0.5, 300, 500), rng.uniform(-10, 10, 500)
    v0, th, s0, a, b, delta = 33.0, 1.4, 2.1, 1.2, 1.7, 4.0
    s_star = s0 + np.maximum(0.0, v * th + v * dv / (2.0 * np.sqrt(a * b)))
    one_line = a * (1.0 - (v / v0) ** delta - (s_star / gap) ** 2)
    np.testing.assert_array_equal(idm_formula(v, gap, dv, v0, th, s0, a, b, delta), one_line)
