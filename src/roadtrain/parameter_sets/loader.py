"""Read combination parameter sets (YAML, one combination per file; writing:
:mod:`roadtrain.parameter_sets.writer`).

Every way a file can be wrong ends in exactly one
:class:`~roadtrain.errors.RoadtrainValidationError` whose message names the file, the field path
(``units[1].axles[2].position``), the offending value and the rule. Checks run in three stages:

1. text: at most :data:`MAX_FILE_BYTES`, readable, UTF-8, YAML syntax (a safe loader only, no
   arbitrary objects: libyaml's C parser where PyYAML has it, about 70 times faster than the
   pure-Python one), no key given twice in a mapping (both line numbers are named);
2. form: the strict schema of :mod:`roadtrain.parameter_sets.schema` (keys, types, finiteness);
3. physics: the vehicle dataclasses' own validation, the plausibility ranges of
   :data:`PLAUSIBLE_RANGES` (a 10 m CoG height is a typing error, not a vehicle), then
   :func:`roadtrain.vehicle.static_loads` (statically determinate and stable, no negative axle
   or coupling loads).
"""

from __future__ import annotations

import enum
import math
import os
import reprlib
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pydantic
import yaml

from roadtrain.errors import RoadtrainValidationError
from roadtrain.parameter_sets.registry import list_combinations, shipped_path
from roadtrain.parameter_sets.schema import (
    TYRE_LAWS,
    TYRE_SPECS,
    AxleRollSpec,
    AxleSpec,
    BrakesSpec,
    CombinationSpec,
    CouplingSpec,
    LongitudinalSpec,
    PowertrainSpec,
    RollSpec,
    UnitSpec,
    enum_token,
)
from roadtrain.vehicle import (
    Axle,
    Combination,
    Coupling,
    CouplingKind,
    Unit,
    UnitKind,
    static_loads,
)
from roadtrain.vehicle.powertrain import Brakes, LongitudinalParameters, Powertrain
from roadtrain.vehicle.roll import AxleRoll, RollProperties

__all__ = [
    "MAX_FILE_BYTES",
    "PLAUSIBLE_RANGES",
    "load_combination",
    "parse_combination",
]

#: Largest parameter-set file the loader reads [bytes]; shipped sets are under 10 kB.
MAX_FILE_BYTES = 2_000_000

#: Plausible range of physical fields of a heavy-vehicle unit, ``(low, high, unit)``; a value
#: outside is rejected as a typing or unit error. ``body_length`` is ``body_front - body_rear``.
PLAUSIBLE_RANGES: dict[str, tuple[float, float, str]] = {
    "mass": (50.0, 100_000.0, "kg"),
    "yaw_inertia": (10.0, 1.0e8, "kg m^2"),
    "cog_height": (0.2, 4.0, "m"),
    "body_width": (0.5, 3.5, "m"),
    "body_length": (0.5, 30.0, "m"),
    "track_width": (0.5, 3.5, "m"),
}

_BaseLoader: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _StrictLoader(_BaseLoader):  # type: ignore[misc, valid-type]
    """Safe YAML loader (libyaml's C parser where available) that rejects duplicate keys."""

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: the base class reports it
                continue
            if first is not None:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"duplicate key {key!r}: first at line {first}, again at line {line} "
                    "(a key may be given once)",
                    key_node.start_mark,
                )
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


_T = TypeVar("_T")

#: Project phrasing of the schema's type rules (strict: no coercion between types).
_RULES = {
    "finite_number": "must be finite (no NaN or inf)",
    "float_type": "must be a number (not a string or a boolean)",
    "int_type": "must be an integer (not a string, a boolean or a float)",
    "bool_type": "must be true or false",
    "string_type": "must be a string",
    "list_type": "must be a list",
    "model_type": "must be a mapping",
    "model_attributes_type": "must be a mapping",
    "dict_type": "must be a mapping",
}
_SHORT = reprlib.Repr()
_SHORT.maxstring = 60
_SHORT.maxother = 60
_SHORT.maxlist = 4
_SHORT.maxdict = 4
_SHORT.maxlevel = 2


