"""Linearised one-track model about straight running at constant speed.

The Jacobians are exact: they are taken by CasADi's algorithmic differentiation of the *same*
generic equations the simulation kernel runs (:mod:`roadtrain.models.one_track_equations`),
so the linear and the nonlinear model cannot drift apart.

The lateral/yaw subsystem keeps the states ``Y, yaw_0, articulation_i, vy_0, yaw_rate_0,
articulation_rate_i`` (``X`` and ``vx_0`` decouple at constant speed) and the steer inputs. Its
two zero eigenvalues are the neutral lateral-position and heading integrators.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models.layout import A_FZ, AI_DRIVEN, S_DRAG, S_ROLLING
from roadtrain.models.one_track import OneTrackModel
from roadtrain.models.one_track_equations import AXLE_OUT_SIZE, UNIT_OUT_SIZE
from roadtrain.models.symbolic import parameter_vector, structure_key, symbolic_arrays
from roadtrain.models.system import VehicleModel

__all__ = ["Mode", "LinearModel", "linearise", "critical_speed"]

_ZERO_EIGENVALUE = 1e-7


@dataclass(frozen=True, slots=True)
class Mode:
    """One eigenmode: eigenvalue [1/s], damped frequency [Hz], damping ratio, eigenvector."""

    eigenvalue: complex
    frequency: float = field(metadata={"unit": "Hz"})
    damping_ratio: float = field(metadata={"unit": "-"})
    shape: np.ndarray

    @property
    def natural_frequency(self) -> float:
        """Undamped natural frequency |lambda| / (2 pi) [Hz]."""
        return float(abs(self.eigenvalue) / (2 * np.pi))


@dataclass(frozen=True, slots=True)
class LinearModel:
    """``dx/dt = A x + B u``, ``y = C x + D u`` of the lateral/yaw dynamics at ``speed``.

    Outputs ``y``: ``yaw_rate_i`` [rad/s], ``ay_i`` (CoG lateral acceleration [m/s^2]) of every
    unit, then ``articulation_i`` [rad].
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    speed: float = field(metadata={"unit": "m/s"})

    def modes(self) -> list[Mode]:
        """Oscillatory and real modes, zero eigenvalues (integrators) excluded, least damped
        first; each complex pair appears once (positive imaginary part). Ties (real modes all
        have damping ratio 1) are broken by frequency, then slowest decay first, so the order
        is total and does not depend on the eigen-solver's."""
        values, vectors = np.linalg.eig(self.a)
        modes = []
        for k, lam in enumerate(values):
            if abs(lam) < _ZERO_EIGENVALUE * max(1.0, np.max(np.abs(values))) or lam.imag < 0:
                continue
            modes.append(
                Mode(
                    eigenvalue=complex(lam),
                    frequency=float(abs(lam.imag) / (2 * np.pi)),
                    damping_ratio=float(-lam.real / abs(lam)),
                    shape=vectors[:, k],
                )
            )
        return sorted(modes, key=lambda m: (m.damping_ratio, m.frequency, -m.eigenvalue.real))

    def _index(self, names: tuple[str, ...], name: str, field: str) -> int:
        if name not in names:
            raise RoadtrainValidationError(field, name, f"must be one of {list(names)}")
        return names.index(name)

    def frequency_response(
        self, frequencies: np.ndarray, input_name: str, output_name: str
    ) -> np.ndarray:
        """Complex gain ``H(j 2 pi f)`` from an input to an output at ``frequencies`` [Hz]."""
        i = self._index(self.input_names, input_name, "input_name")
        o = self._index(self.output_names, output_name, "output_name")
        eye = np.eye(self.a.shape[0])
        gains = []
        for f in np.atleast_1d(np.asarray(frequencies, dtype=float)):
            s = 2j * np.pi * f
            gains.append(self.c[o] @ np.linalg.solve(s * eye - self.a, self.b[:, i]) + self.d[o, i])
        return np.array(gains)

    def steady_state_gain(self, input_name: str, output_name: str) -> float:
        """Steady-state gain of a rate/acceleration/angle output to a constant input.

        The lateral position and heading grow without bound in a steady turn, so the gain is
        taken on the subsystem without those two integrator states (they do not feed back).
        """
        i = self._index(self.input_names, input_name, "input_name")
        o = self._index(self.output_names, output_name, "output_name")
        keep = [k for k, n in enumerate(self.state_names) if n not in ("Y", "yaw_0")]
        a = self.a[np.ix_(keep, keep)]
        b = self.b[keep, i]
        c = self.c[o, keep]
        return float(-c @ np.linalg.solve(a, b) + self.d[o, i])


#: Largest speed ``linearise`` accepts [m/s] (far above any road vehicle; beyond it the drag
#: term of the equilibrium overflows).
MAX_SPEED = 1000.0


def _equilibrium_inputs(model: VehicleModel, speed: float) -> np.ndarray:
    """Inputs for straight running at ``speed``: driven axles balance rolling and air drag."""
    p = model.packed
    u = np.zeros(model.n_inputs)
    loads = p.axle_real[:, A_FZ]
    driven = p.axle_int[:, AI_DRIVEN] > 0
    resistance = p.scalars[S_ROLLING] * loads.sum() + p.scalars[S_DRAG] * speed * abs(speed)
    if driven.any():
        u[p.n_steer : p.n_steer + p.n_axles] = np.where(driven, loads / loads[driven].sum(), 0.0)
        u[p.n_steer : p.n_steer + p.n_axles] *= resistance
    return u


