"""Step a plant with an in-loop controller and keep both states between calls.

:meth:`roadtrain.sim.Simulation.run` starts from the controller's initial state every time; a
receding-horizon loop (the traffic situation prediction, issue 14) instead advances the plant one
control cycle at a time, reads the state, decides, and goes on. :class:`Stepper` is that: the
same compiled kernel, run from the current time ``t`` with the current controller state, which
the kernel advances in place. ``n`` calls of ``advance(k)`` give the same states as one
``advance(n k)`` to round-off (the controller's update at a cycle boundary is called twice with a
zero time step, which changes nothing).

>>> stepper = Stepper(model, driver, initial_state=x0, dt=0.05)
>>> stepper.advance(2)            # 0.1 s
>>> stepper.time, stepper.state, stepper.controller_state
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainError, RoadtrainValidationError
from roadtrain.models.system import System, VehicleModel
from roadtrain.quantities import check_finite, check_positive
from roadtrain.sim import kernel

__all__ = ["Stepper"]


class Stepper:
    """A plant and its in-loop controller, advanced step by step.

    Parameters
    ----------
    model
        The model (one-track, two-track, kinematic).
    controller
        An in-loop controller (``output``/``update`` numba functions, ``params()``,
        ``initial_state()``; see :class:`roadtrain.sim.Controller`).
    initial_state
        Plant state at ``t0``.
    dt
        Output and controller step [s].
    t0
        Start time [s].
    controller_state
        Controller state to start from (default ``controller.initial_state()``).
    """

    def __init__(
        self,
        model: VehicleModel | System,
        controller: Any,
        *,
        initial_state: np.ndarray,
        dt: float,
        t0: float = 0.0,
        controller_state: np.ndarray | None = None,
    ) -> None:
        check_positive("dt", dt)
        check_finite("t0", t0)
        x0 = np.array(initial_state, dtype=float)
        system = model if isinstance(model, System) else System(model)
        if x0.shape != (system.n_states,) or not np.all(np.isfinite(x0)):
            raise RoadtrainValidationError(
                "initial_state", x0.shape, f"must be {system.n_states} finite values"
            )
        self.system = system
        self.model = system.model
        self._forms = system.compiled()
        self.controller = controller
        self.dt = float(dt)
        self._t0 = float(t0)
        self._steps = 0
        self._x = x0
        start = controller.initial_state() if controller_state is None else controller_state
        self._cstate = np.array(start, dtype=float)
        self._params = np.ascontiguousarray(controller.params(), dtype=float)
        self._kernel = kernel.kernel_for(
            self._forms.equations,
            controller.output,
            controller.update,
            getattr(controller, "hold", None),
        )

    @property
    def time(self) -> float:
        """Current time [s]."""
        return self._t0 + self._steps * self.dt

    @property
    def state(self) -> np.ndarray:
        """Current plant state (a copy)."""
        return self._x.copy()

    @property
    def controller_state(self) -> np.ndarray:
        """Current controller state (a copy)."""
        return self._cstate.copy()

    def set_params(self, params: np.ndarray) -> None:
        """Replace the controller's parameter row from now on (e.g. a new actuation request)."""
        self._params = np.ascontiguousarray(params, dtype=float)

    def advance(self, n_steps: int, *, record: bool = False) -> dict[str, Any]:
        """Advance ``n_steps`` steps of ``dt``; returns the kernel output of this stretch
        (``xs`` ``(n_steps + 1, n_states)`` from the current state, ``us``, recorded outputs
        if ``record``, ``status``) and adds ``time`` (absolute, [s])."""
        if int(n_steps) < 1:
            raise RoadtrainValidationError("n_steps", n_steps, "must be >= 1")
        t = self.time
        out: dict[str, Any] = self._kernel.integrate(
            self._x,
            self.dt,
            int(n_steps),
            nq=self._forms.nq,
            tau_per_speed=self._forms.tau_per_speed,
            v_eps=self._forms.v_eps,
            arrays=self._forms.arrays,
            n_inputs=self._forms.n_inputs,
            ctrl_params=self._params,
            ctrl_state=self._cstate,
            record=record,
            t0=t,
        )
        if out["status"] != kernel.STATUS_OK:
            raise RoadtrainError(
                f"the plant diverged at t = {t + out['done'] * self.dt:.2f} s (unstable motion)"
            )
        self._x = np.array(out["xs"][-1])
        self._steps += int(n_steps)
        out["time"] = t + self.dt * np.arange(int(n_steps) + 1)
        return out
