"""Benchmark: the cost of the lag-gap constraint (``roadtrain.tsp.lag_gap``) in one TSP cycle.

The situation of ``bench_tsp.py`` (the A-double, 20 road users on three lanes, 10 s at 0.05 s,
every candidate). Times, interleaved in one process, the whole cycle and the lag-gap margins of
its candidates alone (the kernel call as the predictor makes it), and prints the medians and the
share of the cycle.

Run::

    PYTHONPATH=src python benchmarks/bench_tsp_lag_gap.py [--repeats 200]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bench_tsp import situation
from roadtrain.driver import RoadSamples, straight_road
from roadtrain.driver import kernel as K
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.tsp import TrafficSituationPredictor
from roadtrain.tsp.lag_gap import lag_gap_margins


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    road = straight_road(3, length=3000.0)
    samples = RoadSamples.from_road(road)
    model = OneTrackModel(load_combination("a_double_6x4"))
    predictor = TrafficSituationPredictor(model, samples)
    x, state, users, _, _ = situation(3, model, samples, road, predictor)
    cycle = predictor.predict(x, state, users)  # compile
    win, _ = predictor.window(state, float(x[model.nq]))
    target = win.lane_ids[int(state[K.S_TARGET])]
    base = predictor.driver_row(win, target, users.leads)
    names = [c.manoeuvre.value for c in cycle.candidates]
    targets = cycle.next_states[:, K.S_TARGET].astype(np.int64)  # each candidate's final lane
    args_lag = (base, cycle.boxes, users.boxes, users.speed, targets, 0.83, users.time_gap)
    lag_gap_margins(*args_lag)
    t_cycle, t_lag = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        predictor.predict(x, state, users)
        t1 = time.perf_counter()
        lag_gap_margins(*args_lag)
        t2 = time.perf_counter()
        t_cycle.append(t1 - t0)
        t_lag.append(t2 - t1)
    c, lag = float(np.median(t_cycle)), float(np.median(t_lag))
    print(
        f"{len(names)} candidates, {users.n_boxes} road-user boxes, {cycle.boxes.shape[1]} steps: "
        f"cycle median {c * 1e3:.2f} ms, lag-gap margins median {lag * 1e3:.3f} ms "
        f"({100.0 * lag / c:.1f} % of the cycle)"
    )


if __name__ == "__main__":
    main()
