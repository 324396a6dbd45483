"""Yaw damping coefficient (YDC) from a pulse steer, with the linearised model's modes beside it.

Manoeuvre ``pulse-steer-v1`` (:mod:`roadtrain.sim.manoeuvres`): a 0.2 s road-wheel steer pulse at
the scheme's speed (NTC 100 km/h; Sweden 80 km/h, OpenPBS), then free motion with the steering
held straight. Test conditions and limit: ``tests/reference/pbs/limits.json`` (clauses there).

Metric (NTC rules, yaw damping coefficient: "the damping ratio of the least damped articulation
joint", thesis section 4.4): for every articulation joint take the free oscillation after the
pulse, from its first extremum until every joint's amplitude has fallen below the amplitude
threshold (``AMPLITUDE_THRESHOLD`` of the largest post-pulse articulation amplitude), find the
damping ratio of that joint's oscillation and report the least-damped joint.

Where the rules leave the estimator open, two are computed on the same amplitudes:

* **the rules' amplitude ratio** (``extra["amplitude_ratio_joint_j"]``): successive absolute
  extrema A_1, A_2, ... are half a period apart, so ``delta_h = mean ln(A_i / A_{i+1})`` and
  ``zeta = delta_h / sqrt(pi^2 + delta_h^2)`` (exact for one damped sine; the full-period formula
  on half-period extrema under-estimates zeta by about half, digest 3.4). On a signal carrying
  several modes of close frequency the ratios beat: amplitudes grow for a while and the value
  can even turn negative on a stable vehicle (the triple road train gave -0.053 at 100 km/h).
* **the modal fit** (the value judged): the articulation signals of all joints are fitted at once
  by a sum of damped sinusoids (matrix pencil / shift-invariance of the block-Hankel matrix of the
  samples, an estimator of the exponents ``lambda_k`` of ``x_j(t) = sum_k c_jk exp(lambda_k t)``);
  each joint's damping is that of the least-damped oscillatory component carrying at least
  ``PARTICIPATION`` of the joint's largest component, ``zeta = -Re(lambda)/|lambda|``. For a
  single-mode signal this equals the amplitude ratio exactly; for several modes it stays on the
  least-damped one, which is what the definition asks for. Chosen for that reason.

Beside it, ``extra["linear_least_damped"]`` is ``min zeta`` over the oscillatory modes of the
model linearised at the same speed (an independent figure: the tests require agreement within
5 % for every shipped combination at 80 and 100 km/h).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roadtrain.pbs.common import ManoeuvreFailed, StandardResult
from roadtrain.pbs.context import Assessment
from roadtrain.pbs.highspeed import yaw_damping_speed
from roadtrain.pbs.limits import standard_info
from roadtrain.sim.manoeuvres import ManoeuvreId, OpenLoopManoeuvre

__all__ = [
    "AMPLITUDE_THRESHOLD",
    "INFO",
    "PARTICIPATION",
    "assess",
    "log_decrement_damping",
    "modal_fit",
    "pulse_run",
]

#: Oscillation amplitudes below this fraction of the largest post-pulse amplitude are ignored.
AMPLITUDE_THRESHOLD = 1e-3
#: A fitted component counts in a joint if it carries this fraction of its largest component.
PARTICIPATION = 0.05
#: Peak lateral acceleration of the pulse response kept in the linear regime [g].
_PULSE_AY_G = 0.1

INFO = standard_info(
    standard="yaw-damping",
    name="Yaw damping coefficient",
    manoeuvre=ManoeuvreId.PULSE_STEER.value,
    unit="-",
)


def _extrema(x: np.ndarray) -> np.ndarray:
    d = np.diff(x)
    return np.where(np.sign(d[1:]) != np.sign(d[:-1]))[0] + 1


def log_decrement_damping(
    signal: np.ndarray, *, skip: int = 1, n_ratios: int = 4, floor: float = AMPLITUDE_THRESHOLD
) -> float:
    """Damping ratio from the half-period log decrement of successive absolute extrema.

    Parameters
    ----------
    signal
        Free-oscillation samples (after the excitation).
    skip
        Leading extrema to ignore.
    n_ratios
        Number of successive amplitude ratios averaged.
    floor
        Extrema below ``floor * max|extremum|`` are ignored (the amplitude threshold).

    Returns
    -------
    float
        ``zeta = delta_h / sqrt(pi^2 + delta_h^2)``; NaN if fewer than two extrema remain.
    """
    x = np.asarray(signal, dtype=float)
    amplitudes = np.abs(x[_extrema(x)])
    if len(amplitudes) == 0:
        return float("nan")
    amplitudes = amplitudes[amplitudes > floor * amplitudes.max()][skip:]
    amplitudes = amplitudes[: n_ratios + 1]
    if len(amplitudes) < 2:
        return float("nan")
    delta = float(np.mean(np.log(amplitudes[:-1] / amplitudes[1:])))
    return delta / float(np.sqrt(np.pi**2 + delta**2))


def modal_fit(
    time: np.ndarray, signals: np.ndarray, *, sample_time: float = 0.1, rank_tol: float = 1e-7
) -> tuple[np.ndarray, np.ndarray]:
    """Exponents and amplitudes of a sum of damped exponentials fitted to free responses.

    Matrix pencil on the block-Hankel matrix ``H`` of the (resampled) samples: with ``U`` the
    left singular vectors of the ``r`` singular values above ``rank_tol * s_max``, the shift
    ``U[m:] = U[:-m] A`` gives ``A`` whose eigenvalues are ``z_k = exp(lambda_k dt)``; the
    amplitudes ``c_jk`` follow from a least-squares fit of ``x_j[n] = sum_k c_jk z_k^n``.

    Parameters
    ----------
    time
        Sample times [s], equally spaced.
    signals
        Array (channels, samples).
    sample_time
        Resampling interval [s] (the lateral modes are below 1 Hz).
    rank_tol
        Relative singular-value threshold of the model order.

    Returns
    -------
    tuple of numpy.ndarray
        ``lambda_k`` [1/s] (complex) and the amplitudes ``|c_jk|`` (modes, channels).
    """
    y = np.atleast_2d(np.asarray(signals, dtype=float))
    step = max(1, int(round(sample_time / float(time[1] - time[0]))))
    y = y[:, ::step]
    dt = float(time[1] - time[0]) * step
    m, n = y.shape
    if n < 8:
        raise ManoeuvreFailed("too few samples of free oscillation to fit")
    # few block rows keep the SVD small (order <= 4 m + 8 needs (rows - 1) m above that)
    rows = min(n // 2, max(24, (4 * m + 8) // m + 4))
    cols = n - rows + 1
    hankel = np.vstack([y[:, i : i + cols] for i in range(rows)])
    u, s, _ = np.linalg.svd(hankel, full_matrices=False)
    order = int(min(np.sum(s > rank_tol * s[0]), 4 * m + 8, rows * m - m))
    ur = u[:, :order]
    shift = np.linalg.pinv(ur[:-m]) @ ur[m:]
    z = np.linalg.eigvals(shift).astype(complex)
    z = z[np.abs(z) > 1e-12]
    lam = np.log(z) / dt
    vandermonde = z[None, :] ** np.arange(n)[:, None]
    coefficients, *_ = np.linalg.lstsq(vandermonde, y.T.astype(complex), rcond=None)
    return lam, np.abs(coefficients)


def pulse_run(assessment: Assessment) -> tuple[OpenLoopManoeuvre, Any]:
    """The (cached) pulse-steer manoeuvre and run."""
    speed = yaw_damping_speed(assessment)

    def build() -> tuple[OpenLoopManoeuvre, Any]:
        lin = assessment.linear(speed)
        gain = lin.steady_state_gain(lin.input_names[0], "ay_0")
        spec = OpenLoopManoeuvre(
            kind=ManoeuvreId.PULSE_STEER,
            speed=speed,
            steer_amplitude=_PULSE_AY_G * 9.80665 / gain,
            width=0.2,
            duration=12.0,
        )
        return spec, spec.simulation(assessment.one_track).run()

    return assessment.cached(("pulse", speed), build)


def _free_window(time: np.ndarray, signals: np.ndarray) -> slice:
    """From the first extremum after the pulse to the amplitude threshold of all joints."""
    first = min((int(_extrema(x)[0]) for x in signals if len(_extrema(x))), default=0)
    envelope = np.max(np.abs(signals), axis=0)
    above = np.nonzero(envelope > AMPLITUDE_THRESHOLD * envelope[first:].max())[0]
    last = int(above[-1]) + 1 if len(above) else len(time)
    return slice(first, last)


def assess(assessment: Assessment) -> StandardResult:
    """YDC of ``assessment.combination`` (single units have no articulation: not assessed)."""
    n = assessment.combination.n_units
    if n < 2:
        return INFO.not_assessed(assessment.scheme, "a single unit has no articulation joint")
    spec, result = pulse_run(assessment)
    if not result.completed:
        raise ManoeuvreFailed(f"the pulse-steer run {result.message}")
    after = result.time > 1.0 + spec.width
    time = result.time[after]
    signals = np.array([result[f"articulation_{j}"][after] for j in range(n - 1)])
    window = _free_window(time, signals)
    t_w, y_w = time[window], signals[:, window]
    if float(np.max(np.abs(y_w))) <= 0.0 or len(t_w) < 20:
        raise ManoeuvreFailed("no free oscillation after the pulse (no extrema to measure)")
    lam, amplitude = modal_fit(t_w, y_w)
    oscillatory = lam.imag > 1e-6
    zeta = -lam.real / np.abs(lam)
    extra: dict[str, float] = {}
    per_joint: list[float] = []
    for j in range(n - 1):
        share = amplitude[:, j] / max(float(amplitude[:, j].max()), 1e-300)
        present = oscillatory & (share >= PARTICIPATION)
        if np.any(present):
            k = int(np.argmin(np.where(present, zeta, np.inf)))
            per_joint.append(float(zeta[k]))
            extra[f"joint_{j}"] = float(zeta[k])
            extra[f"joint_{j}_frequency_hz"] = float(lam[k].imag / (2 * np.pi))
        extra[f"amplitude_ratio_joint_{j}"] = log_decrement_damping(y_w[j], skip=0)
    if not per_joint:
        raise ManoeuvreFailed("no oscillatory component in the articulation after the pulse")
    modes = [m for m in assessment.linear(spec.speed).modes() if m.frequency > 0.0]
    if modes:
        least = min(modes, key=lambda m: m.damping_ratio)
        extra["linear_least_damped"] = least.damping_ratio
        extra["linear_least_damped_frequency_hz"] = least.frequency
    return INFO.judge(
        assessment.scheme,
        min(per_joint),
        settings={
            "manoeuvre": spec.kind.value,
            "speed_kmh": spec.speed * 3.6,
            "pulse_width_s": spec.width,
            "steer_amplitude_rad": spec.steer_amplitude,
            "amplitude_threshold": AMPLITUDE_THRESHOLD,
            "estimator": "modal fit of the articulation free response (matrix pencil); "
            "least-damped joint",
        },
        extra=extra,
        trace={"pulse_steer": result},
        message="" if INFO.limit(assessment.scheme) else "no limit in this scheme",
    )