# --- reading ------------------------------------------------------------------------------------
def load_combination(path_or_name: str | os.PathLike[str]) -> Combination:
    """Load a combination from a shipped name or a YAML file.

    Parameters
    ----------
    path_or_name
        A shipped name (see :func:`~roadtrain.parameter_sets.list_combinations`, e.g.
        ``"a_double_6x4"``) or the path of a user file. A ``str`` that is a shipped name loads
        the shipped set; anything else (and every :class:`os.PathLike`) is read as a file.

    Returns
    -------
    Combination
        The validated combination. Its static loads are known to be solvable and non-negative.

    Raises
    ------
    RoadtrainValidationError
        For any bad input (see the module docstring); ``source`` is the file path.
    """
    if isinstance(path_or_name, str) and path_or_name in list_combinations():
        path = shipped_path(path_or_name)
    else:
        path = Path(path_or_name)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise RoadtrainValidationError(
                "file",
                str(path),
                f"is {size} bytes, more than the {MAX_FILE_BYTES} a parameter set may have",
                source=str(path),
            )
        raw = path.read_bytes()
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        hint = "" if path.suffix else f" (nor a shipped name: {', '.join(list_combinations())})"
        raise RoadtrainValidationError(
            "file", str(path), f"cannot be read: {reason}{hint}", source=str(path)
        ) from None
    return parse_combination(raw, source=str(path), default_name=path.stem)


def parse_combination(
    text: str | bytes, *, source: str = "<string>", default_name: str = "unnamed"
) -> Combination:
    """Build a combination from the text of a parameter-set file.

    Parameters
    ----------
    text
        The YAML document (bytes must be UTF-8).
    source
        Where the text came from, named in error messages.
    default_name
        Name of the combination if the document gives none.

    Returns
    -------
    Combination
        The validated combination.

    Raises
    ------
    RoadtrainValidationError
        For any bad input.
    """
    if len(text) > MAX_FILE_BYTES:
        raise RoadtrainValidationError(
            "(document)",
            f"{len(text)} characters",
            f"is longer than the {MAX_FILE_BYTES} a parameter set may have",
            source=source,
        )
    data = _parse_yaml(text, source)
    if not isinstance(data, dict):
        raise RoadtrainValidationError(
            "(document)",
            _short(data),
            "must be a mapping with the keys source, units and couplings",
            source=source,
        )
    try:
        spec = CombinationSpec.model_validate(data)
    except pydantic.ValidationError as exc:
        raise _from_pydantic(exc, source) from None
    combination = _build(spec, source, default_name)
    _check_plausible(combination, source)
    _check_static_loads(combination, source)
    return combination


def _check_plausible(combination: Combination, source: str) -> None:
    """Raise if a physical field lies outside :data:`PLAUSIBLE_RANGES`."""

    def check(field: str, key: str, value: float) -> None:
        low, high, unit = PLAUSIBLE_RANGES[key]
        if not low <= value <= high:
            raise RoadtrainValidationError(
                field,
                value,
                f"is outside the plausible range [{low:g}, {high:g}] {unit} of a heavy-vehicle "
                "unit (a typing or unit error?)",
                source=source,
            )

    for i, unit in enumerate(combination.units):
        for key in ("mass", "yaw_inertia", "cog_height", "body_width"):
            check(f"units[{i}].{key}", key, getattr(unit, key))
        if unit.has_body_box:
            check(f"units[{i}].body_front", "body_length", unit.length)
        for k, axle in enumerate(unit.axles):
            check(f"units[{i}].axles[{k}].track_width", "track_width", axle.track_width)


def _parse_yaml(text: str | bytes, source: str) -> Any:
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise RoadtrainValidationError(
                "(document)",
                text[exc.start : exc.start + 8],
                f"is not UTF-8 text (bad byte at offset {exc.start})",
                source=source,
            ) from None
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a safe loader
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        line = text.splitlines()[mark.line] if mark and mark.line < len(text.splitlines()) else ""
        problem = exc.problem or exc.context or "syntax error"
        raise RoadtrainValidationError(
            "(document)", _short(line), f"is not valid YAML: {problem}{where}", source=source
        ) from None
    except (yaml.YAMLError, ValueError, TypeError, OverflowError, RecursionError) as exc:
        # The YAML constructors raise plain ValueError for e.g. an impossible date (2001-02-30).
        raise RoadtrainValidationError(
            "(document)", _short(text[:60]), f"cannot be parsed as YAML: {exc}", source=source
        ) from None


