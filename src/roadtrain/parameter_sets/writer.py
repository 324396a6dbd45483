"""Write combination parameter sets (YAML): the inverse of :mod:`roadtrain.parameter_sets.loader`.

:func:`combination_to_dict` gives the YAML form of a :class:`~roadtrain.vehicle.Combination`
(the most common tyre becomes the file's default), :func:`save_combination` writes it, checked
by loading it back before anything is written.
"""

from __future__ import annotations

import collections
import dataclasses
import enum
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from roadtrain.errors import RoadtrainValidationError
from roadtrain.parameter_sets.loader import parse_combination
from roadtrain.parameter_sets.schema import TYRE_LAWS, enum_token
from roadtrain.vehicle import Combination
from roadtrain.vehicle.roll import RollProperties

__all__ = ["combination_to_dict", "save_combination"]


def _tyre_to_dict(tyre: Any, where: str) -> dict[str, Any]:
    law = next((name for name, cls in TYRE_LAWS.items() if type(tyre) is cls), None)
    if law is None:
        raise RoadtrainValidationError(
            where, type(tyre).__name__, f"has no YAML form (known laws: {list(TYRE_LAWS)})"
        )
    out: dict[str, Any] = {"law": law}
    for f in dataclasses.fields(tyre):
        value = getattr(tyre, f.name)
        out[f.name] = enum_token(value) if isinstance(value, enum.Enum) else _plain(value)
    return out


def _plain(value: Any) -> Any:
    """Python scalars only, so that ``yaml.safe_dump`` can write them (no numpy types)."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    return value


def _fields(obj: Any, names: tuple[str, ...]) -> dict[str, Any]:
    """``{name: plain value of obj.name}`` for ``names``, in that order."""
    return {name: _plain(getattr(obj, name)) for name in names}


def _roll_to_dict(roll: RollProperties) -> dict[str, Any]:
    """The YAML form of a unit's roll block."""
    doc = _fields(roll, ("roll_inertia", "roll_centre_height", "front_coupling_height"))
    axle_fields = ("roll_stiffness", "roll_damping", "unsprung_mass", "unsprung_cog_height")
    doc["axles"] = [_fields(a, axle_fields) for a in roll.axles]
    return doc


_UNIT_FIELDS = (
    "mass",
    "yaw_inertia",
    "cog_x",
    "cog_height",
    "body_front",
    "body_rear",
    "body_width",
)


def combination_to_dict(combination: Combination, *, description: str = "") -> dict[str, Any]:
    """The parameter-set document of ``combination`` (plain Python data, schema order).

    The most common axle tyre becomes the file's default ``tyre``; other axles name their own.

    Raises
    ------
    RoadtrainValidationError
        If a tyre has no YAML form.
    """
    tyres: dict[tuple[int, int], dict[str, Any]] = {}
    for i, unit in enumerate(combination.units):
        for k, axle in enumerate(unit.axles):
            tyres[i, k] = _tyre_to_dict(axle.tyre, f"units[{i}].axles[{k}].tyre")
    counts = collections.Counter(tuple(t.items()) for t in tyres.values())
    default = dict(counts.most_common(1)[0][0]) if counts else None

    doc: dict[str, Any] = {"name": combination.name, "source": combination.source}
    if description:
        doc["description"] = description
    if default is not None:
        doc["tyre"] = default
    doc["units"] = []
    for i, unit in enumerate(combination.units):
        axles = []
        for k, axle in enumerate(unit.axles):
            entry = _fields(
                axle, ("position", "track_width", "tyres", "steered", "driven", "group")
            )
            if tyres[i, k] != default:
                entry["tyre"] = tyres[i, k]
            axles.append(entry)
        doc["units"].append(
            {
                "name": unit.name,
                "kind": enum_token(unit.kind),
                **_fields(unit, _UNIT_FIELDS),
                "axles": axles,
            }
        )
        if unit.roll is not None:
            doc["units"][-1]["roll"] = _roll_to_dict(unit.roll)
    doc["couplings"] = [
        {
            "kind": enum_token(c.kind),
            **_fields(c, ("towing_x", "towed_x", "carries_vertical_load")),
        }
        for c in combination.couplings
    ]
    if combination.longitudinal is not None:
        lon = combination.longitudinal
        doc["longitudinal"] = {
            "powertrain": _fields(
                lon.powertrain, tuple(f.name for f in dataclasses.fields(lon.powertrain))
            ),
            "brakes": {
                "unit_brake_force": [_plain(v) for v in lon.brakes.unit_brake_force],
                **_fields(lon.brakes, ("response_time", "retarder_force")),
            },
            **_fields(lon, ("rolling_resistance", "drag_area", "air_density")),
        }
    return doc


def save_combination(
    combination: Combination, path: str | os.PathLike[str], *, description: str = ""
) -> Path:
    """Write ``combination`` as a parameter-set file that loads back equal.

    The text is checked by loading it back before anything is written, then written to a
    temporary file in the target directory and renamed over ``path``, so an error never leaves a
    half-written file or destroys an existing one.

    Parameters
    ----------
    combination
        The combination to write.
    path
        Target file (``.yaml``).
    description
        Free text stored in the file's ``description``.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    RoadtrainValidationError
        If the combination cannot be written in a form that loads back equal (a tyre without a
        YAML form, or a combination whose static loads cannot be solved).
    OSError
        If the file cannot be written.
    """
    target = Path(path)
    doc = combination_to_dict(combination, description=description)
    header = (
        "# roadtrain combination parameter set. Positions in m from each unit's first axle,\n"
        "# positive forward; SI units throughout (see roadtrain.parameter_sets.schema).\n"
    )
    text = header + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=100)
    back = parse_combination(text, source=str(target), default_name=target.stem)
    if back != combination:
        raise RoadtrainValidationError(
            "combination", combination.name, "does not survive a YAML round trip", str(target)
        )
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise
    return target