#: The Jacobian Functions built so far, per (equations, structure, sizes): built once per model
#: structure, evaluated with each combination's parameter vector.
_JACOBIANS: dict[tuple[Any, str, int, int], Any] = {}


def _jacobians(
    equations: Callable[..., Any], arrays: tuple[np.ndarray, ...], n_states: int, n_inputs: int
) -> Any:
    """``(x, u, p) -> (df/dx, df/du, dy/dx, dy/du)``, a CasADi Function of ``equations`` for the
    structure of ``arrays`` (:mod:`roadtrain.models.symbolic`), built once per structure.

    ``y`` stacks the yaw rate and lateral acceleration of every unit (``unit_out`` columns 2
    and 7 of the equations) and the articulation angles.
    """
    key = (equations, structure_key(arrays), n_states, n_inputs)
    if key in _JACOBIANS:
        return _JACOBIANS[key]
    import casadi as ca

    from roadtrain.backends import to_casadi

    symbolic, p = symbolic_arrays(arrays)
    n_units, n_axles = arrays[0].shape[0], arrays[2].shape[0]
    x = ca.SX.sym("x", n_states)
    u = ca.SX.sym("u", n_inputs)
    unit_out = ca.SX.zeros(n_units, UNIT_OUT_SIZE)
    axle_out = ca.SX.zeros(n_axles, AXLE_OUT_SIZE)
    dx = to_casadi(equations)(x, u, *symbolic, unit_out, axle_out)
    y = ca.vertcat(unit_out[:, 2], unit_out[:, 7], x[3 : 3 + n_units - 1])
    function = ca.Function(
        "linearisation",
        [x, u, p],
        [ca.jacobian(dx, x), ca.jacobian(dx, u), ca.jacobian(y, x), ca.jacobian(y, u)],
        {"cse": True},
    )
    if len(_JACOBIANS) >= 32:
        _JACOBIANS.pop(next(iter(_JACOBIANS)))
    _JACOBIANS[key] = function
    return function


def linearise(model: VehicleModel, speed: float) -> LinearModel:
    """Linearise ``model`` about straight running at ``speed`` [m/s] (exact CasADi Jacobians).

    Works for the one-track and the two-track model (any model whose generic ``equations`` have
    the one-track kernel signature and whose states start with the one-track states); the
    two-track model's roll states and roll rates are kept in the lateral subsystem.
    """
    capabilities = getattr(model, "capabilities", None)
    if capabilities is None or not capabilities.longitudinal_forces:
        raise RoadtrainValidationError(
            "model", type(model).__name__, "must be a OneTrackModel or a TwoTrackModel"
        )
    if not np.isfinite(speed) or not 0.0 < speed <= MAX_SPEED:
        raise RoadtrainValidationError(
            "speed", speed, f"must be a finite speed in (0, {MAX_SPEED:g}] m/s"
        )
    n = model.n_units
    nq = model.nq
    arrays = model.packed.arrays()
    jac = _jacobians(model.equations, arrays, model.n_states, model.n_inputs)
    x0 = model.initial_state(speed)
    u0 = _equilibrium_inputs(model, speed)
    a_full, b_full, c_full, d_full = (np.asarray(m) for m in jac(x0, u0, parameter_vector(arrays)))
    # X and vx_0 decouple at constant speed; everything else is the lateral/yaw(/roll) subsystem
    keep = [k for k in range(model.n_states) if k not in (0, nq)]
    steer = list(range(model.packed.n_steer))
    names = model.state_names
    outputs = tuple(
        [f"yaw_rate_{i}" for i in range(n)]
        + [f"ay_{i}" for i in range(n)]
        + [f"articulation_{i}" for i in range(n - 1)]
    )
    return LinearModel(
        a=a_full[np.ix_(keep, keep)],
        b=b_full[np.ix_(keep, steer)],
        c=c_full[:, keep],
        d=d_full[:, steer],
        state_names=tuple(names[k] for k in keep),
        input_names=tuple(model.input_names[k] for k in steer),
        output_names=outputs,
        speed=float(speed),
    )


def critical_speed(
    model: OneTrackModel, *, low: float = 1.0, high: float = 60.0, tolerance: float = 1e-3
) -> float:
    """Lowest speed in [low, high] m/s at which a mode becomes unstable (Re lambda > 0), found by
    scanning and bisection; ``inf`` if the model is stable over the whole range."""

    def unstable(v: float) -> bool:
        return any(m.eigenvalue.real > 0.0 for m in linearise(model, v).modes())

    speeds = np.linspace(low, high, 60)
    previous = low
    if unstable(low):
        return float(low)
    for v in speeds[1:]:
        if unstable(float(v)):
            lo, hi = previous, float(v)
            while hi - lo > tolerance:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
            return float(hi)
        previous = float(v)
    return float("inf")
