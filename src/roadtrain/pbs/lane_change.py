"""The path-following single lane change of SAE J2179 / ISO 14791 (``sae-j2179-lane-change-v1``).

Definition (SAE J2179; NTC PBS rearward amplification and HSTO; recalled, digest 3.3,
unverified): at constant speed (88 km/h) the *steer-axle lateral acceleration* follows one period
of a sine of amplitude 0.15 g at 0.4 Hz. In ground axes, ``d2y/dt2 = A sin(2 pi f tau)`` for
``0 <= tau <= 1/f`` gives a final offset ``W = A / (2 pi f^2)`` = 1.46 m (digest 6, item 7).

How the steer is found (model inversion, then iterative learning): the steer that makes the
*linearised* one-track model's steer-axle acceleration equal the target is computed in the
frequency domain, ``delta(omega) = a_ref(omega) / H_a(omega)``, with
``H_a = (j omega)^2 C (j omega I - A)^-1 B`` for the steer-axle lateral position
``Y + x_s psi`` and ``H_a(0)`` the steady-state lateral-acceleration gain; content above
``cutoff`` is dropped. The nonlinear one-track model is then run with that steer and the
remaining acceleration error (second difference of the simulated steer-axle path) is inverted
the same way and added, ``iterations`` times. The inverse is two-sided, so a non-minimum-phase
part would show as steer before the manoeuvre starts; the run has a lead-in for that. This is
exact path following in the linear range (the tests check the final offset against W) and
needs no tuned controller gains. The residual path error is reported in the settings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.models import LinearModel, OneTrackModel
from roadtrain.pbs.common import ManoeuvreFailed
from roadtrain.quantities import check_nonnegative, check_positive, quantity
from roadtrain.sim import Simulation, SimulationResult, SpeedHold, Tabulated
from roadtrain.sim.kernel import STATUS_OK
from roadtrain.units import G

__all__ = ["LANE_CHANGE_ID", "LaneChange", "LaneChangeRun", "first_axle_path"]

LANE_CHANGE_ID = "sae-j2179-lane-change-v1"


@dataclass(frozen=True, slots=True, kw_only=True)
class LaneChange:
    """Settings of the path-following single lane change.

    Parameters
    ----------
    speed
        Constant speed [m/s] (SAE J2179: 88 km/h).
    lateral_acceleration
        Amplitude A of the steer-axle lateral acceleration [m/s^2] (0.15 g).
    frequency
        Frequency f of the single sine period [Hz] (0.4 Hz).
    start
        Time the manoeuvre starts [s] (lead-in of straight running).
    settle
        Time simulated after the sine period ends [s].
    dt
        Output step [s].
    iterations
        Corrections of the steer on the nonlinear model after the linear inversion.
    cutoff
        Highest frequency kept in the inverted steer [Hz].
    """

    speed: float = quantity("m/s", default=88.0 / 3.6)
    lateral_acceleration: float = quantity("m/s^2", default=0.15 * G)
    frequency: float = quantity("Hz", default=0.4)
    start: float = quantity("s", default=2.0)
    settle: float = quantity("s", default=6.0)
    dt: float = quantity("s", default=0.01)
    iterations: int = 2
    cutoff: float = quantity("Hz", default=5.0)

    def __post_init__(self) -> None:
        check_positive("speed", self.speed)
        check_positive("lateral_acceleration", self.lateral_acceleration)
        check_positive("frequency", self.frequency)
        check_positive("start", self.start)
        check_nonnegative("settle", self.settle)
        check_positive("dt", self.dt)
        check_positive("cutoff", self.cutoff)
        # plausibility (issue 11): outside these the width or the duration overflows
        if not 0.01 <= self.frequency <= 10.0:
            raise RoadtrainValidationError("frequency", self.frequency, "must be in [0.01, 10] Hz")
        if not self.lateral_acceleration <= 100.0:
            raise RoadtrainValidationError(
                "lateral_acceleration", self.lateral_acceleration, "must be <= 100 m/s^2"
            )

    @property
    def width(self) -> float:
        """Final lateral offset ``W = A / (2 pi f^2)`` [m] (digest 6, item 7)."""
        return self.lateral_acceleration / (2.0 * np.pi * self.frequency**2)

    @property
    def duration(self) -> float:
        """Simulated time [s], a whole number of steps."""
        raw = self.start + 1.0 / self.frequency + self.settle
        return float(np.ceil(raw / self.dt - 1e-9) * self.dt)

    def reference(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Target steer-axle lateral position [m] and acceleration [m/s^2] at ``t`` [s]."""
        w = 2.0 * np.pi * self.frequency
        tau = np.clip(np.asarray(t, dtype=float) - self.start, 0.0, 1.0 / self.frequency)
        inside = (np.asarray(t) >= self.start) & (np.asarray(t) <= self.start + 1 / self.frequency)
        acc = np.where(inside, self.lateral_acceleration * np.sin(w * tau), 0.0)
        pos = self.lateral_acceleration / w * (tau - np.sin(w * tau) / w)
        after = np.asarray(t) - self.start - 1.0 / self.frequency
        pos = np.where(after > 0.0, self.width, pos)
        return pos, acc

    def settings(self) -> dict[str, float | str]:
        """The settings as plain numbers (for results and reports)."""
        return {
            "manoeuvre": LANE_CHANGE_ID,
            "speed_kmh": self.speed * 3.6,
            "lateral_acceleration_g": self.lateral_acceleration / G,
            "frequency_hz": self.frequency,
            "width_m": self.width,
            "path_following": "linear-model inversion + iterative correction on the nonlinear "
            "one-track model",
        }


