"""Benchmark: one traffic situation prediction cycle, and 64 situations in one batch (issue 14).

One cycle: the A-double with the two-point driver, >= 6 candidates over a 10 s horizon at a
0.05 s step (Heun's rule, the default; RK4 timed beside it), 20 surrounding road users
predicted (constant acceleration, a box per unit), every unit's body against every user's box
and every body corner and axle end against the lane and road edges at every step, then the
choice. Prints the median and 99th percentile of the cycle, the share of each stage, and cycles
per second for 64 independent situations in one batch.

Run::

    PYTHONPATH=src python benchmarks/bench_tsp.py [--repeats 50] [--peer-python PYTHON]

The serial (default) and threaded cycles, with Heun's rule (default) and RK4, and the
conditioned-IDM traffic model are timed interleaved in one process. The peer (CommonRoad
reactive planner, ``commonroad_rp``, the ``bench`` extra) is timed beside it when importable,
or through ``--peer-python`` in an environment of its own (``bench_tsp_peer.py``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from roadtrain.driver import RoadSamples, TwoPointDriver, straight_road
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.traffic import EmulatedTraffic, random_population
from roadtrain.tsp import (
    Integrator,
    Situation,
    TrafficModel,
    TrafficSituationPredictor,
    TSPConfig,
    forecast_users,
)


def situation(seed: int, model, samples, road, predictor):  # type: ignore[no-untyped-def]
    """A random 3-lane situation with 20 road users around the subject (at station 500 m)."""
    pop = random_population(road, 20, seed, s_range=(300.0, 1400.0))
    keep = np.abs(pop.s - 510.0) > 40.0
    from roadtrain.tsp.scenarios import _subset

    pop = _subset(pop, keep)
    traffic = EmulatedTraffic(road, pop, dt=0.1)
    driver = TwoPointDriver(model, samples, lane_id=-2)
    x = driver.vehicle_state(22.0, station=500.0)
    state = predictor.initial_driver_state(-2, x)
    snap = traffic.snapshot()
    users = forecast_users(
        snap, traffic.table, samples, horizon=10.0, dt=0.05, subject_front=503.0, time_gap=0.5
    )
    return x, state, users, snap, traffic


def ebrake_vs_maintain(model, samples, *, repeats: int) -> None:  # type: ignore[no-untyped-def]
    """Cost of an emergency-brake candidate (stops after ~4 s, then stands) against a
    maintain-lane one, 6 of each, 10 s at 0.05 s (issue 14 prerequisite 4)."""
    from roadtrain.driver import DriverMode, ModeSchedule
    from roadtrain.driver.controller import run_rows

    out = {}
    for mode in (DriverMode.MAINTAIN_LANE, DriverMode.EMERGENCY_BRAKE):
        d = TwoPointDriver(model, samples, lane_id=-2, schedule=ModeSchedule.of((0.0, mode)))
        rows = np.stack([d.params()] * 6)
        x0 = np.stack([d.vehicle_state(22.0)] * 6)
        ts = []
        for _ in range(repeats):
            st = np.stack([d.initial_state()] * 6)
            t0 = time.perf_counter()
            run_rows(model, rows, x0, st, duration=10.0, dt=0.05, parallel=False,
                     integrator=TSPConfig().integrator)  # fmt: skip
            ts.append(time.perf_counter() - t0)
        out[mode.name] = float(np.median(ts))
    ratio = out["EMERGENCY_BRAKE"] / out["MAINTAIN_LANE"]
    print(
        f"6 candidates, 10 s: maintain {out['MAINTAIN_LANE'] * 1e3:.1f} ms, emergency brake "
        f"{out['EMERGENCY_BRAKE'] * 1e3:.1f} ms (x{ratio:.2f}; standstill lock)"
    )


def candidate_kernel(predictor, x, state, users, *, repeats: int):  # type: ignore[no-untyped-def]
    """The candidates' one kernel call alone, serial against numba's ``prange`` threads,
    interleaved: wall time (median, min) and CPU time of the process (both threads), so that a
    loaded machine shows whether the threads add work or only wait."""
    import os

    from roadtrain.driver.controller import run_rows
    from roadtrain.tsp import Situation

    cfg = predictor.config
    _, _, rows, states, x0s, _ = predictor._prepare(Situation(x, state, users))
    wall: dict[bool, list[float]] = {False: [], True: []}
    cpu: dict[bool, list[float]] = {False: [], True: []}

    def run(parallel: bool) -> None:
        run_rows(
            predictor.system, rows, x0s, states.copy(), duration=cfg.horizon, dt=cfg.dt,
            parallel=parallel, integrator=cfg.integrator, snapshot_step=cfg.cycle_steps,
        )  # fmt: skip

    run(False), run(True)  # compile
    for _ in range(repeats):
        for parallel in (False, True):
            c0, t0 = time.process_time(), time.perf_counter()
            run(parallel)
            wall[parallel].append(time.perf_counter() - t0)
            cpu[parallel].append(time.process_time() - c0)
    for parallel, name in ((False, "serial"), (True, "prange")):
        w, c = np.array(wall[parallel]) * 1e3, np.array(cpu[parallel]) * 1e3
        print(f"candidate kernel ({name}, {len(rows)} candidates): wall median {np.median(w):.2f} "
              f"ms, min {np.min(w):.2f} ms; CPU median {np.median(c):.2f} ms")  # fmt: skip
    print("  (process CPU counts numba's worker threads, which spin a while after a prange "
          "call: the serial call after one is charged for them)")  # fmt: skip
    ratio = np.median(wall[False]) / np.median(wall[True])
    print(f"  serial / prange wall ratio {ratio:.2f} (load average {os.getloadavg()[0]:.1f})")


def _cycle(predictor, x, state, snap, traffic, samples, repeats):  # type: ignore[no-untyped-def]
    """Times of whole cycles (traffic prediction + predict) and of each stage [s]."""
    cycle: list[float] = []
    stages: dict[str, list[float]] = {
        "candidates": [],
        "traffic prediction": [],
        "constraints": [],
        "choice": [],
    }
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        users = forecast_users(
            snap, traffic.table, samples, horizon=10.0, dt=0.05, subject_front=503.0, time_gap=0.5
        )
        t1 = time.perf_counter()
        result = predictor.predict(x, state, users)
        t2 = time.perf_counter()
        cycle.append(t2 - t0)
        stages["traffic prediction"].append(t1 - t0)
        for k, v in result.timings.items():
            stages.setdefault(k, []).append(v)
    return np.array(cycle), stages, result, users


def _print_cycle(title, cycle, stages):  # type: ignore[no-untyped-def]
    c = cycle * 1e3
    print(f"{title}: median {np.median(c):.2f} ms   p99 {np.percentile(c, 99):.2f} ms   "
          f"min {np.min(c):.2f} ms   (target median <= 4 ms)")  # fmt: skip
    total = sum(np.median(v) for v in stages.values())
    for k, v in stages.items():
        print(f"  {k:20s} {np.median(v) * 1e3:7.2f} ms  {100 * np.median(v) / total:5.1f} %")


def peer(python: str, repeats: int) -> dict[str, float] | None:
    """Medians [ms] of the reactive planner's ``plan()`` from ``bench_tsp_peer.py`` run by the
    interpreter ``python`` (an environment with ``commonroad-reactive-planner``)."""
    import json
    import pathlib
    import subprocess

    script = pathlib.Path(__file__).with_name("bench_tsp_peer.py")
    done = subprocess.run(
        [python, str(script), "--json", "--repeats", str(repeats)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    for line in reversed(done.stdout.splitlines()):
        if line.startswith("{"):
            return dict(json.loads(line))
    print(f"peer: {python} {script.name} failed: {done.stderr.strip().splitlines()[-1:]}")
    return None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=50)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument(
        "--peer-python",
        default=None,
        help="interpreter of an environment with commonroad-reactive-planner (the bench extra)",
    )
    args = ap.parse_args()
    import os

    print(f"load average at start: {os.getloadavg()[0]:.2f}")
    model = OneTrackModel(load_combination("a_double_6x4"))
    road = straight_road(3, length=3000.0)
    samples = RoadSamples.from_road(road)
    predictor = TrafficSituationPredictor(model, samples, config=TSPConfig())
    conditioned = TrafficSituationPredictor(
        model, samples, config=TSPConfig(traffic=TrafficModel.CONDITIONED_IDM)
    )
    threaded = TrafficSituationPredictor(model, samples, config=TSPConfig(parallel=True))
    rk4 = TrafficSituationPredictor(
        model, samples, config=TSPConfig(integrator=Integrator.RK4)
    )  # fmt: skip
    rk4_threaded = TrafficSituationPredictor(
        model, samples, config=TSPConfig(integrator=Integrator.RK4, parallel=True)
    )  # fmt: skip
    x, state, users, snap, traffic = situation(1, model, samples, road, predictor)
    runs = {
        "serial": predictor,
        "threaded": threaded,
        "conditioned IDM": conditioned,
        "serial, RK4": rk4,
        "threaded, RK4": rk4_threaded,
    }
    for p in runs.values():
        p.predict(x, state, users)  # compile
    # interleaved: the variants' cycles alternate in blocks of 5 (default scheme: Heun's)
    got: dict[str, tuple[list, dict]] = {k: ([], {}) for k in runs}
    result = None
    for _ in range(max(1, args.repeats // 5)):
        for name, p in runs.items():
            cyc, st, res, _ = _cycle(p, x, state, snap, traffic, samples, 5)
            got[name][0].extend(cyc)
            for k, v in st.items():
                got[name][1].setdefault(k, []).extend(v)
            if name == "serial":
                result = res
    assert result is not None
    n_cand = len(result.candidates)
    print(
        f"one cycle: {n_cand} candidates x {result.states.shape[1]} steps, "
        f"{users.n_boxes} user boxes ({snap.size} road users), {result.boxes.shape[2]} units"
    )
    for name in runs:
        _print_cycle(f"one cycle ({name})", np.array(got[name][0]), got[name][1])
    med_serial = float(np.median(got["serial"][0]))
    candidate_kernel(predictor, x, state, users, repeats=max(10, args.repeats))
    sits = []
    for seed in range(args.batch):
        xs, st, us, _, _ = situation(100 + seed, model, samples, road, predictor)
        sits.append(Situation(xs, st, us))
    for name, p in (("serial", predictor), ("threaded", threaded)):
        p.predict_many(sits[:2])
        times = []
        for _ in range(max(3, args.repeats // 10)):
            t0 = time.perf_counter()
            p.predict_many(sits)
            times.append(time.perf_counter() - t0)
        med = float(np.median(times))
        print(
            f"{args.batch} situations in one batch ({name}): {med * 1e3:.1f} ms, "
            f"{args.batch / med:.0f} cycles/s ({args.batch * n_cand} candidates)"
        )
    ebrake_vs_maintain(model, samples, repeats=max(5, args.repeats // 5))
    figures = None
    if args.peer_python:
        figures = peer(args.peer_python, max(3, args.repeats // 10))
    if figures is None:
        try:
            import commonroad_rp  # noqa: F401
        except ImportError:
            print("peer: commonroad_rp not importable here; run with --peer-python (see "
                  "bench_tsp_peer.py); issue 14 quotes 195 ms (6 s), ~500 ms (10 s)")  # fmt: skip
            return
        import bench_tsp_peer

        figures = {}
        for h in (6.0, 10.0):
            figures[f"{h:g} s, one process"] = 1e3 * float(
                np.median(bench_tsp_peer.plan_times(h, max(3, args.repeats // 10))[0])
            )
    for key, value in figures.items():
        if key.startswith("samples"):
            continue
        print(f"peer: reactive planner plan() {key}: {value:.1f} ms = "
              f"{value / (med_serial * 1e3):.0f}x one TSP cycle (every unit, 10 s)")  # fmt: skip


if __name__ == "__main__":
    main()
