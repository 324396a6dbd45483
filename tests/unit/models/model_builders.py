"""Combinations built in code for the model tests (independent of the shipped YAML files)."""

from __future__ import annotations

from vehicle_builders import one_axle_unit, two_axle_unit

from roadtrain.tyre import FixedStiffnessLinearTyre, LinearTyre
from roadtrain.vehicle import Combination, Coupling, CouplingKind, UnitKind


def single_axle_train(cornering_coefficient: float = 5.5) -> Combination:
    """Truck (2 single axles) + dolly (1 axle) + semitrailer (1 axle): every unit has single
    axles, so the zero-slip points are the axles themselves (no axle-group scrub)."""
    tyre = LinearTyre(cornering_coefficient=cornering_coefficient)
    truck = two_axle_unit(
        "truck",
        UnitKind.RIGID_TRUCK,
        mass=15000.0,
        yaw_inertia=60000.0,
        cog_x=-2.0,
        wheelbase=5.0,
        tyre=tyre,
        body_front=1.4,
        body_rear=-7.0,
    )
    dolly = one_axle_unit(
        "dolly",
        UnitKind.DOLLY,
        mass=2500.0,
        yaw_inertia=3000.0,
        cog_x=0.0,
        tyre=tyre,
        body_front=0.6,
        body_rear=-0.6,
    )
    trailer = one_axle_unit("semitrailer", UnitKind.SEMITRAILER, mass=20000.0,
                            yaw_inertia=250000.0, cog_x=3.5, tyre=tyre, body_front=9.0,
                            body_rear=-2.0)  # fmt: skip
    return Combination(
        name="single-axle train",
        units=(truck, dolly, trailer),
        couplings=(
            Coupling(kind=CouplingKind.DRAWBAR, towing_x=-6.5, towed_x=3.0),
            Coupling(kind=CouplingKind.FIFTH_WHEEL, towing_x=0.0, towed_x=8.0),
        ),
        source="test fixture",
    )


def rigid_truck(front_stiffness: float, rear_stiffness: float) -> Combination:
    """A two-axle rigid truck with stated axle cornering stiffnesses [N/rad]."""
    truck = two_axle_unit(
        "truck",
        UnitKind.RIGID_TRUCK,
        mass=12000.0,
        yaw_inertia=40000.0,
        cog_x=-2.2,
        wheelbase=5.0,
        tyre=FixedStiffnessLinearTyre(lateral_stiffness=front_stiffness),
        rear_tyre=FixedStiffnessLinearTyre(lateral_stiffness=rear_stiffness),
        body_front=1.4,
        body_rear=-7.5,
    )
    return Combination(name="rigid truck", units=(truck,), source="test fixture")


def tractor_semitrailer_single_axles() -> Combination:
    """Tractor (2 single axles) + semitrailer (1 axle), for tractrix checks."""
    tyre = LinearTyre()
    tractor = two_axle_unit(
        "tractor",
        UnitKind.TRACTOR,
        mass=8000.0,
        yaw_inertia=25000.0,
        cog_x=-1.5,
        wheelbase=3.8,
        tyre=tyre,
        body_front=1.4,
        body_rear=-5.0,
    )
    trailer = one_axle_unit("semitrailer", UnitKind.SEMITRAILER, mass=30000.0,
                            yaw_inertia=400000.0, cog_x=4.0, tyre=tyre, body_front=9.5,
                            body_rear=-3.0)  # fmt: skip
    return Combination(
        name="tractor-semitrailer, single axles",
        units=(tractor, trailer),
        couplings=(Coupling(kind=CouplingKind.FIFTH_WHEEL, towing_x=-3.5, towed_x=8.0),),
        source="test fixture",
    )
