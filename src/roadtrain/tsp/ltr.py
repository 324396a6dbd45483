"""Load transfer ratio check: the chosen candidate replayed on the two-track model.

The candidates are predicted with the one-track model, which has no roll: its lateral
acceleration limit stands in for rollover (the project's validity study measured the one-track
model's error at <= 10 % up to about 0.25 g, 12-34 % at 0.35 g). This option checks the choice
against the model that has roll: the chosen candidate's inputs (road-wheel angle and axle forces,
which are the allocation of its actuation requests: :func:`~roadtrain.tsp.actuation.allocate`
inverts :func:`~roadtrain.tsp.actuation.acceleration_request`) are played open loop, zero-order
hold per prediction step, on :class:`~roadtrain.models.two_track.TwoTrackModel` from the same
state (roll states at rest), and the load transfer ratio of every roll-coupled group

``LTR_g(t) = sum_k (F_z,R - F_z,L) / sum_k (F_z,R + F_z,L)``  (over the group's axles)

is recorded over the horizon. Its peak ``|LTR_g|`` is judged against a limit, by default 0.6
(the RTAC load-transfer-ratio criterion of the PBS rules, :mod:`roadtrain.pbs.rollover`;
a group's wheels lift on one side at 1.0).

:class:`LoadTransferCheck` is a loop ``progress`` callback that replays each cycle's choice.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import check_positive
from roadtrain.sim.stepper import Stepper
from roadtrain.tsp.actuation import Actuation
from roadtrain.tsp.predictor import CycleResult

__all__ = ["LTR_LIMIT", "LoadTransferReplay", "LoadTransferCheck", "replay_load_transfer"]

FloatArray = NDArray[np.float64]

#: Default limit of the peak load transfer ratio of any roll-coupled group [-].
LTR_LIMIT = 0.6


@dataclass(frozen=True, slots=True)
class LoadTransferReplay:
    """One replay: ``ltr (T, G)`` of every roll-coupled group ``groups`` (unit indices) at
    ``times`` [s from the start of the replay], the two-track ``states (T, n_states)`` and
    ``inputs (T, n_inputs)``, and the ``limit`` it is judged by."""

    times: FloatArray
    ltr: FloatArray
    groups: tuple[tuple[int, ...], ...]
    limit: float = field(metadata={"unit": "-"})
    states: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    inputs: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def peak(self) -> FloatArray:
        """Peak ``|LTR|`` of each group over the replay, ``(G,)``."""
        return np.asarray(np.max(np.abs(self.ltr), axis=0))

    @property
    def margin(self) -> float:
        """``limit`` minus the largest peak (negative: the limit is exceeded)."""
        return float(self.limit - np.max(self.peak))

    @property
    def ok(self) -> bool:
        """Whether every group's peak is within the limit."""
        return self.margin >= 0.0

    def table(self) -> list[dict[str, Any]]:
        """One row per group: its units, peak |LTR|, the limit and the margin."""
        return [
            {"group": g, "units": ",".join(map(str, units)), "peak_ltr": float(p),
             "limit": self.limit, "margin": float(self.limit - p)}
            for g, (units, p) in enumerate(zip(self.groups, self.peak, strict=True))
        ]  # fmt: skip


def _two_track_state(two_track: Any, one_track: Any, x: FloatArray) -> FloatArray:
    """The two-track state of one-track state ``x`` (roll angles and rates zero)."""
    x2 = np.asarray(two_track.initial_state(float(x[one_track.nq])), dtype=float)
    names = list(two_track.state_names)
    for i, name in enumerate(one_track.state_names):
        x2[names.index(name)] = x[i]
    return x2


