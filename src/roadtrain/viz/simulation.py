"""Figures of a simulation result (matplotlib, imported lazily).

Figures are made as :class:`matplotlib.figure.Figure` objects without pyplot, so plotting never
switches the caller's backend (a notebook keeps inline display) and never leaves figures open.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from roadtrain.errors import require_extra
from roadtrain.files import save_figure_atomic

__all__ = ["plot_result"]


def _axle_keys(result: Any) -> list[tuple[int, int]]:
    keys = []
    for name in result.channels:
        if name.startswith("axle_x_"):
            _, _, unit, axle = name.split("_")
            keys.append((int(unit), int(axle)))
    return keys


def _label(text: object) -> str:
    """``text`` safe as a matplotlib label: control characters dropped, ``$`` escaped (no
    mathtext parsing of user names)."""
    plain = "".join(ch for ch in str(text) if ch.isprintable())
    return plain.replace("$", r"\$")


def plot_result(result: Any, path: str | Path | None = None) -> Any:
    """Overview of a run: paths of every axle, lateral acceleration and yaw rate of each unit,
    articulation angles. Writes ``path`` (PNG/SVG/PDF by suffix) if given; returns the figure."""
    require_extra("matplotlib", "plots", "plotting a simulation result")
    from matplotlib.figure import Figure

    n = result.n_units
    t = result.time
    fig = Figure(figsize=(9, 11), constrained_layout=True)
    axes = fig.subplots(4, 1)
    ax = axes[0]
    for unit, axle in _axle_keys(result):
        ax.plot(
            result[f"axle_x_{unit}_{axle}"],
            result[f"axle_y_{unit}_{axle}"],
            lw=1.0,
            label=f"unit {unit} axle {axle}" if axle == 0 else None,
        )
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_title(f"{_label(result.metadata.get('combination', ''))}: axle paths")
    ax.legend(fontsize=7, ncol=2)
    for k, (prefix, label, scale) in enumerate(
        (("ay", "lateral acceleration [m/s²]", 1.0), ("yaw_rate", "yaw rate [deg/s]", 180 / np.pi)),
        start=1,
    ):
        for i in range(n):
            name = f"{prefix}_{i}"
            if name in result.channels:
                axes[k].plot(t, result[name] * scale, label=f"unit {i}")
        axes[k].set_ylabel(label)
        axes[k].legend(fontsize=7)
    for i in range(n - 1):
        axes[3].plot(t, np.degrees(result[f"articulation_{i}"]), label=f"coupling {i}")
    axes[3].set_ylabel("articulation [deg]")
    axes[3].set_xlabel("time [s]")
    if n > 1:
        axes[3].legend(fontsize=7)
    for a in axes:
        a.grid(True, alpha=0.3)
    if path is not None:
        save_figure_atomic(fig, path, dpi=110)
    return fig
