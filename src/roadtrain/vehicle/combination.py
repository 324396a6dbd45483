"""Couplings and combinations: a sequence of units joined by couplings.

Coupling ``i`` joins unit ``i`` (towing) to unit ``i + 1`` (towed). A combination is never "a
vehicle with a trailer slot": B-doubles, A-doubles and road trains are all just longer sequences.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import check_finite, quantity
from roadtrain.vehicle.powertrain import LongitudinalParameters
from roadtrain.vehicle.unit import Unit, UnitKind

__all__ = ["CouplingKind", "Coupling", "Combination"]


class CouplingKind(enum.Enum):
    """How two units are joined; all are yaw pins except ``RIGID`` (a C-dolly's double drawbar)."""

    FIFTH_WHEEL = "fifth_wheel"
    DRAWBAR = "drawbar"
    RIGID = "rigid"


#: Which front coupling each towed unit kind takes.
_FRONT_COUPLING = {
    UnitKind.SEMITRAILER: {CouplingKind.FIFTH_WHEEL},
    UnitKind.LINK_TRAILER: {CouplingKind.FIFTH_WHEEL},
    UnitKind.FULL_TRAILER: {CouplingKind.FIFTH_WHEEL},
    UnitKind.DOLLY: {CouplingKind.DRAWBAR},
    UnitKind.C_DOLLY: {CouplingKind.RIGID},
    UnitKind.CENTRE_AXLE_TRAILER: {CouplingKind.DRAWBAR},
}

#: How far behind the rear face of its body a towing unit's drawbar hitch may sit [m]. Hitches
#: are often mounted on a beam that protrudes behind the body: OpenPBS ``Adouble6x4`` has the
#: semitrailer hitch at -4.0 m with the body ending at -3.0 m. A fifth wheel is always on the body.
MAX_HITCH_BEHIND_BODY = 1.5


@dataclass(frozen=True, slots=True, kw_only=True)
class Coupling:
    """A coupling between a towing and a towed unit.

    Parameters
    ----------
    kind
        Fifth wheel (kingpin on the towed unit), drawbar (eye on the towed unit, hitch/pin on the
        towing unit) or rigid (no relative yaw).
    towing_x
        x of the coupling point on the towing unit, from its reference point [m].
    towed_x
        x of the coupling point on the towed unit (kingpin or drawbar eye), from its reference
        point [m].
    carries_vertical_load
        The coupling transmits vertical force (a fifth wheel always; a drawbar that is rigid in
        pitch, as on converter dollies and centre-axle trailers, too).
    """

    kind: CouplingKind
    towing_x: float = quantity("m")
    towed_x: float = quantity("m")
    carries_vertical_load: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.kind, CouplingKind):
            raise RoadtrainValidationError("kind", self.kind, "must be a CouplingKind")
        check_finite("towing_x", self.towing_x)
        check_finite("towed_x", self.towed_x)
        if self.kind is CouplingKind.FIFTH_WHEEL and not self.carries_vertical_load:
            raise RoadtrainValidationError(
                "carries_vertical_load", False, "a fifth wheel always carries vertical load"
            )