def _short(value: Any) -> Any:
    """The value itself if it is a small scalar, else a short textual summary of it."""
    if value is None or isinstance(value, bool | int | float):
        return value
    if isinstance(value, str) and len(value) <= 60:
        return value
    return _SHORT.repr(value)


def _path(loc: tuple[int | str, ...]) -> str:
    """``("units", 1, "axles", 2, "position")`` -> ``"units[1].axles[2].position"``."""
    out = ""
    for i, part in enumerate(loc):
        # A tagged union (the tyre law) adds its tag to the location: drop it.
        if i > 0 and loc[i - 1] == "tyre" and part in TYRE_LAWS:
            continue
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out or "(document)"


def _from_pydantic(exc: pydantic.ValidationError, source: str) -> RoadtrainValidationError:
    """The first schema error as a :class:`RoadtrainValidationError`."""
    err = exc.errors(include_url=False)[0]
    loc = tuple(err["loc"])
    kind = err["type"]
    value: Any = err.get("input")
    rule = _RULES.get(kind, str(err["msg"]).removeprefix("Value error, "))
    if kind == "missing":
        value, rule = "<missing>", "is required"
    elif kind == "extra_forbidden":
        rule = f"is not a known key (allowed: {', '.join(_allowed_keys(loc))})"
    elif kind.startswith("union_tag"):
        ctx = err.get("ctx") or {}
        value = ctx.get("tag", value.get("law") if isinstance(value, dict) else value)
        rule = f"needs a key 'law', one of {list(TYRE_LAWS)}"
    return RoadtrainValidationError(_path(loc), _short(value), rule, source=source)


def _allowed_keys(loc: tuple[int | str, ...]) -> list[str]:
    """Field names of the schema class that holds the unknown key at ``loc``."""
    model: Any = CombinationSpec
    for i, part in enumerate(loc[:-1]):
        if isinstance(part, int):
            continue
        if i > 0 and loc[i - 1] == "tyre" and part in TYRE_SPECS:
            model = TYRE_SPECS[str(part)]
            continue
        if part == "axles" and model is RollSpec:
            model = AxleRollSpec
            continue
        model = {
            "units": UnitSpec,
            "axles": AxleSpec,
            "couplings": CouplingSpec,
            "longitudinal": LongitudinalSpec,
            "powertrain": PowertrainSpec,
            "brakes": BrakesSpec,
            "roll": RollSpec,
        }.get(str(part), model)
    return list(model.model_fields)


def _construct(factory: Callable[..., _T], where: str, origin: str, /, **kwargs: Any) -> _T:
    """Call a dataclass constructor, re-raising its error with the full field path."""
    try:
        return factory(**kwargs)
    except RoadtrainValidationError as exc:
        field = exc.field
        if where:
            field = f"{where}{field}" if field.startswith("[") else f"{where}.{field}"
        raise RoadtrainValidationError(field, exc.value, exc.rule, source=origin) from None


def _make_tyre(spec: Any, where: str, source: str) -> Any:
    cls = TYRE_LAWS[spec.law]
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for name in type(spec).model_fields:
        if name == "law":
            continue
        value = getattr(spec, name)
        hint = hints[name]
        if isinstance(hint, type) and issubclass(hint, enum.Enum):
            value = next(m for m in hint if enum_token(m) == value)
        kwargs[name] = value
    return _construct(cls, where, source, **kwargs)


