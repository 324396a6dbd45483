"""The strict YAML schema of a combination parameter set (pydantic v2).

The schema mirrors the vehicle dataclasses (:class:`~roadtrain.vehicle.Axle`,
:class:`~roadtrain.vehicle.Unit`, :class:`~roadtrain.vehicle.Coupling`) field for field. It checks
*form* only: every key known (``extra="forbid"``), every value of the right type with no coercion
(``strict=True``: ``"1.0"`` is not a number and ``true`` is not 1) and every number finite. The
physical rules (positive mass, axles front to rear, couplings on their units, ...) live once, in
the dataclasses' ``__post_init__``, and the loader reports their errors with the full field path.

Units are stated once: each field description is built from the ``unit`` entry of the matching
dataclass field's metadata (:func:`roadtrain.quantities.quantity`), and defaults are read from the
dataclasses too, so a default never lives in two places.

Tyres are a tagged union on ``law`` whose members are generated from the tyre dataclasses of
:mod:`roadtrain.tyre` (see :data:`TYRE_LAWS`).
"""

from __future__ import annotations

import dataclasses
import enum
import typing
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model, field_validator

from roadtrain.tyre import BrushTyre, FixedStiffnessLinearTyre, LinearTyre, MagicFormulaTyre
from roadtrain.vehicle import Axle, Coupling, CouplingKind, Unit, UnitKind
from roadtrain.vehicle.powertrain import Brakes, LongitudinalParameters, Powertrain
from roadtrain.vehicle.roll import AxleRoll, RollProperties

__all__ = [
    "AxleRollSpec",
    "AxleSpec",
    "BrakesSpec",
    "CombinationSpec",
    "CouplingSpec",
    "LongitudinalSpec",
    "RollSpec",
    "PowertrainSpec",
    "STRICT",
    "TYRE_LAWS",
    "TYRE_SPECS",
    "TyreSpec",
    "UnitSpec",
    "enum_token",
    "json_schema",
]

#: Model configuration shared by every schema class: unknown keys are errors, no type coercion,
#: no NaN or infinity, immutable once parsed.
STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)

#: YAML name of each tyre law and the tyre class it builds.
TYRE_LAWS: dict[str, type] = {
    "linear": LinearTyre,
    "fixed_stiffness_linear": FixedStiffnessLinearTyre,
    "brush": BrushTyre,
    "magic_formula": MagicFormulaTyre,
}


def _field(cls: type, name: str) -> dataclasses.Field[Any]:
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f
    raise KeyError(f"{cls.__name__} has no field {name!r}")


def _doc(cls: type, name: str, text: str) -> str:
    """``text`` followed by the SI unit declared on ``cls.name`` (if it declares one)."""
    unit = _field(cls, name).metadata.get("unit")
    return f"{text} [{unit}]" if unit else text


def _default(cls: type, name: str) -> Any:
    """The dataclass default of ``cls.name`` (the single source of the default value)."""
    f = _field(cls, name)
    if f.default is dataclasses.MISSING:
        raise KeyError(f"{cls.__name__}.{name} has no default")
    return f.default


def _quantity(cls: type, name: str, text: str, *, optional: bool = False) -> Any:
    """A pydantic ``Field`` for a float quantity, described with its unit."""
    if optional:
        return Field(default=_default(cls, name), description=_doc(cls, name, text))
    return Field(description=_doc(cls, name, text))


def enum_token(member: enum.Enum) -> str:
    """The YAML spelling of an enum member: its value if a string, else its lower-case name."""
    return member.value if isinstance(member.value, str) else member.name.lower()


def _check_token(value: str, kind: type[enum.Enum]) -> str:
    allowed = [enum_token(m) for m in kind]
    if value not in allowed:
        raise ValueError(f"must be one of {allowed}")
    return value


def _token_validator(name: str, kind: type[enum.Enum]) -> Any:
    """A pydantic validator of field ``name``: its value must be a token of ``kind``."""

    def check(value: str, _kind: type[enum.Enum] = kind) -> str:
        return _check_token(value, _kind)

    return field_validator(name)(check)


