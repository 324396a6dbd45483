"""The body box is optional on :class:`Unit` (issue 9): dynamics-only units have none.

The box never enters the equations of motion, so a combination whose units have no box must
simulate exactly as the same combination with boxes (states bit for bit, same verdict); and
everything that does need the box (outlines, swept paths, the jack-knife limit, the TSP's unit
boxes, the overall length) must refuse clearly, naming the unit and the field.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel
from roadtrain.parameter_sets import load_combination
from roadtrain.sim import Simulation, SingleSine, SpeedHold
from roadtrain.sim.validity import jackknife_limit
from roadtrain.vehicle import Axle, Unit, UnitKind


def _without_boxes(name: str):  # type: ignore[no-untyped-def]
    combination = load_combination(name)
    units = tuple(
        dataclasses.replace(u, body_front=None, body_rear=None) for u in combination.units
    )
    return combination, dataclasses.replace(combination, units=units)


def test_a_unit_without_a_box_is_valid_and_says_so() -> None:
    unit = Unit(
        name="truck",
        kind=UnitKind.RIGID_TRUCK,
        mass=12000.0,
        yaw_inertia=50000.0,
        cog_x=-2.0,
        axles=(Axle(position=0.0, steered=True), Axle(position=-5.0, driven=True, group=1)),
    )
    assert not unit.has_body_box and unit.body_front is None
    with pytest.raises(RoadtrainValidationError, match=r"unit 'truck'\.body_front.*swept path"):
        unit.body_box("the swept path")
    with pytest.raises(RoadtrainValidationError, match="unit 'truck'.body_front"):
        _ = unit.length


def test_half_a_box_is_refused() -> None:
    with pytest.raises(RoadtrainValidationError, match="body_rear.*both"):
        Unit(
            name="truck",
            kind=UnitKind.RIGID_TRUCK,
            mass=12000.0,
            yaw_inertia=50000.0,
            cog_x=-2.0,
            axles=(Axle(position=0.0, steered=True), Axle(position=-5.0, group=1)),
            body_front=1.0,
        )


def test_dynamics_without_boxes_equal_dynamics_with_boxes() -> None:
    boxed, bare = _without_boxes("a_double_6x4")
    steer = {"steer": SingleSine(amplitude=0.02, frequency=0.4, start=1.0)}
    runs = [
        Simulation(
            OneTrackModel(c), steer, duration=6.0, speed_hold=SpeedHold(target_speed=22.0)
        ).run()
        for c in (boxed, bare)
    ]
    np.testing.assert_array_equal(runs[0].states, runs[1].states)
    assert runs[1].ok and runs[0].violations == runs[1].violations
    assert "corner_x_0_fl" in runs[0].channels and "corner_x_0_fl" not in runs[1].channels
    assert set(runs[1].channels) < set(runs[0].channels)


def test_what_needs_the_box_names_the_unit_and_the_field() -> None:
    _, bare = _without_boxes("tractor_semitrailer_6x2")
    tractor = bare.units[0].name
    pattern = rf"unit '{tractor}'\.body_front"
    with pytest.raises(RoadtrainValidationError, match=pattern + ".*jack-knife"):
        jackknife_limit(bare)
    with pytest.raises(RoadtrainValidationError, match=pattern + ".*overall length"):
        _ = bare.total_length
    system = OneTrackModel(bare).system
    assert not system.has_body_boxes
    with pytest.raises(RoadtrainValidationError, match=pattern + ".*outline"):
        _ = system.body_front_x
    from roadtrain.tsp.predictor import vehicle_geometry

    with pytest.raises(RoadtrainValidationError, match=pattern + ".*traffic situation"):
        vehicle_geometry(bare)
    from roadtrain.pbs.tracking_ability import crossfall_steady_state

    with pytest.raises(RoadtrainValidationError, match=pattern + ".*swept path"):
        crossfall_steady_state(bare, 0.03)
