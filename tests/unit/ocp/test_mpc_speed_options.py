"""Speed options of the MPC step (issue 12) change the cost of a step, never its answer.

Independent figures: the serial evaluation and IPOPT with MUMPS' default scaling. Threaded stage
maps must give the closed-loop drive bit for bit; the warm-start solver without MUMPS scaling
and without IPOPT's gradient-based NLP scaling must reach the same optimum (to 1e-9 in the scaled
variables) in the same iterations as the same solver with both scalings switched back on. The
cost-only and constraint-only stage functions (IPOPT's separate ``f`` and ``g`` calls) must give
the whole stage's values bit for bit, interpreted and compiled.
"""

from __future__ import annotations

import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from roadtrain.errors import RoadtrainValidationError  # noqa: E402
from roadtrain.models import OneTrackModel  # noqa: E402
from roadtrain.ocp.cornering import Hessian  # noqa: E402
from roadtrain.ocp.mpc import MpcSettings, MpcSolver, MpcTrajectoryGenerator  # noqa: E402
from roadtrain.parameter_sets import load_combination  # noqa: E402
from roadtrain.road import county_road  # noqa: E402


def test_threads_are_checked() -> None:
    for bad in (0, -1, 1.5, True):
        with pytest.raises(RoadtrainValidationError, match="threads"):
            MpcSettings(threads=bad)  # type: ignore[arg-type]
    assert MpcSettings(threads=2).threads == 2


def _settings(**kw: object) -> MpcSettings:
    return MpcSettings(
        cruise_speed=19.44, intervals=12, substeps=1, hessian=Hessian.GAUSS_NEWTON, **kw
    )  # type: ignore[arg-type]


@pytest.mark.slow
@pytest.mark.parametrize("solver", list(MpcSolver))
def test_threaded_stages_drive_bit_for_bit(solver: MpcSolver) -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    runs = []
    for threads in (1, 2):
        gen = MpcTrajectoryGenerator(
            model, county_road(0), _settings(solver=solver, threads=threads)
        )
        runs.append(gen.run(start=20.0, length=40.0))
    serial, threaded = runs
    assert len(serial.segments) == len(threaded.segments) >= 4
    assert np.array_equal(serial.iterations, threaded.iterations)
    for name in ("x_0", "y_0", "vx_0"):
        assert np.array_equal(serial.channel(name), threaded.channel(name)), name


@pytest.mark.slow
def test_warm_solver_without_mumps_scaling_reaches_the_same_optimum() -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    gen = MpcTrajectoryGenerator(model, county_road(0), _settings())
    pb = gen.problem
    captured: list[dict[str, object]] = []
    solve = pb.solve

    def spy(*args: object, **kw: object):  # type: ignore[no-untyped-def]
        if kw.get("multipliers") is not None:
            captured.append(kw)
        return solve(*args, **kw)  # type: ignore[arg-type]

    pb.solve = spy  # type: ignore[method-assign]
    gen.run(start=20.0, length=60.0)
    assert len(captured) >= 4
    ours = pb._warm()
    ipopt = pb.warm_ipopt_options()
    assert ipopt["mumps_scaling"] == 0 and ipopt["nlp_scaling_method"] == "none"
    # MUMPS' and IPOPT's default scalings
    del ipopt["mumps_permuting_scaling"], ipopt["mumps_scaling"], ipopt["nlp_scaling_method"]
    reference = ca.nlpsol("reference", "ipopt", pb._nlp, {**pb._solver_options, "ipopt": ipopt})
    for kw in captured:
        weights, x0, p, bounds = pb.nlp_inputs(
            gen.settings.weights(),
            limits=kw["limits"],  # type: ignore[arg-type]
            guess=kw["guess"],  # type: ignore[arg-type]
            start=kw["start"],  # type: ignore[arg-type]
            start_state=kw["start_state"],  # type: ignore[arg-type]
            speed_reference=kw["speed_reference"],  # type: ignore[arg-type]
        )
        lam_x, lam_g = kw["multipliers"]  # type: ignore[misc]
        results = []
        for solver in (ours, reference):
            sol = solver(x0=x0, p=p, **bounds, lam_x0=lam_x, lam_g0=lam_g)
            results.append((np.asarray(sol["x"]).ravel(), solver.stats()["iter_count"]))
            assert solver.stats()["success"]
        (x_ours, it_ours), (x_ref, it_ref) = results
        assert it_ours == it_ref
        assert np.max(np.abs(x_ours - x_ref)) < 1e-9


@pytest.mark.parametrize("compiled", [False, True])
def test_separate_cost_and_constraint_functions_equal_the_stage(compiled: bool) -> None:
    from roadtrain.ocp import CorneringOptions, CorneringProblem, thesis_curve

    model = OneTrackModel(load_combination("a_double_6x4"))
    options = CorneringOptions(start=80.0, length=40.0, intervals=4, substeps=1)
    pb = CorneringProblem(model, thesis_curve(), options, compiled=compiled)
    st = pb.nlp.stages
    if compiled and not st.compiled:
        pytest.skip("no C compiler")
    rng = np.random.default_rng(3)
    x = pb.initial_guess() + 0.05 * rng.standard_normal(pb.nx)
    p = np.concatenate(
        [
            np.array([0.3, 0.7, 1.1, 1e-2, 1e-3, 0.5, 0.2]),
            pb.road_parameters,
            15.0 + rng.random(options.intervals + 1),
        ]
    )
    stage = ca.Function("stage", [pb.nlp.x, pb.nlp.p], [pb.nlp.a, pb.nlp.stage_q])
    a, q = stage(x, p)
    for k in range(options.intervals):
        cost, g = st.eval(a[:, k], q[:, k])
        assert float(st.cost_eval(a[:, k], q[:, k])) == float(cost)
        assert np.array_equal(np.asarray(st.constraint_eval(a[:, k], q[:, k])), np.asarray(g))
    # the NLP's f and g: the sum of the stage costs, the stacked constraints
    f = ca.Function("f", [pb.nlp.x, pb.nlp.p], [pb.nlp.f])
    whole = np.asarray(st.eval.map(options.intervals)(a, q)[0]).ravel()
    assert float(f(x, p)) == pytest.approx(float(np.sum(whole)), rel=1e-15)