def _build(spec: CombinationSpec, source: str, default_name: str) -> Combination:
    default_tyre = _make_tyre(spec.tyre, "tyre", source) if spec.tyre is not None else None
    units = []
    for i, u in enumerate(spec.units):
        axles = []
        for k, a in enumerate(u.axles):
            where = f"units[{i}].axles[{k}]"
            kwargs: dict[str, Any] = {
                "position": a.position,
                "track_width": a.track_width,
                "tyres": a.tyres,
                "steered": a.steered,
                "driven": a.driven,
                "group": a.group,
            }
            if a.tyre is not None:
                kwargs["tyre"] = _make_tyre(a.tyre, f"{where}.tyre", source)
            elif default_tyre is not None:
                kwargs["tyre"] = default_tyre
            axles.append(_construct(Axle, where, source, **kwargs))
        units.append(
            _construct(
                Unit,
                f"units[{i}]",
                source,
                name=u.name,
                kind=UnitKind(u.kind),
                mass=u.mass,
                yaw_inertia=u.yaw_inertia,
                cog_x=u.cog_x,
                cog_height=u.cog_height,
                axles=tuple(axles),
                body_front=u.body_front,
                body_rear=u.body_rear,
                body_width=u.body_width,
                roll=_make_roll(u.roll, f"units[{i}].roll", source),
            )
        )
    couplings = [
        _construct(
            Coupling,
            f"couplings[{i}]",
            source,
            kind=CouplingKind(c.kind),
            towing_x=c.towing_x,
            towed_x=c.towed_x,
            carries_vertical_load=c.carries_vertical_load,
        )
        for i, c in enumerate(spec.couplings)
    ]
    return _construct(
        Combination,
        "",
        source,
        name=spec.name if spec.name is not None else default_name,
        units=tuple(units),
        couplings=tuple(couplings),
        source=spec.source,
        longitudinal=_make_longitudinal(spec.longitudinal, source),
    )


def _make_roll(spec: RollSpec | None, where: str, source: str) -> RollProperties | None:
    """The optional roll block of a unit, validated."""
    if spec is None:
        return None
    axles = tuple(
        _construct(
            AxleRoll,
            f"{where}.axles[{k}]",
            source,
            roll_stiffness=a.roll_stiffness,
            roll_damping=a.roll_damping,
            unsprung_mass=a.unsprung_mass,
            unsprung_cog_height=a.unsprung_cog_height,
        )
        for k, a in enumerate(spec.axles)
    )
    return _construct(
        RollProperties,
        where,
        source,
        roll_inertia=spec.roll_inertia,
        roll_centre_height=spec.roll_centre_height,
        front_coupling_height=spec.front_coupling_height,
        axles=axles,
    )


def _make_longitudinal(spec: LongitudinalSpec | None, source: str) -> LongitudinalParameters | None:
    """The optional longitudinal block (powertrain, brakes, resistances), validated."""
    if spec is None:
        return None
    p, b = spec.powertrain, spec.brakes
    powertrain = _construct(
        Powertrain,
        "longitudinal.powertrain",
        source,
        engine_power=p.engine_power,
        driveline_efficiency=p.driveline_efficiency,
        max_tractive_force=p.max_tractive_force,
        max_speed=p.max_speed,
    )
    brakes = _construct(
        Brakes,
        "longitudinal.brakes",
        source,
        unit_brake_force=tuple(b.unit_brake_force),
        response_time=b.response_time,
        retarder_force=b.retarder_force,
    )
    return _construct(
        LongitudinalParameters,
        "longitudinal",
        source,
        powertrain=powertrain,
        brakes=brakes,
        rolling_resistance=spec.rolling_resistance,
        drag_area=spec.drag_area,
        air_density=spec.air_density,
    )


def _check_static_loads(combination: Combination, source: str) -> None:
    """Raise unless the static loads can be solved and are finite and non-negative."""
    try:
        # Huge (finite) inputs can overflow to inf/NaN inside the solve: catch that below.
        with np.errstate(all="ignore"):
            loads = static_loads(combination)
    except RoadtrainValidationError as exc:
        raise RoadtrainValidationError(exc.field, exc.value, exc.rule, source=source) from None
    for i, unit_loads in enumerate(loads.axle_loads):
        for k, load in enumerate(unit_loads):
            if not math.isfinite(load):
                raise RoadtrainValidationError(
                    f"units[{i}].axles[{k}]",
                    load,
                    "gives a non-finite static load: the numbers are out of range",
                    source=source,
                )
