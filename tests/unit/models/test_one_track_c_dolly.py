"""A C-dolly (double drawbar, no articulation) behaves as if bolted to its towing unit."""

from __future__ import annotations

import numpy as np
import pytest
from vehicle_builders import one_axle_unit, two_axle_unit

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import OneTrackModel, Resistance
from roadtrain.sim import Simulation, SingleSine, SpeedHold
from roadtrain.tyre import FixedStiffnessLinearTyre
from roadtrain.vehicle import Axle, Combination, Coupling, CouplingKind, Unit, UnitKind

TYRE = FixedStiffnessLinearTyre(lateral_stiffness=300e3)
TRUCK = dict(mass=15000.0, inertia=60000.0, cog=-2.0)
DOLLY = dict(mass=2000.0, inertia=1500.0, at=-8.5)  # dolly axle/CoG/fifth wheel in truck axes


def _semitrailer() -> Unit:
    return one_axle_unit("semitrailer", UnitKind.SEMITRAILER, mass=20000.0,
                         yaw_inertia=250000.0, cog_x=3.5, tyre=TYRE, body_front=9.0,
                         body_rear=-2.0)  # fmt: skip


def with_c_dolly() -> Combination:
    truck = two_axle_unit("truck", UnitKind.RIGID_TRUCK, mass=TRUCK["mass"],
                          yaw_inertia=TRUCK["inertia"], cog_x=TRUCK["cog"], wheelbase=5.0,
                          tyre=TYRE, body_front=1.4, body_rear=-7.0)  # fmt: skip
    dolly = one_axle_unit("c-dolly", UnitKind.C_DOLLY, mass=DOLLY["mass"],
                          yaw_inertia=DOLLY["inertia"], cog_x=0.0, tyre=TYRE, body_front=0.6,
                          body_rear=-0.6)  # fmt: skip
    return Combination(
        name="truck + C-dolly + semitrailer",
        units=(truck, dolly, _semitrailer()),
        couplings=(
            Coupling(kind=CouplingKind.RIGID, towing_x=-6.5, towed_x=2.0),
            Coupling(kind=CouplingKind.FIFTH_WHEEL, towing_x=0.0, towed_x=8.0),
        ),
        source="test fixture",
    )


def merged() -> Combination:
    """The truck and the C-dolly as one rigid body (parallel-axis theorem)."""
    m1, m2 = TRUCK["mass"], DOLLY["mass"]
    x1, x2 = TRUCK["cog"], DOLLY["at"]
    mass = m1 + m2
    cog = (m1 * x1 + m2 * x2) / mass
    inertia = TRUCK["inertia"] + m1 * (x1 - cog) ** 2 + DOLLY["inertia"] + m2 * (x2 - cog) ** 2
    body = Unit(
        name="truck+dolly",
        kind=UnitKind.RIGID_TRUCK,
        mass=mass,
        yaw_inertia=inertia,
        cog_x=cog,
        axles=(
            Axle(position=0.0, steered=True, tyre=TYRE),
            Axle(position=-5.0, driven=True, group=1, tyre=TYRE),
            Axle(position=x2, group=1, tyre=TYRE),
        ),
        body_front=1.4,
        body_rear=-9.1,
    )
    return Combination(
        name="merged",
        units=(body, _semitrailer()),
        couplings=(Coupling(kind=CouplingKind.FIFTH_WHEEL, towing_x=x2, towed_x=8.0),),
        source="test fixture",
    )


def test_c_dolly_equals_the_rigidly_merged_body() -> None:
    resistance = Resistance(rolling_coefficient=0.0, drag_area=0.0)
    steer = {"steer": SingleSine(amplitude=0.03, frequency=0.3, start=0.5)}
    runs = [
        Simulation(
            OneTrackModel(c, resistance=resistance), steer, duration=8.0, initial_speed=15.0
        ).run()
        for c in (with_c_dolly(), merged())
    ]
    dolly, rigid = runs
    assert np.max(np.abs(dolly["articulation_0"])) == 0.0  # locked
    np.testing.assert_allclose(dolly["articulation_1"], rigid["articulation_0"], atol=1e-10)
    np.testing.assert_allclose(dolly["yaw_rate_0"], rigid["yaw_rate_0"], atol=1e-10)
    np.testing.assert_allclose(dolly["yaw_rate_2"], rigid["yaw_rate_1"], atol=1e-10)
    np.testing.assert_allclose(dolly["axle_y_2_0"], rigid["axle_y_1_0"], atol=1e-9)


def test_a_model_that_cannot_lock_a_coupling_says_so() -> None:
    from roadtrain.models.two_track import TwoTrackModel

    with pytest.raises(RoadtrainValidationError, match="locked couplings"):
        TwoTrackModel(with_c_dolly())


def test_speed_hold_and_kinematic_model_accept_a_c_dolly() -> None:
    from roadtrain.models import KinematicModel
    from roadtrain.sim import Constant

    result = Simulation(
        OneTrackModel(with_c_dolly()), duration=2.0, speed_hold=SpeedHold(target_speed=10.0)
    ).run()
    assert result.completed
    kinematic = Simulation(
        KinematicModel(with_c_dolly()),
        {"steer": Constant(level=0.1), "speed": Constant(level=3.0)},
        duration=5.0,
    ).run()
    assert np.max(np.abs(kinematic["articulation_0"])) == 0.0
    assert np.max(np.abs(kinematic["articulation_1"])) > 0.01