@dataclass(frozen=True, slots=True)
class LaneChangeRun:
    """A lane change as run: the simulation result, the steer used and the path error."""

    spec: LaneChange
    result: SimulationResult
    steer: np.ndarray
    path_error: float = field(metadata={"unit": "m"})

    @property
    def time(self) -> np.ndarray:
        """Sample times [s]."""
        return self.result.time


def _steer_axle_x(model: OneTrackModel) -> float:
    """x of the first steered axle from unit 0's CoG [m]."""
    return model.system.steer_axle_x


def _acceleration_response(lin: LinearModel, x_s: float, freqs: np.ndarray) -> np.ndarray:
    """``H_a(j 2 pi f)``: steer -> steer-axle lateral (ground) acceleration, linear model."""
    names = lin.state_names
    c = np.zeros(len(names))
    c[names.index("Y")] = 1.0
    c[names.index("yaw_0")] = x_s
    b = lin.b[:, 0]
    n = lin.a.shape[0]
    omega = 2.0 * np.pi * freqs
    out = np.empty(len(freqs), dtype=complex)
    nonzero = omega > 0.0
    s = 1j * omega[nonzero]
    mats = s[:, None, None] * np.eye(n)[None] - lin.a[None]
    sol = np.linalg.solve(mats, np.broadcast_to(b, (len(s), n))[..., None])[..., 0]
    out[nonzero] = s**2 * (sol @ c)
    out[~nonzero] = lin.steady_state_gain(lin.input_names[0], "ay_0")
    return out


def _invert(signal: np.ndarray, response: np.ndarray, keep: np.ndarray, n_fft: int) -> np.ndarray:
    spectrum = np.fft.rfft(signal, n_fft)
    steer = np.where(keep, spectrum / response, 0.0)
    return np.fft.irfft(steer, n_fft)[: len(signal)]


def first_axle_path(sim: Simulation) -> np.ndarray:
    """Lateral position of unit 0's first axle centre [m] (channel ``axle_y_0_0``) of a run,
    from the kernel's recorded poses alone: an intermediate iteration of the path following
    needs no full result (channels, validity checks), and this is the channel's own formula.

    Raises
    ------
    ManoeuvreFailed
        If the run diverges.
    """
    out = sim.kernel.integrate(
        sim.initial_state,
        sim.dt,
        sim.n_steps,
        ctrl_params=sim.controller.params(),
        ctrl_state=sim.controller.initial_state().copy(),
        **sim._kernel_args(),
    )
    if out["status"] != STATUS_OK:
        raise ManoeuvreFailed(f"the lane change run {sim.result_from(out).message}")
    poses = out["poses"]
    lx = float(sim.system.axle_x[0])
    return np.asarray(poses[:, 0, 1] + lx * np.sin(poses[:, 0, 2]))


def run_lane_change(model: OneTrackModel, lin: LinearModel, spec: LaneChange) -> LaneChangeRun:
    """Run the path-following lane change on ``model`` (``lin``: linearised at ``spec.speed``).

    Raises
    ------
    ManoeuvreFailed
        If a run diverges (jack-knife, instability).
    """
    n_steps = int(round(spec.duration / spec.dt))
    t = np.arange(n_steps + 1) * spec.dt
    y_ref, a_ref = spec.reference(t)
    n_fft = int(2 ** np.ceil(np.log2(2 * len(t))))
    freqs = np.fft.rfftfreq(n_fft, spec.dt)
    response = _acceleration_response(lin, _steer_axle_x(model), freqs)
    keep = (freqs <= spec.cutoff) & (np.abs(response) > 1e-12)
    steer = _invert(a_ref, response, keep, n_fft)
    hold = SpeedHold(target_speed=spec.speed)
    result: SimulationResult | None = None
    for iteration in range(spec.iterations + 1):
        sim = Simulation(
            model,
            {"steer": Tabulated(times=tuple(t), values=tuple(steer))},
            duration=spec.duration,
            dt=spec.dt,
            speed_hold=hold,
        )
        if iteration == spec.iterations:
            result = sim.run()
            if not result.completed:
                raise ManoeuvreFailed(f"the lane change run {result.message}")
            break
        y = first_axle_path(sim)
        acc = np.gradient(np.gradient(y, spec.dt), spec.dt)
        steer = steer + _invert(a_ref - acc, response, keep, n_fft)
    assert result is not None
    error = float(np.max(np.abs(result["axle_y_0_0"] - y_ref)))
    return LaneChangeRun(spec=spec, result=result, steer=steer, path_error=error)
