"""Benchmark: the cost of the campaign's judgements and the LTR replay beside one TSP cycle.

Per cycle, interleaved in one process (this machine is shared: medians and ratios): the TSP
cycle itself (``TrafficSituationPredictor.predict``, the A-double, 20 road users, 10 s at
0.05 s), the tractor-box-only judgement of that cycle (:mod:`roadtrain.tsp.tractor_only`), and
the replay of the chosen candidate on the two-track model with its load transfer ratio
(:mod:`roadtrain.tsp.ltr`).

Run::

    PYTHONPATH=src python benchmarks/bench_tsp_checks.py [--repeats 30]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from roadtrain.driver import RoadSamples, TwoPointDriver, straight_road
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.traffic import EmulatedTraffic, random_population
from roadtrain.tsp import TrafficSituationPredictor, TSPConfig, forecast_users
from roadtrain.tsp.ltr import LoadTransferCheck
from roadtrain.tsp.tractor_only import judge_tractor_only


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args()
    road = straight_road(3, length=3000.0)
    samples = RoadSamples.from_road(road)
    model = OneTrackModel(load_combination("a_double_6x4"))
    cfg = TSPConfig()
    tsp = TrafficSituationPredictor(model, samples, config=cfg)
    x0 = TwoPointDriver(model, samples, lane_id=-2).vehicle_state(22.0, station=300.0)
    state = tsp.initial_driver_state(-2, x0)
    pop = random_population(road, 20, 7, s_range=(0.0, 1500.0))
    traffic = EmulatedTraffic(road, pop, dt=0.1)
    users = forecast_users(traffic.snapshot(), traffic.table, samples, horizon=cfg.horizon,
                           dt=cfg.dt, subject_front=310.0)  # fmt: skip
    ltr = LoadTransferCheck(model, dt=cfg.dt)
    cycle = tsp.predict(x0, state, users)  # compile / warm up
    ltr(0.0, cycle)
    judge_tractor_only(cycle, cfg.gap_margin)
    t_cycle, t_judge, t_ltr = [], [], []
    for _ in range(args.repeats):
        tic = time.perf_counter()
        cycle = tsp.predict(x0, state, users)
        t_cycle.append(time.perf_counter() - tic)
        tic = time.perf_counter()
        judge_tractor_only(cycle, cfg.gap_margin)
        t_judge.append(time.perf_counter() - tic)
        tic = time.perf_counter()
        ltr(0.0, cycle)
        t_ltr.append(time.perf_counter() - tic)
    stages = (("cycle", t_cycle), ("tractor-only judgement", t_judge), ("LTR replay", t_ltr))
    med = {k: float(np.median(v)) * 1e3 for k, v in stages}
    for name, value in med.items():
        print(f"{name:24s} median {value:8.3f} ms   ratio to the cycle {value / med['cycle']:.3f}")
    print(f"chosen: {cycle.chosen.manoeuvre.value}; peak LTR per group of its replay: "
          f"{ltr.replays[-1].peak.round(4).tolist()}")  # fmt: skip


if __name__ == "__main__":
    main()
