"""Numeric layout of a combination for the equation kernels.

The generic equations (:mod:`roadtrain.models.one_track_equations`) take plain arrays, so that the
same code runs in numba, NumPy and CasADi. :func:`pack` turns a
:class:`~roadtrain.vehicle.Combination` into those arrays once; every position is re-expressed
relative to the unit's centre of gravity (the thesis's convention in figs. 4.2-4.3: positive
ahead of the CoG).

Array layouts (row per unit / per axle):

``unit_real[i]``
    ``[mass, yaw_inertia, front_coupling_x, rear_coupling_x, body_front_x, body_rear_x,
    body_half_width, kinematic_axle_x]`` [kg, kg m^2, m ...], positions relative to the CoG.
``unit_int[i]``
    ``[first_axle, n_axles, front_coupling_locked]`` (locked: a C-dolly's double drawbar, no
    articulation at that coupling). Unit 0 has no front coupling; its ``front_coupling_locked``
    flag means *prescribed speed*: ``v_x`` of unit 0 is held constant by a longitudinal
    constraint force (:class:`roadtrain.sim.PrescribedSpeed`), handled like a locked coupling.
``axle_real[k]``
    ``[x, static_vertical_load, half_track]`` [m, N, m].
``axle_int[k]``
    ``[unit, steer_input (-1: not steered), tyre_law, driven]``.
``scalars``
    see the ``S_*`` index constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from roadtrain.quantities import check_nonnegative, check_positive, quantity
from roadtrain.tyre import TYRE_PARAM_SIZE
from roadtrain.units import G
from roadtrain.vehicle import Combination, CouplingKind, kinematic_equivalent_axle, static_loads

__all__ = ["Resistance", "PackedCombination", "pack", "resistance_of"]

# unit_real columns
U_MASS, U_INERTIA, U_FRONT, U_REAR, U_BODY_FRONT, U_BODY_REAR, U_HALF_WIDTH, U_KIN_AXLE = range(8)
UNIT_REAL_SIZE = 8
# unit_int columns
UI_FIRST_AXLE, UI_N_AXLES, UI_LOCKED = range(3)
UNIT_INT_SIZE = 3
# axle_real columns
A_X, A_FZ, A_HALF_TRACK = range(3)
AXLE_REAL_SIZE = 3
# axle_int columns
AI_UNIT, AI_STEER, AI_LAW, AI_DRIVEN = range(4)
# scalars
S_GRAVITY, S_ROLLING, S_DRAG, S_V_EPS = range(4)
SCALARS_SIZE = 4


@dataclass(frozen=True, slots=True, kw_only=True)
class Resistance:
    """Driving resistances of the combination.

    Parameters
    ----------
    rolling_coefficient
        Rolling-resistance coefficient f_r [-], force f_r * F_z per axle against its rolling.
    drag_area
        Aerodynamic drag area C_d * A of the whole combination [m^2], acting on unit 0.
    air_density
        Density of air [kg/m^3].
    low_speed_regularisation
        Speed v_eps [m/s] below which slip is regularised: the slip denominator is
        ``|v_x| + v_eps (1 - |v_x| / (4 v_eps))^4`` below ``4 v_eps`` and exactly ``|v_x|``
        above; it stays >= v_eps at standstill, so tyre forces become viscous and the motion
        kinematic.
    """

    rolling_coefficient: float = quantity("-", default=0.005)
    drag_area: float = quantity("m^2", default=6.0)
    air_density: float = quantity("kg/m^3", default=1.2)
    low_speed_regularisation: float = quantity("m/s", default=0.5)

    def __post_init__(self) -> None:
        check_nonnegative("rolling_coefficient", self.rolling_coefficient)
        check_nonnegative("drag_area", self.drag_area)
        check_nonnegative("air_density", self.air_density)
        check_positive("low_speed_regularisation", self.low_speed_regularisation)


@dataclass(frozen=True, slots=True, kw_only=True)
class PackedCombination:
    """A combination as the arrays the kernels read (see the module docstring)."""

    combination: Combination
    unit_real: np.ndarray
    unit_int: np.ndarray
    axle_real: np.ndarray
    axle_int: np.ndarray
    tyre_params: np.ndarray
    scalars: np.ndarray
    steer_axles: tuple[int, ...]
    axle_names: tuple[str, ...] = field(default=())

    @property
    def n_units(self) -> int:
        """Number of units."""
        return int(self.unit_real.shape[0])

    @property
    def n_axles(self) -> int:
        """Number of physical axles."""
        return int(self.axle_real.shape[0])

    @property
    def n_steer(self) -> int:
        """Number of steer inputs (steered axles)."""
        return len(self.steer_axles)

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays in the order the kernels take them."""
        return (
            self.unit_real,
            self.unit_int,
            self.axle_real,
            self.axle_int,
            self.tyre_params,
            self.scalars,
        )