@dataclass(frozen=True, slots=True, kw_only=True)
class Combination:
    """A vehicle combination: units 0..n-1 (unit 0 the prime mover) and couplings 0..n-2.

    Parameters
    ----------
    name
        Label of the combination.
    units
        The units, prime mover first.
    couplings
        ``couplings[i]`` joins ``units[i]`` to ``units[i + 1]``.
    source
        Where the data come from (citation or "estimate: ..."), carried into every result.
    longitudinal
        Powertrain, brakes and driving resistances (optional sub-object, see
        :mod:`roadtrain.vehicle.powertrain`); the longitudinal standards need it.
    """

    name: str
    units: tuple[Unit, ...]
    couplings: tuple[Coupling, ...] = ()
    source: str = "unspecified"
    longitudinal: LongitudinalParameters | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.units, tuple) or len(self.units) == 0:
            raise RoadtrainValidationError("units", self.units, "must be a non-empty tuple of Unit")
        if not isinstance(self.couplings, tuple) or len(self.couplings) != len(self.units) - 1:
            raise RoadtrainValidationError(
                "couplings",
                len(self.couplings) if isinstance(self.couplings, tuple) else self.couplings,
                f"a combination of {len(self.units)} units needs exactly "
                f"{len(self.units) - 1} couplings",
            )
        first = self.units[0]
        if not first.is_prime_mover:
            raise RoadtrainValidationError(
                "units[0].kind", first.kind.value, "the first unit must be a tractor or rigid truck"
            )
        if not any(axle.steered for axle in first.axles):
            raise RoadtrainValidationError(
                "units[0].axles", "no steered axle", "the prime mover needs a steered axle"
            )
        for i, coupling in enumerate(self.couplings):
            self._check_coupling(i, coupling)
        self._check_longitudinal()

    def _check_longitudinal(self) -> None:
        if self.longitudinal is None:
            return
        if not isinstance(self.longitudinal, LongitudinalParameters):
            raise RoadtrainValidationError(
                "longitudinal", self.longitudinal, "must be LongitudinalParameters or None"
            )
        forces = self.longitudinal.brakes.unit_brake_force
        if len(forces) != len(self.units):
            raise RoadtrainValidationError(
                "longitudinal.brakes.unit_brake_force",
                forces,
                f"needs one value per unit ({len(self.units)})",
            )
        if not any(axle.driven for axle in self.units[0].axles):
            raise RoadtrainValidationError(
                "longitudinal", "powertrain", "the prime mover has no driven axle"
            )

    def _check_coupling(self, i: int, coupling: Coupling) -> None:
        towing, towed = self.units[i], self.units[i + 1]
        where = f"couplings[{i}]"
        if towed.is_prime_mover:
            raise RoadtrainValidationError(
                f"units[{i + 1}].kind", towed.kind.value, "only unit 0 may be a prime mover"
            )
        allowed = _FRONT_COUPLING[towed.kind]
        if coupling.kind not in allowed:
            raise RoadtrainValidationError(
                f"{where}.kind",
                coupling.kind.value,
                f"a {towed.kind.value} is towed by {sorted(k.value for k in allowed)}",
            )
        # without body boxes (dynamics-only units) the coupling points cannot be checked
        # against the bodies
        if towing.body_front is not None and towing.body_rear is not None:
            rearmost = towing.body_rear
            if coupling.kind is not CouplingKind.FIFTH_WHEEL:
                rearmost -= MAX_HITCH_BEHIND_BODY
            if not rearmost <= coupling.towing_x <= towing.body_front:
                raise RoadtrainValidationError(
                    f"{where}.towing_x",
                    coupling.towing_x,
                    f"must lie on the towing unit '{towing.name}' "
                    f"[{rearmost}, {towing.body_front}]",
                )
        if coupling.kind is CouplingKind.FIFTH_WHEEL:
            if towed.body_front is None or towed.body_rear is None:
                pass
            elif not towed.body_rear <= coupling.towed_x <= towed.body_front:
                raise RoadtrainValidationError(
                    f"{where}.towed_x",
                    coupling.towed_x,
                    f"the kingpin must lie on the towed unit '{towed.name}' "
                    f"[{towed.body_rear}, {towed.body_front}]",
                )
        elif coupling.towed_x <= 0.0:
            raise RoadtrainValidationError(
                f"{where}.towed_x",
                coupling.towed_x,
                f"the drawbar eye of '{towed.name}' must lie ahead of its first axle (> 0)",
            )

    # --- derived quantities ---------------------------------------------------------------
    @property
    def n_units(self) -> int:
        """Number of units."""
        return len(self.units)

    @property
    def total_mass(self) -> float:
        """Sum of the unit masses [kg]."""
        return sum(unit.mass for unit in self.units)

    def reference_offsets(self) -> tuple[float, ...]:
        """x of each unit's reference point in straight running, from unit 0's reference [m]."""
        offsets = [0.0]
        for i, coupling in enumerate(self.couplings):
            offsets.append(offsets[i] + coupling.towing_x - coupling.towed_x)
        return tuple(offsets)

    @property
    def total_length(self) -> float:
        """Overall length in straight running, front face to rearmost face [m]."""
        offsets = self.reference_offsets()
        boxes = [u.body_box("the overall length") for u in self.units]
        front = max(o + box[0] for o, box in zip(offsets, boxes, strict=True))
        rear = min(o + box[1] for o, box in zip(offsets, boxes, strict=True))
        return front - rear
