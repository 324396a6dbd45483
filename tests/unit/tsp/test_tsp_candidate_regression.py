"""Issue 14: the candidate stage's speed work changes no decision and no margin.

The safety campaign's results were made with main's code at 21ca3fd (before the candidate
kernel lost its atomic reference counting and the Python around it was trimmed). The figures
below were recorded with that code (``PYTHONPATH=/work/main/src``: three ``random-highway-v2``
seeds driven for 3 s by :func:`roadtrain.tsp.scenarios.run`, the default configuration; per
seed the chosen manoeuvre of every cycle, the least logged margin of every constraint over all
cycles and candidates, the least ground-truth gap and road margin, and the plant state at the
last cycle), printed with ``repr``. The present code must reproduce them: bit for bit was the
aim, 1e-12 relative is the tolerance for a changed operation order (issue 14's rule), and the
decisions must be identical.
"""

from __future__ import annotations

import numpy as np
import pytest

from roadtrain.tsp.constraints import CONSTRAINTS
from roadtrain.tsp.scenarios import random_scenario, run

#: seed -> (chosen manoeuvres as runs, least gap [m], least road margin [m], least margins by
#: constraint, plant state at the last cycle); recorded with main at 21ca3fd
MAIN = {
    0: (
        [("follow", 30)],
        0.9624999999999999,
        3.9749999999999996,
        {
            "lateral_acceleration": 2.050921970464936,
            "road_edge": 0.38543935522123074,
            "lane_corridor": 0.38543935522123074,
            "traffic_gap": -3.0477410846991884,
            "steering_angle": 0.5963368049538885,
            "steering_rate": 0.49470056574363,
            "friction": 0.3627016355412027,
            "follower_braking": 2.0,
            "lag_gap": -1.1696832037827969,
        },
        [
            658.3019836677611,
            -5.25,
            0.0,
            0.0,
            0.0,
            0.0,
            20.15440798798297,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
        ],  # fmt: skip
    ),
    1: (
        [("lane-change-right", 1), ("follow", 29)],
        43.32269051377863,
        3.5250237939236957,
        {
            "lateral_acceleration": 0.5748597741899912,
            "road_edge": 0.4292933301557387,
            "lane_corridor": -0.6733239398314224,
            "traffic_gap": -1.5010904263268907,
            "steering_angle": 0.5886107870424512,
            "steering_rate": 0.45560827983862995,
            "friction": 0.3626862289234747,
            "follower_braking": 2.0,
            "lag_gap": 0.0628934373975143,
        },
        [
            671.8714092719298,
            -5.656078953127669,
            -0.023736021182048702,
            -0.003414863541119511,
            -0.005142064344012212,
            -0.008123251153290137,
            23.08151229793427,
            0.09385927266962352,
            -0.008146260394477694,
            0.006509344857335218,
            0.004728585395164492,
            -0.004186074308716586,
        ],  # fmt: skip
    ),
    4: (
        [("lane-change-left", 1), ("follow", 29)],
        31.723515621988742,
        0.47393444357797954,
        {
            "lateral_acceleration": 0.7672245537914786,
            "road_edge": -0.1408572582273635,
            "lane_corridor": -0.7592481539346716,
            "traffic_gap": -2.780067255399331,
            "steering_angle": 0.5866294300868568,
            "steering_rate": 0.44736848772571763,
            "friction": 0.362639759879291,
            "follower_braking": 2.0,
            "lag_gap": 1.5811383641429666,
        },
        [
            663.9673978765557,
            -8.318540363352438,
            0.02748504373085335,
            0.0054392198140369215,
            0.006657113115338633,
            0.008430876995198858,
            21.58805259252639,
            -0.09664846859023545,
            0.012128795582974767,
            -0.005692635842869849,
            -0.0028433822396747212,
            0.005683571768146452,
        ],  # fmt: skip
    ),
}


def _runs(chosen: tuple[str, ...]) -> list[tuple[str, int]]:
    out: list[tuple[str, int]] = []
    for m in chosen:
        if out and out[-1][0] == m:
            out[-1] = (m, out[-1][1] + 1)
        else:
            out.append((m, 1))
    return out


@pytest.mark.parametrize("seed", sorted(MAIN))
def test_random_highway_v2_decisions_and_margins_equal_main(seed: int) -> None:
    chosen, gap, road, least, final = MAIN[seed]
    res = run(random_scenario("v2", seed), duration=3.0)
    assert _runs(res.chosen) == chosen
    assert float(np.min(res.actual_gap)) == pytest.approx(gap, rel=1e-12, abs=1e-12)
    assert float(np.min(res.actual_road_margin)) == pytest.approx(road, rel=1e-12, abs=1e-12)
    assert set(least) == set(CONSTRAINTS)
    for name, value in least.items():
        got = min(r[f"margin_{name}"] for r in res.log)
        assert got == pytest.approx(value, rel=1e-12, abs=1e-12), name
    np.testing.assert_allclose(res.states[-1], final, rtol=1e-12, atol=1e-12)
