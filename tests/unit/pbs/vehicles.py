"""Small test combinations with single-axle groups (closed forms are exact for them)."""

from __future__ import annotations

from vehicle_builders import one_axle_unit, two_axle_unit

from roadtrain.tyre import LinearTyre
from roadtrain.vehicle import (
    Brakes,
    Combination,
    Coupling,
    CouplingKind,
    LongitudinalParameters,
    Powertrain,
    UnitKind,
)

TYRE = LinearTyre(cornering_coefficient=5.5)

#: Rigid truck: steer axle at 0, one driven axle 5 m behind, body from +1.4 to -7.5 m.
WHEELBASE = 5.0
TRACK = 2.05
BODY_WIDTH = 2.5
FRONT_OVERHANG = 1.4
REAR_END = -7.5


def rigid_truck(longitudinal: LongitudinalParameters | None = None) -> Combination:
    """A two-axle rigid truck (single axles, so its kinematic axle is the rear axle)."""
    unit = two_axle_unit(
        "truck",
        UnitKind.RIGID_TRUCK,
        mass=12000.0,
        yaw_inertia=45000.0,
        cog_x=-2.0,
        cog_height=1.2,
        wheelbase=WHEELBASE,
        track_width=TRACK,
        tyre=TYRE,
        body_front=FRONT_OVERHANG,
        body_rear=REAR_END,
        body_width=BODY_WIDTH,
    )
    return Combination(name="rigid truck", units=(unit,), longitudinal=longitudinal)


def single_axle_semi() -> Combination:
    """Two-axle tractor (L = 3.7 m, fifth wheel 0.3 m ahead of the rear axle) and a one-axle
    semitrailer (kingpin 7.8 m ahead of its axle): the digest 6 item 3 example geometry."""
    tractor = two_axle_unit(
        "tractor",
        UnitKind.TRACTOR,
        mass=8000.0,
        yaw_inertia=25000.0,
        cog_x=-1.2,
        wheelbase=3.7,
        tyre=TYRE,
        body_front=1.2,
        body_rear=-4.8,
    )
    trailer = one_axle_unit("semitrailer", UnitKind.SEMITRAILER, mass=25000.0,
                            yaw_inertia=350000.0, cog_x=3.0, cog_height=1.8, tyre=TYRE,
                            body_front=8.8, body_rear=-2.5)  # fmt: skip
    return Combination(
        name="single-axle tractor-semitrailer",
        units=(tractor, trailer),
        couplings=(Coupling(kind=CouplingKind.FIFTH_WHEEL, towing_x=-3.4, towed_x=7.8),),
    )


def hand_longitudinal(**powertrain: float) -> LongitudinalParameters:
    """Round-number longitudinal parameters for hand calculations."""
    return LongitudinalParameters(
        powertrain=Powertrain(
            engine_power=powertrain.get("engine_power", 200e3),
            driveline_efficiency=powertrain.get("driveline_efficiency", 1.0),
            max_tractive_force=powertrain.get("max_tractive_force", 30e3),
            max_speed=powertrain.get("max_speed", 25.0),
        ),
        brakes=Brakes(unit_brake_force=(60e3,), response_time=0.5, retarder_force=10e3),
        rolling_resistance=powertrain.get("rolling_resistance", 0.0),
        drag_area=powertrain.get("drag_area", 0.0),
        air_density=1.2,
    )
