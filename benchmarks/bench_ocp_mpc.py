"""The two compiled MPC steps of issue 12 alone, runnable on any revision (old against new).

One MPC step on county road 0 (A-double ``a_double_6x4``, 70 km/h, 6 s horizon, 12 intervals
of 1 RK4 step, re-planning every 0.5 s), closed loop for ``--steps`` steps, ``--rounds`` runs:
IPOPT warm-started with the compiled Gauss-Newton stages, and the real-time iteration (condensed
QP, qpOASES) on the compiled stages. Prints the median and 99th percentile of the step's wall
and CPU (process) time, the iterations and the failures, and the load average (the machine is
shared: CPU time is the steadier figure). Only the API common to every revision since the
compiled stages is used, so the same file measures ``main`` and a branch alternately::

    PYTHONPATH=/work/main/src python benchmarks/bench_ocp_mpc.py --tag main
    PYTHONPATH=src python benchmarks/bench_ocp_mpc.py --tag branch
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from roadtrain.models import OneTrackModel
from roadtrain.ocp.cornering import Hessian
from roadtrain.ocp.mpc import MpcSettings, MpcSolver, MpcTrajectoryGenerator
from roadtrain.parameter_sets import load_combination
from roadtrain.road import county_road

VARIANTS = (
    ("IPOPT, compiled, Gauss-Newton", MpcSolver.IPOPT, Hessian.GAUSS_NEWTON),
    ("RTI, compiled", MpcSolver.RTI, Hessian.EXACT),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--tag", default="")
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    model = OneTrackModel(load_combination("a_double_6x4"))
    for label, solver, hessian in VARIANTS:
        settings = MpcSettings(
            cruise_speed=19.44,
            intervals=12,
            substeps=1,
            step=0.5,
            solver=solver,
            hessian=hessian,
            compiled=True,
        )
        gen = MpcTrajectoryGenerator(model, county_road(0), settings)
        walls: list[float] = []
        cpus: list[float] = []
        iters: list[int] = []
        failures = 0
        for _ in range(args.rounds):
            run = gen.run(start=20.0, length=args.steps * settings.step * settings.cruise_speed)
            walls += list(run.solve_times[1:])  # the first plan of a run is a cold IPOPT solve
            cpus += list(run.cpu_times[1:])
            iters += list(run.iterations[1:])
            failures += run.failures
        w, c = 1e3 * np.array(walls), 1e3 * np.array(cpus)
        print(
            f"{args.tag} MPC step, {label}: median {np.median(w):.1f} ms wall /"
            f" {np.median(c):.1f} ms CPU, p99 {np.percentile(w, 99):.1f} ms wall /"
            f" {np.percentile(c, 99):.1f} ms CPU over {len(w)} steps, iterations median"
            f" {np.median(iters):.0f} total {int(np.sum(iters))}, failures {failures},"
            f" load {os.getloadavg()[0]:.1f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
