"""A model bound to a combination: the one boundary between the equations and their users.

The equations work on packed arrays (:mod:`roadtrain.models.layout`); nobody outside
:mod:`roadtrain.models` should have to (DESIGN.md section 4a). :class:`System` gives, by name:

* the state, input and output indices (``system.state_index("articulation_0")``,
  ``system.input_slice("fx")``), resolved once, so compiled controllers still get plain
  index arrays;
* the derived quantities simulations, drivers and standards need (axle positions and loads,
  steered and driven axles, masses, driving resistances, body boxes, cornering stiffnesses);
* capability flags (longitudinal forces, roll, locked couplings, steered trailer axles,
  prescribed speed, driver support);
* its compiled forms, through one method, :meth:`System.compiled`.

>>> system = System(OneTrackModel(load_combination("a_double_6x4")))
>>> system.state_index("vx_0"), system.input_slice("fx")
(6, slice(1, 12, None))

Positions are relative to each unit's centre of gravity, positive forward (thesis figs.
4.2-4.3), in metres; forces in newtons; masses in kilograms.

:class:`VehicleModel` is the protocol every model implements (the one-track, kinematic and
two-track models); code above the models types against it instead of ``Any`` and asks the
model's :class:`Capabilities` instead of comparing names.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models.layout import (
    A_FZ,
    A_HALF_TRACK,
    A_X,
    AI_DRIVEN,
    AI_STEER,
    AI_UNIT,
    S_DRAG,
    S_GRAVITY,
    S_ROLLING,
    S_V_EPS,
    U_BODY_FRONT,
    U_BODY_REAR,
    U_FRONT,
    U_HALF_WIDTH,
    U_INERTIA,
    U_KIN_AXLE,
    U_MASS,
    U_REAR,
    UI_LOCKED,
    PackedCombination,
)
from roadtrain.quantities import quantity
from roadtrain.tyre import P_CORNERING_COEFFICIENT, P_CORNERING_STIFFNESS_CONSTANT
from roadtrain.vehicle import Combination

if TYPE_CHECKING:
    from roadtrain.models.linear import LinearModel

__all__ = ["Capabilities", "CompiledForms", "System", "VehicleModel", "INPUT_GROUPS"]

#: Input groups of :meth:`System.input_slice`: the name prefix of each group's inputs.
INPUT_GROUPS = ("steer", "fx", "grade", "speed")


@dataclass(frozen=True, slots=True, kw_only=True)
class Capabilities:
    """What a model's equations can represent (class-level facts of a model type).

    Parameters
    ----------
    longitudinal_forces
        The inputs are tyre force demands and ``vx_0`` is a state (one-track, two-track); a
        kinematic model takes the speed as an input instead.
    roll
        Roll states and lateral load transfer (two-track).
    locked_couplings
        Rigid (C-dolly) couplings are honoured.
    steered_trailer_axles
        Steered axles on towed units are honoured.
    prescribed_speed
        The equations can hold ``vx_0`` exactly by a constraint force.
    driver
        The two-point driver model can close the loop around this model.
    """

    longitudinal_forces: bool
    roll: bool = False
    locked_couplings: bool = True
    steered_trailer_axles: bool = True
    prescribed_speed: bool = False
    driver: bool = False


@dataclass(frozen=True, slots=True, kw_only=True)
class CompiledForms:
    """What the compiled kernels take from a system (see :mod:`roadtrain.sim.kernel`).

    Parameters
    ----------
    equations
        The generic equations (one formulation; numba, NumPy and CasADi forms derive from it).
    dynamics
        Their numba form.
    arrays
        The packed arrays, in the order the equations take them.
    nq
        Number of generalised coordinates (index of ``vx_0`` when it is a state).
    n_inputs
        Length of the input vector.
    tau_per_speed
        Fastest tyre lag per unit speed [s/(m/s)] (sub-stepping of the kernel).
    v_eps
        Low-speed slip regularisation speed [m/s].
    """

    equations: Any
    dynamics: Any
    arrays: tuple[np.ndarray, ...]
    nq: int
    n_inputs: int
    tau_per_speed: float = quantity("s/(m/s)")
    v_eps: float = quantity("m/s")


@runtime_checkable
class VehicleModel(Protocol):
    """The interface of a vehicle model bound to a combination (DESIGN.md section 3)."""

    name: str
    combination: Combination
    packed: PackedCombination
    capabilities: Capabilities

    @property
    def state_names(self) -> tuple[str, ...]: ...

    @property
    def input_names(self) -> tuple[str, ...]: ...

    @property
    def n_units(self) -> int: ...

    @property
    def n_states(self) -> int: ...

    @property
    def n_inputs(self) -> int: ...

    @property
    def nq(self) -> int: ...

    @property
    def equations(self) -> Any: ...

    @property
    def dynamics(self) -> Any: ...

    def initial_state(
        self, speed: float = 0.0, *, x: float = 0.0, y: float = 0.0, heading: float = 0.0
    ) -> np.ndarray: ...

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray: ...

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> dict[str, float]: ...

    def steer_input_name(self, steered_axle: int = 0) -> str: ...

    def tau_per_speed(self) -> float: ...


class System:
    """A model bound to its combination, addressed by name (module docstring).

    Parameters
    ----------
    model
        A :class:`VehicleModel` (:class:`~roadtrain.models.OneTrackModel`,
        :class:`~roadtrain.models.KinematicModel`, :class:`~roadtrain.models.TwoTrackModel`).
    """

    def __init__(self, model: VehicleModel) -> None:
        if not isinstance(model, VehicleModel):
            raise RoadtrainValidationError(
                "model", type(model).__name__, "must be a roadtrain vehicle model"
            )
        self.model = model
        self._states = {name: k for k, name in enumerate(model.state_names)}
        self._linearised: dict[float, LinearModel] = {}
        self._compiled: dict[bool, tuple[PackedCombination, CompiledForms]] = {}
        self._inputs = {name: k for k, name in enumerate(model.input_names)}

    @classmethod
    def bind(cls, model_type: type[Any], combination: Combination, **options: Any) -> System:
        """``System(model_type(combination, **options))``: bind a model type to a combination."""
        return cls(model_type(combination, **options))

    def __repr__(self) -> str:
        return f"System({self.model.name}, {self.combination.name!r})"

    # --- names and indices ------------------------------------------------------------------
    @property
    def combination(self) -> Combination:
        """The bound combination."""
        return self.model.combination

    @property
    def packed(self) -> PackedCombination:
        """The packed arrays (for the models package and the compiled kernels)."""
        return self.model.packed

    @property
    def capabilities(self) -> Capabilities:
        """What the model's equations represent."""
        return self.model.capabilities

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the states, in order."""
        return self.model.state_names

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the inputs, in order."""
        return self.model.input_names

    @property
    def n_states(self) -> int:
        """Length of the state vector."""
        return len(self._states)

    @property
    def n_inputs(self) -> int:
        """Length of the input vector."""
        return len(self._inputs)

    @property
    def nq(self) -> int:
        """Number of generalised coordinates."""
        return self.model.nq

    def state_index(self, name: str) -> int:
        """Index of state ``name`` in the state vector, or a clear error."""
        try:
            return self._states[name]
        except KeyError:
            raise RoadtrainValidationError(
                "state", name, f"unknown state; the model has {list(self._states)}"
            ) from None

    def input_index(self, name: str) -> int:
        """Index of input ``name`` (``"steer"``: the first steered axle's input)."""
        key = self.steer_input if name == "steer" else name
        try:
            return self._inputs[key]
        except KeyError:
            raise RoadtrainValidationError(
                "input", name, f"unknown input; the model takes {list(self._inputs)}"
            ) from None

    def input_indices(self, names: tuple[str, ...] | list[str]) -> np.ndarray:
        """Indices of ``names`` as an ``int64`` array (for compiled controllers)."""
        return np.array([self.input_index(n) for n in names], dtype=np.int64)

    def input_slice(self, group: str) -> slice:
        """The contiguous inputs of ``group`` (:data:`INPUT_GROUPS`: ``steer``, ``fx``,
        ``grade``, ``speed``); an empty slice if the model has none of that group."""
        if group not in INPUT_GROUPS:
            raise RoadtrainValidationError("group", group, f"must be one of {INPUT_GROUPS}")
        hits = [
            k
            for k, name in enumerate(self.input_names)
            if name == group or name.startswith(group + "_")
        ]
        if not hits:
            return slice(0, 0)
        if hits != list(range(hits[0], hits[-1] + 1)):
            raise RoadtrainValidationError("group", group, "inputs are not contiguous")
        return slice(hits[0], hits[-1] + 1)

    def input_group(self, group: str) -> tuple[str, ...]:
        """Names of the inputs of ``group``, in order."""
        return self.input_names[self.input_slice(group)]

    @property
    def steer_input(self) -> str:
        """Input name of the first steered axle (what ``"steer"`` stands for)."""
        return self.model.steer_input_name()

    @property
    def speed_state(self) -> int | None:
        """Index of ``vx_0`` (longitudinal speed of unit 0) if it is a state, else None."""
        return self._states.get("vx_0")

    @cached_property
    def output_names(self) -> tuple[str, ...]:
        """Names of the output channels of a run (as in a ``SimulationResult``)."""
        x = self.model.initial_state(1.0)
        u = np.zeros(self.n_inputs)
        return tuple(self.model.outputs(0.0, x, u))

    # --- derived quantities ---------------------------------------------------------------
    @property
    def n_units(self) -> int:
        """Number of units."""
        return self.packed.n_units

    @property
    def n_axles(self) -> int:
        """Number of physical axles."""
        return self.packed.n_axles

    @property
    def axle_names(self) -> tuple[str, ...]:
        """``u<i>a<k>`` per axle (unit i, k-th axle of that unit), front to rear."""
        return self.packed.axle_names

    def _unit_col(self, col: int) -> np.ndarray:
        return np.array(self.packed.unit_real[:, col], dtype=float)

    def _axle_col(self, col: int) -> np.ndarray:
        return np.array(self.packed.axle_real[:, col], dtype=float)

    @property
    def unit_masses(self) -> np.ndarray:
        """Mass of each unit [kg]."""
        return self._unit_col(U_MASS)

    @property
    def total_mass(self) -> float:
        """Mass of the combination [kg]."""
        return float(sum(u.mass for u in self.combination.units))

    @property
    def yaw_inertias(self) -> np.ndarray:
        """Yaw inertia of each unit about its CoG [kg m^2]."""
        return self._unit_col(U_INERTIA)

    @property
    def front_coupling_x(self) -> np.ndarray:
        """Front coupling point of each unit from its CoG [m] (unit 0: 0)."""
        return self._unit_col(U_FRONT)

    @property
    def rear_coupling_x(self) -> np.ndarray:
        """Rear coupling point of each unit from its CoG [m] (last unit: 0)."""
        return self._unit_col(U_REAR)

    @property
    def kinematic_axle_x(self) -> np.ndarray:
        """Kinematic equivalent axle of each unit from its CoG [m] (digest 5.5)."""
        return self._unit_col(U_KIN_AXLE)

    @property
    def has_body_boxes(self) -> bool:
        """Whether every unit has a body box (dynamics-only units have none)."""
        return all(unit.has_body_box for unit in self.combination.units)

    def _boxes(self, column: int, purpose: str) -> np.ndarray:
        for unit in self.combination.units:
            unit.body_box(purpose)  # a clear error naming the unit without a box
        return self._unit_col(column)

    @property
    def body_front_x(self) -> np.ndarray:
        """Front of each body box from its CoG [m] (a clear error for a unit without a box)."""
        return self._boxes(U_BODY_FRONT, "the body outline (System.body_front_x)")

    @property
    def body_rear_x(self) -> np.ndarray:
        """Rear of each body box from its CoG [m] (a clear error for a unit without a box)."""
        return self._boxes(U_BODY_REAR, "the body outline (System.body_rear_x)")

    @property
    def body_half_width(self) -> np.ndarray:
        """Half width of each body box [m]."""
        return self._unit_col(U_HALF_WIDTH)

    @property
    def axle_x(self) -> np.ndarray:
        """Position of each axle from its unit's CoG [m]."""
        return self._axle_col(A_X)

    @property
    def axle_loads(self) -> np.ndarray:
        """Static vertical load of each axle [N]."""
        return self._axle_col(A_FZ)

    @property
    def axle_half_track(self) -> np.ndarray:
        """Half track width of each axle [m]."""
        return self._axle_col(A_HALF_TRACK)

    @property
    def axle_units(self) -> np.ndarray:
        """Unit index of each axle."""
        return np.array(self.packed.axle_int[:, AI_UNIT], dtype=np.int64)

    def axles_of(self, unit: int) -> np.ndarray:
        """Axle indices of ``unit``, front to rear."""
        return np.flatnonzero(self.axle_units == unit)

    @property
    def steered_axles(self) -> tuple[int, ...]:
        """Axle indices of the steered axles, in steer-input order."""
        return self.packed.steer_axles

    @property
    def steered(self) -> np.ndarray:
        """Whether each axle is steered."""
        return np.asarray(self.packed.axle_int[:, AI_STEER] >= 0)

    @property
    def steer_axle_x(self) -> float:
        """Position of the first steered axle from unit 0's CoG [m]."""
        return float(self.packed.axle_real[self.steered_axles[0], A_X])

    @property
    def driven(self) -> np.ndarray:
        """Whether each axle is driven."""
        return np.asarray(self.packed.axle_int[:, AI_DRIVEN] > 0)

    @property
    def drive_weights(self) -> np.ndarray:
        """Share of a drive force per axle: driven axles by static load (sums to 1; all zero
        if nothing is driven)."""
        drive = np.where(self.driven, self.axle_loads, 0.0)
        total = drive.sum()
        return drive / total if total > 0 else drive

    @property
    def brake_weights(self) -> np.ndarray:
        """Share of a braking force per axle: every axle by static load (sums to 1)."""
        loads = self.axle_loads
        return np.asarray(loads / loads.sum())

    @property
    def cornering_stiffness(self) -> np.ndarray:
        """Cornering stiffness of each axle at its static load [N/rad]."""
        p = self.packed
        return np.asarray(
            p.tyre_params[:, P_CORNERING_COEFFICIENT] * p.axle_real[:, A_FZ]
            + p.tyre_params[:, P_CORNERING_STIFFNESS_CONSTANT]
        )

    @property
    def gravity(self) -> float:
        """Gravitational acceleration the equations use [m/s^2]."""
        return float(self.packed.scalars[S_GRAVITY])

    @property
    def rolling_coefficient(self) -> float:
        """Rolling-resistance coefficient f_r [-]."""
        return float(self.packed.scalars[S_ROLLING])

    @property
    def drag_coefficient(self) -> float:
        """Air-drag coefficient ``0.5 rho C_d A`` [N s^2/m^2] (drag force ``k v |v|``)."""
        return float(self.packed.scalars[S_DRAG])

    @property
    def constant_resistance(self) -> float:
        """Rolling resistance of the whole combination on the level, ``f_r m g`` [N]."""
        return self.rolling_coefficient * self.total_mass * self.gravity

    @property
    def low_speed_regularisation(self) -> float:
        """Slip regularisation speed v_eps [m/s]."""
        return float(self.packed.scalars[S_V_EPS])

    # --- capability flags (this combination on this model) --------------------------------
    @property
    def has_forces(self) -> bool:
        """Inputs are force demands and ``vx_0`` is a state."""
        return self.capabilities.longitudinal_forces

    @property
    def has_roll(self) -> bool:
        """The model has roll states."""
        return self.capabilities.roll

    @property
    def has_locked_couplings(self) -> bool:
        """The combination has a locked (C-dolly) coupling."""
        return bool(np.any(self.packed.unit_int[1:, UI_LOCKED] != 0))

    @property
    def has_steered_trailer_axles(self) -> bool:
        """The combination has a steered axle on a towed unit."""
        return bool(np.any(self.steered & (self.axle_units > 0)))

    @property
    def has_driven_axle(self) -> bool:
        """At least one axle is driven."""
        return bool(np.any(self.driven))

    @property
    def supports_driver(self) -> bool:
        """The two-point driver can drive this system (a one-track model with a driven axle)."""
        return self.capabilities.driver and self.has_driven_axle

    def linearised(self, speed: float) -> LinearModel:
        """The :class:`~roadtrain.models.LinearModel` about straight running at ``speed``
        [m/s], computed once per speed and kept by this system (a manoeuvre that sets its
        amplitude from a steady-state gain pays for the linearisation once)."""
        from roadtrain.models.linear import linearise

        key = float(speed)
        if key not in self._linearised:
            self._linearised[key] = linearise(self.model, key)
        return self._linearised[key]

    # --- compiled forms -------------------------------------------------------------------
    def compiled(self, *, prescribed_speed: bool = False) -> CompiledForms:
        """The equations, their compiled form and the arrays they take (one access point; how
        the kernels are built from them is :mod:`roadtrain.sim.kernel`'s business).

        ``prescribed_speed`` flags unit 0 so that ``vx_0`` stays constant (a longitudinal
        constraint force, :class:`Capabilities`); only models with that capability.
        """
        key = bool(prescribed_speed)
        cached = self._compiled.get(key)
        if cached is None or cached[0] is not self.packed:
            cached = (self.packed, self._compile(key))
            self._compiled[key] = cached
        return cached[1]

    def _compile(self, prescribed_speed: bool) -> CompiledForms:
        p = self.packed
        arrays = p.arrays()
        if prescribed_speed:
            if not self.capabilities.prescribed_speed:
                raise RoadtrainValidationError(
                    "speed_hold",
                    "prescribed speed",
                    f"not supported by the {self.model.name} model",
                )
            unit_int = p.unit_int.copy()
            unit_int[0, UI_LOCKED] = 1
            arrays = (arrays[0], unit_int, *arrays[2:])
        return CompiledForms(
            equations=self.model.equations,
            dynamics=self.model.dynamics,
            arrays=arrays,
            nq=self.nq,
            n_inputs=self.n_inputs,
            tau_per_speed=self.model.tau_per_speed(),
            v_eps=self.low_speed_regularisation,
        )
