"""Named output channels of a chain model over a time history (compute once, vectorised).

Channel names (i: unit index, k: axle index within its unit):

* ``x_i``, ``y_i``, ``yaw_i`` - CoG position [m] and heading [rad] of unit i (earth axes);
* ``vx_i``, ``vy_i``, ``yaw_rate_i``, ``ax_i``, ``ay_i``, ``yaw_acc_i`` - body velocity [m/s],
  yaw rate [rad/s], CoG acceleration in unit axes [m/s^2] and yaw acceleration [rad/s^2];
* ``articulation_i`` [rad] (theta_i = psi_i - psi_{i+1}), ``articulation_rate_i`` [rad/s];
* ``axle_x_i_k``, ``axle_y_i_k`` - axle centre position [m]; ``slip_i_k`` (S_Y [-]),
  ``fx_i_k``, ``fy_i_k`` (wheel axes [N]), ``fz_i_k`` [N], ``steer_i_k`` [rad];
* ``corner_x_i_c``, ``corner_y_i_c`` for c in ``fl, fr, rl, rr`` - body box corners [m] (units
  with a body box).

A model with an ``extra_channels(xs, us)`` method (the two-track model,
:mod:`roadtrain.models.two_track`) adds its own channels, ``name: (values, unit)``, to these.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterator, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from roadtrain.backends import to_numba
from roadtrain.models.layout import (
    A_X,
    AI_UNIT,
    U_BODY_FRONT,
    U_BODY_REAR,
    U_HALF_WIDTH,
)
from roadtrain.models.one_track_equations import AXLE_OUT_SIZE, UNIT_OUT_SIZE, unit_poses

if TYPE_CHECKING:
    from roadtrain.models.system import VehicleModel

__all__ = [
    "Channels",
    "build_channels",
    "instant_outputs",
    "CORNERS",
    "UNIT_OUT_SIZE",
    "AXLE_OUT_SIZE",
]

CORNERS = ("fl", "fr", "rl", "rr")


def instant_outputs(
    model: VehicleModel,
    x: np.ndarray,
    u: np.ndarray,
    arrays: tuple[np.ndarray, ...] | None = None,
) -> tuple[np.ndarray, ...]:
    """Unit buffer, axle buffer and unit poses at one instant, each with a leading axis of 1
    (``arrays``: the packed arrays to use instead of the model's, e.g. with a prescribed
    speed)."""
    p = model.packed
    units = np.zeros((p.n_units, UNIT_OUT_SIZE))
    axles = np.zeros((p.n_axles, AXLE_OUT_SIZE))
    model.dynamics(x, u, *(arrays if arrays is not None else p.arrays()), units, axles)
    poses = to_numba(unit_poses)(x, p.unit_real)
    return units[None], axles[None], np.asarray(poses)[None]


class Channels(Mapping[str, np.ndarray]):
    """The channels of one run as a read-only mapping, each computed on first access.

    The names (and so ``len``, iteration and ``in``) are known at once; the values of a group
    (a unit's pose, an axle's position, a unit's box corners, ...) are computed from the recorded
    arrays when one of them is first read, then kept. Most channels are views of the recorded
    buffers; the positions of axles and body corners need trigonometry over the run. Pickled as
    a plain ``dict`` of every channel.
    """

    __slots__ = ("_groups", "_values", "_raw", "_blocks")

    def __init__(
        self,
        groups: dict[str, Callable[[], dict[str, np.ndarray]]],
        raw: tuple[np.ndarray, ...] = (),
        blocks: dict[str, tuple[np.ndarray, tuple[str, ...]]] | None = None,
    ) -> None:
        self._groups = groups
        self._values: dict[str, np.ndarray] = {}
        self._raw = raw
        self._blocks = blocks or {}

    def block(self, names: list[str]) -> np.ndarray | None:
        """The channels ``names`` as the columns of one recorded array ``(n_samples,
        len(names))`` (a view, nothing computed), if they are exactly one recorded block (e.g.
        every axle's ``slip_i_k`` in axle order); else ``None``."""
        if not names:
            return None
        prefix = names[0].rsplit("_", 2)[0] if names[0].count("_") >= 2 else names[0]
        for key in (prefix, names[0].rsplit("_", 1)[0]):
            entry = self._blocks.get(key)
            if entry is not None and list(entry[1]) == names:
                return entry[0]
        return None

    def __getitem__(self, name: str) -> np.ndarray:
        value = self._values.get(name)
        if value is None:
            group = self._groups[name]  # KeyError for an unknown name, as a dict
            self._values.update(group())
            value = self._values[name]
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(self._groups)

    def __len__(self) -> int:
        return len(self._groups)

    def __contains__(self, name: object) -> bool:
        return name in self._groups

    def __repr__(self) -> str:
        return f"Channels({len(self)} channels: {list(self._groups)[:6]}...)"

    def __reduce__(self) -> tuple[Any, ...]:
        return (dict, (dict(self.items()),))

    def raw_finite(self) -> bool | None:
        """Whether every recorded array the channels are computed from is finite (then every
        channel is: they are finite functions of them); ``None`` if the mapping does not know
        (extra model channels computed otherwise)."""
        if not self._raw:
            return None
        return all(bool(np.isfinite(a).all()) for a in self._raw)


def build_channels(
    model: VehicleModel,
    time: np.ndarray,
    xs: np.ndarray,
    us: np.ndarray,
    unit_out: np.ndarray,
    axle_out: np.ndarray,
    poses: np.ndarray,
) -> tuple[Channels, dict[str, str]]:
    """All channels of ``model`` from a recorded run (computed on first access, :class:`Channels`).

    Parameters
    ----------
    model
        The model that produced the run.
    time, xs, us
        Sample times [s], states and inputs (rows per sample).
    unit_out, axle_out, poses
        Recorded model buffers ``(T, n, UNIT_OUT_SIZE)``, ``(T, na, AXLE_OUT_SIZE)`` and unit
        poses ``(T, n, 3)`` (see :mod:`roadtrain.sim.kernel`).

    Returns
    -------
    (channels, units)
        Arrays of length ``len(time)`` by name, and the SI unit of each channel.
    """
    p = model.packed
    xs = np.asarray(xs, dtype=float)
    time = np.asarray(time, dtype=float)
    groups: dict[str, Callable[[], dict[str, np.ndarray]]] = {}
    units: dict[str, str] = {}

    def declare(names: list[tuple[str, str]], group: Callable[[], dict[str, np.ndarray]]) -> None:
        for name, unit in names:
            groups[name] = group
            units[name] = unit

    def views(pairs: dict[str, tuple[np.ndarray, str]]) -> None:
        # views of the recorded buffers: one group each (taking a view costs next to nothing)
        for name, (values, unit) in pairs.items():
            groups[name] = functools.partial(_single, name, values)
            units[name] = unit

    n = p.n_units
    nq = n + 2
    kinematic = not model.capabilities.longitudinal_forces
    declared: dict[str, tuple[np.ndarray, str]] = {"time": (time, "s")}
    for i in range(n):
        declared[f"x_{i}"] = (poses[:, i, 0], "m")
        declared[f"y_{i}"] = (poses[:, i, 1], "m")
        declared[f"yaw_{i}"] = (poses[:, i, 2], "rad")
    if not kinematic:
        for i in range(n):
            for col, name, unit in _UNIT_COLUMNS:
                declared[f"{name}_{i}"] = (unit_out[:, i, col], unit)
    for i in range(n - 1):
        declared[f"articulation_{i}"] = (xs[:, 3 + i], "rad")
        if not kinematic:
            declared[f"articulation_rate_{i}"] = (xs[:, nq + 3 + i], "rad/s")
    views(declared)
    counters = [0] * n
    for k in range(p.n_axles):
        i = int(p.axle_int[k, AI_UNIT])
        j = counters[i]
        counters[i] += 1
        declare(
            [(f"axle_x_{i}_{j}", "m"), (f"axle_y_{i}_{j}", "m")],
            functools.partial(_axle_position, poses, i, j, float(p.axle_real[k, A_X])),
        )
        if not kinematic:
            views(
                {
                    f"{name}_{i}_{j}": (axle_out[:, k, col], unit)
                    for col, name, unit in _AXLE_COLUMNS
                }
            )
    for i in range(n):
        if not model.combination.units[i].has_body_box:
            continue  # a dynamics-only unit: no body box, no corner channels
        box = (
            float(p.unit_real[i, U_BODY_FRONT]),
            float(p.unit_real[i, U_BODY_REAR]),
            float(p.unit_real[i, U_HALF_WIDTH]),
        )
        declare(
            [(f"corner_{axis}_{i}_{corner}", "m") for corner in CORNERS for axis in "xy"],
            functools.partial(_corners, poses, i, box),
        )
    views(
        {
            f"input_{name}": (us[:, j], "rad" if name.startswith("steer") else "-")
            for j, name in enumerate(model.input_names)
        }
    )
    # model-specific channels (the two-track model's wheel loads, roll angles, LTR, ...)
    raw: tuple[np.ndarray, ...] = (time, xs, us, unit_out, axle_out, poses)
    # recorded blocks of several channels, read at once by the validity guards
    blocks: dict[str, tuple[np.ndarray, tuple[str, ...]]] = {
        "yaw": (poses[:, :, 2], tuple(f"yaw_{i}" for i in range(n)))
    }
    if not kinematic:
        axle_names = _axle_names(p)
        for col, name, _ in _AXLE_COLUMNS:
            blocks[name] = (axle_out[:, :, col], tuple(f"{name}_{a}" for a in axle_names))
        for col, name, _ in _UNIT_COLUMNS:
            blocks[name] = (unit_out[:, :, col], tuple(f"{name}_{i}" for i in range(n)))
    extra = getattr(model, "extra_channels", None)
    if extra is not None:
        raw = ()
        more = dict(extra(xs, us))
        views(more)
        blocks = {k: v for k, v in blocks.items() if not set(v[1]) & set(more)}
    return Channels(groups, raw, blocks), units


def _axle_names(p: Any) -> list[str]:
    """``"i_j"`` (unit, axle within the unit) of every packed axle, in packed order."""
    counters = [0] * p.n_units
    out = []
    for k in range(p.n_axles):
        i = int(p.axle_int[k, AI_UNIT])
        out.append(f"{i}_{counters[i]}")
        counters[i] += 1
    return out


_UNIT_COLUMNS = (
    (0, "vx", "m/s"),
    (1, "vy", "m/s"),
    (2, "yaw_rate", "rad/s"),
    (6, "ax", "m/s^2"),
    (7, "ay", "m/s^2"),
    (5, "yaw_acc", "rad/s^2"),
)
_AXLE_COLUMNS = (
    (0, "slip", "-"),
    (1, "fx", "N"),
    (2, "fy", "N"),
    (3, "fz", "N"),
    (4, "steer", "rad"),
)


def _single(name: str, values: np.ndarray) -> dict[str, np.ndarray]:
    return {name: values}


def _axle_position(poses: np.ndarray, i: int, j: int, lx: float) -> dict[str, np.ndarray]:
    """Axle centre ``(x, y)`` [m] of axle ``j`` of unit ``i``, ``lx`` [m] ahead of its CoG."""
    psi = poses[:, i, 2]
    return {
        f"axle_x_{i}_{j}": poses[:, i, 0] + lx * np.cos(psi),
        f"axle_y_{i}_{j}": poses[:, i, 1] + lx * np.sin(psi),
    }


def _corners(poses: np.ndarray, i: int, box: tuple[float, float, float]) -> dict[str, np.ndarray]:
    """Body box corners of unit ``i`` [m] (``box``: front, rear, half width from the CoG)."""
    front, rear, half = box
    psi = poses[:, i, 2]
    c, s = np.cos(psi), np.sin(psi)
    out: dict[str, np.ndarray] = {}
    for corner, (bx, by) in zip(
        CORNERS, ((front, half), (front, -half), (rear, half), (rear, -half)), strict=True
    ):
        out[f"corner_x_{i}_{corner}"] = poses[:, i, 0] + bx * c - by * s
        out[f"corner_y_{i}_{corner}"] = poses[:, i, 1] + bx * s + by * c
    return out
