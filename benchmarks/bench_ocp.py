"""Optimal-control timings (issue 12).

1. Min-jerk cornering of the A-double (``a_double_6x4``) over the 300 m thesis fig. 5.2 curve
   (straight, clothoid, R 150 m arc to the left, clothoid, straight), entry and least mean
   speed 60 km/h, IPOPT with the exact Hessian: median solve time of ``--repeats`` solves and
   the iterations, for the structured stage-wise derivatives (``roadtrain.ocp.structured``:
   one SX stage function of ``[z_k, w_k, z_k+1]``, its gradient, Jacobian and Hessian mapped
   over the intervals and scattered into IPOPT's sparse patterns) and, with ``--automatic``,
   for CasADi's automatic derivatives of the whole MX graph. Grids: ``--grids`` as
   ``intervals/substeps`` (RK4 steps per interval); each grid's solution is re-simulated open
   loop in the compiled kernel and its largest lane and constraint errors printed, so a coarser
   grid is only quoted with its accuracy.
2. One MPC step (horizon 6 s at 70 km/h, ``--mpc-intervals`` intervals of ``--mpc-substeps``
   RK4 steps) on county road seed 0, closed loop for ``--steps`` steps: the IPOPT step
   warm-started from the shifted plan (exact and Gauss-Newton Hessian) and the real-time
   iteration (one Gauss-Newton QP, OSQP) - median and 99th percentile.

Wall and CPU (process) time are both printed: the machine is shared, CPU time is the steadier.

Run::

    PYTHONPATH=src /work/main/.venv/bin/python benchmarks/bench_ocp.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from roadtrain.models import OneTrackModel
from roadtrain.ocp import CorneringOptions, CorneringProblem, Hessian, Objective, thesis_curve
from roadtrain.ocp.mpc import MpcSettings, MpcSolver, MpcTrajectoryGenerator
from roadtrain.ocp.resimulate import resimulate
from roadtrain.parameter_sets import load_combination
from roadtrain.road import county_road


def cornering(intervals: int, substeps: int, structured: bool, repeats: int) -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    options = CorneringOptions(
        entry_speed=16.67, min_mean_speed=16.67, intervals=intervals, substeps=substeps
    )
    started = time.perf_counter()
    problem = CorneringProblem(model, thesis_curve(), options, structured=structured)
    build = time.perf_counter() - started
    walls, cpus = [], []
    for _ in range(repeats):
        c0 = time.process_time()
        sol = problem.solve(Objective.MIN_JERK)
        cpus.append(time.process_time() - c0)
        walls.append(sol.stats.solve_time)
    st = sol.stats
    check = resimulate(problem, sol)
    kind = "structured" if structured else "automatic (MX)"
    print(
        f"min-jerk cornering 300 m, {intervals} intervals x {substeps} RK4 steps, {kind}:"
        f" build {build:.1f} s, solve median {np.median(walls):.2f} s wall,"
        f" {np.median(cpus):.2f} s CPU ({repeats} solves), {st.iterations} iterations,"
        f" {st.status}, {problem.nx} variables; re-simulated: offset error"
        f" {check.offset_error:.3f} m",
        flush=True,
    )


def mpc_steps(
    intervals: int, substeps: int, steps: int, solver: MpcSolver, hessian: Hessian
) -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    settings = MpcSettings(
        cruise_speed=19.44,
        intervals=intervals,
        substeps=substeps,
        step=0.5,
        solver=solver,
        hessian=hessian,
    )
    gen = MpcTrajectoryGenerator(model, county_road(0), settings)
    length = steps * settings.step * settings.cruise_speed
    run = gen.run(start=20.0, length=length)
    warm, cpu = run.solve_times[1:], run.cpu_times[1:]
    print(
        f"MPC step ({solver.value}, {hessian.value} Hessian), horizon"
        f" {settings.horizon_time:g} s, {intervals} intervals x {substeps} RK4 steps:"
        f" median {1e3 * np.median(warm):.1f} ms wall / {1e3 * np.median(cpu):.1f} ms CPU,"
        f" p99 {1e3 * np.percentile(warm, 99):.1f} ms wall / {1e3 * np.percentile(cpu, 99):.1f}"
        f" ms CPU over {len(warm)} steps, median iterations"
        f" {np.median(run.iterations[1:]):.0f}, failures {run.failures}",
        flush=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--grids", nargs="+", default=["60/2", "40/1"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--automatic", action="store_true")
    parser.add_argument("--mpc-intervals", type=int, default=12)
    parser.add_argument("--mpc-substeps", type=int, default=1)
    parser.add_argument("--steps", type=int, default=12)
    args = parser.parse_args()
    for grid in args.grids:
        intervals, substeps = (int(v) for v in grid.split("/"))
        cornering(intervals, substeps, True, args.repeats)
        if args.automatic:
            cornering(intervals, substeps, False, 1)
    for solver, hessian in (
        (MpcSolver.IPOPT, Hessian.EXACT),
        (MpcSolver.IPOPT, Hessian.GAUSS_NEWTON),
        (MpcSolver.RTI, Hessian.EXACT),
    ):
        mpc_steps(args.mpc_intervals, args.mpc_substeps, args.steps, solver, hessian)


if __name__ == "__main__":
    main()
