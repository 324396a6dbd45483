"""The thesis fig. 5.2 curve with the three objectives (issue 12, acceptance 2 and 3).

* opt 1 (min-time) takes the shortest time, opt 3 (min-jerk) the lowest jerk and has the
  roundest G-g diagram (roundness: hull over bounding-box area, nearest pi/4, ``roadtrain.ocp.gg``).
  The thesis also implies opt 1 is the squarest; here it is not (measured R = 0.67, 0.69, 0.75
  for opt 1, 2, 3 with 30 intervals): with the last unit's lateral acceleration limit (0.3 g)
  binding close to the 80 km/h speed limit, the min-time drive barely brakes (a_x >= -1.1 m/s^2),
  so its diagram is a narrow wedge, not a square. Forcing braking (entry = exit = 80 km/h, a
  0.2 g last-unit limit so that the curve speed is the drivers' ~60 km/h) makes opt 1 an L,
  R = 0.51-0.54: it brakes on the straight, then corners, because the binding limit is the last
  unit's a_y alone (docs/optimal-control.md, "The thesis's setup"). Not asserted.
* every solved trajectory, re-simulated open loop with the compiled simulation kernel from the
  optimiser's inputs, keeps its own constraints within tolerance: 0.1 m of lane (the open-loop
  drift of a 10 m grid over 300 m; min-time rides on the lane border) and 3 % of the friction
  and lateral-acceleration limits.
"""

from __future__ import annotations

import pytest

pytest.importorskip("casadi")

from roadtrain.models import OneTrackModel  # noqa: E402
from roadtrain.ocp import CorneringOptions, CorneringProblem, Objective, thesis_curve  # noqa: E402
from roadtrain.ocp.gg import distance_from_round, roundness  # noqa: E402
from roadtrain.ocp.resimulate import resimulate  # noqa: E402
from roadtrain.parameter_sets import load_combination  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def solved() -> tuple[CorneringProblem, dict[Objective, object]]:
    model = OneTrackModel(load_combination("a_double_6x4"))
    options = CorneringOptions(entry_speed=16.67, min_mean_speed=16.67, intervals=30)
    problem = CorneringProblem(model, thesis_curve(), options)
    return problem, {objective: problem.solve(objective) for objective in Objective}


def test_objectives_order_as_the_thesis_implies(solved) -> None:  # type: ignore[no-untyped-def]
    _, sols = solved
    t1, t2, t3 = (sols[o].final_time for o in Objective)
    j1, j2, j3 = (sols[o].jerk_integral() for o in Objective)
    r1, r2, r3 = (roundness(*sols[o].outputs["front_axle_acc"]) for o in Objective)
    assert t1 < t2 and t1 < t3
    assert j3 < j2 < j1
    # opt 3 roundest (nearest an ellipse's pi/4)
    assert distance_from_round(r3) < distance_from_round(r1)
    assert distance_from_round(r3) < distance_from_round(r2)


@pytest.mark.parametrize("objective", list(Objective))
def test_resimulated_trajectory_keeps_its_constraints(solved, objective) -> None:  # type: ignore[no-untyped-def]
    problem, sols = solved
    check = resimulate(problem, sols[objective])
    assert check.offset_error < 0.1
    assert check.satisfied(sols[objective], lane=0.1, relative=0.03), check