def resistance_of(combination: Combination) -> Resistance:
    """The driving resistances of ``combination``: the one source every model uses.

    The combination's own values (``longitudinal.rolling_resistance``, ``drag_area`` and
    ``air_density``, from its parameter set) when it has a
    :class:`~roadtrain.vehicle.LongitudinalParameters` sub-object, else the
    :class:`Resistance` defaults. A standard that prescribes other values passes its own
    :class:`Resistance` to the model instead.
    """
    lon = combination.longitudinal
    if lon is None:
        return Resistance()
    return Resistance(
        rolling_coefficient=lon.rolling_resistance,
        drag_area=lon.drag_area,
        air_density=lon.air_density,
    )


def pack(
    combination: Combination,
    resistance: Resistance | None = None,
    *,
    allow_locked: bool = False,
    gravity: float = G,
) -> PackedCombination:
    """Pack ``combination`` (and its driving resistances) into kernel arrays.

    Locked (``RIGID``) couplings, as of a C-dolly, are flagged in ``unit_int[:, UI_LOCKED]``;
    a model whose equations honour the flag passes ``allow_locked=True``, any other model gets a
    clear error instead of silently articulating the coupling. ``resistance`` defaults to
    :func:`resistance_of` the combination; ``gravity`` [m/s^2] defaults to standard gravity
    9.80665 (ISO 80000-3).
    """
    from roadtrain.errors import RoadtrainValidationError

    check_positive("gravity", gravity)
    resistance = resistance or resistance_of(combination)
    for i, coupling in enumerate(combination.couplings):
        if coupling.kind is CouplingKind.RIGID and not allow_locked:
            raise RoadtrainValidationError(
                f"couplings[{i}].kind",
                "rigid",
                "locked couplings (C-dolly) are not modelled "
                "by this model; use the one-track or the kinematic model",
            )
    loads = static_loads(combination, gravity)
    units = combination.units
    n = len(units)
    unit_real = np.zeros((n, UNIT_REAL_SIZE))
    unit_int = np.zeros((n, UNIT_INT_SIZE), dtype=np.int64)
    axle_rows: list[list[float]] = []
    axle_ints: list[list[int]] = []
    tyre_rows: list[np.ndarray] = []
    steer_axles: list[int] = []
    names: list[str] = []
    for i, unit in enumerate(units):
        cog = unit.cog_x
        front = combination.couplings[i - 1].towed_x if i > 0 else cog
        rear = combination.couplings[i].towing_x if i < n - 1 else cog
        if i == 0:
            steer_x = max(a.position for a in unit.axles if a.steered)
            lead = steer_x
        else:
            lead = front
        kin_x = kinematic_equivalent_axle(unit, lead) if lead > unit.group_centre(-1) else lead
        # no body box (a dynamics-only unit): NaN, never read by the equations; the System's
        # box accessors refuse it by name
        box_front = unit.body_front - cog if unit.body_front is not None else math.nan
        box_rear = unit.body_rear - cog if unit.body_rear is not None else math.nan
        unit_real[i] = [
            unit.mass,
            unit.yaw_inertia,
            front - cog,
            rear - cog,
            box_front,
            box_rear,
            0.5 * unit.body_width,
            kin_x - cog,
        ]
        locked = i > 0 and combination.couplings[i - 1].kind is CouplingKind.RIGID
        unit_int[i] = [len(axle_rows), len(unit.axles), int(locked)]
        for k, axle in enumerate(unit.axles):
            fz = loads.axle_loads[i][k]
            axle_rows.append([axle.position - cog, fz, 0.5 * axle.track_width])
            steer_index = -1
            if axle.steered:
                steer_index = len(steer_axles)
                steer_axles.append(len(axle_rows) - 1)
            axle_ints.append([i, steer_index, axle.tyre.law_code, int(axle.driven)])
            row = np.asarray(axle.tyre.parameters(fz), dtype=float)
            assert row.shape == (TYRE_PARAM_SIZE,)
            tyre_rows.append(row)
            names.append(f"u{i}a{k}")
    scalars = np.zeros(SCALARS_SIZE)
    scalars[S_GRAVITY] = gravity
    scalars[S_ROLLING] = resistance.rolling_coefficient
    scalars[S_DRAG] = 0.5 * resistance.air_density * resistance.drag_area
    scalars[S_V_EPS] = resistance.low_speed_regularisation
    return PackedCombination(
        combination=combination,
        unit_real=unit_real,
        unit_int=unit_int,
        axle_real=np.array(axle_rows, dtype=float),
        axle_int=np.array(axle_ints, dtype=np.int64),
        tyre_params=np.array(tyre_rows, dtype=float),
        scalars=scalars,
        steer_axles=tuple(steer_axles),
        axle_names=tuple(names),
    )
