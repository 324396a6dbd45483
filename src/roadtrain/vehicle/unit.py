"""Vehicle units: prime movers, trailers and dollies as rigid bodies with axles and a body box."""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Any

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import check_finite, check_positive, quantity
from roadtrain.vehicle.axle import Axle
from roadtrain.vehicle.roll import RollProperties

__all__ = ["UnitKind", "Unit", "PRIME_MOVERS", "DEFAULT_BODY_MARGIN"]

#: Margin [m] of the default body box beyond the outer axles (dynamics-only units).
DEFAULT_BODY_MARGIN = 0.5


class UnitKind(enum.Enum):
    """What a unit is; decides which couplings it may have (:mod:`roadtrain.vehicle.combination`).

    ``FULL_TRAILER`` is the body of a full trailer; its turntable dolly is a separate ``DOLLY``
    unit (a full trailer is two rigid bodies in the yaw plane). ``C_DOLLY`` is a converter dolly
    with a double drawbar: it cannot yaw relative to its towing unit.
    """

    TRACTOR = "tractor"
    RIGID_TRUCK = "rigid_truck"
    SEMITRAILER = "semitrailer"
    LINK_TRAILER = "link_trailer"
    DOLLY = "dolly"
    C_DOLLY = "c_dolly"
    CENTRE_AXLE_TRAILER = "centre_axle_trailer"
    FULL_TRAILER = "full_trailer"


PRIME_MOVERS = frozenset({UnitKind.TRACTOR, UnitKind.RIGID_TRUCK})


