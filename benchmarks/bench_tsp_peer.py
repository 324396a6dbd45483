"""The peer of ``bench_tsp.py``: the CommonRoad reactive planner's ``plan()`` (issue 14).

A 3-lane straight highway (3.5 m lanes, 1 km) with 20 cars at constant velocity, the ego car
in the middle lane at 22 m/s; the planner samples quintic/quartic Frenet trajectories and checks
each against the cars' boxes (one box for the ego car). Prints the median ``plan()`` time for a
6 s (its default) and a 10 s horizon at its default 0.1 s step.

It needs ``commonroad-reactive-planner`` (the ``bench`` extra), which pins numpy and
commonroad-io versions of its own: run it in an environment of its own, e.g.::

    python3 -m venv /tmp/crpvenv && /tmp/crpvenv/bin/pip install commonroad-reactive-planner
    /tmp/crpvenv/bin/python benchmarks/bench_tsp_peer.py [--repeats 10]

``bench_tsp.py --peer-python /tmp/crpvenv/bin/python`` runs it and prints the ratio. No
roadtrain import here (the planner's environment does not have roadtrain's dependencies).
"""

from __future__ import annotations

import argparse
import json
import logging
import time

import numpy as np


def _scenario(n_cars: int, seed: int, horizon_steps: int):  # type: ignore[no-untyped-def]
    from commonroad.common.util import Interval
    from commonroad.geometry.shape import Rectangle
    from commonroad.planning.goal import GoalRegion
    from commonroad.planning.planning_problem import PlanningProblem
    from commonroad.prediction.prediction import TrajectoryPrediction
    from commonroad.scenario.lanelet import Lanelet, LaneletNetwork
    from commonroad.scenario.obstacle import DynamicObstacle, ObstacleType
    from commonroad.scenario.scenario import Scenario
    from commonroad.scenario.state import CustomState, InitialState
    from commonroad.scenario.trajectory import Trajectory

    dt, length, width = 0.1, 1000.0, 3.5
    scenario = Scenario(dt)
    net = LaneletNetwork()
    xs = np.linspace(0.0, length, 101)
    for k in range(3):  # lanes right (k = 0) to left
        right = np.stack([xs, np.full_like(xs, k * width)], axis=1)
        left = np.stack([xs, np.full_like(xs, (k + 1) * width)], axis=1)
        centre = 0.5 * (right + left)
        net.add_lanelet(
            Lanelet(
                left_vertices=left,
                center_vertices=centre,
                right_vertices=right,
                lanelet_id=k + 1,
                adjacent_left=k + 2 if k < 2 else None,
                adjacent_left_same_direction=True if k < 2 else None,
                adjacent_right=k if k > 0 else None,
                adjacent_right_same_direction=True if k > 0 else None,
            )
        )
    scenario.add_objects(net)
    rng = np.random.default_rng(seed)
    placed = 0
    while placed < n_cars:
        lane = int(rng.integers(0, 3))
        x0 = float(rng.uniform(0.0, 900.0))
        if abs(x0 - 200.0) < 60.0:
            continue  # the ego's surroundings are free now (a situation it can plan in)
        v = float(rng.uniform(20.0, 28.0))
        y = (lane + 0.5) * width
        states = [
            CustomState(position=np.array([x0 + v * dt * i, y]), orientation=0.0, velocity=v,
                        time_step=i)
            for i in range(1, horizon_steps + 2)
        ]  # fmt: skip
        shape = Rectangle(4.5, 1.8)
        obstacle = DynamicObstacle(
            obstacle_id=scenario.generate_object_id(),
            obstacle_type=ObstacleType.CAR,
            obstacle_shape=shape,
            initial_state=InitialState(
                position=np.array([x0, y]),
                orientation=0.0,
                velocity=v,
                acceleration=0.0,
                yaw_rate=0.0,
                slip_angle=0.0,
                time_step=0,
            ),  # fmt: skip
            prediction=TrajectoryPrediction(Trajectory(1, states), shape),
        )
        scenario.add_objects(obstacle)
        placed += 1
    ego = InitialState(position=np.array([200.0, 1.5 * width]), orientation=0.0, velocity=22.0,
                       acceleration=0.0, yaw_rate=0.0, slip_angle=0.0, time_step=0)  # fmt: skip
    goal = GoalRegion([CustomState(time_step=Interval(horizon_steps, horizon_steps + 50))])
    problem = PlanningProblem(1000, ego, goal)
    reference = np.stack([np.linspace(0.0, length, 201), np.full(201, 1.5 * width)], axis=1)
    return scenario, problem, reference


