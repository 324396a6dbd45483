"""Central finite-difference Jacobians of a model's ``rhs`` (the independent figure the
linearisation tests compare the exact Jacobians with)."""

from __future__ import annotations

from typing import Any

import numpy as np


def fd_jacobians(
    model: Any, x0: np.ndarray, u0: np.ndarray, inputs: list[int], step: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """``(df/dx, df/du[:, inputs])`` of ``model.rhs(0, x, u)`` at ``(x0, u0)`` by central
    differences of ``step`` in each state and in each input index of ``inputs``."""
    a_fd = np.zeros((model.n_states, model.n_states))
    for j in range(model.n_states):
        dx = np.zeros(model.n_states)
        dx[j] = step
        a_fd[:, j] = (model.rhs(0, x0 + dx, u0) - model.rhs(0, x0 - dx, u0)) / (2 * step)
    b_fd = np.zeros((model.n_states, len(inputs)))
    for j, k in enumerate(inputs):
        du = np.zeros(model.n_inputs)
        du[k] = step
        b_fd[:, j] = (model.rhs(0, x0, u0 + du) - model.rhs(0, x0, u0 - du)) / (2 * step)
    return a_fd, b_fd