@dataclass(frozen=True, slots=True, kw_only=True)
class Unit:
    """One rigid vehicle unit.

    All x positions are measured from the unit reference point, the centre of its first axle,
    positive forward (so the first axle is at 0 and the others are negative). Data measured
    from the centre of gravity instead: :meth:`from_cog_reference` (and :meth:`from_cog` for a
    single position, e.g. of a coupling).

    Parameters
    ----------
    name
        Label used in outputs (``"tractor"``, ``"semitrailer 1"``).
    kind
        What the unit is.
    mass
        Mass of the unit as driven, payload included [kg].
    yaw_inertia
        Yaw moment of inertia about the vertical axis through the CoG [kg m^2].
    cog_x
        x of the centre of gravity [m].
    cog_height
        Height of the centre of gravity above the ground [m].
    axles
        The axles, front to rear.
    body_front, body_rear
        x of the front and rear faces of the body box [m]. The box only matters for outlines,
        swept paths, clearances and the geometric jack-knife limit, never for the equations of
        motion: for dynamics-only use leave both out (``None``); whatever needs the box then
        asks for it through :meth:`body_box`, which names the unit and the missing field.
        (:meth:`dynamics_only` instead fills in a box spanning the axles and the CoG.)
    body_width
        Width of the body box [m].
    roll
        Optional roll properties (suspension roll stiffness, roll centre, unsprung masses) for
        the two-track model and the rollover procedure; ``None``: documented estimates
        (:func:`roadtrain.vehicle.roll.estimate_roll`).
    """

    name: str
    kind: UnitKind
    mass: float = quantity("kg")
    yaw_inertia: float = quantity("kg m^2")
    cog_x: float = quantity("m")
    cog_height: float = quantity("m", default=1.0)
    axles: tuple[Axle, ...]
    body_front: float | None = quantity("m", default=None)
    body_rear: float | None = quantity("m", default=None)
    body_width: float = quantity("m", default=2.55)
    roll: RollProperties | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.kind, UnitKind):
            raise RoadtrainValidationError("kind", self.kind, "must be a UnitKind")
        check_positive("mass", self.mass)
        check_positive("yaw_inertia", self.yaw_inertia)
        check_finite("cog_x", self.cog_x)
        check_positive("cog_height", self.cog_height)
        if (self.body_front is None) != (self.body_rear is None):
            missing = "body_front" if self.body_front is None else "body_rear"
            raise RoadtrainValidationError(
                missing, None, "give both body_front and body_rear, or neither (no body box)"
            )
        if self.body_front is not None and self.body_rear is not None:
            check_finite("body_front", self.body_front)
            check_finite("body_rear", self.body_rear)
        check_positive("body_width", self.body_width)
        if not isinstance(self.axles, tuple) or len(self.axles) == 0:
            raise RoadtrainValidationError("axles", self.axles, "must be a non-empty tuple of Axle")
        positions = [axle.position for axle in self.axles]
        if positions[0] != 0.0:
            raise RoadtrainValidationError(
                "axles[0].position", positions[0], "must be 0 (the first axle is the reference)"
            )
        for k in range(1, len(positions)):
            if not positions[k] < positions[k - 1]:
                raise RoadtrainValidationError(
                    f"axles[{k}].position",
                    positions[k],
                    f"axles must be ordered front to rear (strictly below {positions[k - 1]})",
                )
        groups = [axle.group for axle in self.axles]
        for k in range(1, len(groups)):
            if groups[k] not in (groups[k - 1], groups[k - 1] + 1):
                raise RoadtrainValidationError(
                    f"axles[{k}].group",
                    groups[k],
                    f"groups must be numbered 0, 1, ... front to rear with adjacent axles "
                    f"(previous axle is in group {groups[k - 1]})",
                )
        if groups[0] != 0:
            raise RoadtrainValidationError("axles[0].group", groups[0], "the first group is 0")
        if self.body_front is None or self.body_rear is None:
            pass  # no body box: dynamics only
        elif not self.body_front > self.body_rear:
            raise RoadtrainValidationError(
                "body_rear", self.body_rear, f"must be behind body_front = {self.body_front}"
            )
        elif not self.body_rear <= self.cog_x <= self.body_front:
            raise RoadtrainValidationError(
                "cog_x",
                self.cog_x,
                f"must lie within the body [{self.body_rear}, {self.body_front}]",
            )
        if self.roll is not None:
            if not isinstance(self.roll, RollProperties):
                raise RoadtrainValidationError("roll", self.roll, "must be RollProperties or None")
            self.roll.check_for_unit(len(self.axles), self.mass, self.cog_height)

    @classmethod
    def dynamics_only(cls, **fields: Any) -> Unit:
        """A unit for dynamics-only use: ``body_front`` / ``body_rear`` may be left out and then
        span the axles and the CoG with :data:`DEFAULT_BODY_MARGIN` to spare at each end (the
        box enters only outlines, swept paths and clearances, never the equations of motion).
        Every other field as for :class:`Unit`."""
        axles = fields.get("axles")
        if not isinstance(axles, tuple) or len(axles) == 0 or not isinstance(axles[0], Axle):
            raise RoadtrainValidationError("axles", axles, "must be a non-empty tuple of Axle")
        if "cog_x" not in fields:
            raise RoadtrainValidationError("cog_x", None, "is required")
        xs = [a.position for a in axles] + [float(fields["cog_x"])]
        fields.setdefault("body_front", max(xs) + DEFAULT_BODY_MARGIN)
        fields.setdefault("body_rear", min(xs) - DEFAULT_BODY_MARGIN)
        return cls(**fields)

    @classmethod
    def from_cog_reference(cls, **fields: Any) -> Unit:
        """A unit whose x positions (``axles[k].position``, ``body_front``, ``body_rear``) are
        given from the centre of gravity, positive forward, instead of from the first axle.

        ``cog_x`` must not be given: it follows as minus the first axle's position from the
        CoG. A missing body box is filled in as by :meth:`dynamics_only`. Every other field as
        for :class:`Unit`.

        >>> unit = Unit.from_cog_reference(name="truck", kind=UnitKind.RIGID_TRUCK, mass=1e4,
        ...     yaw_inertia=5e4, axles=(Axle(position=2.0), Axle(position=-3.0)))
        >>> unit.cog_x, [a.position for a in unit.axles]
        (-2.0, [0.0, -5.0])
        """
        if "cog_x" in fields:
            raise RoadtrainValidationError(
                "cog_x", fields["cog_x"], "is implied (0 in CoG coordinates); leave it out"
            )
        axles = fields.get("axles")
        if not isinstance(axles, tuple) or len(axles) == 0 or not isinstance(axles[0], Axle):
            raise RoadtrainValidationError("axles", axles, "must be a non-empty tuple of Axle")
        shift = -axles[0].position  # x from the first axle = x from the CoG + shift
        fields["axles"] = tuple(dataclasses.replace(a, position=a.position + shift) for a in axles)
        for name in ("body_front", "body_rear"):
            if name in fields:
                fields[name] = fields[name] + shift
        return cls.dynamics_only(cog_x=shift, **fields)

    @property
    def has_body_box(self) -> bool:
        """Whether the unit has a body box (``body_front`` and ``body_rear`` given)."""
        return self.body_front is not None and self.body_rear is not None

    def body_box(self, purpose: str = "this") -> tuple[float, float, float]:
        """``(body_front, body_rear, body_width)`` [m]; a clear error naming the unit and the
        field if the unit was defined without a body box (dynamics only) and ``purpose`` (what
        asks for it: outlines, swept paths, clearances, the jack-knife limit) needs one."""
        if self.body_front is None or self.body_rear is None:
            raise RoadtrainValidationError(
                f"unit '{self.name}'.body_front",
                None,
                f"is not given (a dynamics-only unit has no body box) and {purpose} needs the "
                "body box: give body_front and body_rear",
            )
        return float(self.body_front), float(self.body_rear), float(self.body_width)

    def from_cog(self, x_from_cog: float) -> float:
        """A position given from the CoG [m] as a position from the unit reference (first
        axle) [m], e.g. a coupling point measured from the CoG."""
        return float(x_from_cog) + self.cog_x

    @property
    def groups(self) -> tuple[tuple[int, ...], ...]:
        """Axle indices of each axle group, front to rear."""
        n_groups = self.axles[-1].group + 1
        return tuple(
            tuple(k for k, axle in enumerate(self.axles) if axle.group == g)
            for g in range(n_groups)
        )

    def group_centre(self, group: int) -> float:
        """x of the load centre of an axle group (mean axle position, equal load sharing) [m]."""
        indices = self.groups[group]
        return sum(self.axles[k].position for k in indices) / len(indices)

    @property
    def front_overhang(self) -> float:
        """Distance from the first axle forward to the body front [m]."""
        return self.body_box("the front overhang")[0]

    @property
    def rear_overhang(self) -> float:
        """Distance from the last axle back to the body rear [m]."""
        return self.axles[-1].position - self.body_box("the rear overhang")[1]

    @property
    def length(self) -> float:
        """Body length [m]."""
        front, rear, _ = self.body_box("the body length")
        return front - rear

    @property
    def is_prime_mover(self) -> bool:
        """The unit is a tractor or a rigid truck."""
        return self.kind in PRIME_MOVERS
