"""The real-time-iteration MPC (issue 12): one Gauss-Newton QP per sample.

Independent figures: the closed loop is measured on the simulated plant (compiled kernel) with
the road's own Frenet projection, and compared with the full IPOPT MPC (converged every step) on
the same road: the RTI drive must follow the IPOPT drive's lateral offset within 0.15 m and its
speed within 0.3 m/s along the station, and keep every axle and body corner in the lane (on the
one-track plan model and on the two-track plant with roll and load transfer).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("casadi")

from roadtrain.errors import RoadtrainValidationError  # noqa: E402
from roadtrain.models import OneTrackModel  # noqa: E402
from roadtrain.ocp.mpc import (  # noqa: E402
    MpcRun,
    MpcSettings,
    MpcSolver,
    MpcTrajectoryGenerator,
    Plant,
    QpSolver,
)
from roadtrain.ocp.rti import c_stdout_silenced  # noqa: E402
from roadtrain.parameter_sets import load_combination  # noqa: E402
from roadtrain.road import Road, county_road  # noqa: E402


def _qpoases_solve() -> float:
    import casadi as ca

    h, a = ca.DM([[2.0, 0.0], [0.0, 2.0]]), ca.DM([[1.0, 1.0]])
    qp = ca.conic("q", "qpoases", {"h": h.sparsity(), "a": a.sparsity()}, {"printLevel": "none"})
    return float(qp(h=h, a=a, g=[1.0, 1.0], lba=-1.0, uba=1.0)["cost"])


def test_qpoases_banner_is_silenced(capfd: pytest.CaptureFixture[str]) -> None:
    # the banner comes despite printLevel 'none'
    unsilenced = _qpoases_solve()
    assert "qpOASES" in capfd.readouterr().out
    with c_stdout_silenced():
        print("python output in the block", flush=True)
        silenced = _qpoases_solve()
    captured = capfd.readouterr().out
    assert "qpOASES" not in captured
    assert "python output in the block" not in captured
    # min x^2 + y^2 + x + y (|x + y| <= 1): x = y = -1/2, cost -1/2 (closed form)
    assert unsilenced == pytest.approx(-0.5, abs=1e-12)
    assert silenced == pytest.approx(-0.5, abs=1e-12)
    print("after the block")
    assert "after the block" in capfd.readouterr().out


def test_settings_check_the_options() -> None:
    with pytest.raises(RoadtrainValidationError, match="solver"):
        MpcSettings(solver="rti")  # type: ignore[arg-type]
    with pytest.raises(RoadtrainValidationError, match="plant"):
        MpcSettings(plant="two-track")  # type: ignore[arg-type]
    with pytest.raises(RoadtrainValidationError, match="substeps"):
        MpcSettings(substeps=0)
    assert MpcSettings(solver=MpcSolver.RTI, qp_solver=QpSolver.QRQP).solver is MpcSolver.RTI


def _offset_speed(run: MpcRun, road: Road) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s, d = road.to_frenet(run.channel("x_0"), run.channel("y_0"))
    return s, d, run.channel("vx_0")


@pytest.mark.slow
def test_rti_closed_loop_follows_the_ipopt_mpc(capfd: pytest.CaptureFixture[str]) -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    road = county_road(1)
    drives = {}
    for solver in (MpcSolver.IPOPT, MpcSolver.RTI):
        settings = MpcSettings(cruise_speed=19.44, intervals=16, step=1.0, solver=solver)
        gen = MpcTrajectoryGenerator(model, road, settings)
        drives[solver] = (gen.run(start=20.0, length=200.0), gen)
    s_i, d_i, v_i = _offset_speed(drives[MpcSolver.IPOPT][0], road)
    s_r, d_r, v_r = _offset_speed(drives[MpcSolver.RTI][0], road)
    rti_run, rti_gen = drives[MpcSolver.RTI]
    assert "qpOASES" not in capfd.readouterr().out  # no banner from the QP solver
    assert rti_run.failures == 0
    assert np.all(rti_run.iterations[1:] == 1)  # one QP per step after the IPOPT start
    grid = np.linspace(max(s_i[0], s_r[0]), min(s_i[-1], s_r[-1]), 200)
    assert grid[-1] - grid[0] > 150.0
    dev_d = np.max(np.abs(np.interp(grid, s_r, d_r) - np.interp(grid, s_i, d_i)))
    dev_v = np.max(np.abs(np.interp(grid, s_r, v_r) - np.interp(grid, s_i, v_i)))
    assert dev_d < 0.15, dev_d
    assert dev_v < 0.3, dev_v
    # unit 0's CoG stays in the lane (every point: the test below)
    right, left = rti_gen.problem.frame.lane_borders(s_r)
    assert np.all(d_r > right) and np.all(d_r < left)


@pytest.mark.slow
@pytest.mark.parametrize("plant", list(Plant))
def test_rti_mpc_keeps_every_unit_in_the_lane(plant: Plant) -> None:
    from roadtrain.automation import Strategy, drive_county_road

    settings = MpcSettings(
        cruise_speed=19.44, intervals=16, step=1.0, solver=MpcSolver.RTI, plant=plant
    )
    drive = drive_county_road(Strategy.MPC, 1, length=200.0, mpc=settings)
    m = drive.metrics
    assert m.lane_clearance > -0.05  # every axle and body corner of the two-track plant
    assert m.max_lateral_acceleration[-1] <= 2.94 * 1.03
    assert m.mean_speed > 10.0


def test_condensed_qp_without_unbounded_rows_takes_the_same_step() -> None:
    """Rows with two infinite bounds constrain nothing: the QP without them (the default) takes
    the step of the QP with every row, on a step perturbed by 0.2 m off the plan."""
    from roadtrain.ocp.cornering import Limits
    from roadtrain.ocp.rti import RealTimeIteration, condensed_rows

    model = OneTrackModel(load_combination("a_double_6x4"))
    settings = MpcSettings(cruise_speed=19.44, intervals=12, substeps=1, solver=MpcSolver.RTI)
    gen = MpcTrajectoryGenerator(model, county_road(0), settings)
    assert gen.rti is not None
    s, z = 40.0, gen.problem.spatial.straight_guess(np.array([40.0]), 19.44)[:, 0]
    plan = gen.plan(s, z)  # IPOPT (the first plan of a run)
    pb = gen.problem
    bounds = pb._bounds(Limits())
    rows = condensed_rows(pb, **bounds)
    n_all = pb.spatial.n_path * (pb.options.intervals + 1) + pb.spatial.nz * pb.options.intervals
    assert rows.size < n_all  # the A-double: 894 of 1026
    full = RealTimeIteration(pb)
    full.rows = None
    full._build()
    z_off = z.copy()
    z_off[pb.spatial.i_n] += 0.2
    steps = []
    for rti in (gen.rti, full):
        step = rti.step(
            settings.weights(),
            guess=plan,
            start=s,
            start_state=z_off,
            speed_reference=np.full(pb.options.intervals + 1, 19.44),
        )
        steps.append(pb._pack(step.states, step.controls))
    assert np.max(np.abs(steps[1] - pb._pack(plan.states, plan.controls))) > 1e-3  # a real step
    assert gen.rti.rows is not None and gen.rti.rows.size == rows.size
    np.testing.assert_allclose(steps[0], steps[1], rtol=0.0, atol=1e-9)