def plan_times(
    horizon: float, repeats: int, n_cars: int = 20, seed: int = 0, *, multiproc: bool = False
) -> tuple[list[float], int]:
    """Wall times [s] of ``repeats`` calls of ``plan()`` over ``horizon`` [s], and the number
    of trajectories it sampled in the last call. ``multiproc``: the planner's own default
    (6 worker processes for the kinematic checks), else one process."""
    from commonroad_clcs.config import CLCSParams
    from commonroad_rp.reactive_planner import ReactivePlanner
    from commonroad_rp.state import ReactivePlannerState
    from commonroad_rp.utility.config import ReactivePlannerConfiguration
    from commonroad_rp.utility.utils_coordinate_system import CoordinateSystem

    logging.getLogger("RP_LOGGER").setLevel(logging.ERROR)
    steps = int(round(horizon / 0.1))
    scenario, problem, reference = _scenario(n_cars, seed, steps)
    config = ReactivePlannerConfiguration()
    config.planning.time_steps_computation = steps
    config.planning.__post_init__()
    config.debug.multiproc = multiproc
    config.update(scenario=scenario, planning_problem=problem)
    planner = ReactivePlanner(config)
    # default curvilinear-frame parameters given explicitly (commonroad-clcs 2025.2 no longer
    # fills them in for the planner's 2025.1 wrapper)
    planner.set_reference_path(
        coordinate_system=CoordinateSystem(reference, clcs_params=CLCSParams())
    )
    ego = problem.initial_state
    # the planner's state sits on the rear axle (its create_from_initial_state trips over
    # commonroad-io 2024.3's slotted states, so it is built here)
    x0 = ReactivePlannerState(
        position=ego.position - np.array([config.vehicle.wb_rear_axle, 0.0]),
        orientation=0.0, velocity=float(ego.velocity), acceleration=0.0, yaw_rate=0.0,
        steering_angle=0.0, time_step=0,
    )  # fmt: skip
    out = []
    for _ in range(repeats):
        planner.reset(initial_state_cart=x0, collision_checker=planner.collision_checker)
        planner.set_desired_velocity(25.0, x0.velocity)
        tic = time.perf_counter()
        result = planner.plan()
        out.append(time.perf_counter() - tic)
        if result is None or result[0] is None:
            raise RuntimeError(
                f"the reactive planner found no trajectory: {planner.infeasible_reason_dict}, "
                f"collisions {planner.infeasible_count_collision}, samples "
                f"{planner.total_count_samples}"
            )
    return out, int(planner.total_count_samples)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--json", action="store_true", help="one JSON line of medians [ms]")
    args = ap.parse_args()
    medians = {}
    for multiproc in (False, True):
        for horizon in (6.0, 10.0):
            times, samples = plan_times(horizon, args.repeats, multiproc=multiproc)
            key = f"{horizon:g} s, {'6 worker processes' if multiproc else 'one process'}"
            medians[key] = float(np.median(times) * 1e3)
            medians[f"samples {key}"] = samples
    if args.json:
        print(json.dumps(medians))
    else:
        for key, value in medians.items():
            if not key.startswith("samples"):
                print(
                    f"reactive planner plan(), {key}, 20 cars: median {value:.1f} ms "
                    f"({medians['samples ' + key]} trajectories sampled)"
                )


if __name__ == "__main__":
    main()
