"""Parametrised builders of the small test combinations' units (one place for the axle
layouts the model, PBS and C-dolly tests share; independent of the shipped YAML files)."""

from __future__ import annotations

from typing import Any

from roadtrain.tyre import TyreModel
from roadtrain.vehicle import Axle, Unit, UnitKind


def two_axle_unit(
    name: str,
    kind: UnitKind,
    *,
    mass: float,
    yaw_inertia: float,
    cog_x: float,
    wheelbase: float,
    tyre: TyreModel,
    body_front: float,
    body_rear: float,
    rear_tyre: TyreModel | None = None,
    track_width: float | None = None,
    **unit: Any,
) -> Unit:
    """A unit with a steered axle at 0 and a driven axle (group 1) ``wheelbase`` [m] behind it;
    ``rear_tyre`` defaults to ``tyre``; ``track_width`` [m] (both axles) to the
    :class:`~roadtrain.vehicle.Axle` default; ``unit`` holds further :class:`Unit` fields."""
    track = {} if track_width is None else {"track_width": track_width}
    return Unit(
        name=name,
        kind=kind,
        mass=mass,
        yaw_inertia=yaw_inertia,
        cog_x=cog_x,
        axles=(
            Axle(position=0.0, steered=True, tyre=tyre, **track),
            Axle(
                position=-wheelbase,
                driven=True,
                group=1,
                tyre=tyre if rear_tyre is None else rear_tyre,
                **track,
            ),
        ),
        body_front=body_front,
        body_rear=body_rear,
        **unit,
    )


def one_axle_unit(
    name: str,
    kind: UnitKind,
    *,
    mass: float,
    yaw_inertia: float,
    cog_x: float,
    tyre: TyreModel,
    body_front: float,
    body_rear: float,
    **unit: Any,
) -> Unit:
    """A unit with one unsteered, undriven axle at 0 (a dolly or a one-axle semitrailer)."""
    return Unit(
        name=name,
        kind=kind,
        mass=mass,
        yaw_inertia=yaw_inertia,
        cog_x=cog_x,
        axles=(Axle(position=0.0, tyre=tyre),),
        body_front=body_front,
        body_rear=body_rear,
        **unit,
    )
