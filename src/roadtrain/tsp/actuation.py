"""Actuation requests to the plant: road-wheel angle and longitudinal acceleration.

The traffic situation management layer sends, per control cycle, the chosen candidate's
road-wheel angle and acceleration request down to vehicle motion management (thesis 5.1).
:func:`allocate` is that layer's public allocation: the total longitudinal force
``F = m a + F_roll + c_d v |v| + m g sin(grade)`` (the driver model's own feed-forward,
:mod:`roadtrain.driver.kernel`) shared over the axles by the public allocation
(:func:`~roadtrain.sim.controllers.allocate_force`: drive force to the driven axles, braking
by the brake weights); below 0.3 m/s the brakes hold the grade force (the driver kernel's
standstill rule). :func:`acceleration_request` inverts it on a candidate's inputs, so that
allocating the request gives back the candidate's axle forces.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from roadtrain.driver import kernel as K
from roadtrain.models.system import System
from roadtrain.sim.controllers import (
    allocate_force,
    tabulated_output,
    tabulated_params,
    tabulated_update,
)

__all__ = ["allocate", "acceleration_request", "Actuation"]

FloatArray = NDArray[np.float64]


def allocate(
    row: FloatArray,
    steer: ArrayLike,
    acceleration: ArrayLike,
    grade: ArrayLike,
    speed: ArrayLike,
    n_inputs: int,
    *,
    system: System,
) -> FloatArray:
    """Model inputs ``(n, n_inputs)`` for road-wheel angles [rad] and acceleration requests
    [m/s^2] at speeds [m/s] on grades [rad] (``row``: a packed driver row of the combination,
    for the feed-forward and the input indices; the force goes to the axles through the public
    allocation :func:`~roadtrain.sim.controllers.allocate_force` of ``system``, the one the
    driver kernel uses)."""
    steer, acceleration, grade, speed = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(a, dtype=float)) for a in (steer, acceleration, grade, speed))
    )
    mass, g = row[K.P_MASS], row[K.P_GRAV]
    hold = mass * g * np.sin(grade)
    force = mass * acceleration + row[K.P_ROLL] + row[K.P_DRAG] * speed * np.abs(speed) + hold
    rest = force - hold
    fade = np.clip(speed / K._LOW_SPEED, -1.0, 1.0)
    force = np.where(rest < 0.0, hold + fade * rest, force)
    out = np.zeros((steer.size, n_inputs))
    out[:, int(row[K.P_STEER])] = steer
    first = int(row[K.P_FX0])
    out[:, first : first + int(row[K.P_NAX])] = allocate_force(system, force)
    out[:, int(row[K.P_GRADE_IN])] = grade
    return out


def acceleration_request(row: FloatArray, inputs: FloatArray, speed: FloatArray) -> FloatArray:
    """The acceleration request [m/s^2] behind model inputs ``(n, n_inputs)`` at ``speed``.

    Inverse of :func:`allocate` where the brakes do not fade (|v| >= 0.3 m/s); in the fade
    band the faded (effective) request.
    """
    first, n = int(row[K.P_FX0]), int(row[K.P_NAX])
    force = inputs[:, first : first + n].sum(axis=1)
    grade = inputs[:, int(row[K.P_GRADE_IN])]
    mass = row[K.P_MASS]
    res = (
        row[K.P_ROLL] + row[K.P_DRAG] * speed * np.abs(speed) + mass * row[K.P_GRAV] * np.sin(grade)
    )
    return np.asarray((force - res) / mass)


class Actuation:
    """The plant's in-loop controller: a zero-order hold of the requests of the present cycle
    (a tabulated input table, :mod:`roadtrain.sim.controllers`).

    Its update is the tabulated inputs' own (:func:`~roadtrain.sim.controllers.tabulated_update`),
    which does nothing for a table without a speed hold (:meth:`table`): the plant then runs on
    the same compiled kernel as the tabulated inputs of :class:`~roadtrain.sim.Simulation` (the
    PBS manoeuvres), one compilation for both on a fresh install (issue 11).
    """

    output = tabulated_output
    update = tabulated_update

    def __init__(self, n_inputs: int, n_axles: int) -> None:
        self.n_inputs = int(n_inputs)
        self.n_axles = int(n_axles)
        self._params = self.table(np.array([0.0, 1.0]), np.zeros((2, n_inputs)))

    def table(self, times: FloatArray, values: FloatArray) -> FloatArray:
        """Controller parameters that play ``values (n, n_inputs)`` held from each time [s]
        to the next (a step table: every value is repeated just before the next time)."""
        t = np.asarray(times, dtype=float)
        eps = 1e-9 * max(1.0, float(np.max(np.abs(t))))
        tt = np.empty(2 * t.size - 1)
        tt[0::2] = t
        tt[1::2] = t[1:] - eps
        vv = np.repeat(values, 2, axis=0)[:-1]
        zeros = np.zeros(self.n_axles)
        return tabulated_params(
            tt, vv, speed_hold=None, total_mass=1.0, constant_resistance=0.0,
            drag_coefficient=0.0, drive_weights=zeros, brake_weights=zeros,
            first_force_input=0, speed_state_index=0,
        )  # fmt: skip

    def set(self, params: FloatArray) -> None:
        """Use ``params`` (from :meth:`table`) from now on."""
        self._params = params

    def params(self) -> FloatArray:
        return self._params

    def initial_state(self) -> FloatArray:
        return np.zeros(1)