def replay_load_transfer(
    two_track: Any,
    one_track: Any,
    x: FloatArray,
    inputs: FloatArray,
    dt: float,
    *,
    limit: float = LTR_LIMIT,
) -> LoadTransferReplay:
    """Play ``inputs (T, n_inputs)`` (held over each ``dt`` [s]) on ``two_track`` from the
    one-track state ``x`` of ``one_track``; the load transfer ratio of every roll-coupled group
    at the ``T`` sample times.

    Parameters
    ----------
    two_track
        A :class:`~roadtrain.models.two_track.TwoTrackModel` of the same combination.
    one_track
        The one-track model the inputs and ``x`` belong to (same inputs, same first states).
    x
        One-track state at the start [SI].
    inputs
        Model inputs per step (road-wheel angles [rad], axle forces [N], grade [rad]).
    dt
        Step [s].
    limit
        Limit of the peak ``|LTR|`` [-], in ``(0, 1]``.
    """
    check_positive("dt", dt)
    if not 0.0 < limit <= 1.0 or not np.isfinite(limit):
        raise RoadtrainValidationError("limit", limit, "an LTR limit must be in (0, 1]")
    if two_track.name != "two_track":
        raise RoadtrainValidationError("two_track", two_track.name, "must be the two-track model")
    us = np.asarray(inputs, dtype=float)
    if us.ndim != 2 or us.shape[1] != two_track.n_inputs or us.shape[0] < 2:
        raise RoadtrainValidationError(
            "inputs", us.shape, f"must be (T >= 2, {two_track.n_inputs}) model inputs"
        )
    if list(one_track.input_names) != list(two_track.input_names):
        raise RoadtrainValidationError(
            "one_track", one_track.name, "inputs differ from the two-track model's"
        )
    n_t = us.shape[0]
    actuation = Actuation(two_track.n_inputs, two_track.packed.n_axles)
    times = dt * np.arange(n_t, dtype=np.float64)
    actuation.set(actuation.table(times, us))
    stepper = Stepper(two_track, actuation, initial_state=_two_track_state(two_track, one_track, x),
                      dt=dt)  # fmt: skip
    out = stepper.advance(n_t - 1)
    xs = np.asarray(out["xs"])
    channels = two_track.extra_channels(xs, us)
    groups = tuple(tuple(int(i) for i in g) for g in two_track.groups)
    ltr = np.stack([channels[f"ltr_group_{g}"][0] for g in range(len(groups))], axis=1)
    return LoadTransferReplay(
        times=times, ltr=ltr, groups=groups, limit=float(limit), states=xs, inputs=us
    )


class LoadTransferCheck:
    """A loop ``progress(time, cycle)`` callback: every ``every``-th cycle, the chosen candidate
    is replayed on the two-track model (:func:`replay_load_transfer`) and recorded.

    Parameters
    ----------
    one_track
        The predictor's one-track model.
    limit
        Limit of the peak ``|LTR|`` [-].
    every
        Replay every ``every``-th cycle (1: all).
    dt
        Prediction step of the cycles [s].
    """

    def __init__(
        self, one_track: Any, *, dt: float, limit: float = LTR_LIMIT, every: int = 1
    ) -> None:
        from roadtrain.models.two_track import TwoTrackModel

        if int(every) < 1:
            raise RoadtrainValidationError("every", every, "must be >= 1")
        check_positive("dt", dt)
        self.one_track = one_track
        self.two_track = TwoTrackModel(one_track.combination)
        self.limit = float(limit)
        self.every = int(every)
        self.dt = float(dt)
        self.times: list[float] = []
        self.manoeuvres: list[str] = []
        self.replays: list[LoadTransferReplay] = []
        self._count = 0

    def __call__(self, time: float, cycle: CycleResult) -> None:
        self._count += 1
        if (self._count - 1) % self.every:
            return
        c = cycle.choice.index
        replay = replay_load_transfer(
            self.two_track, self.one_track, cycle.states[c, 0], cycle.inputs[c], self.dt,
            limit=self.limit,
        )  # fmt: skip
        self.times.append(float(time))
        self.manoeuvres.append(cycle.chosen.manoeuvre.value)
        self.replays.append(replay)

    def peaks(self) -> FloatArray:
        """Peak ``|LTR|`` per replayed cycle and group, ``(n, G)``."""
        if not self.replays:
            return np.zeros((0, 0))
        return np.stack([r.peak for r in self.replays])

    def summary(self) -> dict[str, Any]:
        """Replays, the largest peak per group, the limit and the cycles over it."""
        peaks = self.peaks()
        worst = peaks.max(axis=0) if peaks.size else np.zeros(0)
        return {
            "ltr_replays": len(self.replays),
            "ltr_limit": self.limit,
            "ltr_peak_per_group": [float(v) for v in worst],
            "ltr_cycles_over_limit": int(np.sum(np.any(peaks > self.limit, axis=1)))
            if peaks.size
            else 0,
        }