# --- tyres ----------------------------------------------------------------------------------------
def _tyre_spec(law: str, cls: type) -> type[BaseModel]:
    """A strict schema class for one tyre law, generated from the tyre dataclass fields."""
    hints = typing.get_type_hints(cls)
    fields: dict[str, Any] = {
        "law": (Literal[law], Field(description="Name of the tyre force law")),  # type: ignore[valid-type]
    }
    validators: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        default = f.default if f.default is not dataclasses.MISSING else ...
        description = _doc(cls, f.name, f.name.replace("_", " ").capitalize())
        if isinstance(hint, type) and issubclass(hint, enum.Enum):
            token = enum_token(default) if isinstance(default, enum.Enum) else ...
            allowed = [enum_token(m) for m in hint]
            fields[f.name] = (str, Field(default=token, description=f"{description}: {allowed}"))
            validators[f"check_{f.name}"] = _token_validator(f.name, hint)
        elif hint in (float, int, bool, str):
            fields[f.name] = (hint, Field(default=default, description=description))
        # Fields of other types have no YAML form; the tyre's own default is used.
    return create_model(  # type: ignore[call-overload, no-any-return]
        f"{cls.__name__}Spec",
        __config__=STRICT,
        __doc__=f"YAML form of :class:`roadtrain.tyre.{cls.__name__}`.",
        __validators__=validators,
        **fields,
    )


#: Schema class of each tyre law, by YAML name.
TYRE_SPECS: dict[str, type[BaseModel]] = {
    law: _tyre_spec(law, cls) for law, cls in TYRE_LAWS.items()
}

if typing.TYPE_CHECKING:  # the union is built at run time from the tyre dataclasses
    TyreSpec = BaseModel
else:
    #: Any tyre law, selected by its ``law`` key.
    TyreSpec = Annotated[
        typing.Union[tuple(TYRE_SPECS.values())],  # noqa: UP007
        Field(discriminator="law"),
    ]


# --- vehicle --------------------------------------------------------------------------------------
class AxleSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.Axle`."""

    model_config = STRICT

    position: float = _quantity(
        Axle, "position", "x of the axle centre from the unit's first axle, positive forward"
    )
    track_width: float = _quantity(
        Axle, "track_width", "Distance between the left and right tyre centres", optional=True
    )
    tyres: int = Field(
        default=_default(Axle, "tyres"), description="Number of tyres (2 single, 4 twin)"
    )
    steered: bool = Field(default=_default(Axle, "steered"), description="Steered axle")
    driven: bool = Field(default=_default(Axle, "driven"), description="Driven axle")
    group: int = Field(
        default=_default(Axle, "group"),
        description="Axle group index (0, 1, ... front to rear); a group shares its load equally",
    )
    tyre: TyreSpec | None = Field(
        default=None, description="Tyre of this axle (default: the combination's `tyre`)"
    )


class AxleRollSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.AxleRoll` (one entry per axle of a unit)."""

    model_config = STRICT

    roll_stiffness: float = _quantity(
        AxleRoll, "roll_stiffness", "Effective roll stiffness, suspension and tyres in series"
    )
    roll_damping: float = _quantity(
        AxleRoll, "roll_damping", "Roll damping of the suspension", optional=True
    )
    unsprung_mass: float = _quantity(
        AxleRoll, "unsprung_mass", "Unsprung mass (axle, wheels, brakes)", optional=True
    )
    unsprung_cog_height: float = _quantity(
        AxleRoll, "unsprung_cog_height", "Height of the unsprung CoG", optional=True
    )


class RollSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.RollProperties` (optional block of a unit)."""

    model_config = STRICT

    roll_inertia: float = _quantity(
        RollProperties, "roll_inertia", "Roll inertia of the sprung mass about its CoG"
    )
    roll_centre_height: float = _quantity(
        RollProperties, "roll_centre_height", "Height of the roll axis above ground"
    )
    front_coupling_height: float = _quantity(
        RollProperties,
        "front_coupling_height",
        "Height of the kingpin or drawbar eye above ground",
        optional=True,
    )
    axles: list[AxleRollSpec] = Field(min_length=1, description="One entry per axle")


class UnitSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.Unit`."""

    model_config = STRICT

    name: str = Field(min_length=1, description="Label of the unit")
    kind: str = Field(description=f"What the unit is: {[enum_token(k) for k in UnitKind]}")
    mass: float = _quantity(Unit, "mass", "Mass as driven, payload included")
    yaw_inertia: float = _quantity(Unit, "yaw_inertia", "Yaw moment of inertia about the CoG")
    cog_x: float = _quantity(Unit, "cog_x", "x of the centre of gravity from the first axle")
    cog_height: float = _quantity(
        Unit, "cog_height", "Height of the centre of gravity above ground", optional=True
    )
    body_front: float | None = _quantity(
        Unit, "body_front", "x of the front face of the body (leave out: no body box)",
        optional=True,
    )  # fmt: skip
    body_rear: float | None = _quantity(
        Unit, "body_rear", "x of the rear face of the body (leave out: no body box)",
        optional=True,
    )  # fmt: skip
    body_width: float = _quantity(Unit, "body_width", "Width of the body", optional=True)
    axles: list[AxleSpec] = Field(min_length=1, description="The axles, front to rear")
    roll: RollSpec | None = Field(
        default=None,
        description="Roll properties for the two-track model (default: documented estimates)",
    )

    _kind = _token_validator("kind", UnitKind)


class CouplingSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.Coupling`."""

    model_config = STRICT

    kind: str = Field(description=f"Coupling type: {[enum_token(k) for k in CouplingKind]}")
    towing_x: float = _quantity(
        Coupling, "towing_x", "x of the coupling point on the towing unit from its first axle"
    )
    towed_x: float = _quantity(
        Coupling, "towed_x", "x of the kingpin or drawbar eye on the towed unit from its first axle"
    )
    carries_vertical_load: bool = Field(
        default=_default(Coupling, "carries_vertical_load"),
        description="The coupling transmits vertical force",
    )

    _kind = _token_validator("kind", CouplingKind)


class PowertrainSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.Powertrain`."""

    model_config = STRICT

    engine_power: float = _quantity(Powertrain, "engine_power", "Maximum engine power")
    driveline_efficiency: float = _quantity(
        Powertrain, "driveline_efficiency", "Engine-to-wheel efficiency", optional=True
    )
    max_tractive_force: float = _quantity(
        Powertrain, "max_tractive_force", "Largest tractive ground force (lowest gear)"
    )
    max_speed: float = _quantity(Powertrain, "max_speed", "Governed top speed", optional=True)


class BrakesSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.Brakes`."""

    model_config = STRICT

    unit_brake_force: list[float] = Field(
        min_length=1,
        description="Largest service-brake ground force of each unit, prime mover first [N]",
    )
    response_time: float = _quantity(
        Brakes, "response_time", "Equivalent brake delay", optional=True
    )
    retarder_force: float = _quantity(
        Brakes, "retarder_force", "Continuous retarder + engine-brake ground force", optional=True
    )


class LongitudinalSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.LongitudinalParameters` (optional block)."""

    model_config = STRICT

    powertrain: PowertrainSpec = Field(description="Engine and driveline")
    brakes: BrakesSpec = Field(description="Service brakes and retarder")
    rolling_resistance: float = _quantity(
        LongitudinalParameters,
        "rolling_resistance",
        "Rolling-resistance coefficient",
        optional=True,
    )
    drag_area: float = _quantity(
        LongitudinalParameters, "drag_area", "Aerodynamic drag area C_d A", optional=True
    )
    air_density: float = _quantity(
        LongitudinalParameters, "air_density", "Density of air", optional=True
    )


class CombinationSpec(BaseModel):
    """YAML form of :class:`roadtrain.vehicle.Combination`: one combination per file."""

    model_config = STRICT

    name: str | None = Field(
        default=None, min_length=1, description="Label of the combination (default: file name)"
    )
    source: str = Field(
        min_length=1,
        pattern=r"\S",
        description='Where the data come from: a citation, or "estimate: ..." (required)',
    )
    description: str = Field(default="", description="Free text about the set")
    tyre: TyreSpec | None = Field(
        default=None, description="Default tyre of every axle that does not name its own"
    )
    units: list[UnitSpec] = Field(min_length=1, description="The units, prime mover first")
    couplings: list[CouplingSpec] = Field(
        default_factory=list, description="couplings[i] joins units[i] to units[i + 1]"
    )
    longitudinal: LongitudinalSpec | None = Field(
        default=None,
        description="Powertrain, brakes and resistances (needed by the longitudinal PBS)",
    )


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a parameter-set file (for editors and documentation)."""
    return CombinationSpec.model_json_schema()
