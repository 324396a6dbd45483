"""The MPC's warm start beyond the previous plan (issue 12): nodes integrated, not held.

Independent figure: the NLP's own shooting defects (the compiled stage constraints) at the
shifted guess. The nodes beyond the previous plan's end are integrated with the planning RK4
from the node before them, so the last interval's defect must vanish to round-off, where the
previous plan's held last node leaves a defect; the nodes inside the previous plan are the
interpolated ones, unchanged.
"""

from __future__ import annotations

import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from roadtrain.models import OneTrackModel  # noqa: E402
from roadtrain.ocp.mpc import MpcSettings, MpcTrajectoryGenerator, _shift  # noqa: E402
from roadtrain.parameter_sets import load_combination  # noqa: E402
from roadtrain.road import county_road  # noqa: E402


def test_nodes_beyond_the_previous_plan_are_integrated() -> None:
    model = OneTrackModel(load_combination("a_double_6x4"))
    settings = MpcSettings(cruise_speed=19.44, intervals=12, substeps=1)
    gen = MpcTrajectoryGenerator(model, county_road(0), settings)
    pb = gen.problem
    s0 = 200.0
    _, z = gen.spatial_state(
        model.initial_state(
            19.44,
            x=float(gen.road.to_global(s0, -1.75)[0]),
            y=float(gen.road.to_global(s0, -1.75)[1]),
            heading=float(gen.road.heading(s0)),
        )
    )
    plan = gen.plan(s0, z)
    start = s0 + 0.5 * 19.44
    offsets = np.linspace(0.0, pb.length, pb.options.intervals + 1)
    held = _shift(plan, start, offsets, pb.spatial.n_path)
    extended = gen._extend(held, float(plan.station[-1]))
    beyond = held.station > plan.station[-1]
    assert beyond.sum() >= 1 and not beyond[0]
    assert np.array_equal(extended.states[:, ~beyond], held.states[:, ~beyond])
    g = ca.Function("g", [pb.nlp.x, pb.nlp.p], [pb.nlp.g])
    nz, n = pb.spatial.nz, pb.options.intervals
    defects = {}
    for name, guess in (("held", held), ("extended", extended)):
        _, x0, p, _ = pb.nlp_inputs(
            settings.weights(),
            guess=guess,
            start=start,
            speed_reference=gen.reference_speed(start + offsets),
        )
        defect = np.asarray(g(x0, p)).ravel()[: nz * n].reshape((nz, n), order="F")
        defects[name] = np.max(np.abs(defect[:, beyond[1:]]))
    assert defects["extended"] < 1e-9
    assert defects["held"] > 1e3 * max(defects["extended"], 1e-12)
