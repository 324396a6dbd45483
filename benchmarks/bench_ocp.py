"""Optimal-control timings (issue 12): the SX interpreter beside the compiled stage functions.

0. Compilation of the stage functions (``roadtrain.ocp.compiled``: one stage's eval,
   gradient, Jacobian and Gauss-Newton block and the terminal stage, generated as C, ``-O1``,
   up to two compiler processes): cold (a fresh cache directory) and warm (loaded from the disk
   cache), for the MPC grid (1 RK4 step per interval) and the cornering grid (2 steps).
1. Min-jerk cornering of the A-double (``a_double_6x4``) over the 300 m thesis fig. 5.2 curve
   (straight, clothoid, R 150 m arc to the left, clothoid, straight), entry and least mean
   speed 60 km/h: median solve time of ``--repeats`` solves and the iterations for the SX stage
   functions with the exact Hessian and the compiled stages with the Gauss-Newton Hessian
   (and, with ``--exact-compiled``, the compiled first derivatives with the SX exact Hessian),
   interleaved. Grids: ``--grids`` as ``intervals/substeps``; each solution is re-simulated
   open loop in the compiled kernel and its lane offset error printed.
2. One MPC step (horizon 6 s at 70 km/h, ``--mpc-intervals`` intervals of ``--mpc-substeps``
   RK4 steps) on county road seed 0, closed loop for ``--steps`` steps: IPOPT warm-started
   (primal and multipliers) with the SX exact Hessian, the SX and the compiled Gauss-Newton
   Hessian, and the real-time iteration (one Gauss-Newton QP, condensed, qpOASES) on SX and
   compiled stages, the compiled ones also with the stages on 2 threads (``threads=2``; pays
   on an idle machine only) - median and 99th percentile, the alternatives interleaved
   (``--rounds`` rounds; ``--compiled-only`` skips the SX variants).

Wall and CPU (process) time are both printed: the machine is shared, CPU time is the steadier.

Run::

    PYTHONPATH=src /work/main/.venv/bin/python benchmarks/bench_ocp.py
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from roadtrain.models import OneTrackModel
from roadtrain.ocp import CorneringOptions, CorneringProblem, Hessian, Objective, thesis_curve
from roadtrain.ocp import compiled as compiled_stage
from roadtrain.ocp.cornering import N_WEIGHTS
from roadtrain.ocp.mpc import MpcSettings, MpcSolver, MpcTrajectoryGenerator
from roadtrain.ocp.resimulate import resimulate
from roadtrain.ocp.structured import StageFunctions
from roadtrain.parameter_sets import load_combination
from roadtrain.road import county_road

MODEL = "a_double_6x4"


def compile_times(substeps: int) -> None:
    """Cold compilation in a fresh cache directory, then the warm load from it."""
    model = OneTrackModel(load_combination(MODEL))
    options = CorneringOptions(length=40.0, intervals=4, substeps=substeps)
    pb = CorneringProblem(model, thesis_curve(), options)
    saved = compiled_stage.cache_directory
    with tempfile.TemporaryDirectory() as directory:
        compiled_stage.cache_directory = lambda: Path(directory)  # type: ignore[assignment]
        try:
            figures = []
            for _ in range(2):
                compiled_stage._LOADED.clear()
                started = time.perf_counter()
                StageFunctions(pb.spatial, substeps, pb.scale_z, pb.scale_w, N_WEIGHTS, True)
                total = time.perf_counter() - started
                figures.append((total, compiled_stage.last_report()))
        finally:
            compiled_stage.cache_directory = saved  # type: ignore[assignment]
    (cold, rep_cold), (warm, rep_warm) = figures
    assert rep_cold is not None and rep_warm is not None
    print(
        f"stage functions, {substeps} RK4 step(s) per interval ({' '.join(rep_cold.flags[:1])}):"
        f" cold {cold:.1f} s (compilation {rep_cold.compile_time:.1f} s wall,"
        f" {rep_cold.compiled} functions, {rep_cold.fallback} left in SX);"
        f" warm {warm:.2f} s (load {rep_warm.load_time:.2f} s, {rep_warm.loaded} loaded)",
        flush=True,
    )


def stage_evaluations(intervals: int, substeps: int, rounds: int, whole: bool) -> None:
    """CPU time of the mapped stage functions over ``intervals`` stages: the SX interpreter,
    the MX composition of the compiled pieces and (``whole``) the whole stage compiled as one
    unit each (the previous design; minutes to compile cold), interleaved."""
    import casadi as ca

    model = OneTrackModel(load_combination(MODEL))
    options = CorneringOptions(length=40.0, intervals=intervals, substeps=substeps)
    pb = CorneringProblem(model, thesis_curve(), options, compiled=False)
    sx = pb.stages
    composed = StageFunctions(pb.spatial, substeps, pb.scale_z, pb.scale_w, N_WEIGHTS, True)
    variants: list[tuple[str, dict[str, object]]] = [
        ("SX", {n: getattr(sx, n) for n in StageFunctions.COMPILED}),
        ("composed pieces", {n: getattr(composed, n) for n in StageFunctions.COMPILED}),
    ]
    variants[0][1]["rti"] = sx.rti
    variants[1][1]["rti"] = composed.rti
    if whole:
        started = time.perf_counter()
        one = compiled_stage.compile_functions([getattr(sx, n) for n in StageFunctions.COMPILED])
        print(f"whole stage compiled / loaded in {time.perf_counter() - started:.1f} s", flush=True)
        variants.append(
            ("whole stage compiled", dict(zip(StageFunctions.COMPILED, one, strict=True)))
        )
    rng = np.random.default_rng(1)
    x = pb.initial_guess() + 0.01 * rng.standard_normal(pb.nx)
    p = np.concatenate([np.ones(N_WEIGHTS), pb.road_parameters, np.full(intervals + 1, 16.0)])
    a_fun = ca.Function("a", [pb.nlp.x, pb.nlp.p], [pb.nlp.a, pb.nlp.stage_q])
    a, q = (np.asarray(v) for v in a_fun(x, p))
    names = ["eval", "jacobian", "gauss_newton", "rti"]
    maps = {
        (label, name): funcs[name].map(intervals)  # type: ignore[attr-defined]
        for label, funcs in variants
        for name in names
        if name in funcs
    }
    if whole:  # the real-time iteration's data from the separate compiled functions
        parts = [maps[("whole stage compiled", n)] for n in ("jacobian", "gauss_newton")]
        grad = variants[2][1]["gradient"].map(intervals)  # type: ignore[attr-defined]
        parts.append(grad)
    times: dict[tuple[str, str], list[float]] = {key: [] for key in maps}
    if whole:
        times[("whole stage compiled", "rti")] = []
    calls = 20
    for _ in range(rounds):
        for key, function in maps.items():
            started = time.process_time()
            for _ in range(calls):
                function(a, q)
            times[key].append((time.process_time() - started) / calls)
        if whole:
            started = time.process_time()
            for _ in range(calls):
                for function in parts:
                    function(a, q)
            times[("whole stage compiled", "rti")].append((time.process_time() - started) / calls)
    for name in names:
        row = ", ".join(
            f"{label} {1e3 * np.median(times[(label, name)]):.2f} ms"
            for label, _ in variants
            if (label, name) in times
        )
        print(
            f"stage {name} mapped over {intervals} stages ({substeps} RK4 step(s)), median CPU"
            f" of {rounds} rounds: {row}",
            flush=True,
        )


def cornering(intervals: int, substeps: int, repeats: int, exact_compiled: bool) -> None:
    model = OneTrackModel(load_combination(MODEL))
    options = CorneringOptions(
        entry_speed=16.67, min_mean_speed=16.67, intervals=intervals, substeps=substeps
    )
    variants = [("SX, exact Hessian", False, Hessian.EXACT)]
    variants.append(("compiled, Gauss-Newton Hessian", True, Hessian.GAUSS_NEWTON))
    if exact_compiled:
        variants.append(("compiled first derivatives, SX exact Hessian", True, Hessian.EXACT))
    problems = []
    for label, comp, hess in variants:
        started = time.perf_counter()
        pb = CorneringProblem(model, thesis_curve(), options, hessian=hess, compiled=comp)
        problems.append((label, pb, time.perf_counter() - started))
    walls: dict[str, list[float]] = {label: [] for label, _, _ in problems}
    cpus: dict[str, list[float]] = {label: [] for label, _, _ in problems}
    sols = {}
    for _ in range(repeats):
        for label, pb, _ in problems:
            c0 = time.process_time()
            sol = pb.solve(Objective.MIN_JERK)
            cpus[label].append(time.process_time() - c0)
            walls[label].append(sol.stats.solve_time)
            sols[label] = sol
    for label, pb, build in problems:
        sol = sols[label]
        check = resimulate(pb, sol)
        print(
            f"min-jerk cornering 300 m, {intervals} x {substeps} RK4, {label}: build {build:.1f} s,"
            f" solve median {np.median(walls[label]):.2f} s wall,"
            f" {np.median(cpus[label]):.2f} s CPU ({repeats} solves), {sol.stats.iterations}"
            f" iterations, {sol.stats.status}, objective {sol.stats.objective:.6g},"
            f" {pb.nx} variables; re-simulated offset error {check.offset_error:.4f} m",
            flush=True,
        )


MPC_VARIANTS = (
    ("IPOPT, SX, exact Hessian", MpcSolver.IPOPT, Hessian.EXACT, False, 1),
    ("IPOPT, SX, Gauss-Newton", MpcSolver.IPOPT, Hessian.GAUSS_NEWTON, False, 1),
    ("IPOPT, compiled, Gauss-Newton", MpcSolver.IPOPT, Hessian.GAUSS_NEWTON, True, 1),
    ("IPOPT, compiled, Gauss-Newton, 2 threads", MpcSolver.IPOPT, Hessian.GAUSS_NEWTON, True, 2),
    ("RTI, SX", MpcSolver.RTI, Hessian.EXACT, False, 1),
    ("RTI, compiled", MpcSolver.RTI, Hessian.EXACT, True, 1),
    ("RTI, compiled, 2 threads", MpcSolver.RTI, Hessian.EXACT, True, 2),
)


def mpc_steps(intervals: int, substeps: int, steps: int, rounds: int, compiled_only: bool) -> None:
    model = OneTrackModel(load_combination(MODEL))
    generators = []
    for label, solver, hessian, comp, threads in MPC_VARIANTS:
        if compiled_only and not comp:
            continue
        settings = MpcSettings(
            cruise_speed=19.44,
            intervals=intervals,
            substeps=substeps,
            step=0.5,
            solver=solver,
            hessian=hessian,
            compiled=comp,
            threads=threads,
        )
        generators.append(
            (label, settings, MpcTrajectoryGenerator(model, county_road(0), settings))
        )
    walls: dict[str, list[float]] = {label: [] for label, _, _ in generators}
    cpus: dict[str, list[float]] = {label: [] for label, _, _ in generators}
    iters: dict[str, list[int]] = {label: [] for label, _, _ in generators}
    failures = dict.fromkeys(walls, 0)
    for _ in range(rounds):
        for label, settings, gen in generators:
            run = gen.run(start=20.0, length=steps * settings.step * settings.cruise_speed)
            walls[label] += list(run.solve_times[1:])
            cpus[label] += list(run.cpu_times[1:])
            iters[label] += list(run.iterations[1:])
            failures[label] += run.failures
    for label, settings, _ in generators:
        w, c = np.array(walls[label]), np.array(cpus[label])
        print(
            f"MPC step, {label}, horizon {settings.horizon_time:g} s, {intervals} x {substeps}"
            f" RK4: median {1e3 * np.median(w):.1f} ms wall / {1e3 * np.median(c):.1f} ms CPU,"
            f" p99 {1e3 * np.percentile(w, 99):.1f} ms wall / {1e3 * np.percentile(c, 99):.1f}"
            f" ms CPU over {len(w)} steps, median iterations {np.median(iters[label]):.0f},"
            f" failures {failures[label]}",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--grids", nargs="+", default=["60/2"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--exact-compiled", action="store_true")
    parser.add_argument("--skip-compile", action="store_true")
    parser.add_argument("--skip-cornering", action="store_true")
    parser.add_argument("--skip-mpc", action="store_true")
    parser.add_argument("--skip-stages", action="store_true")
    parser.add_argument("--whole-stage", action="store_true")
    parser.add_argument("--mpc-intervals", type=int, default=12)
    parser.add_argument("--mpc-substeps", type=int, default=1)
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--compiled-only", action="store_true", help="MPC: no SX variants")
    args = parser.parse_args()
    if not args.skip_compile:
        for substeps in sorted({args.mpc_substeps, 2}):
            compile_times(substeps)
    if not args.skip_stages:
        stage_evaluations(args.mpc_intervals, args.mpc_substeps, 7, args.whole_stage)
    if not args.skip_cornering:
        for grid in args.grids:
            intervals, substeps = (int(v) for v in grid.split("/"))
            cornering(intervals, substeps, args.repeats, args.exact_compiled)
    if not args.skip_mpc:
        mpc_steps(
            args.mpc_intervals, args.mpc_substeps, args.steps, args.rounds, args.compiled_only
        )


if __name__ == "__main__":
    main()
