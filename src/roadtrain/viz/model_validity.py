"""Heat map of the one-track model's validity study (matplotlib, no pyplot; imported lazily)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from roadtrain.campaign.model_validity import MANOEUVRES, METRICS, ValidityResult
from roadtrain.errors import require_extra
from roadtrain.files import save_figure_atomic

__all__ = ["plot"]


def plot(result: ValidityResult, path: Path) -> None:
    """Heat maps of the one-track model's error (matplotlib, no pyplot), 5 % and 10 % contours."""
    require_extra("matplotlib", "plots", "the model-validity heat maps")
    from matplotlib.figure import Figure  # no pyplot: the caller's backend is left alone

    fig = Figure(figsize=(13, 7.5))
    axes = fig.subplots(2, 3, sharex=True, sharey=True)
    f = np.arange(len(result.frequencies))
    a = np.arange(len(result.accelerations))
    for r, manoeuvre in enumerate(MANOEUVRES):
        for c, metric in enumerate(METRICS):
            ax = axes[r, c]
            data = 100 * result.errors[manoeuvre][metric]
            data = np.where(result.rollover[manoeuvre], np.nan, data)
            image = ax.imshow(
                np.minimum(data, 30),
                origin="lower",
                aspect="auto",
                cmap="viridis",
                vmin=0,
                vmax=30,
            )
            ax.contour(f, a, np.nan_to_num(data, nan=100), levels=[5, 10], colors=["w", "r"])
            for (i, j), value in np.ndenumerate(data):
                text = "R" if result.rollover[manoeuvre][i, j] else f"{value:.0f}"
                ax.text(
                    j,
                    i,
                    text,
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="k" if (np.isfinite(value) and value > 18) else "w",
                )
            ax.set_title(f"{manoeuvre}: {metric}")
            ax.set_xticks(f, [f"{v:g}" for v in result.frequencies])
            ax.set_yticks(a, [f"{v:g}" for v in result.accelerations])
            if r == 1:
                ax.set_xlabel("steer frequency [Hz]")
            if c == 0:
                ax.set_ylabel("nominal peak last-unit a_y [g]")
    fig.colorbar(image, ax=axes, label="one-track error vs two-track [%] (white 5 %, red 10 %)")
    fig.suptitle(
        "A-double, 80 km/h, Magic Formula tyres: one-track model error (R = two-track rollover)"
    )
    save_figure_atomic(fig, path, dpi=110)
